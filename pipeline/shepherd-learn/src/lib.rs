//! Linear actor-critic learning for the shepherding reproduction (docs/model.md §2, §4): feature
//! maps over a clipped state, a TD(λ) critic, Gaussian and softmax actors with eligibility
//! traces, push training with Algorithm 1's curriculum, push evaluation, and policies as
//! bytes. Pure and deterministic: no I/O, no threads, every draw from a seeded stream.
//!
//! | what | item |
//! |---|---|
//! | tile coding (tabular = one tiling) | [`tiles::TileCoder`] |
//! | push state: Eq. 3 (`raw-eq3`), the sheep→target frame (`frame`), the frame with walls (`frame-walls`) and with the wall's normal (`frame-walls-normal`, default) | [`push_basis::PushBasis`] |
//! | `atan2`, `ln_1p`, `tanh` on the per-step path, tested against libm | [`approx`] |
//! | eligibility traces, O(active features) per step | [`traces::TracedWeights`] |
//! | critic `V(s) = wᵀφ(s)`, TD(λ) | [`critic::LinearCritic`] |
//! | Gaussian actor (push) | [`gaussian::GaussianActor`] |
//! | softmax actor (mode selection) | [`softmax::SoftmaxActor`] |
//! | push training, Algorithm 1 | [`push_train::train_push`] |
//! | learning-curve checkpoints (the frozen policy every K episodes) | [`checkpoints::Checkpoints`], [`push_train::train_push_checkpointed`] |
//! | push evaluation (§6.1.2) | [`push_eval::evaluate_push`] |
//! | Strömbom reference | [`controller::StrombomPush`] |
//! | policy format | [`policy_bytes`], [`push_policy::PushPolicy::to_bytes`] |

#![forbid(unsafe_code)]

pub mod approx;
pub mod checkpoints;
pub mod controller;
pub mod critic;
pub mod error;
pub mod gaussian;
pub mod policy_bytes;
pub mod push_basis;
pub mod push_eval;
pub mod push_policy;
pub mod push_train;
pub mod softmax;
pub mod tiles;
pub mod traces;

pub use checkpoints::Checkpoints;
pub use controller::{PushController, StrombomPush};
pub use error::{ConfigError, PolicyFileError};
pub use push_basis::{PushBasisConfig, PushBasisKind, PushFeatureLayout, PushView};
pub use push_eval::{evaluate_push, evaluation_seeds, PushEvalRow};
pub use push_policy::PushPolicy;
pub use push_train::{
    train_push, train_push_checkpointed, PushCondition, PushCurveRow, PushEpisodeRow,
    PushTrainConfig, PushTrainOutput,
};
