//! Mode-selection training and evaluation on one seed, to measure speed and quality while
//! tuning: `mode [--simplified K] [--main K] [--seed S] [--push-policy FILE]
//! [--drive-offset X] [--sheep PRESET]` (`--simplified 0`: no curriculum). Without a push
//! policy file the Strömbom pushing behaviour executes the options. Prints the training's
//! throughput (low-level sheep and dog steps per CPU-second of the training thread, the
//! option execution, the flock analysis and the learning all included), then the learned
//! policy's results on 100 scenarios of each env, its modes sampled and greedy, beside the
//! drive-only and uniform reference selectors.

use crate::clock::cpu_seconds_of;
use shepherd_learn::{PushController, PushPolicy, StrombomPush};
use shepherd_mode::episode::Pusher;
use shepherd_mode::{
    evaluate_mode, train_mode, Actions, ModeCondition, ModeEvaluation, ModeTrainConfig,
    ReferenceSelector, Selector,
};
use shepherd_sim::params::{SheepParams, SheepPreset};
use shepherd_sim::streams::{derive_indexed, derive_seed};
use std::path::PathBuf;
use std::process::ExitCode;

/// `mode [--simplified K] [--main K] [--seed S] [--push-policy FILE] [--drive-offset X]
/// [--sheep PRESET]`.
#[derive(clap::Args)]
pub struct Args {
    /// Training episodes on the simplified env; 0 trains on the main env only
    /// (non-curriculum).
    #[arg(long, value_name = "K", default_value_t = ModeTrainConfig::default().simplified_episodes)]
    simplified: usize,
    /// Training episodes on the main env.
    #[arg(long, value_name = "K", default_value_t = ModeTrainConfig::default().main_episodes)]
    main: usize,
    /// The training seed.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// A push policy file to execute the options (default: the Strömbom pushing behaviour).
    #[arg(long, value_name = "FILE")]
    push_policy: Option<PathBuf>,
    /// The drive option's offset k (≥ 0): its push policy is shown a point k·√n behind the
    /// LCCM.
    #[arg(
        long,
        value_name = "X",
        allow_negative_numbers = true,
        default_value_t = ModeTrainConfig::default().options.drive_offset
    )]
    drive_offset: f64,
    /// The sheep preset, a reading of Table 1.
    #[arg(long, value_name = "PRESET", default_value = "paper", value_parser = crate::SheepPresetParser)]
    sheep: SheepPreset,
}

pub fn run(args: &Args) -> ExitCode {
    let mut config = ModeTrainConfig {
        simplified_episodes: args.simplified,
        main_episodes: args.main,
        sheep: SheepParams::preset(args.sheep),
        ..ModeTrainConfig::default()
    };
    config.options.drive_offset = args.drive_offset;
    if config.simplified_episodes == 0 {
        config.condition = ModeCondition::NonCurriculum;
    }
    match &args.push_policy {
        Some(path) => {
            let bytes = match std::fs::read(path) {
                Ok(b) => b,
                Err(e) => {
                    eprintln!("shepherd-bench mode: cannot read {}: {e}", path.display());
                    return ExitCode::from(2);
                }
            };
            match PushPolicy::from_bytes(&bytes) {
                Ok(mut p) => {
                    let side = p.meta.layout.scale;
                    measure(&config, &mut p, side, args.seed)
                }
                Err(e) => {
                    eprintln!("shepherd-bench mode: {}: {e}", path.display());
                    ExitCode::from(2)
                }
            }
        }
        None => measure(
            &config,
            &mut StrombomPush {
                offset: 1.0,
                v_dog: config.sheep.v_dog,
            },
            60.0,
            args.seed,
        ),
    }
}

fn measure<P: PushController>(
    config: &ModeTrainConfig,
    push: &mut P,
    side: f64,
    seed: u64,
) -> ExitCode {
    let mut out = None;
    let secs = cpu_seconds_of(|| out = Some(train_mode(config, push, side, seed)));
    let out = match out.expect("ran") {
        Ok(o) => o,
        Err(e) => {
            eprintln!("shepherd-bench mode: {e}");
            return ExitCode::from(2);
        }
    };
    let steps: u64 = out.episodes.iter().map(|r| u64::from(r.steps)).sum();
    let main_tail: Vec<_> = out.episodes.iter().rev().take(200).collect();
    println!(
        "trained {} episodes ({} low-level steps) in {secs:.1} CPU-s of the training thread, learning included: {:.0} steps per CPU-second; last 200 episodes: success {:.1}%",
        out.episodes.len(),
        steps,
        steps as f64 / secs,
        100.0 * main_tail.iter().filter(|r| r.success).count() as f64 / main_tail.len().max(1) as f64
    );
    let root = derive_seed(0, "bench-eval");
    let seeds: Vec<u64> = (0..100).map(|k| derive_indexed(root, k)).collect();
    for (name, env) in [("simplified", config.simplified), ("main", config.main)] {
        let mut pusher = Pusher {
            policy: &mut *push,
            trained_side: side,
            options: config.options,
        };
        let mut selectors = vec![
            ("sample", Selector::Learned(&out.policy, Actions::Sample)),
            ("greedy", Selector::Learned(&out.policy, Actions::Greedy)),
            (
                "drive-only",
                Selector::Reference(ReferenceSelector::DriveOnly),
            ),
            ("uniform", Selector::Reference(ReferenceSelector::Uniform)),
        ];
        if let Some(after) = out.after_simplified.as_ref() {
            selectors.push((
                "after simplified",
                Selector::Learned(after, Actions::Sample),
            ));
        }
        for (label, selector) in selectors {
            let eval = ModeEvaluation {
                selector,
                stream_label: "bench",
                env_params: &env,
                env_name: name,
                sheep: &config.sheep,
            };
            let mut evaluated = None;
            let secs = cpu_seconds_of(|| {
                evaluated = Some(evaluate_mode(&eval, &mut pusher, &seeds).expect("valid env"))
            });
            let (rows, decisions) = evaluated.expect("evaluated");
            report(name, label, rows.iter().map(|r| (r.success, r.steps)));
            let steps: u64 = rows.iter().map(|r| u64::from(r.steps)).sum();
            println!(
                "    evaluation: {steps} steps in {secs:.3} CPU-s, {:.0} steps/s",
                steps as f64 / secs
            );
            let collect = decisions.iter().filter(|d| d.mode == "collect").count();
            println!(
                "    collect share {:.1}% of {} decisions",
                100.0 * collect as f64 / decisions.len().max(1) as f64,
                decisions.len()
            );
        }
    }
    ExitCode::SUCCESS
}

fn report(env: &str, label: &str, outcomes: impl Iterator<Item = (bool, u32)>) {
    let v: Vec<(bool, u32)> = outcomes.collect();
    let ok: Vec<f64> = v.iter().filter(|o| o.0).map(|o| f64::from(o.1)).collect();
    println!(
        "  {env:>10} {label:>16}: success {:>5.1}%  mean task time {:>7.1} steps",
        100.0 * ok.len() as f64 / v.len().max(1) as f64,
        ok.iter().sum::<f64>() / ok.len().max(1) as f64
    );
}
