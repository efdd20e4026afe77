//! The Strömbom dog on the first K scenarios of an evaluation set (default: 100 main-env
//! scenarios, seeds `derive_indexed(derive_seed(0, "bench-eval"), k)`): success rate and
//! mean task time. `--grid` sweeps the rule's offsets, to choose its defaults.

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
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--simplified" => preset = HerdingPreset::Simplified,
            "--grid" => grid = true,
            "--scenarios" => match it.next().and_then(|v| v.parse().ok()) {
                Some(k) if k > 0 => scenarios = k,
                _ => {
                    eprintln!("shepherd-bench strombom: --scenarios takes a positive integer");
                    return ExitCode::from(2);
                }
            },
            other => {
                eprintln!("shepherd-bench strombom: unknown argument {other:?} (known: --simplified, --grid, --scenarios K)");
                return ExitCode::from(2);
            }
        }
    }
    let env = HerdingEnvParams::preset(preset);
    let root = derive_seed(0, "bench-eval");
    let seeds: Vec<u64> = (0..scenarios).map(|k| derive_indexed(root, k)).collect();
    let candidates: Vec<StrombomParams> = if grid {
        let mut v = Vec::new();
        for collect_offset in [0.4, 1.0, 2.0] {
            for drive_offset_scale in [0.5, 1.0, 2.0] {
                for stop_radius in [0.0, 1.2] {
                    v.push(StrombomParams {
                        collect_offset,
                        drive_offset_scale,
                        stop_radius,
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
        "{:>8} {:>8} {:>8} {:>9} {:>14} {:>8}",
        "collect", "drive×", "stop", "success", "mean steps (ok)", "cpu s"
    );
    for params in candidates {
        let mut dog = StrombomDog::new(params).expect("grid parameters are valid");
        let mut outcomes = Vec::new();
        let secs = cpu_seconds_of(|| {
            outcomes = evaluate_on_seeds(&env, &SheepParams::default(), &mut dog, &seeds)
                .expect("preset is valid");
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
            "{:>8} {:>8} {:>8} {:>8.1}% {:>14.1} {:>8.2}",
            params.collect_offset,
            params.drive_offset_scale,
            params.stop_radius,
            100.0 * ok.len() as f64 / outcomes.len() as f64,
            mean,
            secs
        );
    }
    ExitCode::SUCCESS
}
