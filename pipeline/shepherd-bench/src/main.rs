//! `shepherd-bench <benchmark>`: throughput measurements, printed as tables. Run in release:
//! `cargo run --release -p shepherd-bench -- sim`. These are measurements, not tests: they
//! never fail on a number, they report it.

mod clock;
mod sim;
mod strombom;

use std::process::ExitCode;

const USAGE: &str = "usage: shepherd-bench <benchmark>\n\nbenchmarks:\n  sim       simulator steps per second on one thread, N in {1, 15, 50, 200, 1000, 10000}\n  strombom  the Strömbom dog on 100 evaluation scenarios [--simplified] [--grid] [--scenarios K]";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("sim") => sim::run(&args[1..]),
        Some("strombom") => strombom::run(&args[1..]),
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
