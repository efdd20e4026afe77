//! Names that become path components (experiments, stages, eval sets, axis values, output
//! files): letters, digits, `-`, `_` (and `.` inside values), never a separator or `..`.

/// A name or path component that cannot be used, and which rule it breaks.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NameError {
    #[error(
        "a name must be 1–64 letters, digits, `-` or `_` (not starting with `-`); \
         path separators and `..` are not allowed: {0:?}"
    )]
    Name(String),
    #[error(
        "{0:?} cannot be part of a cell id or file name: use 1–64 letters, digits, \
         `-`, `_` or `.` (no path separators, no leading `.` or `-`)"
    )]
    Component(String),
}

/// Checks an experiment, stage, eval-set or input name.
pub fn check_name(name: &str) -> Result<(), NameError> {
    let ok = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        && !name.starts_with('-');
    if ok {
        Ok(())
    } else {
        Err(NameError::Name(name.to_string()))
    }
}

/// Checks a path component made from an axis value or an output file name: as
/// [`check_name`], and `.` is allowed except as the whole component or a leading dot.
pub fn check_component(text: &str) -> Result<(), NameError> {
    let ok = !text.is_empty()
        && text.len() <= 64
        && !text.starts_with('.')
        && !text.starts_with('-')
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(())
    } else {
        Err(NameError::Component(text.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separators_and_dots_are_refused() {
        assert!(check_name("paper").is_ok());
        assert!(check_name("push-eval_2").is_ok());
        for bad in ["", "a/b", "..", "a..b", "a\\b", "-x", "a b", "é"] {
            assert!(check_name(bad).is_err(), "{bad}");
        }
        assert!(check_component("0.5").is_ok());
        for bad in ["..", ".", ".hidden", "a/b", ""] {
            assert!(check_component(bad).is_err(), "{bad}");
        }
    }
}
