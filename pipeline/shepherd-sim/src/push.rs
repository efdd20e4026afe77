//! Sub-task 1, pushing (§5.2.1, Table 2): one sheep at P_a, a target P_b, the dog P_β.
//! The state of Eq. 3, the final condition of Eq. 4, the reward, the normalised reward of
//! Eq. 6, and the scenario draws of Algorithm 1 (bounded) and of evaluation (unrestricted).

use crate::error::{positive, ParamError};
use crate::field::Field;
use crate::geometry::Vec2;
use crate::params::SheepParams;
use crate::world::World;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Table 2 and the pushing reward.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PushEnvParams {
    /// L: side of the field.
    pub side: f64,
    /// R_G: the episode ends when the sheep is closer than this to the target (Eq. 4).
    pub goal_radius: f64,
    /// T_max: steps per episode.
    pub t_max: u32,
    /// Reward of every step.
    pub step_reward: f64,
    /// Reward added on the step that meets Eq. 4.
    pub success_reward: f64,
}

impl Default for PushEnvParams {
    fn default() -> Self {
        PushEnvParams {
            side: 60.0,
            goal_radius: 2.2,
            t_max: 250,
            step_reward: -0.06,
            success_reward: 15.0,
        }
    }
}

impl PushEnvParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("push.side", self.side)?;
        positive("push.goal_radius", self.goal_radius)?;
        if 2.0 * self.goal_radius >= self.side {
            return Err(ParamError::new(
                "push.goal_radius",
                self.goal_radius,
                format!(
                    "the goal disc must fit in the field (2·R_G < L = {})",
                    self.side
                ),
            ));
        }
        if self.t_max == 0 {
            return Err(ParamError::new("push.t_max", 0, "must be at least 1"));
        }
        Ok(())
    }

    /// `R_min = step_reward · T_max`, the lowest episode return (Eq. 6).
    pub fn min_return(&self) -> f64 {
        self.step_reward * f64::from(self.t_max)
    }
}

/// Upper bounds on the initial distances D⁰_ab and D⁰_aβ (Algorithm 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PushBounds {
    /// Largest initial sheep–target distance.
    pub d_ab: f64,
    /// Largest initial sheep–dog distance.
    pub d_a_dog: f64,
}

impl PushBounds {
    /// No restriction: `D = D_max = √2·L`, i.e. positions uniform in the field.
    pub fn unrestricted(side: f64) -> Self {
        let d = std::f64::consts::SQRT_2 * side;
        PushBounds {
            d_ab: d,
            d_a_dog: d,
        }
    }
}

/// The initial positions of a pushing episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PushScenario {
    /// P_a.
    pub sheep: Vec2,
    /// P_b.
    pub target: Vec2,
    /// P_β.
    pub dog: Vec2,
}

impl PushScenario {
    /// D_ab + D_aβ, the scenario complexity plotted in Fig 1.
    pub fn complexity(&self) -> f64 {
        self.sheep.distance(self.target) + self.sheep.distance(self.dog)
    }
}

/// Draws P_a uniformly in the field, then P_b uniformly on `{R_G ≤ ‖P_a − P_b‖ ≤ D_ab}` and
/// P_β uniformly on `{‖P_a − P_β‖ ≤ D_aβ}`, both within the field (rejection sampling from
/// the bounding square, so the draw is exactly uniform on each set). With
/// [`PushBounds::unrestricted`] this is the non-curriculum and evaluation draw.
pub fn draw_push_scenario<R: Rng>(
    params: &PushEnvParams,
    bounds: PushBounds,
    rng: &mut R,
) -> PushScenario {
    let side = params.side;
    let sheep = Vec2::new(rng.random_range(0.0..=side), rng.random_range(0.0..=side));
    let d_ab = bounds.d_ab.max(params.goal_radius);
    let target = draw_in_ring(rng, sheep, params.goal_radius, d_ab, side);
    let dog = draw_in_ring(rng, sheep, 0.0, bounds.d_a_dog.max(0.0), side);
    PushScenario { sheep, target, dog }
}

/// A point uniform on `{r_min ≤ ‖p − centre‖ ≤ r_max} ∩ [0, side]²`. The set is never
/// empty here (r_min < side/2), so the loop ends with probability 1; its acceptance rate
/// is at least about 1/4 for the radii this project uses.
fn draw_in_ring<R: Rng>(rng: &mut R, centre: Vec2, r_min: f64, r_max: f64, side: f64) -> Vec2 {
    let (x0, x1) = ((centre.x - r_max).max(0.0), (centre.x + r_max).min(side));
    let (y0, y1) = ((centre.y - r_max).max(0.0), (centre.y + r_max).min(side));
    loop {
        let p = Vec2::new(rng.random_range(x0..=x1), rng.random_range(y0..=y1));
        let d = p.distance(centre);
        if d >= r_min && d <= r_max {
            return p;
        }
    }
}

/// Eq. 3: `((x_β − x_b), (y_β − y_b), (x_a − x_b), (y_a − y_b)) / L`.
pub fn push_state(dog: Vec2, a: Vec2, b: Vec2, side: f64) -> [f64; 4] {
    let (dog_b, a_b) = ((dog - b) / side, (a - b) / side);
    [dog_b.x, dog_b.y, a_b.x, a_b.y]
}

/// Eq. 4: the push is done when `‖P_a − P_b‖ < R_G`.
pub fn push_reached(a: Vec2, b: Vec2, goal_radius: f64) -> bool {
    a.distance_squared(b) < goal_radius * goal_radius
}

/// Eq. 6: `R̂ = (R + |R_min|) · (D_aβ + D_ab) / (2·D_max)` with the episode's initial distances.
pub fn normalized_reward(
    episode_return: f64,
    params: &PushEnvParams,
    scenario: &PushScenario,
) -> f64 {
    let d_max = std::f64::consts::SQRT_2 * params.side;
    (episode_return + params.min_return().abs()) * scenario.complexity() / (2.0 * d_max)
}

/// What one pushing step returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushStep {
    pub reward: f64,
    /// Eq. 4 holds after this step.
    pub reached: bool,
    /// The episode is over (reached, or T_max steps taken).
    pub done: bool,
}

/// The pushing environment: one sheep, a fixed target.
#[derive(Debug, Clone)]
pub struct PushEnv {
    pub params: PushEnvParams,
    pub world: World,
    pub target: Vec2,
    pub steps: u32,
}

impl PushEnv {
    pub fn new(
        params: PushEnvParams,
        sheep: SheepParams,
        scenario: &PushScenario,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        let field = Field::new(params.side)?;
        let world = World::new(field, sheep, vec![scenario.sheep], scenario.dog)?;
        Ok(PushEnv {
            params,
            world,
            target: scenario.target,
            steps: 0,
        })
    }

    /// Starts a new episode from `scenario`, reusing the buffers.
    pub fn reset(&mut self, scenario: &PushScenario) {
        self.world.place(&[scenario.sheep], scenario.dog);
        self.target = scenario.target;
        self.steps = 0;
    }

    pub fn sheep(&self) -> Vec2 {
        self.world.sheep[0]
    }

    /// Eq. 3 for the current positions.
    pub fn state(&self) -> [f64; 4] {
        push_state(self.world.dog, self.sheep(), self.target, self.params.side)
    }

    pub fn step(&mut self, action: Vec2) -> PushStep {
        self.world.step(action);
        self.steps += 1;
        let reached = push_reached(self.sheep(), self.target, self.params.goal_radius);
        let reward = self.params.step_reward
            + if reached {
                self.params.success_reward
            } else {
                0.0
            };
        PushStep {
            reward,
            reached,
            done: reached || self.steps >= self.params.t_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::streams::stream;

    #[test]
    fn eq3_on_a_hand_made_state() {
        let s = push_state(
            Vec2::new(30.0, 12.0),
            Vec2::new(24.0, 6.0),
            Vec2::new(18.0, 0.0),
            60.0,
        );
        assert_eq!(s, [0.2, 0.2, 0.1, 0.1]);
    }

    #[test]
    fn eq4_is_strict() {
        assert!(push_reached(Vec2::new(0.0, 0.0), Vec2::new(2.1, 0.0), 2.2));
        assert!(!push_reached(Vec2::new(0.0, 0.0), Vec2::new(2.2, 0.0), 2.2));
    }

    #[test]
    fn eq6_scales_by_complexity() {
        let p = PushEnvParams::default();
        let s = PushScenario {
            sheep: Vec2::new(0.0, 0.0),
            target: Vec2::new(30.0, 0.0),
            dog: Vec2::new(0.0, 40.0),
        };
        // R_min = −15; a return of 5 gives (5 + 15) · 70 / (2·60√2).
        let expected = 20.0 * 70.0 / (120.0 * std::f64::consts::SQRT_2);
        assert!((normalized_reward(5.0, &p, &s) - expected).abs() < 1e-12);
    }

    #[test]
    fn bounded_draws_respect_their_bounds() {
        let p = PushEnvParams::default();
        let mut rng = stream(3);
        for k in 0..5000 {
            let b = PushBounds {
                d_ab: 2.2 + 1.0 + 0.01 * k as f64,
                d_a_dog: 46.0 + 0.003 * k as f64,
            };
            let s = draw_push_scenario(&p, b, &mut rng);
            let field = Field::new(p.side).unwrap();
            assert!(field.contains(s.sheep) && field.contains(s.target) && field.contains(s.dog));
            let (d_ab, d_adog) = (s.sheep.distance(s.target), s.sheep.distance(s.dog));
            assert!(
                d_ab >= p.goal_radius && d_ab <= b.d_ab,
                "{d_ab} outside [R_G, {}]",
                b.d_ab
            );
            assert!(d_adog <= b.d_a_dog);
        }
    }

    #[test]
    fn unrestricted_draws_cover_the_field() {
        let p = PushEnvParams::default();
        let mut rng = stream(4);
        let far = (0..2000)
            .map(|_| draw_push_scenario(&p, PushBounds::unrestricted(p.side), &mut rng))
            .filter(|s| s.sheep.distance(s.target) > 50.0)
            .count();
        assert!(
            far > 20,
            "only {far} long pushes in 2000 unrestricted draws"
        );
    }

    #[test]
    fn episode_ends_on_eq4_with_the_bonus() {
        let p = PushEnvParams::default();
        // Sheep 2.5 from the target; the dog steps to 1.5 behind it, pushing it 1/1.5 units.
        let s = PushScenario {
            sheep: Vec2::new(30.0, 30.0),
            target: Vec2::new(32.5, 30.0),
            dog: Vec2::new(27.0, 30.0),
        };
        let mut env = PushEnv::new(p, SheepParams::default(), &s).unwrap();
        let out = env.step(Vec2::new(1.0, 0.0));
        assert!((env.sheep().x - (30.0 + 1.0 / 1.5)).abs() < 1e-12);
        assert!(out.reached && out.done);
        assert!((out.reward - (15.0 - 0.06)).abs() < 1e-12);
    }

    #[test]
    fn episode_ends_at_t_max() {
        let p = PushEnvParams {
            t_max: 3,
            ..PushEnvParams::default()
        };
        let s = PushScenario {
            sheep: Vec2::new(5.0, 5.0),
            target: Vec2::new(50.0, 50.0),
            dog: Vec2::new(55.0, 5.0),
        };
        let mut env = PushEnv::new(p, SheepParams::default(), &s).unwrap();
        let dones: Vec<bool> = (0..3).map(|_| env.step(Vec2::ZERO).done).collect();
        assert_eq!(dones, vec![false, false, true]);
    }

    #[test]
    fn bad_parameters_are_named() {
        let bad = PushEnvParams {
            goal_radius: 40.0,
            ..PushEnvParams::default()
        };
        let s = PushScenario {
            sheep: Vec2::ZERO,
            target: Vec2::ZERO,
            dog: Vec2::ZERO,
        };
        let e = PushEnv::new(bad, SheepParams::default(), &s).unwrap_err();
        assert_eq!(e.parameter, "push.goal_radius");
        let e = PushEnvParams {
            side: -1.0,
            ..PushEnvParams::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.parameter, "push.side");
    }
}
