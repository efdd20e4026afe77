//! The Strömbom et al. (2014) dog (docs/model.md §5), the rule-based baseline: collect when the
//! furthest sheep is farther than `f(N) = r_a·N^(2/3)` from the GCM (stand behind it, away
//! from the GCM), otherwise drive (stand behind the GCM, away from the goal).

use crate::clusters::{centroid, furthest_from};
use crate::error::{non_negative, ParamError};
use crate::evaluate::DogPolicy;
use crate::geometry::Vec2;
use crate::herding::HerdingEnv;
use serde::{Deserialize, Serialize};

/// The rule's distances, all in field units.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StrombomParams {
    /// r_a, Strömbom's agent interaction distance; defaults to R_ππ.
    pub agent_radius: f64,
    /// Collect position: this far behind the furthest sheep (Strömbom: r_a).
    pub collect_offset: f64,
    /// Drive position: this many `r_a·√N` behind the GCM (Strömbom: 1).
    pub drive_offset_scale: f64,
    /// The dog does not move while any sheep is closer than this (Strömbom: 3·r_a); 0 disables.
    pub stop_radius: f64,
}

impl Default for StrombomParams {
    fn default() -> Self {
        StrombomParams {
            agent_radius: 0.4,
            collect_offset: 1.0,
            drive_offset_scale: 1.0,
            stop_radius: 0.0,
        }
    }
}

impl StrombomParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        non_negative("strombom.agent_radius", self.agent_radius)?;
        non_negative("strombom.collect_offset", self.collect_offset)?;
        non_negative("strombom.drive_offset_scale", self.drive_offset_scale)?;
        non_negative("strombom.stop_radius", self.stop_radius)
    }

    /// `f(N) = r_a · N^(2/3)`: the largest GCM distance at which the flock counts as collected.
    pub fn collected_radius(&self, n: usize) -> f64 {
        self.agent_radius * (n as f64).powf(2.0 / 3.0)
    }
}

/// Which behaviour the rule chose.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StrombomMode {
    Collect,
    Drive,
}

/// The action that walks the dog at full speed to the point `offset` behind `a` on the far
/// side from `b` (so that, standing there, it pushes `a` towards `b`), arriving exactly.
pub fn push_from_behind(dog: Vec2, a: Vec2, b: Vec2, offset: f64, v_dog: f64) -> Vec2 {
    let behind = a + (a - b).unit_or_zero() * offset;
    ((behind - dog) / v_dog).clamp_norm(1.0)
}

/// The Strömbom dog as a per-step policy.
#[derive(Debug, Clone, Default)]
pub struct StrombomDog {
    pub params: StrombomParams,
}

impl StrombomDog {
    pub fn new(params: StrombomParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(StrombomDog { params })
    }

    /// The rule on explicit positions: the mode, and P_a, P_b of the push it makes.
    pub fn decide(&self, sheep: &[Vec2], goal: Vec2) -> (StrombomMode, Vec2, Vec2, f64) {
        let gcm = centroid(sheep.iter().copied());
        let furthest = sheep[furthest_from(sheep, gcm)];
        let n = sheep.len();
        if furthest.distance(gcm) > self.params.collected_radius(n) {
            (
                StrombomMode::Collect,
                furthest,
                gcm,
                self.params.collect_offset,
            )
        } else {
            let offset =
                self.params.drive_offset_scale * self.params.agent_radius * (n as f64).sqrt();
            (StrombomMode::Drive, gcm, goal, offset)
        }
    }
}

impl DogPolicy for StrombomDog {
    fn reset(&mut self, _env: &HerdingEnv) {}

    fn act(&mut self, env: &HerdingEnv) -> Vec2 {
        let world = &env.world;
        let (_, a, b, offset) = self.decide(&world.sheep, env.goal.centre);
        let r2 = self.params.stop_radius * self.params.stop_radius;
        if r2 > 0.0
            && world
                .sheep
                .iter()
                .any(|p| p.distance_squared(world.dog) < r2)
        {
            return Vec2::ZERO;
        }
        push_from_behind(world.dog, a, b, offset, world.params.v_dog)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collects_a_straggler_then_drives() {
        let dog = StrombomDog::default();
        let goal = Vec2::new(100.0, 100.0);
        let mut sheep = vec![Vec2::new(10.0, 10.0); 9];
        sheep.push(Vec2::new(40.0, 10.0));
        let (mode, a, _, _) = dog.decide(&sheep, goal);
        assert_eq!((mode, a), (StrombomMode::Collect, Vec2::new(40.0, 10.0)));
        sheep[9] = Vec2::new(11.0, 10.0);
        let (mode, _, b, _) = dog.decide(&sheep, goal);
        assert_eq!((mode, b), (StrombomMode::Drive, goal));
    }

    #[test]
    fn walks_behind_the_sheep() {
        // Sheep at the origin, target to the east: the spot 1 unit west of the sheep.
        let a = push_from_behind(
            Vec2::new(-1.0, 10.0),
            Vec2::ZERO,
            Vec2::new(10.0, 0.0),
            1.0,
            1.5,
        );
        assert!((a - Vec2::new(0.0, -1.0)).norm() < 1e-12);
        // Close enough to arrive in one step: the action lands exactly there.
        let a = push_from_behind(
            Vec2::new(-1.0, 0.75),
            Vec2::ZERO,
            Vec2::new(10.0, 0.0),
            1.0,
            1.5,
        );
        assert!((a - Vec2::new(0.0, -0.5)).norm() < 1e-12);
    }
}
