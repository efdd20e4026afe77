//! The documentation a reader of the clone meets — README.md, docs/, python/README.md,
//! CITATION.cff — must stand on its own: no commit hashes to look up (a figure names the
//! command and machine it came from, not a revision), every relative link and anchor
//! leads somewhere, and every repository path written in backticks exists.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `file` as a path from the repository's root, for messages.
fn shown(file: &Path) -> String {
    file.strip_prefix(root())
        .unwrap_or(file)
        .display()
        .to_string()
}

/// Hex words that are not revisions of this repository, each with its reason.
const ALLOWED_HEX_WORDS: &[(&str, &str)] = &[(
    "9020d22",
    "python/README.md: the version of the external shepherd_gym package benchmarked against",
)];

/// The documentation files: the READMEs, the citation file and every Markdown file under
/// docs/.
fn documentation() -> Vec<PathBuf> {
    let root = root();
    let mut files: Vec<PathBuf> = ["README.md", "CITATION.cff", "python/README.md"]
        .iter()
        .map(|f| root.join(f))
        .filter(|p| p.exists())
        .collect();
    let mut dirs = vec![root.join("docs")];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("docs/ exists") {
            let path = entry.expect("readable docs/").path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "md") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The words of `text`: maximal runs of ASCII letters, digits and `_`.
fn words(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
}

/// A word of 7 to 40 lowercase hex digits: what a commit hash, abbreviated or full, is made
/// of.
fn is_lowercase_hex(word: &str) -> bool {
    (7..=40).contains(&word.len())
        && word
            .bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

/// A word of 7 to 40 lowercase hex digits holding both a digit and a letter: what an
/// abbreviated or full commit hash looks like, and what neither an English word nor a
/// number does.
fn looks_like_a_hash(word: &str) -> bool {
    is_lowercase_hex(word)
        && word.bytes().any(|b| b.is_ascii_digit())
        && word.bytes().any(|b| b.is_ascii_alphabetic())
}

/// Whether `word` names a commit of this repository (false when git cannot tell, e.g. in
/// an export without `.git`): catches a hash made only of digits or only of letters.
fn is_a_commit(word: &str) -> bool {
    Command::new("git")
        .args(["cat-file", "-e", &format!("{word}^{{commit}}")])
        .current_dir(root())
        .output()
        .is_ok_and(|out| out.status.success())
}

#[test]
fn the_documentation_names_no_commit() {
    let allowed: BTreeSet<&str> = ALLOWED_HEX_WORDS.iter().map(|(w, _)| *w).collect();
    let mut found = Vec::new();
    for file in documentation() {
        let text = std::fs::read_to_string(&file).expect("documentation is UTF-8");
        for (n, line) in text.lines().enumerate() {
            for word in words(line) {
                if allowed.contains(word) || !is_lowercase_hex(word) {
                    continue;
                }
                if looks_like_a_hash(word) || is_a_commit(word) {
                    found.push(format!("{}:{}: {word}", shown(&file), n + 1));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "commit-hash-like words in the documentation (name the command and machine of a \
         figure instead, or add a word that is not a revision to ALLOWED_HEX_WORDS with its \
         reason):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_hash_check_catches_hashes_and_spares_words_and_numbers() {
    for hash in [
        "444b838",
        "f7d872a",
        "9b1a13742255ea5f258fb70dccbeaec6bc6b543b",
    ] {
        assert!(looks_like_a_hash(hash), "{hash}");
    }
    for word in [
        "acceded",
        "defaced",
        "1234567",
        "8337417493475932750",
        "sha256",
        "f32",
    ] {
        assert!(!looks_like_a_hash(word), "{word}");
    }
    let line = "at commit 444b838 (results version 3), 1,351 of 50.3 M";
    let hits: Vec<&str> = words(line).filter(|w| looks_like_a_hash(w)).collect();
    assert_eq!(hits, ["444b838"]);
}

/// GitHub's anchor of a heading: lowercase, spaces to `-`, every character but letters,
/// digits, `-` and `_` dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown file's headings (outside code blocks).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut in_code = false;
    let mut set = BTreeSet::new();
    for line in text.lines() {
        if line.starts_with("```") {
            in_code = !in_code;
        } else if !in_code && line.starts_with('#') {
            set.insert(anchor(line.trim_start_matches('#')));
        }
    }
    set
}

/// The targets of a Markdown file's inline links `[text](target)`, outside code blocks.
fn link_targets(text: &str) -> Vec<String> {
    let mut in_code = false;
    let mut targets = Vec::new();
    for line in text.lines() {
        if line.starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        let mut rest = line;
        while let Some(i) = rest.find("](") {
            rest = &rest[i + 2..];
            if let Some(end) = rest.find(')') {
                targets.push(rest[..end].to_string());
                rest = &rest[end..];
            }
        }
    }
    targets
}

#[test]
fn every_relative_link_and_anchor_in_the_documentation_resolves() {
    let mut broken = Vec::new();
    for file in documentation()
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "md"))
    {
        let text = std::fs::read_to_string(&file).expect("documentation is UTF-8");
        for target in link_targets(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (path, fragment) = match target.split_once('#') {
                Some((p, f)) => (p, Some(f)),
                None => (target.as_str(), None),
            };
            let linked = if path.is_empty() {
                file.clone()
            } else {
                file.parent().expect("a file has a directory").join(path)
            };
            if !linked.exists() {
                broken.push(format!("{}: {target} (no such file)", shown(&file)));
                continue;
            }
            if let Some(fragment) = fragment {
                let linked_text = std::fs::read_to_string(&linked).unwrap_or_default();
                if !anchors(&linked_text).contains(fragment) {
                    broken.push(format!("{}: {target} (no such heading)", shown(&file)));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn anchors_follow_github() {
    assert_eq!(anchor(" 1.2 Sheep (Eq. 2)"), "12-sheep-eq-2");
    assert_eq!(anchor(" 7. The paper's numbers"), "7-the-papers-numbers");
    assert_eq!(anchor(" 5. The Strömbom dog"), "5-the-strömbom-dog");
    assert_eq!(anchor(" When to bump a version"), "when-to-bump-a-version");
}

/// The repository's top-level directories a path written in backticks may start from.
const ROOTS: &[&str] = &[
    "pipeline/",
    "tests/",
    "docs/",
    "experiments/",
    "python/",
    "tools/",
    "reports/",
    ".ci/",
];

/// Paths the documentation names that a checkout does not hold, each with its reason.
const GENERATED_OR_EXAMPLE_PATHS: &[(&str, &str)] = &[
    ("reports/quick/", "written by `just quick`, git-ignored"),
    (
        "pipeline/shepherd-runner/src/stages/push_noise_eval.rs",
        "docs/extending.md: the new file of its worked example",
    ),
];

/// The repository paths a Markdown file writes in backticks (relative to the root, or to
/// the file's own directory as python/README.md writes them: `pipeline/…`, `docs/…`, …),
/// outside code blocks: whole code spans that start with one of [`ROOTS`] and hold no
/// placeholder (`<experiment>`, `*`, `{…}`, `…`) or space.
fn code_paths(text: &str) -> Vec<String> {
    let mut in_code = false;
    let mut paths = Vec::new();
    for line in text.lines() {
        if line.starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        for (i, span) in line.split('`').enumerate() {
            let placeholder = span.contains(['<', '*', '{', ' ', '…', '$']);
            if i % 2 == 1 && !placeholder && ROOTS.iter().any(|r| span.starts_with(r)) {
                let path = span.split([':', '#']).next().unwrap_or(span);
                paths.push(path.to_string());
            }
        }
    }
    paths
}

#[test]
fn every_repository_path_written_in_the_documentation_exists() {
    let mut missing = Vec::new();
    for file in documentation()
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "md"))
    {
        let text = std::fs::read_to_string(&file).expect("documentation is UTF-8");
        let here = file.parent().expect("a file has a directory");
        for path in code_paths(&text) {
            let generated = GENERATED_OR_EXAMPLE_PATHS.iter().any(|(p, _)| *p == path);
            if !generated && !root().join(&path).exists() && !here.join(&path).exists() {
                missing.push(format!("{}: `{path}`", shown(&file)));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "paths in backticks that the repository does not hold:\n{}",
        missing.join("\n")
    );
}

#[test]
fn code_paths_are_whole_spans_from_the_root_without_placeholders() {
    let line = "see `pipeline/shepherd-sim/src/sheep.rs:234`, `reports/<experiment>/`, \
                `sheep/motion.rs`, `docs/model.md#3-mode` and `tests/*.rs`";
    assert_eq!(
        code_paths(line),
        ["pipeline/shepherd-sim/src/sheep.rs", "docs/model.md"]
    );
}
