//! The report stage of the shepherding reproduction (issue 7).

pub mod stats;
