//! Mode-selection training and evaluation on one seed, to measure speed and quality while
//! tuning: `mode [--simplified K] [--main K] [--seed S] [--push-policy FILE]
//! [--drive-offset X] [--sheep PRESET]`. Without a
//! push policy file the Strömbom pushing behaviour executes the options. Prints the learned
//! policy's results on 100 scenarios of each env, its modes sampled and greedy, beside the
//! drive-only and uniform reference selectors.

use crate::clock::cpu_seconds_of;
use crate::sheep_preset;
use shepherd_learn::{PushController, PushPolicy, StrombomPush};
use shepherd_mode::episode::Pusher;
use shepherd_mode::{
    evaluate_mode, train_mode, Actions, ModeCondition, ModeEvaluation, ModeTrainConfig,
    ReferenceSelector, Selector,
};
use shepherd_sim::params::SheepParams;
use shepherd_sim::streams::{derive_indexed, derive_seed};
use std::process::ExitCode;

fn bad_argument(a: &str, value: Option<&String>) -> ExitCode {
    eprintln!("shepherd-bench mode: bad argument {a:?} {value:?} (known: --simplified K, --main K, --seed S, --push-policy FILE, --drive-offset X, --sheep paper|paper-45-5|paper-044-5-5|paper-literal)");
    ExitCode::from(2)
}

pub fn run(args: &[String]) -> ExitCode {
    let mut config = ModeTrainConfig::default();
    let (mut seed, mut push_file) = (0u64, None::<String>);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let value = it.next();
        let count = value.and_then(|v| v.parse::<usize>().ok());
        match (a.as_str(), count) {
            ("--simplified", Some(k)) => config.simplified_episodes = k,
            ("--main", Some(k)) => config.main_episodes = k,
            ("--seed", Some(k)) => seed = k as u64,
            ("--push-policy", _) if value.is_some() => push_file = value.cloned(),
            ("--drive-offset", _) => match value.and_then(|v| v.parse::<f64>().ok()) {
                Some(x) => config.options.drive_offset = x,
                None => return bad_argument(a, value),
            },
            ("--sheep", _) => match sheep_preset(value) {
                Some(p) => config.sheep = SheepParams::preset(p),
                None => return bad_argument(a, value),
            },
            _ => return bad_argument(a, value),
        }
    }
    if config.simplified_episodes == 0 {
        config.condition = ModeCondition::NonCurriculum;
    }
    match push_file {
        Some(path) => {
            let bytes = match std::fs::read(&path) {
                Ok(b) => b,
                Err(e) => {
                    eprintln!("shepherd-bench mode: cannot read {path}: {e}");
                    return ExitCode::from(2);
                }
            };
            match PushPolicy::from_bytes(&bytes) {
                Ok(mut p) => {
                    let side = p.meta.layout.scale;
                    measure(&config, &mut p, side, seed)
                }
                Err(e) => {
                    eprintln!("shepherd-bench mode: {path}: {e}");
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
            seed,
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
        "trained {} episodes ({} steps) in {secs:.1} CPU-s: {:.0} steps/s; last 200 episodes: success {:.1}%",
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
