# Recipes for the shepherding reproduction. `just --list` shows them.

# Run the whole test suite (the command CI runs): the Rust tests, then the Python package's.
test:
    ./.ci/run

# Simulator throughput: environment steps per second on one thread.
bench:
    cargo run --release --locked -p shepherd-bench -- sim

# experiments/paper.toml is the paper's protocol under Table 1's reading B (docs/model.md §1), with
# the drive offset as a paired grid axis; readings.toml sets the three readings side by
# side; push-ablations.toml the learning core's ablations (raw Eq. 3, frame, tabular).
# The full reproduction: the three experiments, each with its report, then README's results
# block and reports/CLAIMS.md from every committed report.
reproduce-all:
    just experiment experiments/paper.toml
    just experiment experiments/readings.toml
    just experiment experiments/push-ablations.toml
    just summary

# Resumable (complete cells are skipped); the report is kept only if it was written from the
# same cells, made by the same revisions, by the same report code.
# One experiment: run its cells, re-check every artifact's checksums, write reports/<experiment>/.
experiment spec:
    cargo run --release --locked -p shepherd-runner -- run {{spec}}
    cargo run --release --locked -p shepherd-runner -- verify {{spec}}
    cargo run --release --locked -p shepherd-runner -- report {{spec}}

# Beyond the paper: the learned and the Strömbom dog from N = 10 to 500 sheep, constant
# density and L = 200 (experiments/swarm-size.toml, about 10 min on 2 cores).
swarm-size:
    just experiment experiments/swarm-size.toml

# The baseline against its own paper: our Strömbom shepherd on Strömbom et al. (2014)'s
# agents, their success map over (N, n), the open readings, the distance study, and the
# same dog on our Eq. 2 sheep (experiments/strombom-2014.toml; 9–12 min on a 2-core AMD
# EPYC, docs/performance.md).
strombom-2014:
    just experiment experiments/strombom-2014.toml

# Beyond the paper: the learned mode selector and the Strömbom dog over Strömbom et al.
# (2014)'s agents in the paper's task, N = 20, 50, 100 (experiments/strombom-world.toml).
strombom-world:
    just experiment experiments/strombom-world.toml

# Beyond the paper: the main env's flock starting as k = 1 (the paper's square), 2, 3, 4
# separated groups (experiments/split-starts.toml). Not in reproduce-all: 320 mode-training
# runs whose episodes grow with k, 18.6 core-hours summed on a 2-core AMD EPYC (a k = 4
# training cell about 140–250 s, one per core); best on a cluster (`shepherd slurm`).
split-starts:
    just experiment experiments/split-starts.toml

# The same pipeline, small (experiments/quick.toml), ending with reports/quick/.
quick:
    just experiment experiments/quick.toml

# README.md's results block and reports/CLAIMS.md, from the committed reports' claims
# ledgers (`shepherd summary --check` fails when either is stale).
summary:
    cargo run --release --locked -p shepherd-runner -- summary

# Every cell of an experiment (id, config hash, axes) and the counts, without running;
# `just expand SPEC --configs` prints each cell's resolved config.toml too.
expand spec="experiments/paper.toml" *args:
    cargo run --release --locked -p shepherd-runner -- expand {{spec}} {{args}}

# Every stage kind's parameters (key, type, default, meaning), or one kind's:
# `just kinds strombom-eval`. docs/parameters.md holds the same reference.
kinds kind="":
    cargo run --release --locked -p shepherd-runner -- kinds {{kind}}

# Regenerate docs/parameters.md from the parameter types (a test fails when it is stale).
parameters:
    cargo run --release --locked -p shepherd-runner -- kinds > docs/parameters.md

# Formatting and lints, as required at every commit.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets --locked -- -D warnings

# Check trajectory recordings (trajectories.mcap) with the Python `mcap` reader, installed into .venv/.
check-mcap PATH="artifacts":
    test -x .venv/bin/python || python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check mcap==1.6.0
    .venv/bin/python tools/check_mcap.py {{PATH}}

# Open an evaluation cell's trajectories in the Rerun viewer (or print how to install it),
# e.g. `just view artifacts/paper/mode-eval/curriculum/seed-00`.
view TARGET:
    cargo run --release --locked -p shepherd-runner -- view {{TARGET}}

# The readers of the project's own files fed damaged copies of real ones, CASES cases per
# property: the Rust readers (tests/readers_fuzz.rs: policy.bin, manifest.json, config.toml,
# claims, failure records, Parquet) and the Python ones (python/tests/test_readers_fuzz.py:
# policy.bin, a store through read_experiment, recordings through tools/check_mcap.py, in
# the venv .ci/run builds under target/). Never a panic, always an error or a corrupt cell.
# The Python readers get PY_CASES (each case reads a whole store: 2,000 take about 5 min).
fuzz cases="50000" py_cases="2000":
    PROPTEST_CASES={{cases}} cargo test --locked -p shepherd-runner --test readers_fuzz -- --nocapture
    test -x target/python-venv/bin/pytest || (python3 -m venv target/python-venv && target/python-venv/bin/pip install --quiet --disable-pip-version-check "./python[test]")
    SHEPHERD_FUZZ_CASES={{py_cases}} SHEPHERD_BIN=target/debug/shepherd target/python-venv/bin/pytest -q python/tests/test_readers_fuzz.py

# Several runners on one store of experiments/quick.toml, killed with SIGKILL at random
# moments and restarted, ROUNDS times; then the final tables against an undisturbed run's.
soak rounds="50":
    cargo build --release --locked -p shepherd-runner
    python3 tools/soak.py --rounds {{rounds}}

# The runner's own overhead on a generated experiment of cheap cells (docs/performance.md,
# "The runner at many cells"): wall time and peak memory of each command.
bench-runner *cells:
    cargo build --release --locked -p shepherd-runner
    python3 tools/bench_runner.py {{cells}}
