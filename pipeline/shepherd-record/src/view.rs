//! Opening a recording in the Rerun viewer (`shepherd view <cell dir or file>`): the viewer is
//! spawned on the cell's `.rrd` when `rerun` is on the PATH; otherwise the caller is given the
//! exact command that installs the viewer matching the SDK this crate writes with.

use crate::{MCAP_FILE, RRD_FILE};
use std::path::{Path, PathBuf};
use std::process::{Child, Command};

/// The Rerun version the recordings are written with (the SDK's own build info).
pub fn rerun_version() -> String {
    re_sdk::build_info().version.to_string()
}

/// The command that installs a viewer able to open this crate's `.rrd` files.
pub fn install_command() -> String {
    format!("pip install rerun-sdk=={}", rerun_version())
}

#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    #[error("no Rerun recording at {}: expected a .rrd file or a cell directory holding {RRD_FILE}", path.display())]
    NoRecording { path: PathBuf },
    #[error("could not start the Rerun viewer {}: {source}", program.display())]
    Spawn {
        program: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// What [`view`] did.
#[derive(Debug)]
pub enum Viewer {
    /// The viewer is running on `rrd`.
    Started { rrd: PathBuf, child: Child },
    /// `rerun` is not on the PATH; `Display` says how to install it and open `rrd`.
    Missing { rrd: PathBuf },
}

impl std::fmt::Display for Viewer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Viewer::Started { rrd, child } => write!(
                f,
                "opened {} in the Rerun viewer (pid {})",
                rrd.display(),
                child.id()
            ),
            Viewer::Missing { rrd } => write!(
                f,
                "the Rerun viewer (`rerun`) is not on the PATH; install the matching version with\n    {}\nand open the recording with\n    rerun {}",
                install_command(),
                rrd.display()
            ),
        }
    }
}

/// The `.rrd` that `target` names: the file itself, the cell's `trajectories.rrd` for a cell
/// directory, or the `.rrd` beside a `trajectories.mcap`.
pub fn rrd_for(target: &Path) -> Result<PathBuf, ViewError> {
    let candidate = if target.is_dir() {
        target.join(RRD_FILE)
    } else if target.file_name().is_some_and(|n| n == MCAP_FILE) {
        target.with_file_name(RRD_FILE)
    } else {
        target.to_owned()
    };
    let is_rrd = candidate.extension().is_some_and(|e| e == "rrd");
    if is_rrd && candidate.is_file() {
        Ok(candidate)
    } else {
        Err(ViewError::NoRecording {
            path: target.to_owned(),
        })
    }
}

/// The first executable called `program` on `path` (a `PATH`-style list).
pub fn find_on_path(program: &str, path: Option<&std::ffi::OsStr>) -> Option<PathBuf> {
    std::env::split_paths(path?)
        .map(|dir| dir.join(program))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        p.metadata()
            .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    }
    #[cfg(not(unix))]
    {
        p.is_file()
    }
}

/// Opens the recording `target` names in the Rerun viewer, if one is on the PATH.
pub fn view(target: &Path) -> Result<Viewer, ViewError> {
    view_with_path(target, std::env::var_os("PATH").as_deref())
}

/// [`view`] with an explicit search path (for tests and callers with their own PATH).
pub fn view_with_path(
    target: &Path,
    search_path: Option<&std::ffi::OsStr>,
) -> Result<Viewer, ViewError> {
    let rrd = rrd_for(target)?;
    let Some(program) = find_on_path("rerun", search_path) else {
        return Ok(Viewer::Missing { rrd });
    };
    let child = Command::new(&program)
        .arg(&rrd)
        .spawn()
        .map_err(|source| ViewError::Spawn { program, source })?;
    Ok(Viewer::Started { rrd, child })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "shepherd-record-view-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn the_install_command_pins_the_sdk_version() {
        assert_eq!(rerun_version(), "0.36.3");
        assert_eq!(install_command(), "pip install rerun-sdk==0.36.3");
    }

    #[test]
    fn without_rerun_on_the_path_the_install_command_is_given() {
        let dir = scratch("missing");
        std::fs::write(dir.join(RRD_FILE), b"rrd").unwrap();
        let empty = scratch("empty-path");
        let viewer = view_with_path(&dir, Some(empty.as_os_str())).unwrap();
        assert!(matches!(&viewer, Viewer::Missing { rrd } if *rrd == dir.join(RRD_FILE)));
        let text = viewer.to_string();
        assert!(text.contains("pip install rerun-sdk==0.36.3"), "{text}");
        // The .mcap of a cell leads to its .rrd.
        let via_mcap = view_with_path(&dir.join(MCAP_FILE), Some(empty.as_os_str())).unwrap();
        assert!(matches!(via_mcap, Viewer::Missing { rrd } if rrd == dir.join(RRD_FILE)));
        std::fs::remove_dir_all(&dir).unwrap();
        std::fs::remove_dir_all(&empty).unwrap();
    }

    #[test]
    fn a_rerun_on_the_path_is_started_on_the_recording() {
        let dir = scratch("spawn");
        let rrd = dir.join("x.rrd");
        std::fs::write(&rrd, b"rrd").unwrap();
        let bin = dir.join("bin");
        std::fs::create_dir(&bin).unwrap();
        // A stand-in viewer that records its argument.
        let seen = dir.join("seen");
        let script = format!("#!/bin/sh\necho \"$1\" > '{}'\n", seen.display());
        let program = bin.join("rerun");
        std::fs::write(&program, script).unwrap();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&program, std::fs::Permissions::from_mode(0o755)).unwrap();
        }
        let Viewer::Started { mut child, .. } =
            view_with_path(&rrd, Some(bin.as_os_str())).unwrap()
        else {
            panic!("rerun is on the path");
        };
        assert!(child.wait().unwrap().success());
        let arg = std::fs::read_to_string(&seen).unwrap();
        assert_eq!(arg.trim(), rrd.display().to_string());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_path_without_a_recording_is_an_error() {
        let dir = scratch("none");
        let e = rrd_for(&dir).unwrap_err();
        assert!(e.to_string().contains(RRD_FILE), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
