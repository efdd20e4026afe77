//! The world: field, sheep, dog, and one step — the dog moves first, then every sheep
//! updates synchronously from the positions at `t` and the dog's new position (docs/model.md §1),
//! under the sheep model its parameters name ([`crate::flock`]).

use crate::error::ParamError;
use crate::field::Field;
use crate::flock::Flock;
use crate::geometry::Vec2;
use crate::params::SheepParams;
use crate::sheep::dog_step;

#[derive(Debug, Clone)]
pub struct World {
    pub field: Field,
    pub params: SheepParams,
    pub sheep: Vec<Vec2>,
    pub dog: Vec2,
    flock: Flock,
}

impl World {
    /// A world with validated parameters; positions are clamped into the field.
    pub fn new(
        field: Field,
        params: SheepParams,
        sheep: Vec<Vec2>,
        dog: Vec2,
    ) -> Result<Self, ParamError> {
        if sheep.is_empty() {
            return Err(ParamError::new("n_sheep", 0, "must be at least 1"));
        }
        params.validate_flock(sheep.len())?;
        let mut world = World {
            field,
            params,
            sheep: Vec::new(),
            dog,
            flock: Flock::new(&params, sheep.len()),
        };
        world.place(&sheep, dog);
        Ok(world)
    }

    /// Puts the agents at new positions (clamped into the field), keeping the buffers; a
    /// flock of the same size (Strömbom's agents: new headings, from this start's stream).
    pub fn place(&mut self, sheep: &[Vec2], dog: Vec2) {
        self.sheep.clear();
        self.sheep
            .extend(sheep.iter().map(|&p| self.field.clamp(p)));
        self.dog = self.field.clamp(dog);
        self.flock.place(&self.sheep, self.dog);
    }

    /// One time step under the dog action `a ∈ [−1, 1]²`.
    pub fn step(&mut self, action: Vec2) {
        self.dog = dog_step(&self.params, &self.field, self.dog, action);
        self.flock
            .step(&self.params, &self.field, &mut self.sheep, self.dog);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::herding::{draw_herding_scenario, HerdingEnvParams, HerdingPreset};
    use crate::streams::stream;
    use proptest::prelude::*;

    fn world_from_seed(seed: u64, preset: HerdingPreset) -> World {
        let p = HerdingEnvParams::preset(preset);
        let s = draw_herding_scenario(&p, &mut stream(seed));
        World::new(
            Field::new(p.side).unwrap(),
            SheepParams::default(),
            s.sheep,
            s.dog,
        )
        .unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(40))]
        /// Positions stay in the field, no agent moves faster than its speed, nothing is NaN,
        /// under arbitrary (even non-finite) dog actions.
        #[test]
        fn invariants_hold_along_random_trajectories(
            seed in any::<u64>(),
            actions in prop::collection::vec((-3.0f64..3.0, -3.0f64..3.0), 50..200),
            nan_at in 0usize..50,
        ) {
            let mut w = world_from_seed(seed, HerdingPreset::Simplified);
            let tol = 1e-9;
            for (k, &(ax, ay)) in actions.iter().enumerate() {
                let a = if k == nan_at { Vec2::new(f64::NAN, f64::INFINITY) } else { Vec2::new(ax, ay) };
                let (before, dog_before) = (w.sheep.clone(), w.dog);
                w.step(a);
                prop_assert!(w.dog.is_finite() && w.field.contains(w.dog));
                prop_assert!(w.dog.distance(dog_before) <= w.params.v_dog + tol);
                for (p, q) in w.sheep.iter().zip(&before) {
                    prop_assert!(p.is_finite() && w.field.contains(*p));
                    prop_assert!(p.distance(*q) <= w.params.v_sheep + tol);
                }
            }
        }

        #[test]
        fn coincident_sheep_and_a_dog_on_them_never_give_nan(n in 2usize..120, x in 0.0f64..50.0, y in 0.0f64..50.0) {
            let field = Field::new(50.0).unwrap();
            let p = Vec2::new(x, y);
            let mut w = World::new(field, SheepParams::default(), vec![p; n], p).unwrap();
            for _ in 0..20 {
                w.step(Vec2::ZERO);
                prop_assert!(w.sheep.iter().all(|s| s.is_finite() && field.contains(*s)));
            }
        }
    }

    #[test]
    fn identical_seeds_give_identical_trajectories() {
        let run = |seed| {
            let mut w = world_from_seed(seed, HerdingPreset::Main);
            let mut rng = stream(seed ^ 1);
            use rand::Rng;
            for _ in 0..300 {
                w.step(Vec2::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                ));
            }
            w.sheep
                .iter()
                .map(|p| (p.x.to_bits(), p.y.to_bits()))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }
}
