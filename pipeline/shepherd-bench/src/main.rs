//! `shepherd-bench <benchmark>`: throughput measurements, printed as tables. Run in release:
//! `cargo run --release -p shepherd-bench -- sim`. These are measurements, not tests: they
//! never fail on a number, they report it. `shepherd-bench <benchmark> --help` lists each
//! benchmark's options.

mod clock;
mod mode;
mod push;
mod sim;
mod strombom;
mod strombom2014;

use clap::builder::{PossibleValue, RangedI64ValueParser, TypedValueParser};
use clap::{Parser, Subcommand};
use shepherd_sim::params::SheepPreset;
use std::ffi::OsStr;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "shepherd-bench",
    about = "Throughput benchmarks of the shepherding simulator and learners (run in --release).",
    // As the hand-written parser did: a repeated option takes its last value.
    args_override_self = true
)]
struct Cli {
    #[command(subcommand)]
    benchmark: Benchmark,
}

#[derive(Subcommand)]
enum Benchmark {
    /// Simulator steps per second on one thread, N in {1, 15, 50, 200, 1000, 10000}.
    Sim(sim::Args),
    /// The Strömbom dog on 100 evaluation scenarios.
    Strombom(strombom::Args),
    /// Strömbom et al. (2014)'s own model: steps per second and the n-nearest-neighbour
    /// search against a full sort, N in {50, 150, 1000}, n in {N - 1, 10}.
    #[command(name = "strombom-2014")]
    Strombom2014(strombom2014::Args),
    /// Mode-selection training + evaluation on one seed.
    Mode(mode::Args),
    /// Push training steps per CPU-second (learning included).
    Push(push::ThroughputArgs),
    /// 15 seeds × 2 conditions of push training + greedy evaluation on 2 threads, per-seed
    /// table and wall time.
    PushProtocol(push::ProtocolArgs),
}

/// Parses `--sheep PRESET`, a sheep preset (docs/model.md §1) by its configuration name, with
/// [`SheepPreset::from_name`]; `--help` lists the names.
#[derive(Clone)]
struct SheepPresetParser;

impl TypedValueParser for SheepPresetParser {
    type Value = SheepPreset;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<SheepPreset, clap::Error> {
        // A function parser formats the error with the flag's name.
        SheepPreset::from_name.parse_ref(cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            SheepPreset::ALL.iter().map(|(_, n)| PossibleValue::new(*n)),
        ))
    }
}

/// Parses a count option, a positive integer.
fn positive() -> RangedI64ValueParser<usize> {
    RangedI64ValueParser::new().range(1..)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // A SHEPHERD_SIMD the simulator cannot honour: say so and stop, before any kernel.
    match shepherd_sim::simd::selected() {
        Ok(path) => eprintln!("SIMD path of the Eq. 2 sweep: {}", path.name()),
        Err(e) => {
            eprintln!("shepherd-bench: {e}");
            return ExitCode::from(2);
        }
    }
    match cli.benchmark {
        Benchmark::Sim(args) => sim::run(&args),
        Benchmark::Strombom(args) => strombom::run(&args),
        Benchmark::Strombom2014(args) => strombom2014::run(&args),
        Benchmark::Mode(args) => mode::run(&args),
        Benchmark::Push(args) => push::run_throughput(&args),
        Benchmark::PushProtocol(args) => push::run_protocol(&args),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("shepherd-bench").chain(args.iter().copied()))
    }

    #[test]
    fn the_command_line_is_well_formed() {
        Cli::command().debug_assert();
    }

    #[test]
    fn bad_arguments_exit_2_naming_the_flag() {
        for (args, flag) in [
            (&["sim", "0"][..], "[N]"),
            (&["strombom", "--sheep", "nope"], "--sheep"),
            (&["strombom-2014", "1"], "[N]"),
            (&["mode", "--main", "x"], "--main"),
            (&["push", "--condition", "x"], "--condition"),
            (&["push-protocol", "--threads", "0"], "--threads"),
        ] {
            let err = parse(args).err().expect("rejected");
            assert_eq!(err.exit_code(), 2, "{args:?}");
            assert!(err.to_string().contains(flag), "{args:?}: {err}");
        }
    }
}
