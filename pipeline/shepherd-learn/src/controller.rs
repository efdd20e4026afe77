//! Anything that drives the dog for one push (P_a → P_b) step by step: the learned policy
//! and the Strömbom reference both implement [`PushController`], so evaluation treats them
//! alike.

use crate::push_basis::PushView;
use shepherd_sim::params::SheepParams;
use shepherd_sim::strombom::{push_from_behind, StrombomParams};
use shepherd_sim::Vec2;

/// A pushing behaviour: the action `a ∈ [−1, 1]²` for the positions in `view`.
pub trait PushController {
    fn act(&mut self, view: &PushView) -> Vec2;
}

/// The Strömbom dog's pushing behaviour (docs/model.md §5): walk at full speed to the point `offset`
/// behind P_a on the far side from P_b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrombomPush {
    /// How far behind the sheep the dog stands.
    pub offset: f64,
    /// V_β, to turn the displacement into an action.
    pub v_dog: f64,
}

impl StrombomPush {
    /// The drive behaviour for one sheep: offset `drive_offset_scale · r_a · √1`.
    pub fn for_one_sheep(strombom: &StrombomParams, sheep: &SheepParams) -> Self {
        StrombomPush {
            offset: strombom.drive_offset_scale * strombom.agent_radius,
            v_dog: sheep.v_dog,
        }
    }
}

impl PushController for StrombomPush {
    fn act(&mut self, view: &PushView) -> Vec2 {
        push_from_behind(view.dog, view.sheep, view.target, self.offset, self.v_dog)
    }
}
