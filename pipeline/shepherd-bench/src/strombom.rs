//! The Strömbom dog on the first K scenarios of an evaluation set (default: 100 main-env
//! scenarios, seeds `derive_indexed(derive_seed(0, "bench-eval"), k)`): success rate and
//! mean task time. `--decisions K` changes T_max (the step budget is T_max·τ_max); `--sheep PRESET` the reading of Table 1. `--grid` sweeps r_a (hence f(N)) and the rule's offsets, to show their effect.

use crate::clock::cpu_seconds_of;
use shepherd_sim::evaluate::evaluate_on_seeds;
use shepherd_sim::herding::{HerdingEnvParams, HerdingPreset};
use shepherd_sim::params::SheepParams;
use shepherd_sim::streams::{derive_indexed, derive_seed};
use shepherd_sim::strombom::{StrombomDog, StrombomParams};
use std::process::ExitCode;

pub fn run(args: &[String]) -> ExitCode {
    let mut preset = HerdingPreset::Main;
    let mut scenarios = 100u64;
    let mut grid = false;
    let mut decisions = None;
    let mut sheep = SheepParams::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--simplified" => preset = HerdingPreset::Simplified,
            "--grid" => grid = true,
            "--decisions" => match it.next().and_then(|v| v.parse().ok()) {
                Some(k) if k > 0 => decisions = Some(k),
                _ => {
                    eprintln!("shepherd-bench strombom: --decisions takes a positive integer");
                    return ExitCode::from(2);
                }
            },
            "--scenarios" => match it.next().and_then(|v| v.parse().ok()) {
                Some(k) if k > 0 => scenarios = k,
                _ => {
                    eprintln!("shepherd-bench strombom: --scenarios takes a positive integer");
                    return ExitCode::from(2);
                }
            },
            "--sheep" => match crate::sheep_preset(it.next()) {
                Some(p) => sheep = SheepParams::preset(p),
                None => {
                    eprintln!("shepherd-bench strombom: --sheep takes paper, paper-45-5, paper-044-5-5 or paper-literal");
                    return ExitCode::from(2);
                }
            },
            other => {
                eprintln!("shepherd-bench strombom: unknown argument {other:?} (known: --simplified, --grid, --scenarios K, --decisions K, --sheep PRESET)");
                return ExitCode::from(2);
            }
        }
    }
    let mut env = HerdingEnvParams::preset(preset);
    if let Some(k) = decisions {
        env.t_max_decisions = k;
    }
    let root = derive_seed(0, "bench-eval");
    let seeds: Vec<u64> = (0..scenarios).map(|k| derive_indexed(root, k)).collect();
    let candidates: Vec<StrombomParams> = if grid {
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
