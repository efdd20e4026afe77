//! The one way the runner writes a file: into a temporary file beside the target
//! (tempfile's named temp file in the same directory, so the rename stays on one file
//! system), synced, then persisted over the target by a rename. A reader sees the old file
//! or the whole new one, never a half-written file under the final name; on failure the
//! temporary file is removed and the error names the target. Every file is synced before
//! its rename: a cell's manifest, written last, then only names files that are on disk.

use anyhow::Context;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `dir/name` through `write`, atomically; returns the target's path.
pub fn write_file(
    dir: &Path,
    name: &str,
    write: impl FnOnce(&mut File) -> anyhow::Result<()>,
) -> anyhow::Result<PathBuf> {
    let target = dir.join(name);
    let written = (|| -> anyhow::Result<()> {
        let mut temp = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(".tmp")
            .tempfile_in(dir)?;
        write(temp.as_file_mut())?;
        temp.as_file_mut().flush()?;
        temp.as_file().sync_all()?;
        temp.persist(&target)?;
        Ok(())
    })();
    written.with_context(|| format!("cannot write {}", target.display()))?;
    Ok(target)
}

/// [`write_file`] of `bytes`.
pub fn write_bytes(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<PathBuf> {
    write_file(dir, name, |f| Ok(f.write_all(bytes)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_target_and_leaves_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.txt"), b"old").unwrap();
        let path = write_bytes(dir.path(), "a.txt", b"new contents").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new contents");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }

    #[test]
    fn a_failed_write_names_the_target_keeps_the_old_file_and_no_temp_file() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.txt"), b"old").unwrap();
        let e = write_file(dir.path(), "a.txt", |_| anyhow::bail!("disk full")).unwrap_err();
        let message = format!("{e:#}");
        assert!(
            message.contains("a.txt") && message.contains("disk full"),
            "{message}"
        );
        assert_eq!(std::fs::read(dir.path().join("a.txt")).unwrap(), b"old");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "the temporary file is gone");
        // A directory that cannot hold the file: the error names the target.
        let missing = dir.path().join("nowhere");
        let e = write_bytes(&missing, "b.txt", b"x").unwrap_err();
        assert!(format!("{e:#}").contains("nowhere/b.txt"), "{e:#}");
    }
}
