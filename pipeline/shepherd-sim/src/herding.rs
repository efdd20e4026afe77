//! The shepherding task of sub-task 2 (§5.2.2, Table 3): N sheep, a goal disc, the
//! simplified and main environments, their scenario draws, and success (Eq. 1).

use crate::error::{positive, ParamError};
use crate::field::Field;
use crate::geometry::Vec2;
use crate::params::SheepParams;
use crate::start::StartLayout;
use crate::world::World;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// The goal disc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Goal {
    /// P_G.
    pub centre: Vec2,
    /// R_G.
    pub radius: f64,
}

impl Goal {
    pub fn contains(&self, p: Vec2) -> bool {
        p.distance_squared(self.centre) < self.radius * self.radius
    }
}

/// Which row of Table 3.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HerdingPreset {
    Simplified,
    Main,
}

/// One row of Table 3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HerdingEnvParams {
    /// L: side of the field.
    pub side: f64,
    /// N: number of sheep.
    pub n_sheep: usize,
    /// R_G: goal radius.
    pub goal_radius: f64,
    /// T_max, counted in mode decisions.
    pub t_max_decisions: u32,
    /// τ_max: the longest option, in steps.
    pub tau_max: u32,
    /// Where the flock starts (default: the paper's square; written only when not).
    #[serde(default, skip_serializing_if = "StartLayout::is_square")]
    pub start: StartLayout,
}

impl HerdingEnvParams {
    pub fn preset(preset: HerdingPreset) -> Self {
        match preset {
            HerdingPreset::Simplified => HerdingEnvParams {
                side: 50.0,
                n_sheep: 15,
                goal_radius: 8.7,
                t_max_decisions: 150,
                tau_max: 10,
                start: StartLayout::Square,
            },
            HerdingPreset::Main => HerdingEnvParams {
                side: 200.0,
                n_sheep: 50,
                goal_radius: 15.8,
                t_max_decisions: 350,
                tau_max: 10,
                start: StartLayout::Square,
            },
        }
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        positive("env.side", self.side)?;
        if self.n_sheep == 0 {
            return Err(ParamError::new("env.n_sheep", 0, "must be at least 1"));
        }
        positive("env.goal_radius", self.goal_radius)?;
        if 2.0 * self.goal_radius > self.side {
            return Err(ParamError::new(
                "env.goal_radius",
                self.goal_radius,
                format!(
                    "the goal disc must fit in the field (2·R_G ≤ L = {})",
                    self.side
                ),
            ));
        }
        if self.t_max_decisions == 0 {
            return Err(ParamError::new(
                "env.t_max_decisions",
                0,
                "must be at least 1",
            ));
        }
        if self.tau_max == 0 {
            return Err(ParamError::new("env.tau_max", 0, "must be at least 1"));
        }
        self.start.validate(self.side)
    }

    /// The low-level step budget: T_max decisions of at most τ_max steps each. A per-step
    /// policy (the Strömbom dog) gets this many steps.
    pub fn step_limit(&self) -> u32 {
        self.t_max_decisions * self.tau_max
    }
}

/// Initial positions of a shepherding episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HerdingScenario {
    pub sheep: Vec<Vec2>,
    pub dog: Vec2,
    pub goal: Goal,
}

/// Sheep as the start layout places them (the paper's: uniform in a square of side L/2
/// centred at `c ∈ (L/4, 3L/4)²`), the dog uniform in the field, the goal centre uniform
/// with the disc inside the field; redrawn while every sheep is already inside the goal.
pub fn draw_herding_scenario<R: Rng>(params: &HerdingEnvParams, rng: &mut R) -> HerdingScenario {
    let l = params.side;
    loop {
        let sheep = params.start.draw_sheep(l, params.n_sheep, rng);
        let dog = Vec2::new(rng.random_range(0.0..=l), rng.random_range(0.0..=l));
        let r = params.goal_radius;
        let goal = Goal {
            centre: Vec2::new(rng.random_range(r..=l - r), rng.random_range(r..=l - r)),
            radius: r,
        };
        if !all_in_goal(&sheep, &goal) {
            return HerdingScenario { sheep, dog, goal };
        }
    }
}

/// Eq. 1: success when every sheep is strictly inside the goal disc.
pub fn all_in_goal(sheep: &[Vec2], goal: &Goal) -> bool {
    sheep.iter().all(|&p| goal.contains(p))
}

/// The shepherding environment, stepped one low-level step at a time.
#[derive(Debug, Clone)]
pub struct HerdingEnv {
    pub params: HerdingEnvParams,
    pub world: World,
    pub goal: Goal,
    /// Low-level steps taken this episode.
    pub steps: u32,
}

impl HerdingEnv {
    pub fn new(
        params: HerdingEnvParams,
        sheep: SheepParams,
        scenario: &HerdingScenario,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        if scenario.sheep.len() != params.n_sheep {
            return Err(ParamError::new(
                "scenario.sheep",
                scenario.sheep.len(),
                format!("must hold env.n_sheep = {} positions", params.n_sheep),
            ));
        }
        let world = World::new(
            Field::new(params.side)?,
            sheep,
            scenario.sheep.clone(),
            scenario.dog,
        )?;
        Ok(HerdingEnv {
            params,
            world,
            goal: scenario.goal,
            steps: 0,
        })
    }

    /// Starts a new episode from a scenario of the same size.
    pub fn reset(&mut self, scenario: &HerdingScenario) {
        debug_assert_eq!(scenario.sheep.len(), self.params.n_sheep);
        self.world.place(&scenario.sheep, scenario.dog);
        self.goal = scenario.goal;
        self.steps = 0;
    }

    /// One low-level step; returns whether Eq. 1 holds after it.
    pub fn step(&mut self, action: Vec2) -> bool {
        self.world.step(action);
        self.steps += 1;
        self.success()
    }

    pub fn success(&self) -> bool {
        all_in_goal(&self.world.sheep, &self.goal)
    }

    /// Sheep strictly inside the goal disc.
    pub fn sheep_in_goal(&self) -> usize {
        self.world
            .sheep
            .iter()
            .filter(|&&p| self.goal.contains(p))
            .count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::streams::stream;

    #[test]
    fn scenario_draws_respect_table3() {
        for preset in [HerdingPreset::Simplified, HerdingPreset::Main] {
            let p = HerdingEnvParams::preset(preset);
            let mut rng = stream(11);
            let field = Field::new(p.side).unwrap();
            for _ in 0..300 {
                let s = draw_herding_scenario(&p, &mut rng);
                assert_eq!(s.sheep.len(), p.n_sheep);
                assert!(s.sheep.iter().all(|&q| field.contains(q)) && field.contains(s.dog));
                let (lo, hi) = (
                    s.goal.centre.x.min(s.goal.centre.y),
                    s.goal.centre.x.max(s.goal.centre.y),
                );
                assert!(lo >= p.goal_radius && hi <= p.side - p.goal_radius);
                assert!(!all_in_goal(&s.sheep, &s.goal));
                // All sheep within a square of side L/2 whose centre is in (L/4, 3L/4)².
                let (mut x0, mut x1) = (f64::MAX, f64::MIN);
                for q in &s.sheep {
                    x0 = x0.min(q.x);
                    x1 = x1.max(q.x);
                }
                assert!(x1 - x0 <= p.side / 2.0 && x0 >= 0.0 && x1 <= p.side);
            }
        }
    }

    #[test]
    fn eq1_needs_every_sheep_strictly_inside() {
        let goal = Goal {
            centre: Vec2::new(10.0, 10.0),
            radius: 2.0,
        };
        assert!(all_in_goal(
            &[Vec2::new(10.0, 11.9), Vec2::new(9.0, 10.0)],
            &goal
        ));
        assert!(!all_in_goal(
            &[Vec2::new(10.0, 11.9), Vec2::new(12.0, 10.0)],
            &goal
        ));
    }

    #[test]
    fn invalid_environments_are_refused_with_the_parameter_named() {
        let main = HerdingEnvParams::preset(HerdingPreset::Main);
        let cases = [
            (HerdingEnvParams { side: 0.0, ..main }, "env.side"),
            (HerdingEnvParams { n_sheep: 0, ..main }, "env.n_sheep"),
            (
                HerdingEnvParams {
                    goal_radius: -1.0,
                    ..main
                },
                "env.goal_radius",
            ),
            (
                HerdingEnvParams {
                    goal_radius: 150.0,
                    ..main
                },
                "env.goal_radius",
            ),
            (HerdingEnvParams { tau_max: 0, ..main }, "env.tau_max"),
        ];
        let s = draw_herding_scenario(&main, &mut stream(1));
        for (p, name) in cases {
            let e = HerdingEnv::new(p, SheepParams::default(), &s).unwrap_err();
            assert_eq!(e.parameter, name, "{e}");
        }
        let sp = SheepParams {
            v_dog: -1.5,
            ..SheepParams::default()
        };
        let e = HerdingEnv::new(main, sp, &s).unwrap_err();
        assert_eq!(e.parameter, "sheep.v_dog");
        assert!(e.to_string().contains("-1.5"));
    }
}
