//! Atomic file writes: the bytes go to a temporary file beside the target in one write, and the
//! temporary file is renamed over the target. A reader sees the old file or the whole new one,
//! never a half-written file under the final name; on any failure the temporary file is removed.
//!
//! No `fsync`: the rename is what keeps a half-written file from the final name, and against a
//! power cut the runner's manifest checksums every output (a re-run recomputes a cell whose
//! files do not match). Syncing a recording's megabytes cost more than encoding them.

use crate::error::RecordError;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically (same-directory temp file, one write, rename).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), RecordError> {
    let temp = temp_path(path);
    let fail = |source| RecordError::Write {
        path: path.to_owned(),
        source,
    };
    let written = File::create(&temp).and_then(|mut file| file.write_all(bytes));
    let renamed = written.and_then(|()| std::fs::rename(&temp, path));
    if let Err(e) = renamed {
        // The temp file may not exist (create failed); either way nothing of ours stays.
        let _ = std::fs::remove_file(&temp);
        return Err(fail(e));
    }
    Ok(())
}

/// `<dir>/<name>.<pid>.tmp`: beside the target (so the rename stays on one file system),
/// distinct per process, and matched by the repository's `*.tmp` ignore rule.
fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "recording".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!("{name}.{}.tmp", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "shepherd-record-atomic-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn replaces_the_target_and_leaves_no_temp_file() {
        let dir = scratch("ok");
        let path = dir.join("trajectories.mcap");
        std::fs::write(&path, b"old").unwrap();
        write_atomically(&path, b"new contents").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new contents");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("trajectories.mcap")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_place_is_an_error_naming_the_path() {
        // Tests run as root, so permissions do not stop a write: a regular file where a
        // directory should be does.
        let dir = scratch("fail");
        let not_a_dir = dir.join("cell");
        std::fs::write(&not_a_dir, b"a file").unwrap();
        let path = not_a_dir.join("trajectories.rrd");
        let e = write_atomically(&path, b"x").unwrap_err();
        assert!(e.to_string().contains(&*path.to_string_lossy()), "{e}");
        let missing = dir.join("no-such-dir").join("trajectories.rrd");
        let e = write_atomically(&missing, b"x").unwrap_err();
        assert!(e.to_string().contains("no-such-dir"), "{e}");
        assert!(!missing.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_rename_keeps_the_old_file_and_removes_the_temp_file() {
        // The target is a non-empty directory: the temp file is written, the rename fails.
        let dir = scratch("rename");
        let path = dir.join("trajectories.mcap");
        std::fs::create_dir(&path).unwrap();
        std::fs::write(path.join("keep"), b"k").unwrap();
        let e = write_atomically(&path, b"new").unwrap_err();
        assert!(matches!(e, RecordError::Write { .. }), "{e}");
        assert!(path.join("keep").exists());
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("trajectories.mcap")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
