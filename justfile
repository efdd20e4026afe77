# Recipes for the shepherding reproduction. `just --list` shows them.

# Run the whole test suite (the command CI runs).
test:
    cargo test --workspace --locked

# Simulator throughput: environment steps per second on one thread.
bench:
    cargo run --release --locked -p shepherd-bench -- sim

# The full reproduction of the paper (experiments/paper.toml) and its report.
reproduce-all:
    @echo "reproduce-all: the experiment runner is not built yet (issue 3); see README.md" >&2
    @exit 1

# Formatting and lints, as required at every commit.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets --locked -- -D warnings
