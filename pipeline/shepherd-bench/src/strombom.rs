//! The Strömbom dog on the first K scenarios of an evaluation set (`--scenarios K`, default
//! 100; main-env scenarios, or simplified-env ones with `--simplified`; seeds
//! `derive_indexed(derive_seed(0, "bench-eval"), k)`): success rate and mean task time.
//! `--decisions K` changes T_max (the step budget is T_max·τ_max); `--sheep PRESET` the
//! reading of Table 1. `--grid` sweeps r_a (hence f(N)) and the rule's offsets, to show
//! their effect.

use crate::clock::cpu_seconds_of;
use shepherd_sim::evaluate::evaluate_on_seeds;
use shepherd_sim::herding::{HerdingEnvParams, HerdingPreset};
use shepherd_sim::params::{SheepParams, SheepPreset};
use shepherd_sim::streams::{derive_indexed, derive_seed};
use shepherd_sim::strombom::{StrombomDog, StrombomParams};
use std::process::ExitCode;

/// `strombom [--simplified] [--grid] [--scenarios K] [--decisions K] [--sheep PRESET]`.
#[derive(clap::Args)]
pub struct Args {
    /// Evaluate on the simplified env instead of the main one.
    #[arg(long)]
    simplified: bool,
    /// Sweep r_a (hence f(N)), the collect offset and the drive offset scale.
    #[arg(long)]
    grid: bool,
    /// Evaluate on the first K scenarios of the evaluation set.
    #[arg(long, value_name = "K", default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..))]
    scenarios: u64,
    /// T_max, the decision budget (default: the env preset's); the step budget is T_max·τ_max.
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
    decisions: Option<u32>,
    /// The sheep preset, a reading of Table 1.
    #[arg(long, value_name = "PRESET", default_value = "paper", value_parser = crate::SheepPresetParser)]
    sheep: SheepPreset,
}

pub fn run(args: &Args) -> ExitCode {
    let preset = if args.simplified {
        HerdingPreset::Simplified
    } else {
        HerdingPreset::Main
    };
    let (scenarios, sheep) = (args.scenarios, SheepParams::preset(args.sheep));
    let mut env = HerdingEnvParams::preset(preset);
    if let Some(k) = args.decisions {
        env.t_max_decisions = k;
    }
    let root = derive_seed(0, "bench-eval");
    let seeds: Vec<u64> = (0..scenarios).map(|k| derive_indexed(root, k)).collect();
    let candidates: Vec<StrombomParams> = if args.grid {
        let mut v = Vec::new();
        for agent_radius in [0.4, 1.0, 2.0] {
            for collect_offset in [0.4, 1.0, 2.0] {
                for drive_offset_scale in [0.5, 1.0, 2.0] {
                    v.push(StrombomParams {
                        agent_radius,
                        collect_offset,
                        drive_offset_scale,
                        ..StrombomParams::default()
                    });
                }
            }
        }
        v
    } else {
        vec![StrombomParams::default()]
    };
    println!(
        "Strömbom dog, {preset:?} env, {scenarios} scenarios, step limit {}",
        env.step_limit()
    );
    println!(
        "{:>8} {:>8} {:>8} {:>8} {:>9} {:>16} {:>8}",
        "r_a", "f(N)", "collect", "drive×", "success", "mean steps (ok)", "cpu s"
    );
    for params in candidates {
        let mut dog = StrombomDog::new(params).expect("grid parameters are valid");
        let mut outcomes = Vec::new();
        let secs = cpu_seconds_of(|| {
            outcomes = evaluate_on_seeds(&env, &sheep, &mut dog, &seeds).expect("preset is valid");
        });
        let ok: Vec<f64> = outcomes
            .iter()
            .filter(|o| o.success)
            .map(|o| f64::from(o.steps))
            .collect();
        let mean = if ok.is_empty() {
            f64::NAN
        } else {
            ok.iter().sum::<f64>() / ok.len() as f64
        };
        println!(
            "{:>8} {:>8.2} {:>8} {:>8} {:>8.1}% {:>16.1} {:>8.2}",
            params.agent_radius,
            params.collected_radius(env.n_sheep),
            params.collect_offset,
            params.drive_offset_scale,
            100.0 * ok.len() as f64 / outcomes.len() as f64,
            mean,
            secs
        );
    }
    ExitCode::SUCCESS
}
