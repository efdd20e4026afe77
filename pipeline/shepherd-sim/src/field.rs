//! The square field `[0, L]²` and the clamp applied after every move (docs/model.md §1).

use crate::error::{positive, ParamError};
use crate::geometry::Vec2;
use serde::{Deserialize, Serialize};

/// The square field `[0, side]²`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Field {
    pub side: f64,
}

impl Field {
    pub fn new(side: f64) -> Result<Self, ParamError> {
        positive("side", side)?;
        Ok(Field { side })
    }

    /// The point moved to the nearest point of the field.
    pub fn clamp(&self, p: Vec2) -> Vec2 {
        Vec2::new(p.x.clamp(0.0, self.side), p.y.clamp(0.0, self.side))
    }

    pub fn contains(&self, p: Vec2) -> bool {
        (0.0..=self.side).contains(&p.x) && (0.0..=self.side).contains(&p.y)
    }

    /// `D_max = √2 · L`, the field's diagonal.
    pub fn diagonal(&self) -> f64 {
        std::f64::consts::SQRT_2 * self.side
    }

    pub fn centre(&self) -> Vec2 {
        Vec2::new(self.side / 2.0, self.side / 2.0)
    }
}
