# Recipes for the shepherding reproduction. `just --list` shows them.

# Run the whole test suite (the command CI runs).
test:
    cargo test --workspace --locked

# Simulator throughput: environment steps per second on one thread.
bench:
    cargo run --release --locked -p shepherd-bench -- sim

# Resumable: re-running skips complete cells; stages whose kinds are not implemented yet
# are listed as not run. `verify` then re-checks every artifact's checksums, and `report`
# writes reports/paper/ from the artifacts (keeping a report the `report` stage already
# wrote from the same cells, so it is made once).
# The full reproduction of the paper: experiments/paper.toml, ending with its report.
reproduce-all:
    cargo run --release --locked -p shepherd-runner -- run experiments/paper.toml
    cargo run --release --locked -p shepherd-runner -- verify experiments/paper.toml
    cargo run --release --locked -p shepherd-runner -- report experiments/paper.toml

# The same pipeline, small (experiments/quick.toml), ending with reports/quick/.
quick:
    cargo run --release --locked -p shepherd-runner -- run experiments/quick.toml
    cargo run --release --locked -p shepherd-runner -- verify experiments/quick.toml
    cargo run --release --locked -p shepherd-runner -- report experiments/quick.toml

# Every cell of an experiment (id, config hash, axes) and the counts, without running.
expand spec="experiments/paper.toml":
    cargo run --release --locked -p shepherd-runner -- expand {{spec}}

# Formatting and lints, as required at every commit.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets --locked -- -D warnings

# Check trajectory recordings (trajectories.mcap) with the Python `mcap` reader, installed into .venv/.
check-mcap PATH="artifacts":
    test -x .venv/bin/python || python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check mcap==1.6.0
    .venv/bin/python tools/check_mcap.py {{PATH}}

# Open a record cell's trajectories in the Rerun viewer (or print how to install it).
view TARGET:
    cargo run --release --locked -p shepherd-runner -- view {{TARGET}}
