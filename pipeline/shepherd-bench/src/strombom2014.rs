//! Strömbom et al. (2014)'s own model on one thread: steps per CPU-second of the whole
//! model (agents and shepherd, Table 1, the paper's start of seed 2014) at N agents
//! attracted to n = N − 1 and to n = 10 neighbours (`--nearest K` for others), and the cost of the n-nearest-neighbour
//! attraction alone, per agent, by each search and by the full-sort reference, on the flock
//! as it stands after the timed steps. "reacting" is the share of agent-steps with the
//! shepherd within r_s (only those need their neighbours). `strombom-2014 N…` measures
//! only the given sizes.

use crate::clock::cpu_seconds_of;
use shepherd_sim::nearest::{brute_force_local_centre, NearestKernel, NearestMethod};
use shepherd_sim::streams::{derive_seed, stream};
use shepherd_sim::strombom2014::{
    draw_start, Strombom2014Params, Strombom2014Preset, Strombom2014World,
};
use shepherd_sim::Vec2;
use std::hint::black_box;
use std::process::ExitCode;

const SIZES: [usize; 3] = [50, 150, 1000];

/// `strombom-2014 [--nearest K]… [N…]`: the flock sizes to measure, and the n besides N − 1.
#[derive(clap::Args)]
pub struct Args {
    /// A number of nearest neighbours n to measure besides N − 1 (repeatable; those not
    /// below N − 1 are skipped).
    #[arg(
        long,
        value_name = "K",
        default_values_t = [10],
        value_parser = crate::positive()
    )]
    nearest: Vec<usize>,
    /// Flock sizes N to measure, each at least 2.
    #[arg(
        value_name = "N",
        default_values_t = SIZES,
        value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(2..)
    )]
    sizes: Vec<usize>,
}

pub fn run(args: &Args) -> ExitCode {
    println!("Strömbom et al. (2014) model, one thread, Table 1, paper's start (steps per CPU-second; ns per agent-step in brackets)");
    println!(
        "{:>6} {:>6} {:>8} {:>9} {:>22} | LCM per agent (ns): {:>8} {:>10} {:>8} {:>10}",
        "N", "n", "steps", "reacting", "model step", "grid", "selection", "auto", "full sort"
    );
    for &agents in &args.sizes {
        let small = args.nearest.iter().filter(|&&n| n < agents - 1);
        for n in std::iter::once(agents - 1).chain(small.copied()) {
            let r = measure(agents, n);
            let per_agent =
                |s: f64, reps: usize| format!("{:.0}", s * 1e9 / (reps * agents) as f64);
            println!(
                "{:>6} {:>6} {:>8} {:>8.0}% {:>11.0} [{:>7.1}] | {:>28} {:>10} {:>8} {:>10}",
                agents,
                n,
                r.steps,
                100.0 * r.reacting,
                r.steps as f64 / r.step_s,
                r.step_s * 1e9 / (r.steps * agents) as f64,
                per_agent(r.lcm_s[0], r.lcm_reps),
                per_agent(r.lcm_s[1], r.lcm_reps),
                per_agent(r.lcm_s[2], r.lcm_reps),
                per_agent(r.brute_s, r.brute_reps),
            );
        }
    }
    ExitCode::SUCCESS
}

struct Measurement {
    steps: usize,
    reacting: f64,
    step_s: f64,
    lcm_s: [f64; 3],
    lcm_reps: usize,
    brute_s: f64,
    brute_reps: usize,
}

fn measure(agents: usize, n: usize) -> Measurement {
    let p = Strombom2014Params::preset(Strombom2014Preset::Table1, agents, n);
    let start = draw_start(&p, &mut stream(derive_seed(2014, "strombom-2014/start")));
    let mut world = Strombom2014World::new(p, &start).expect("benchmark parameters are valid");
    let mut rng = stream(derive_seed(2014, "strombom-2014/motion"));
    let steps = (4_000_000 / agents).clamp(200, 20_000);
    let step_s = cpu_seconds_of(|| {
        for _ in 0..steps {
            world.step(&mut rng);
        }
    });
    black_box(&world.agents);
    // The same trajectory again, untimed, for the share of reacting agent-steps.
    let mut replay = Strombom2014World::new(p, &start).expect("valid");
    let mut rng = stream(derive_seed(2014, "strombom-2014/motion"));
    let r_s2 = p.r_s * p.r_s;
    let mut reacting = 0usize;
    for _ in 0..steps {
        replay.step(&mut rng);
        reacting += replay
            .agents
            .iter()
            .filter(|a| a.distance_squared(replay.shepherd) < r_s2)
            .count();
    }

    let flock = world.agents.clone();
    let lcm_reps = (2_000_000 / (agents * n.min(200))).max(3);
    let lcm_s = [
        NearestMethod::Grid,
        NearestMethod::Selection,
        NearestMethod::Auto,
    ]
    .map(|m| all_centres_seconds(&flock, n, m, lcm_reps));
    let brute_reps = (20_000_000 / (agents * agents)).clamp(1, 200);
    let brute_s = cpu_seconds_of(|| {
        for _ in 0..brute_reps {
            for i in 0..agents {
                black_box(brute_force_local_centre(&flock, i, n));
            }
        }
    });
    Measurement {
        steps,
        reacting: reacting as f64 / (steps * agents) as f64,
        step_s,
        lcm_s,
        lcm_reps,
        brute_s,
        brute_reps,
    }
}

/// CPU seconds for `reps` passes of every agent's LCM with `method`.
fn all_centres_seconds(flock: &[Vec2], n: usize, method: NearestMethod, reps: usize) -> f64 {
    let mut kernel = NearestKernel::new(method);
    cpu_seconds_of(|| {
        for _ in 0..reps {
            kernel.prepare(flock, n);
            for i in 0..flock.len() {
                black_box(kernel.local_centre(flock, i));
            }
        }
    })
}
