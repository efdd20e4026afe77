//! The one way the shepherding pipeline writes a file: into a temporary file beside the
//! target (tempfile's named temp file in the same directory, so the rename stays on one
//! file system), synced, then persisted over the target by a rename. A reader sees the old
//! file or the whole new one, never a half-written file under the final name; on failure
//! the temporary file is removed and the error names the target. Every file is synced
//! before its rename: a cell's manifest, written last, then only names files on disk.
//!
//! The runner writes every file of a cell through it (configs, manifests, tables, policies,
//! recordings), and the report every file of `reports/<experiment>/`.

#![forbid(unsafe_code)]

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Writes `dir/name` through `write`, atomically; returns the target's path. The error
/// keeps its kind and names the target.
pub fn write_file(
    dir: &Path,
    name: &str,
    write: impl FnOnce(&mut File) -> io::Result<()>,
) -> io::Result<PathBuf> {
    let target = dir.join(name);
    let written = (|| -> io::Result<()> {
        let mut temp = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(".tmp")
            .tempfile_in(dir)?;
        write(temp.as_file_mut())?;
        temp.as_file_mut().flush()?;
        temp.as_file().sync_all()?;
        temp.persist(&target).map_err(|e| e.error)?;
        Ok(())
    })();
    written
        .map_err(|e| io::Error::new(e.kind(), format!("cannot write {}: {e}", target.display())))?;
    Ok(target)
}

/// [`write_file`] of `bytes` to `path`.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> io::Result<PathBuf> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("cannot write {}: not a file name", path.display()),
            )
        })?;
    write_file(dir, &name, |f| f.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch() -> tempfile::TempDir {
        tempfile::tempdir().unwrap()
    }

    #[test]
    fn replaces_the_target_and_leaves_no_temp_file() {
        let dir = scratch();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, b"old").unwrap();
        assert_eq!(write_bytes(&path, b"new contents").unwrap(), path);
        assert_eq!(std::fs::read(&path).unwrap(), b"new contents");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_failed_write_names_the_target_keeps_the_old_file_and_no_temp_file() {
        let dir = scratch();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, b"old").unwrap();
        let e =
            write_file(dir.path(), "a.txt", |_| Err(io::Error::other("disk full"))).unwrap_err();
        let message = e.to_string();
        assert!(
            message.contains("a.txt") && message.contains("disk full"),
            "{message}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            1,
            "no temp file left"
        );
        let nowhere = dir.path().join("nowhere").join("b.txt");
        let e = write_bytes(&nowhere, b"x").unwrap_err();
        assert!(e.to_string().contains("nowhere/b.txt"), "{e}");
    }
}
