//! Measures what recording costs: the Strömbom dog on the main-env evaluation scenarios of
//! seeds 0..SCENARIOS, unrecorded, and with the first K recorded and written as
//! `trajectories.mcap` and `trajectories.rrd` (as the runner does per cell). Both are run
//! REPEATS times, alternating, and the fastest of each is compared (the machine is shared).
//! Also writes the first scenario alone, for the size of one main-env scenario's files.
//!
//! ```sh
//! cargo run --release -p shepherd-record --example measure_recording -- [SCENARIOS] [K] [REPEATS] [EVERY] [OUT_DIR]
//! ```

use shepherd_record::{
    encode_cell_recordings, record_strombom_episode, Trajectory, TrajectoryMeta,
};
use shepherd_sim::evaluate::{run_episode, scenario_for_seed, EpisodeOutcome};
use shepherd_sim::herding::{HerdingEnv, HerdingEnvParams, HerdingPreset, HerdingScenario};
use shepherd_sim::params::SheepParams;
use shepherd_sim::strombom::StrombomDog;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One evaluation stage: every scenario in order, the first `k` recorded and written to `out`.
fn evaluate(
    env: &mut HerdingEnv,
    scenarios: &[(u64, HerdingScenario)],
    k: usize,
    every: u32,
    out: &Path,
) -> Result<(Vec<EpisodeOutcome>, Vec<Trajectory>), Box<dyn std::error::Error>> {
    let mut outcomes = Vec::with_capacity(scenarios.len());
    let mut trajectories = Vec::with_capacity(k);
    for (i, (seed, scenario)) in scenarios.iter().enumerate() {
        let mut dog = StrombomDog::default();
        if i < k {
            let meta = TrajectoryMeta {
                cell_id: "measure/main".into(),
                config_hash: String::new(),
                scenario_index: i as u32,
                scenario_seed: *seed,
                policy: "strombom".into(),
                record_every: every,
            };
            let (outcome, t) = record_strombom_episode(env, &mut dog, scenario, "main", meta);
            outcomes.push(outcome);
            trajectories.push(t);
        } else {
            outcomes.push(run_episode(env, &mut dog, scenario));
        }
    }
    if k > 0 {
        write_recordings(out, &trajectories)?;
    }
    Ok((outcomes, trajectories))
}

/// CPU seconds used by this process so far, all threads (ended ones included), from
/// `/proc/self/stat` (Linux; 10 ms resolution). Wall time on a shared machine is too noisy.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are the 12th and 13th.
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map_or(Vec::new(), |(_, rest)| rest.split_whitespace().collect());
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    // USER_HZ is 100 on every Linux this project runs on.
    (ticks(11) + ticks(12)) / 100.0
}

fn size(p: &Path) -> u64 {
    std::fs::metadata(p).map_or(0, |m| m.len())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: u64 = args.next().map_or(Ok(100), |s| s.parse())?;
    let k: usize = args.next().map_or(Ok(3), |s| s.parse())?;
    let repeats: usize = args.next().map_or(Ok(3), |s| s.parse())?;
    let every: u32 = args.next().map_or(Ok(1), |s| s.parse())?;
    let out = args.next().map_or_else(
        || std::env::temp_dir().join("shepherd-record-measure"),
        PathBuf::from,
    );
    std::fs::create_dir_all(out.join("single"))?;

    let params = HerdingEnvParams::preset(HerdingPreset::Main);
    let scenarios: Vec<(u64, HerdingScenario)> =
        (0..n).map(|s| (s, scenario_for_seed(&params, s))).collect();
    let mut env = HerdingEnv::new(params, SheepParams::default(), &scenarios[0].1)?;

    let (mut plain_best, mut recorded_best) = (f64::INFINITY, f64::INFINITY);
    let (mut plain_cpu, mut recorded_cpu) = (f64::INFINITY, f64::INFINITY);
    let mut runs = None;
    for _ in 0..repeats {
        let (start, cpu) = (Instant::now(), cpu_seconds());
        let (plain, _) = evaluate(&mut env, &scenarios, 0, every, &out)?;
        plain_best = plain_best.min(start.elapsed().as_secs_f64());
        plain_cpu = plain_cpu.min(cpu_seconds() - cpu);
        let (start, cpu) = (Instant::now(), cpu_seconds());
        let (recorded, trajectories) = evaluate(&mut env, &scenarios, k, every, &out)?;
        recorded_best = recorded_best.min(start.elapsed().as_secs_f64());
        recorded_cpu = recorded_cpu.min(cpu_seconds() - cpu);
        assert_eq!(plain, recorded, "recording must not change an outcome");
        runs = Some((plain, trajectories));
    }
    let (outcomes, trajectories) = runs.expect("at least one repeat");

    // Where the recording's time goes, on the K recorded scenarios.
    // Best of 5: the first call of each also pays for fresh pages and cold caches.
    let timed = |f: &mut dyn FnMut() -> Result<(), Box<dyn std::error::Error>>| {
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let start = Instant::now();
            f()?;
            best = best.min(start.elapsed().as_secs_f64());
        }
        Ok::<f64, Box<dyn std::error::Error>>(best)
    };
    let mut env2 = env.clone();
    let plain_k = timed(&mut || {
        for (_, scenario) in &scenarios[..k] {
            run_episode(&mut env2, &mut StrombomDog::default(), scenario);
        }
        Ok(())
    })?;
    let captured_k = timed(&mut || {
        for (i, (seed, scenario)) in scenarios[..k].iter().enumerate() {
            let meta = TrajectoryMeta {
                cell_id: String::new(),
                config_hash: String::new(),
                scenario_index: i as u32,
                scenario_seed: *seed,
                policy: String::new(),
                record_every: every,
            };
            record_strombom_episode(
                &mut env2,
                &mut StrombomDog::default(),
                scenario,
                "main",
                meta,
            );
        }
        Ok(())
    })?;
    let encoding = |trajectories: &[Trajectory]| {
        let mcap = timed(&mut || {
            shepherd_record::mcap_writer::encode_mcap(trajectories)?;
            Ok(())
        })?;
        let rrd = timed(&mut || {
            shepherd_record::rrd_writer::encode_rrd(trajectories)?;
            Ok(())
        })?;
        Ok::<(f64, f64), Box<dyn std::error::Error>>((mcap, rrd))
    };
    let (mcap_encode, rrd_encode) = encoding(&trajectories)?;
    // What does not scale with the frames: encoding and writing one-frame trajectories.
    let stubs: Vec<Trajectory> = trajectories
        .iter()
        .map(|t| Trajectory {
            frames: t.frames[..1].to_vec(),
            ..t.clone()
        })
        .collect();
    let (fixed_mcap, fixed_rrd) = encoding(&stubs)?;
    let fixed_write = timed(&mut || {
        write_recordings(&out.join("single"), &stubs)?;
        Ok(())
    })?;
    println!(
        "fixed costs ({k} one-frame trajectories): .mcap {:.2} ms, .rrd {:.2} ms, encoding and writing all three files {:.2} ms",
        fixed_mcap * 1e3,
        fixed_rrd * 1e3,
        fixed_write * 1e3
    );
    println!(
        "breakdown for the {k} recorded scenarios: episodes {plain_k:.3} s plain vs {captured_k:.3} s captured; encoding .mcap {mcap_encode:.3} s, .rrd {rrd_encode:.3} s"
    );

    let start = Instant::now();
    let files = RecordingFiles {
        mcap: out.join(shepherd_record::MCAP_FILE),
        rrd: out.join(shepherd_record::RRD_FILE),
    };
    let single = write_recordings(&out.join("single"), &trajectories[..1])?;
    let single_write = start.elapsed().as_secs_f64();

    let frames: usize = trajectories.iter().map(|t| t.frames.len()).sum();
    let successes = outcomes.iter().filter(|o| o.success).count();
    let steps: u64 = outcomes.iter().map(|o| u64::from(o.steps)).sum();
    println!("main env, {n} scenarios ({successes} Strömbom successes, {steps} steps), first {k} recorded every {every} steps ({frames} frames); best of {repeats}");
    println!("evaluation without recording: {plain_best:.3} s wall, {plain_cpu:.3} s CPU");
    println!("evaluation with recording:    {recorded_best:.3} s wall, {recorded_cpu:.3} s CPU");
    println!(
        "overhead: {:+.1}% wall, {:+.1}% CPU",
        100.0 * (recorded_best - plain_best) / plain_best,
        100.0 * (recorded_cpu - plain_cpu) / plain_cpu
    );
    println!(
        "K={k} files: {} {} bytes, {} {} bytes",
        files.mcap.display(),
        size(&files.mcap),
        files.rrd.display(),
        size(&files.rrd)
    );
    println!(
        "one scenario (seed {}, {} steps, success {}): .mcap {} bytes, .rrd {} bytes (written in {single_write:.3} s)",
        trajectories[0].meta.scenario_seed,
        outcomes[0].steps,
        outcomes[0].success,
        size(&single.mcap),
        size(&single.rrd)
    );
    Ok(())
}

/// Where [`write_recordings`] put a cell's files.
struct RecordingFiles {
    mcap: PathBuf,
    rrd: PathBuf,
}

/// Writes a cell's recordings into `dir` (the runner does this inside a cell; here a plain
/// write is enough to time and size them).
fn write_recordings(
    dir: &Path,
    trajectories: &[Trajectory],
) -> Result<RecordingFiles, Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    for (name, bytes) in encode_cell_recordings(trajectories)? {
        std::fs::write(dir.join(name), bytes)?;
    }
    Ok(RecordingFiles {
        mcap: dir.join(shepherd_record::MCAP_FILE),
        rrd: dir.join(shepherd_record::RRD_FILE),
    })
}
