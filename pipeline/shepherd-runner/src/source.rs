//! A spec file's text and the places in it: key paths (`stage[1].params.env.n_sheep`),
//! their line and column, and the value written there — what every error message names.

use crate::error::SpecError;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// One step of a key path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A table key.
    Key(String),
    /// An array index.
    Index(usize),
}

/// A path from the document root to a key or array element.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KeyPath(pub Vec<Segment>);

impl KeyPath {
    /// The root.
    pub fn root() -> Self {
        KeyPath(Vec::new())
    }

    /// This path extended by a key.
    pub fn key(&self, key: &str) -> Self {
        let mut p = self.clone();
        p.0.push(Segment::Key(key.to_string()));
        p
    }

    /// This path extended by an index.
    pub fn index(&self, index: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Segment::Index(index));
        p
    }

    /// This path extended by a dotted relative path such as `env.n_sheep`.
    pub fn dotted(&self, relative: &str) -> Self {
        relative
            .split('.')
            .filter(|s| !s.is_empty())
            .fold(self.clone(), |p, k| p.key(k))
    }

    /// This path extended by a path from `serde_path_to_error`.
    pub fn extend_serde(&self, path: &serde_path_to_error::Path) -> Self {
        use serde_path_to_error::Segment as S;
        let mut p = self.clone();
        for segment in path.iter() {
            match segment {
                S::Seq { index } => p.0.push(Segment::Index(*index)),
                S::Map { key } => p.0.push(Segment::Key(key.clone())),
                S::Enum { variant } => p.0.push(Segment::Key(variant.clone())),
                S::Unknown => {}
            }
        }
        p
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, segment) in self.0.iter().enumerate() {
            match segment {
                Segment::Index(n) => write!(f, "[{n}]")?,
                Segment::Key(k) => {
                    if i > 0 {
                        f.write_str(".")?;
                    }
                    let bare = !k.is_empty()
                        && k.chars()
                            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
                    if bare {
                        f.write_str(k)?;
                    } else {
                        write!(f, "{k:?}")?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// A spec file as read.
#[derive(Debug, Clone)]
pub struct SpecSource {
    /// Where it was read from.
    pub file: PathBuf,
    /// Its text.
    pub text: String,
}

impl SpecSource {
    /// Reads a spec file; failures are bad input naming the file.
    pub fn read(file: &Path) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(file).map_err(|e| SpecError {
            file: file.to_path_buf(),
            location: None,
            path: None,
            value: None,
            message: format!("cannot read the spec: {e}"),
        })?;
        Ok(SpecSource {
            file: file.to_path_buf(),
            text,
        })
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        (line, before[line_start..].chars().count() + 1)
    }

    /// The span of the key (for a table entry) or element (for an array index) at `path`,
    /// or of its deepest ancestor written in the file; and whether `path` itself was found.
    pub fn locate(&self, path: &KeyPath) -> Option<(Range<usize>, Option<String>)> {
        let root = DeTable::parse(&self.text).ok()?;
        let mut best: Option<(Range<usize>, Option<String>)> = None;
        let mut current: Option<&Spanned<DeValue<'_>>> = None;
        let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
        for segment in &path.0 {
            let next = match (segment, table, current) {
                (Segment::Key(k), Some(t), _) => t
                    .iter()
                    .find(|(key, _)| key.get_ref().as_ref() == k.as_str())
                    .map(|(key, value)| (key.span(), value)),
                (Segment::Index(i), None, Some(v)) => v
                    .get_ref()
                    .as_array()
                    .and_then(|a| a.get(*i))
                    .map(|value| (value.span(), value)),
                _ => None,
            };
            let Some((span, value)) = next else {
                return best.map(|(s, _)| (s, None));
            };
            best = Some((span, Some(self.snippet(value.span()))));
            current = Some(value);
            table = value.get_ref().as_table();
        }
        best
    }

    /// The source text of a span, shortened to one line of at most 80 characters.
    fn snippet(&self, span: Range<usize>) -> String {
        let raw = self.text.get(span).unwrap_or("").trim();
        let first = raw.lines().next().unwrap_or("");
        let mut s: String = first.chars().take(80).collect();
        if s.len() < raw.len() {
            s.push('…');
        }
        s
    }

    /// An error at `path`, located in the file, with the value written there.
    pub fn error_at(&self, path: &KeyPath, message: impl Into<String>) -> SpecError {
        let (location, value) = match self.locate(path) {
            Some((span, value)) => (Some(self.line_col(span.start)), value),
            None => (None, None),
        };
        SpecError {
            file: self.file.clone(),
            location,
            path: (!path.0.is_empty()).then(|| path.to_string()),
            value,
            message: message.into(),
        }
    }

    /// An error at a byte offset (a TOML syntax error), with no key path.
    pub fn error_at_offset(&self, offset: Option<usize>, message: impl Into<String>) -> SpecError {
        SpecError {
            file: self.file.clone(),
            location: offset.map(|o| self.line_col(o)),
            path: None,
            value: None,
            message: message.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn source(text: &str) -> SpecSource {
        SpecSource {
            file: PathBuf::from("x.toml"),
            text: text.to_string(),
        }
    }

    #[test]
    fn paths_print_as_toml_keys() {
        let p = KeyPath::root()
            .key("stage")
            .index(1)
            .key("grid")
            .key("params")
            .key("env.n_sheep");
        assert_eq!(p.to_string(), "stage[1].grid.params.\"env.n_sheep\"");
    }

    #[test]
    fn locates_keys_in_arrays_of_tables() {
        let s = source("experiment = \"x\"\n[[stage]]\nname = \"a\"\n[[stage]]\nname = \"b\"\n[stage.params.env]\nn_sheep = 0\n");
        let p = KeyPath::root()
            .key("stage")
            .index(1)
            .key("params")
            .key("env")
            .key("n_sheep");
        let (span, value) = s.locate(&p).unwrap();
        assert_eq!(s.line_col(span.start), (7, 1));
        assert_eq!(value.as_deref(), Some("0"));
        // A missing key falls back to its deepest written ancestor.
        let (span, value) = s.locate(&p.key("deeper").key("still")).unwrap();
        assert_eq!((s.line_col(span.start), value), ((7, 1), None));
    }
}
