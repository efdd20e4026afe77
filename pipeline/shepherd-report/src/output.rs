//! Naming the report's files.

/// A name made safe for a file stem: ASCII letters, digits, `-` and `_`; others become `_`.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
