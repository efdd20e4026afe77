//! Reading a spec file into the type tree of [`crate::spec`], every error located in the
//! file (line, column, key path, the value written there).

use crate::error::SpecError;
use crate::source::{KeyPath, SpecSource};
use crate::spec::ExperimentSpec;

/// Parses and deserialises a spec. Semantic checks (names, the DAG, params) are the
/// planner's.
pub fn load(source: &SpecSource) -> Result<ExperimentSpec, SpecError> {
    let deserializer = toml::de::Deserializer::parse(&source.text).map_err(|e| {
        source.error_at_offset(
            e.span().map(|s| s.start),
            format!("malformed TOML: {}", e.message()),
        )
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = KeyPath::root().extend_serde(e.path());
        let mut err = source.error_at(&path, e.inner().message());
        if err.location.is_none() {
            err.location = e.inner().span().map(|s| source.line_col(s.start));
        }
        err
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn load_text(text: &str) -> Result<ExperimentSpec, SpecError> {
        load(&SpecSource {
            file: PathBuf::from("t.toml"),
            text: text.to_string(),
        })
    }

    #[test]
    fn unknown_keys_at_depth_are_located() {
        let e = load_text(
            "experiment = \"x\"\n[[stage]]\nname = \"a\"\nkind = \"k\"\n[stage.grid]\nseed = 3\n",
        )
        .unwrap_err();
        assert_eq!(e.path.as_deref(), Some("stage[0].grid.seed"), "{e}");
        assert_eq!(e.location, Some((6, 1)), "{e}");
        assert!(e.message.contains("unknown field `seed`"), "{e}");
    }

    #[test]
    fn wrong_types_and_syntax() {
        let e = load_text(
            "experiment = \"x\"\n[[stage]]\nname = \"a\"\nkind = \"k\"\ngrid.seeds = \"three\"\n",
        )
        .unwrap_err();
        assert_eq!(e.path.as_deref(), Some("stage[0].grid.seeds"), "{e}");
        assert_eq!(e.value.as_deref(), Some("\"three\""), "{e}");
        let e = load_text("experiment = \"x\"\n[[stage]\n").unwrap_err();
        assert_eq!(e.location.map(|l| l.0), Some(2), "{e}");
        assert!(e.message.starts_with("malformed TOML"), "{e}");
    }
}
