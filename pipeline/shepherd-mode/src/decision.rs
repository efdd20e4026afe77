//! What a mode decision sees beyond Eq. 5, and one rule it may follow. The geometry of the
//! flock at a decision (clusters, the largest cluster's distance to the goal, the distance
//! between clusters) is what the paper's behavioural claim reads: its policies "drive
//! sub-clusters without collecting them when at least one is very close to the goal or when
//! sub-clusters are very distant from each other" (§6.2.2). The `held` rule tests the
//! explanation of the greedy gap: a chosen option whose Eq. 4 already holds ends after one
//! step, and an argmax that keeps choosing it wastes its decisions.

use crate::options::{points_now, Mode};
use serde::{Deserialize, Serialize};
use shepherd_sim::clusters::Flock;
use shepherd_sim::herding::HerdingEnv;
use shepherd_sim::push::push_reached;
use shepherd_sim::Vec2;

/// What a chosen option whose goal (Eq. 4) already holds does (`options.held`).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Held {
    /// It runs (for its one step), as in SPEC §3.
    #[default]
    Run,
    /// Not in the paper: it is replaced by the other mode for that decision (logged as
    /// `refused`), whether or not the other's goal holds too.
    Refuse,
}

impl Held {
    /// The paper's rule (what a configuration need not write).
    pub fn is_run(&self) -> bool {
        *self == Held::Run
    }

    /// The mode that runs when `chosen` is chosen at the state whose analysis is `flock`,
    /// and whether `chosen` was refused.
    pub fn apply(self, chosen: Mode, flock: &Flock, env: &HerdingEnv) -> (Mode, bool) {
        if self == Held::Run {
            return (chosen, false);
        }
        let (a, b) = points_now(chosen, flock, &env.world.sheep, env.goal.centre);
        if push_reached(a, b, env.params.goal_radius) {
            let other = match chosen {
                Mode::Collect => Mode::Drive,
                Mode::Drive => Mode::Collect,
            };
            (other, true)
        } else {
            (chosen, false)
        }
    }
}

/// The flock at a decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecisionGeometry {
    /// Clusters (SPEC §3: connected components of distance < R_Λ).
    pub clusters: u32,
    /// ‖LCCM − P_G‖: the largest cluster's distance to the goal centre.
    pub lccm_goal: f64,
    /// The distance from the LCCM to the nearest other cluster's centroid (0 when the
    /// flock is one cluster).
    pub cluster_gap: f64,
}

impl DecisionGeometry {
    /// From the analysis `flock` of `sheep`, with the goal centre `goal`.
    pub fn of(flock: &Flock, sheep: &[Vec2], goal: Vec2) -> Self {
        let clusters = flock.cluster_sizes.len();
        let lccm_goal = flock.lccm.distance(goal);
        if clusters == 1 {
            // The usual case, without the per-cluster sums.
            return DecisionGeometry {
                clusters: 1,
                lccm_goal,
                cluster_gap: 0.0,
            };
        }
        let mut sums = vec![Vec2::ZERO; clusters];
        for (&label, &p) in flock.labels.iter().zip(sheep) {
            sums[label as usize] += p;
        }
        let cluster_gap = (0..clusters)
            .filter(|&c| c != flock.largest as usize)
            .map(|c| {
                let centroid = sums[c] * (1.0 / f64::from(flock.cluster_sizes[c]));
                centroid.distance(flock.lccm)
            })
            .fold(None, |best: Option<f64>, d| {
                Some(best.map_or(d, |b| b.min(d)))
            })
            .unwrap_or(0.0);
        DecisionGeometry {
            clusters: clusters as u32,
            lccm_goal,
            cluster_gap,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shepherd_sim::clusters::FlockKernel;
    use shepherd_sim::herding::{Goal, HerdingEnvParams, HerdingPreset, HerdingScenario};
    use shepherd_sim::params::SheepParams;

    fn env_with(sheep: Vec<Vec2>, goal: Vec2) -> HerdingEnv {
        let params = HerdingEnvParams {
            n_sheep: sheep.len(),
            ..HerdingEnvParams::preset(HerdingPreset::Main)
        };
        let scenario = HerdingScenario {
            sheep,
            dog: Vec2::new(1.0, 1.0),
            goal: Goal {
                centre: goal,
                radius: params.goal_radius,
            },
        };
        HerdingEnv::new(params, SheepParams::default(), &scenario).unwrap()
    }

    fn analysed(env: &HerdingEnv) -> Flock {
        let mut flock = Flock::default();
        FlockKernel::new().analyse(&env.world.sheep, env.world.params.r_cohesion, &mut flock);
        flock
    }

    #[test]
    fn geometry_names_the_clusters_and_their_distances() {
        // Three sheep at (20, 20) ± 1 and one at (120, 20): two clusters under R_Λ = 55.
        let sheep = vec![
            Vec2::new(19.0, 20.0),
            Vec2::new(21.0, 20.0),
            Vec2::new(20.0, 20.0),
            Vec2::new(120.0, 20.0),
        ];
        let env = env_with(sheep, Vec2::new(20.0, 60.0));
        let flock = analysed(&env);
        let g = DecisionGeometry::of(&flock, &env.world.sheep, env.goal.centre);
        assert_eq!(g.clusters, 2);
        assert!((g.lccm_goal - 40.0).abs() < 1e-12);
        assert!((g.cluster_gap - 100.0).abs() < 1e-12);
        let one = env_with(vec![Vec2::new(10.0, 10.0); 3], Vec2::new(100.0, 100.0));
        let g = DecisionGeometry::of(&analysed(&one), &one.world.sheep, one.goal.centre);
        assert_eq!((g.clusters, g.cluster_gap), (1, 0.0));
    }

    #[test]
    fn refuse_replaces_only_an_option_whose_goal_holds() {
        // A gathered flock away from the goal: collect's Eq. 4 holds, drive's does not.
        let env = env_with(vec![Vec2::new(50.0, 50.0); 4], Vec2::new(150.0, 150.0));
        let flock = analysed(&env);
        assert_eq!(
            Held::Run.apply(Mode::Collect, &flock, &env),
            (Mode::Collect, false)
        );
        assert_eq!(
            Held::Refuse.apply(Mode::Collect, &flock, &env),
            (Mode::Drive, true)
        );
        assert_eq!(
            Held::Refuse.apply(Mode::Drive, &flock, &env),
            (Mode::Drive, false)
        );
    }
}
