//! The errors of this crate: a configuration that cannot be trained, and a policy buffer
//! that cannot be read. The runner adds the file name ("while reading X: …").

use crate::tiles::TileCodingError;
use shepherd_sim::ParamError;
use std::fmt;

/// A training or evaluation configuration that cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub enum ConfigError {
    /// A world or curriculum parameter, named as in the configuration.
    World(ParamError),
    /// A feature layout that cannot be built.
    Features(TileCodingError),
    /// A learning parameter, named as in the configuration.
    Learner { parameter: String, rule: String },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::World(e) => write!(f, "{e}"),
            ConfigError::Features(e) => write!(f, "{e}"),
            ConfigError::Learner { parameter, rule } => write!(f, "{parameter}: {rule}"),
        }
    }
}

impl std::error::Error for ConfigError {}

impl From<ParamError> for ConfigError {
    fn from(e: ParamError) -> Self {
        ConfigError::World(e)
    }
}

impl From<TileCodingError> for ConfigError {
    fn from(e: TileCodingError) -> Self {
        ConfigError::Features(e)
    }
}

/// Why a policy buffer was refused. Nothing is ever reinterpreted: any mismatch is an error.
#[derive(Debug, Clone, PartialEq)]
pub enum PolicyFileError {
    /// The buffer ends before `section` does.
    Truncated {
        section: &'static str,
        needed: usize,
        available: usize,
    },
    /// The buffer does not start with the policy magic bytes.
    NotAPolicy,
    /// Written by another version of the format.
    UnsupportedVersion { found: u32, supported: u32 },
    /// The JSON header is malformed or has unknown or missing fields.
    Header(String),
    /// A policy of another kind (e.g. a mode policy where a push policy was expected).
    WrongKind { expected: String, found: String },
    /// The stored feature layout is not the one asked for.
    LayoutMismatch { expected: String, found: String },
    /// An array's shape does not fit the stored feature layout.
    ArrayShape {
        name: String,
        expected: Vec<usize>,
        found: Vec<usize>,
    },
    /// Bytes after the last array.
    TrailingBytes { extra: usize },
}

impl fmt::Display for PolicyFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PolicyFileError::Truncated {
                section,
                needed,
                available,
            } => write!(
                f,
                "truncated policy: the {section} needs {needed} bytes, only {available} remain"
            ),
            PolicyFileError::NotAPolicy => write!(f, "not a policy file (bad magic bytes)"),
            PolicyFileError::UnsupportedVersion { found, supported } => write!(
                f,
                "policy format version {found} is not supported (this build reads version {supported}){}",
                crate::policy_bytes::retired_because(*found)
            ),
            PolicyFileError::Header(e) => write!(f, "bad policy header: {e}"),
            PolicyFileError::WrongKind { expected, found } => {
                write!(f, "expected a {expected} policy, found a {found} policy")
            }
            PolicyFileError::LayoutMismatch { expected, found } => write!(
                f,
                "wrong feature layout: expected {expected}, the policy has {found}"
            ),
            PolicyFileError::ArrayShape {
                name,
                expected,
                found,
            } => write!(
                f,
                "array `{name}` has shape {found:?}, its feature layout needs {expected:?}"
            ),
            PolicyFileError::TrailingBytes { extra } => {
                write!(f, "{extra} unexpected bytes after the last array")
            }
        }
    }
}

impl std::error::Error for PolicyFileError {}
