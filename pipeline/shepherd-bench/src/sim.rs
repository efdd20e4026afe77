//! Simulator throughput on one thread with the Strömbom dog, for swarms from 1 to 10,000
//! sheep. Above N = 50 the field grows as `L = 200·√(N/50)`, so the initial sheep density
//! matches the main environment (50 sheep in a 100 × 100 square). Three timings per N, all
//! over the same trajectory (the dog's actions are recorded once, then replayed):
//! the sheep update alone (Eq. 2 plus the dog's move), a full step with the Strömbom dog
//! deciding, and the sheep update plus the cluster analysis (clusters, LCCM, Eq. 5 counts).
//! "neighbours" is the mean number of sheep within R_Λ of a sheep over the trajectory: the
//! cost of Eq. 2 grows with it, whatever the kernel. `sim N…` measures only the given
//! sizes.

use crate::clock::cpu_seconds_of;
use shepherd_sim::clusters::{Flock, FlockKernel};
use shepherd_sim::evaluate::{scenario_for_seed, DogPolicy};
use shepherd_sim::herding::{HerdingEnv, HerdingEnvParams, HerdingPreset, HerdingScenario};
use shepherd_sim::params::SheepParams;
use shepherd_sim::strombom::StrombomDog;
use shepherd_sim::Vec2;
use std::hint::black_box;
use std::process::ExitCode;

const SIZES: [usize; 6] = [1, 15, 50, 200, 1000, 10_000];

/// `sim [N…]`: the swarm sizes to measure.
#[derive(clap::Args)]
pub struct Args {
    /// Swarm sizes N to measure, each a positive integer.
    #[arg(
        value_name = "N",
        default_values_t = SIZES,
        value_parser = crate::positive()
    )]
    sizes: Vec<usize>,
}

pub fn run(args: &Args) -> ExitCode {
    println!("simulator throughput, one thread, Strömbom dog (steps per CPU-second of the thread; ns per sheep-step in brackets)");
    println!(
        "{:>6} {:>8} {:>8} {:>10} {:>22} {:>22} {:>22}",
        "N", "L", "steps", "neighbours", "sheep update", "step + Strömbom dog", "update + clusters"
    );
    for &n in &args.sizes {
        let r = measure(n);
        let cell = |s: f64| {
            format!(
                "{:>11.0} [{:>6.1}]",
                r.steps as f64 / s,
                s * 1e9 / (r.steps as f64 * n as f64)
            )
        };
        println!(
            "{:>6} {:>8.1} {:>8} {:>10.1} {:>22} {:>22} {:>22}",
            n,
            r.side,
            r.steps,
            r.mean_neighbours,
            cell(r.update_s),
            cell(r.full_s),
            cell(r.clusters_s)
        );
    }
    ExitCode::SUCCESS
}

struct Measurement {
    side: f64,
    steps: usize,
    mean_neighbours: f64,
    update_s: f64,
    full_s: f64,
    clusters_s: f64,
}

fn measure(n: usize) -> Measurement {
    let main = HerdingEnvParams::preset(HerdingPreset::Main);
    let side = if n > main.n_sheep {
        main.side * (n as f64 / main.n_sheep as f64).sqrt()
    } else {
        main.side
    };
    let params = HerdingEnvParams {
        side,
        n_sheep: n,
        t_max_decisions: u32::MAX / main.tau_max,
        ..main
    };
    let sheep = SheepParams::default();
    let scenario = scenario_for_seed(&params, 20221);
    let steps = (20_000_000 / (n + 10)).clamp(200, 1_000_000);
    let mut env =
        HerdingEnv::new(params, sheep, &scenario).expect("benchmark parameters are valid");
    let mut dog = StrombomDog::default();

    // Full step: the Strömbom dog decides, then the world moves. Its actions are kept.
    let mut actions = Vec::with_capacity(steps);
    dog.reset(&env);
    let full_s = cpu_seconds_of(|| {
        for _ in 0..steps {
            let a = dog.act(&env);
            env.world.step(a);
            actions.push(a);
        }
    });
    black_box(&env.world.sheep);

    let update_s = replay(&mut env, &scenario, &actions, &mut |s| {
        black_box(s);
    });
    let mut kernel = FlockKernel::new();
    let mut flock = Flock::default();
    let mut neighbour_sum = 0u64;
    let clusters_s = replay(&mut env, &scenario, &actions, &mut |s| {
        kernel.analyse(s, sheep.r_cohesion, &mut flock);
        neighbour_sum += flock
            .neighbour_counts
            .iter()
            .map(|&c| u64::from(c))
            .sum::<u64>();
    });
    let mean_neighbours = neighbour_sum as f64 / (steps * n) as f64;
    Measurement {
        side,
        steps,
        mean_neighbours,
        update_s,
        full_s,
        clusters_s,
    }
}

/// CPU seconds to replay `actions` from `scenario`, calling `extra` after every step.
fn replay(
    env: &mut HerdingEnv,
    scenario: &HerdingScenario,
    actions: &[Vec2],
    extra: &mut dyn FnMut(&[Vec2]),
) -> f64 {
    env.reset(scenario);
    cpu_seconds_of(|| {
        for &a in actions {
            env.world.step(a);
            extra(&env.world.sheep);
        }
    })
}
