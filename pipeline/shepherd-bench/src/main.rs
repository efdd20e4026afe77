//! `shepherd-bench <benchmark>`: throughput measurements, printed as tables. Run in release:
//! `cargo run --release -p shepherd-bench -- sim`. These are measurements, not tests: they
//! never fail on a number, they report it.

mod clock;
mod mode;
mod push;
mod sim;
mod strombom;

use shepherd_sim::params::SheepPreset;
use std::process::ExitCode;

/// A sheep preset (SPEC §1) by its configuration name: `paper`, `paper-45-5`, `paper-044-5-5`, `paper-literal`.
fn sheep_preset(name: Option<&String>) -> Option<SheepPreset> {
    name.and_then(|n| serde_json::from_value(serde_json::Value::String(n.clone())).ok())
}

const USAGE: &str = "usage: shepherd-bench <benchmark>\n\nbenchmarks:\n  sim       simulator steps per second on one thread, N in {1, 15, 50, 200, 1000, 10000}\n  strombom  the Strömbom dog on 100 evaluation scenarios [--simplified] [--grid] [--scenarios K] [--decisions K] [--sheep PRESET]\n  mode      mode-selection training + evaluation on one seed [--simplified K] [--main K] [--seed S] [--push-policy FILE] [--drive-offset X] [--sheep PRESET]\n  push      push training steps per CPU-second (learning included) [--episodes K] [--seeds S] [--condition C] [--config JSON]\n  push-protocol  15 seeds × 2 conditions of push training + greedy evaluation on 2 threads, per-seed table and wall time [--seeds S] [--threads T] [--episodes K] [--scenarios K] [--condition C] [--config JSON]";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("sim") => sim::run(&args[1..]),
        Some("strombom") => strombom::run(&args[1..]),
        Some("mode") => mode::run(&args[1..]),
        Some("push") => push::run_throughput(&args[1..]),
        Some("push-protocol") => push::run_protocol(&args[1..]),
        Some("-h" | "--help") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        other => {
            eprintln!("shepherd-bench: unknown benchmark {other:?}\n\n{USAGE}");
            ExitCode::from(2)
        }
    }
}
