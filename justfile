# Recipes for the shepherding reproduction. `just --list` shows them.

# Run the whole test suite (the command CI runs).
test:
    cargo test --workspace --locked

# Simulator throughput: environment steps per second on one thread.
bench:
    cargo run --release --locked -p shepherd-bench -- sim

# Resumable: re-running skips complete cells; stages whose kinds are not implemented yet
# are listed as not run. `verify` then re-checks every artifact's checksums.
# The full reproduction of the paper: experiments/paper.toml, report stage included.
reproduce-all:
    cargo run --release --locked -p shepherd-runner -- run experiments/paper.toml
    cargo run --release --locked -p shepherd-runner -- verify experiments/paper.toml

# The same pipeline, small (experiments/quick.toml).
quick:
    cargo run --release --locked -p shepherd-runner -- run experiments/quick.toml
    cargo run --release --locked -p shepherd-runner -- verify experiments/quick.toml

# Every cell of an experiment (id, config hash, axes) and the counts, without running.
expand spec="experiments/paper.toml":
    cargo run --release --locked -p shepherd-runner -- expand {{spec}}

# Formatting and lints, as required at every commit.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets --locked -- -D warnings
