//! The world: field, sheep, dog, and one step — the dog moves first, then every sheep
//! updates synchronously from the positions at `t` and the dog's new position (SPEC §1).

use crate::error::ParamError;
use crate::field::Field;
use crate::geometry::Vec2;
use crate::params::SheepParams;
use crate::sheep::{dog_step, SheepKernel};

#[derive(Debug, Clone)]
pub struct World {
    pub field: Field,
    pub params: SheepParams,
    pub sheep: Vec<Vec2>,
    pub dog: Vec2,
    kernel: SheepKernel,
}

impl World {
    /// A world with validated parameters; positions are clamped into the field.
    pub fn new(
        field: Field,
        params: SheepParams,
        sheep: Vec<Vec2>,
        dog: Vec2,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        if sheep.is_empty() {
            return Err(ParamError::new("n_sheep", 0, "must be at least 1"));
        }
        let mut world = World {
            field,
            params,
            sheep: Vec::new(),
            dog,
            kernel: SheepKernel::new(),
        };
        world.place(&sheep, dog);
        Ok(world)
    }

    /// Puts the agents at new positions (clamped into the field), keeping the buffers.
    pub fn place(&mut self, sheep: &[Vec2], dog: Vec2) {
        self.sheep.clear();
        self.sheep
            .extend(sheep.iter().map(|&p| self.field.clamp(p)));
        self.dog = self.field.clamp(dog);
    }

    /// One time step under the dog action `a ∈ [−1, 1]²`.
    pub fn step(&mut self, action: Vec2) {
        self.dog = dog_step(&self.params, &self.field, self.dog, action);
        self.kernel
            .step(&self.params, &self.field, &mut self.sheep, self.dog);
    }
}
