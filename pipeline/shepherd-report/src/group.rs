//! The groups a result belongs to — curriculum, non-curriculum, the Strömbom dog — with the
//! order and colour they keep in every table and figure.

use std::collections::BTreeMap;

/// Who produced a result.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Group {
    Curriculum,
    NonCurriculum,
    /// The rule-based dog of Strömbom et al. (2014), SPEC §5.
    Strombom,
    /// A condition value the report does not know, kept under its own name.
    Other(String),
}

impl Group {
    /// The group of a cell, from its `policy` and `condition` axes.
    pub fn of_axes(axes: &BTreeMap<String, String>) -> Self {
        if axes.get("policy").is_some_and(|p| p == "strombom") {
            return Group::Strombom;
        }
        match axes.get("condition").map(String::as_str) {
            Some("curriculum") => Group::Curriculum,
            Some("non-curriculum") => Group::NonCurriculum,
            Some(other) => Group::Other(other.to_string()),
            None => Group::Other("(no condition axis)".to_string()),
        }
    }

    /// The name a reader sees.
    pub fn label(&self) -> String {
        match self {
            Group::Curriculum => "curriculum".to_string(),
            Group::NonCurriculum => "non-curriculum".to_string(),
            Group::Strombom => "Strömbom".to_string(),
            Group::Other(name) => name.clone(),
        }
    }

    /// RGB colour, the same in every figure (Okabe–Ito palette, colour-blind safe).
    pub fn colour(&self) -> (u8, u8, u8) {
        match self {
            Group::Curriculum => (0, 114, 178),
            Group::NonCurriculum => (213, 94, 0),
            Group::Strombom => (0, 158, 115),
            Group::Other(_) => (120, 120, 120),
        }
    }

    pub fn is_learned(&self) -> bool {
        !matches!(self, Group::Strombom)
    }
}

/// Colours of the two modes in Fig 4 (distinct from the group colours).
pub const COLLECT_COLOUR: (u8, u8, u8) = (204, 121, 167);
pub const DRIVE_COLOUR: (u8, u8, u8) = (86, 180, 233);
