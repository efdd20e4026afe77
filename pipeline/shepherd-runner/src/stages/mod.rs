//! The registry of stage kinds. Adding a kind: write `stages/<kind>.rs` implementing
//! [`crate::stage::StageKind`], declare it below, and add its one line to [`registry`].

pub mod learning_curve;
pub mod mode_eval;
pub mod mode_tables;
pub mod mode_train;
pub mod param_errors;
pub mod policies;
pub mod push_eval;
pub mod push_train;
pub mod recording;
pub mod report;
pub mod selector_eval;
pub mod strombom_2014;
pub mod strombom_eval;
pub mod trained_world;

use crate::stage::{DynStageKind, Registered};

/// Every stage kind the runner knows, by name.
pub fn registry() -> &'static [&'static dyn DynStageKind] {
    static KINDS: &[&dyn DynStageKind] = &[
        &Registered::<strombom_eval::StrombomEval>::new(),
        &Registered::<push_train::PushTrain>::new(),
        &Registered::<push_eval::PushEval>::new(),
        &Registered::<push_eval::PushStrombom>::new(),
        &Registered::<mode_train::ModeTrain>::new(),
        &Registered::<mode_eval::ModeEval>::new(),
        &Registered::<selector_eval::SelectorEval>::new(),
        &Registered::<strombom_2014::Strombom2014>::new(),
        &Registered::<report::Report>::new(),
    ];
    KINDS
}

/// The kind called `name`.
pub fn find(name: &str) -> Option<&'static dyn DynStageKind> {
    registry().iter().copied().find(|k| k.name() == name)
}

/// The names of all kinds, for error messages.
pub fn names() -> Vec<&'static str> {
    registry().iter().map(|k| k.name()).collect()
}
