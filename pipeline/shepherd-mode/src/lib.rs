//! Sub-task 2 of Hussein et al. (AAMAS 2022), mode selection (§5.2.2, docs/model.md §3): a
//! semi-MDP whose two options, *collect* (push π* towards the LCCM) and *drive* (push the
//! LCCM to the goal), are executed step by step by a trained pushing policy; a linear
//! softmax actor-critic over features of Eq. 5 chooses between them. Pure and
//! deterministic: no I/O, no threads, every draw from a seeded stream.
//!
//! | what | item |
//! |---|---|
//! | options, retargeting, τ_max, Eq. 4 | [`options::run_option`] |
//! | features of Eq. 5 | [`features::ModeFeatures`] |
//! | softmax actor-critic, γ^τ per option | [`learner::ModeLearner`] |
//! | one episode (training, sampled, greedy or a fixed selector) | [`episode::run_mode_episode`] |
//! | simplified → main curriculum | [`train::train_mode`] |
//! | learning-curve checkpoints (sampled, main env) | [`train::train_mode_checkpointed`] |
//! | evaluation (`actions`, reference selectors), decision log | [`eval::evaluate_mode`] |
//! | `options.held`, the flock's geometry at a decision | [`decision`] |

#![forbid(unsafe_code)]

pub mod decision;
pub mod episode;
pub mod eval;
pub mod features;
pub mod learner;
pub mod options;
pub mod policy;
pub mod train;

pub use episode::EndedBy;
pub use eval::{
    evaluate_mode, evaluate_mode_observed, Actions, EvalObserver, ModeDecisionRow, ModeEvalRow,
    ModeEvaluation, OptionStep, ReferenceSelector, Selector,
};
pub use options::{Mode, PushNormalisation, Retarget};
pub use policy::ModePolicy;
pub use train::{
    checkpoint_stream_label, train_mode, train_mode_checkpointed, train_mode_observed,
    ModeCondition, ModeCurveRow, ModeEpisodeRow, ModeTrainConfig, ModeTrainOutput,
};
