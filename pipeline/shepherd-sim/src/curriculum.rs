//! Algorithm 1: the pushing curriculum. D⁰_aβ = R_πβ + d₀ and D⁰_ab = R_G + d₀; before each
//! episode, if the mean of the last ω outcomes exceeds θ, both grow by δ (capped at
//! D_max = √2·L). The history starts as ω failures and is never cleared.

use crate::error::{positive, ParamError};
use crate::push::PushBounds;
use serde::{Deserialize, Serialize};

/// Table 2's curriculum parameters.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurriculumParams {
    /// d₀: initial slack beyond R_πβ and R_G.
    pub d0: f64,
    /// θ: success rate over the last ω episodes that must be exceeded to grow.
    pub theta: f64,
    /// ω: length of the success history.
    pub omega: usize,
    /// δ: growth of both bounds per step of the curriculum.
    pub delta: f64,
}

impl Default for CurriculumParams {
    fn default() -> Self {
        CurriculumParams {
            d0: 1.0,
            theta: 0.8,
            omega: 30,
            delta: 0.3,
        }
    }
}

impl CurriculumParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.d0.is_finite() && self.d0 >= 0.0) {
            return Err(ParamError::new(
                "curriculum.d0",
                self.d0,
                "must be a finite number >= 0",
            ));
        }
        if !(self.theta > 0.0 && self.theta <= 1.0) {
            return Err(ParamError::new(
                "curriculum.theta",
                self.theta,
                "must lie in (0, 1]",
            ));
        }
        if self.omega == 0 {
            return Err(ParamError::new("curriculum.omega", 0, "must be at least 1"));
        }
        positive("curriculum.delta", self.delta)
    }
}

/// The state of Algorithm 1 over one training run.
#[derive(Debug, Clone, PartialEq)]
pub struct Algorithm1Curriculum {
    params: CurriculumParams,
    bounds: PushBounds,
    d_max: f64,
    history: Vec<bool>,
    episode: usize,
    successes_in_history: usize,
}

impl Algorithm1Curriculum {
    /// Lines 2–4: `r_dog` is R_πβ, `goal_radius` R_G, `side` L.
    pub fn new(
        params: CurriculumParams,
        r_dog: f64,
        goal_radius: f64,
        side: f64,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        let d_max = std::f64::consts::SQRT_2 * side;
        Ok(Algorithm1Curriculum {
            params,
            bounds: PushBounds {
                d_ab: (goal_radius + params.d0).min(d_max),
                d_a_dog: (r_dog + params.d0).min(d_max),
            },
            d_max,
            history: vec![false; params.omega],
            episode: 0,
            successes_in_history: 0,
        })
    }

    /// Lines 6–9, run before each episode: grows the bounds if the recent success rate
    /// exceeds θ, and returns the bounds for this episode's scenario (line 10).
    pub fn bounds_for_next_episode(&mut self) -> PushBounds {
        let rate = self.successes_in_history as f64 / self.params.omega as f64;
        if rate > self.params.theta {
            self.bounds.d_ab = (self.bounds.d_ab + self.params.delta).min(self.d_max);
            self.bounds.d_a_dog = (self.bounds.d_a_dog + self.params.delta).min(self.d_max);
        }
        self.bounds
    }

    /// Lines 12–16: the episode's outcome into the ring buffer.
    pub fn record(&mut self, arrived: bool) {
        let slot = self.episode % self.params.omega;
        self.successes_in_history =
            self.successes_in_history + usize::from(arrived) - usize::from(self.history[slot]);
        self.history[slot] = arrived;
        self.episode += 1;
    }

    pub fn bounds(&self) -> PushBounds {
        self.bounds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_at_d0_and_grows_only_above_theta() {
        let p = CurriculumParams {
            omega: 5,
            ..CurriculumParams::default()
        };
        let mut c = Algorithm1Curriculum::new(p, 45.0, 2.2, 60.0).unwrap();
        let b = c.bounds_for_next_episode();
        assert_eq!((b.d_ab, b.d_a_dog), (2.2 + 1.0, 46.0));
        // 4 of 5 = 0.8 is not above θ = 0.8.
        for s in [true, true, true, true, false] {
            c.record(s);
        }
        assert_eq!(c.bounds_for_next_episode().d_ab, 2.2 + 1.0);
        for _ in 0..4 {
            c.record(true); // replaces an older success: still 4/5
            assert_eq!(c.bounds_for_next_episode().d_ab, 2.2 + 1.0);
        }
        c.record(true); // replaces the failure: 5/5
        let b = c.bounds_for_next_episode();
        assert!((b.d_ab - 3.5).abs() < 1e-12 && (b.d_a_dog - 46.3).abs() < 1e-12);
    }

    #[test]
    fn bounds_are_capped_at_the_diagonal() {
        let p = CurriculumParams {
            omega: 1,
            delta: 10.0,
            ..CurriculumParams::default()
        };
        let mut c = Algorithm1Curriculum::new(p, 45.0, 2.2, 60.0).unwrap();
        for _ in 0..20 {
            c.record(true);
            c.bounds_for_next_episode();
        }
        let d_max = std::f64::consts::SQRT_2 * 60.0;
        assert_eq!(
            c.bounds(),
            PushBounds {
                d_ab: d_max,
                d_a_dog: d_max
            }
        );
    }

    #[test]
    fn invalid_parameters_are_named() {
        for (p, name) in [
            (
                CurriculumParams {
                    theta: 0.0,
                    ..Default::default()
                },
                "curriculum.theta",
            ),
            (
                CurriculumParams {
                    theta: 1.5,
                    ..Default::default()
                },
                "curriculum.theta",
            ),
            (
                CurriculumParams {
                    omega: 0,
                    ..Default::default()
                },
                "curriculum.omega",
            ),
            (
                CurriculumParams {
                    delta: 0.0,
                    ..Default::default()
                },
                "curriculum.delta",
            ),
        ] {
            assert_eq!(
                Algorithm1Curriculum::new(p, 45.0, 2.2, 60.0)
                    .unwrap_err()
                    .parameter,
                name
            );
        }
    }
}
