//! The pushing sub-task (docs/model.md §2): `push` measures training throughput (agent steps per
//! CPU-second of the thread, learning updates included); `push-protocol` runs the full
//! 15-seed × 2-condition protocol (10,000 training episodes per run, then greedy
//! evaluation on 100 unrestricted scenarios) on 2 threads and prints the per-seed table,
//! the mean and SD over seeds, the Strömbom reference on the same scenarios, and the wall
//! time. Both take `--seeds S` runs per condition (`push`: 1, `push-protocol`: 15),
//! `--episodes K`, `--condition curriculum|non-curriculum|both` (default both) and
//! `--config JSON`, a `PushTrainConfig` patch; `push-protocol` also `--threads T` and
//! `--scenarios K`. Run seeds: `derive_indexed(derive_seed(0, "bench-push/<condition>"), k)`;
//! evaluation scenarios: `evaluation_seeds(0, K)`.

use crate::clock::thread_cpu_seconds;
use shepherd_learn::push_eval::summarise;
use shepherd_learn::{
    evaluate_push, evaluation_seeds, train_push, PushCondition, PushTrainConfig, StrombomPush,
};
use shepherd_sim::streams::{derive_indexed, derive_seed};
use shepherd_sim::strombom::StrombomParams;
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// `push [--seeds S] [--episodes K] [--condition C] [--config JSON]`.
#[derive(clap::Args)]
pub struct ThroughputArgs {
    /// Training runs per condition.
    #[arg(long, value_name = "S", default_value_t = 1, value_parser = crate::positive())]
    seeds: usize,
    #[command(flatten)]
    training: TrainingArgs,
}

/// `push-protocol [--seeds S] [--threads T] [--scenarios K] [--episodes K] [--condition C]
/// [--config JSON]`.
#[derive(clap::Args)]
pub struct ProtocolArgs {
    /// Training runs per condition.
    #[arg(long, value_name = "S", default_value_t = 15, value_parser = crate::positive())]
    seeds: usize,
    /// Runs trained and evaluated at once, one per thread.
    #[arg(long, value_name = "T", default_value_t = 2, value_parser = crate::positive())]
    threads: usize,
    /// Unrestricted evaluation scenarios per run.
    #[arg(long, value_name = "K", default_value_t = 100, value_parser = crate::positive())]
    scenarios: usize,
    #[command(flatten)]
    training: TrainingArgs,
}

/// How both benchmarks train.
#[derive(clap::Args)]
struct TrainingArgs {
    /// Training episodes per run (default: the configuration's, 10,000); overrides the
    /// `episodes` of --config.
    #[arg(long, value_name = "K", value_parser = crate::positive())]
    episodes: Option<usize>,
    /// The conditions trained.
    #[arg(long, value_name = "C", value_enum, default_value_t = Conditions::Both)]
    condition: Conditions,
    /// A PushTrainConfig patch in JSON, e.g. '{"basis":{"kind":"raw-eq3"}}'; fields it
    /// leaves out keep their defaults.
    #[arg(long, value_name = "JSON", value_parser = push_config)]
    config: Option<PushTrainConfig>,
}

impl TrainingArgs {
    /// The configuration of every run, before its condition is set.
    fn config(&self) -> PushTrainConfig {
        let mut config = self.config.clone().unwrap_or_default();
        if let Some(k) = self.episodes {
            config.episodes = k;
        }
        config
    }
}

fn push_config(json: &str) -> Result<PushTrainConfig, serde_json::Error> {
    serde_json::from_str(json)
}

/// `--condition`: which of the two training conditions run.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Conditions {
    /// Algorithm 1's curriculum only.
    Curriculum,
    /// Unrestricted scenarios only.
    NonCurriculum,
    /// Curriculum, then non-curriculum.
    Both,
}

impl Conditions {
    fn list(self) -> Vec<PushCondition> {
        match self {
            Conditions::Curriculum => vec![PushCondition::Curriculum],
            Conditions::NonCurriculum => vec![PushCondition::NonCurriculum],
            Conditions::Both => vec![PushCondition::Curriculum, PushCondition::NonCurriculum],
        }
    }
}

/// `push`: one training run per (condition, seed), timed on its own thread's CPU clock.
pub fn run_throughput(args: &ThroughputArgs) -> ExitCode {
    let (base, conditions) = (args.training.config(), args.training.condition.list());
    println!(
        "push training throughput, one thread: {} episodes per run, basis {:?}",
        base.episodes, base.basis.kind
    );
    println!(
        "{:>15} {:>5} {:>10} {:>8} {:>16} {:>9}",
        "condition", "seed", "steps", "cpu s", "steps / cpu-s", "success"
    );
    for &condition in &conditions {
        let config = PushTrainConfig {
            condition,
            ..base.clone()
        };
        for k in 0..args.seeds {
            let start = thread_cpu_seconds();
            let out = match train_push(&config, run_seed(condition, k)) {
                Ok(out) => out,
                Err(e) => {
                    eprintln!("shepherd-bench push: {e}");
                    return ExitCode::FAILURE;
                }
            };
            let cpu = thread_cpu_seconds() - start;
            let steps: u64 = out.episodes.iter().map(|r| u64::from(r.length)).sum();
            let successes = out.episodes.iter().filter(|r| r.success).count();
            println!(
                "{:>15} {:>5} {:>10} {:>8.2} {:>16.0} {:>8.1}%",
                condition_name(condition),
                k,
                steps,
                cpu,
                steps as f64 / cpu,
                100.0 * successes as f64 / out.episodes.len() as f64
            );
        }
    }
    ExitCode::SUCCESS
}

/// One finished run of the protocol.
struct RunResult {
    condition: PushCondition,
    seed_index: usize,
    success: f64,
    mean_length: f64,
    mean_length_successful: f64,
    training_steps: u64,
    training_success_last_1000: f64,
    cpu_seconds: f64,
}

/// `push-protocol`: every (condition, seed) run, two at a time by default.
pub fn run_protocol(args: &ProtocolArgs) -> ExitCode {
    let (base, conditions) = (args.training.config(), args.training.condition.list());
    let wall = Instant::now();
    let eval_seeds = evaluation_seeds(0, args.scenarios);
    let jobs: Vec<(PushCondition, usize)> = conditions
        .iter()
        .flat_map(|&c| (0..args.seeds).map(move |k| (c, k)))
        .collect();
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    let failure = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..args.threads {
            scope.spawn(|| loop {
                let j = next.fetch_add(1, Ordering::Relaxed);
                let Some(&(condition, k)) = jobs.get(j) else {
                    break;
                };
                let config = PushTrainConfig {
                    condition,
                    ..base.clone()
                };
                match protocol_run(&config, k, &eval_seeds) {
                    Ok(r) => results.lock().unwrap().push(r),
                    Err(e) => *failure.lock().unwrap() = Some(e),
                }
            });
        }
    });
    if let Some(e) = failure.into_inner().unwrap() {
        eprintln!("shepherd-bench push-protocol: {e}");
        return ExitCode::FAILURE;
    }
    let wall = wall.elapsed().as_secs_f64();
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|r| (r.condition != PushCondition::Curriculum, r.seed_index));

    println!(
        "push protocol: {} seeds × {:?}, {} training episodes each, greedy evaluation on {} unrestricted scenarios, {} threads",
        args.seeds,
        conditions.iter().map(|&c| condition_name(c)).collect::<Vec<_>>(),
        base.episodes,
        args.scenarios,
        args.threads
    );
    println!(
        "{:>15} {:>5} {:>9} {:>11} {:>14} {:>12} {:>16} {:>8}",
        "condition",
        "seed",
        "success",
        "mean length",
        "length (succ.)",
        "train steps",
        "train succ. last 1000",
        "cpu s"
    );
    for r in &results {
        println!(
            "{:>15} {:>5} {:>8.1}% {:>11.1} {:>14.1} {:>12} {:>20.1}% {:>8.2}",
            condition_name(r.condition),
            r.seed_index,
            100.0 * r.success,
            r.mean_length,
            r.mean_length_successful,
            r.training_steps,
            100.0 * r.training_success_last_1000,
            r.cpu_seconds
        );
    }
    println!("summary over seeds (mean ± SD; mean length counts failures as T_max):");
    for &condition in &conditions {
        let rows: Vec<&RunResult> = results
            .iter()
            .filter(|r| r.condition == condition)
            .collect();
        let (s_mean, s_sd) = mean_sd(rows.iter().map(|r| 100.0 * r.success));
        let (l_mean, l_sd) = mean_sd(rows.iter().map(|r| r.mean_length));
        let (ls_mean, ls_sd) = mean_sd(rows.iter().map(|r| r.mean_length_successful));
        let steps: u64 = rows.iter().map(|r| r.training_steps).sum();
        let cpu: f64 = rows.iter().map(|r| r.cpu_seconds).sum();
        println!(
            "{:>15}: success {s_mean:.1}% ± {s_sd:.1}, mean length {l_mean:.1} ± {l_sd:.1}, successful episodes {ls_mean:.1} ± {ls_sd:.1}; training {:.0} steps / cpu-s",
            condition_name(condition),
            steps as f64 / cpu
        );
    }
    let strombom = StrombomPush::for_one_sheep(&StrombomParams::default(), &base.sheep);
    match evaluate_push(&mut strombom.clone(), &base.env, &base.sheep, &eval_seeds) {
        Ok(rows) => {
            let (s, l) = summarise(&rows);
            println!(
                "{:>15}: success {:.1}%, mean length {l:.1} (offset {})",
                "Strömbom push",
                100.0 * s,
                strombom.offset
            );
        }
        Err(e) => eprintln!("shepherd-bench push-protocol: Strömbom reference: {e}"),
    }
    println!("wall time {wall:.1} s");
    ExitCode::SUCCESS
}

fn protocol_run(
    config: &PushTrainConfig,
    k: usize,
    eval_seeds: &[u64],
) -> Result<RunResult, String> {
    let start = thread_cpu_seconds();
    let out = train_push(config, run_seed(config.condition, k)).map_err(|e| e.to_string())?;
    let mut policy = out.policy;
    let rows = evaluate_push(&mut policy, &config.env, &config.sheep, eval_seeds)
        .map_err(|e| e.to_string())?;
    let cpu_seconds = thread_cpu_seconds() - start;
    let (success, mean_length) = summarise(&rows);
    let ok: Vec<f64> = rows
        .iter()
        .filter(|r| r.success)
        .map(|r| f64::from(r.length))
        .collect();
    let last = &out.episodes[out.episodes.len().saturating_sub(1000)..];
    Ok(RunResult {
        condition: config.condition,
        seed_index: k,
        success,
        mean_length,
        mean_length_successful: ok.iter().sum::<f64>() / ok.len().max(1) as f64,
        training_steps: out.episodes.iter().map(|r| u64::from(r.length)).sum(),
        training_success_last_1000: last.iter().filter(|r| r.success).count() as f64
            / last.len().max(1) as f64,
        cpu_seconds,
    })
}

fn run_seed(condition: PushCondition, k: usize) -> u64 {
    let label = format!("bench-push/{}", condition_name(condition));
    derive_indexed(derive_seed(0, &label), k as u64)
}

fn condition_name(c: PushCondition) -> &'static str {
    match c {
        PushCondition::Curriculum => "curriculum",
        PushCondition::NonCurriculum => "non-curriculum",
    }
}

fn mean_sd(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let v: Vec<f64> = values.collect();
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n.max(1.0);
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Push {
        #[command(flatten)]
        args: ThroughputArgs,
    }

    #[derive(Parser)]
    struct PushProtocol {
        #[command(flatten)]
        args: ProtocolArgs,
    }

    #[test]
    fn push_runs_one_seed_and_the_protocol_fifteen_by_default() {
        let push = Push::parse_from(["push"]).args;
        let protocol = PushProtocol::parse_from(["push-protocol"]).args;
        assert_eq!((push.seeds, protocol.seeds), (1, 15));
        assert_eq!(protocol.training.condition.list().len(), 2);
    }

    #[test]
    fn episodes_override_the_config_patch() {
        let push = Push::parse_from([
            "push",
            "--config",
            r#"{"episodes": 7, "basis": {"kind": "raw-eq3"}}"#,
            "--episodes",
            "5",
        ])
        .args;
        let config = push.training.config();
        assert_eq!(config.episodes, 5);
        assert_ne!(config.basis, PushTrainConfig::default().basis);
    }
}
