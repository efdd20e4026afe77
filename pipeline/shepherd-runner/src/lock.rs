//! One runner per experiment directory. An unsharded `run` holds `.lock` exclusively; a
//! shard (`--shard K/N`) holds `.lock` shared and `.lock.shard-K-of-N` exclusively, so
//! distinct shards may share a directory while a second copy of any runner is refused.
//! The locks are `flock`s: the kernel releases them when a runner dies, even by kill -9.

use crate::error::RunnerError;
use crate::shard::Shard;
use std::fs::{File, OpenOptions, TryLockError};
use std::path::Path;

/// Held locks; dropping releases them.
pub struct RunLock {
    _files: Vec<File>,
}

/// How a command uses the directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Computing cells (optionally one shard of them).
    Run(Option<Shard>),
    /// Reading only (`verify`).
    Read,
}

/// Takes the locks for `access` in the experiment directory `dir` (which must exist).
pub fn acquire(dir: &Path, access: Access) -> Result<RunLock, RunnerError> {
    let main = dir.join(".lock");
    let open = |path: &Path| {
        OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(path)
            .map_err(|e| RunnerError::io("create the lock file", path, e))
    };
    let refuse = |path: &Path, e: TryLockError| match e {
        TryLockError::WouldBlock => RunnerError::BadInput(format!(
            "another shepherd runner is using {} (lock {} is held); wait for it to finish \
             or stop it, then run again",
            dir.display(),
            path.display()
        )),
        TryLockError::Error(e) => RunnerError::io("lock", path, e),
    };
    let file = open(&main)?;
    let mut files = Vec::new();
    match access {
        Access::Run(None) => file.try_lock().map_err(|e| refuse(&main, e))?,
        Access::Run(Some(_)) | Access::Read => {
            file.try_lock_shared().map_err(|e| refuse(&main, e))?
        }
    }
    files.push(file);
    if let Access::Run(Some(shard)) = access {
        let path = dir.join(format!(".lock.shard-{}-of-{}", shard.index, shard.count));
        let file = open(&path)?;
        file.try_lock().map_err(|e| refuse(&path, e))?;
        files.push(file);
    }
    Ok(RunLock { _files: files })
}
