//! Opening a recording in the Rerun viewer (`shepherd view <cell dir or file>`): the cell's
//! `trajectories.mcap` is turned into a `.rrd` ([`rrd_for`]: decoded by
//! [`crate::mcap_reader`], encoded by [`crate::rrd_writer`], kept under the temporary
//! directory's `shepherd-view/` by the MCAP file's contents), and the viewer is spawned on it
//! when `rerun` is on the PATH; otherwise the caller is given the exact command that installs
//! the viewer matching the SDK this crate writes with. A cell written by an earlier version
//! holds its own `trajectories.rrd`, which is opened as it is.

use crate::{mcap_reader, rrd_writer, RecordError, MCAP_FILE, RRD_FILE};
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
    #[error("no recording at {}: expected a .mcap or .rrd file or a cell directory holding {MCAP_FILE}", path.display())]
    NoRecording { path: PathBuf },
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Convert {
        path: PathBuf,
        #[source]
        source: RecordError,
    },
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

/// The `.rrd` that `target` names: the file itself; for a cell directory its own
/// `trajectories.rrd` if it holds one (an earlier version's cell), else the `.rrd` made from
/// its `trajectories.mcap`; for a `.mcap` file the `.rrd` made from it ([`rrd_of_mcap`]).
pub fn rrd_for(target: &Path) -> Result<PathBuf, ViewError> {
    let missing = || ViewError::NoRecording {
        path: target.to_owned(),
    };
    let has_ext = |p: &Path, ext: &str| p.extension().is_some_and(|e| e == ext);
    if target.is_dir() {
        let own = target.join(RRD_FILE);
        if own.is_file() {
            return Ok(own);
        }
        let mcap = target.join(MCAP_FILE);
        return if mcap.is_file() {
            rrd_of_mcap(&mcap)
        } else {
            Err(missing())
        };
    }
    match (
        target.is_file(),
        has_ext(target, "rrd"),
        has_ext(target, "mcap"),
    ) {
        (true, true, _) => Ok(target.to_owned()),
        (true, _, true) => rrd_of_mcap(target),
        _ => Err(missing()),
    }
}

/// FNV-1a 64 of `bytes`: names a converted recording after its source's contents.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The `.rrd` of the MCAP recording at `mcap`, written once per contents to
/// `<temp dir>/shepherd-view/<digest>.rrd` (through a temporary file and a rename, so a
/// half-written one is never opened).
pub fn rrd_of_mcap(mcap: &Path) -> Result<PathBuf, ViewError> {
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| ViewError::Io { path, source }
    };
    let bytes = std::fs::read(mcap).map_err(io(mcap))?;
    let dir = std::env::temp_dir().join("shepherd-view");
    let out = dir.join(format!("{:016x}.rrd", fnv1a(&bytes)));
    if out.is_file() {
        return Ok(out);
    }
    let convert = |source| ViewError::Convert {
        path: mcap.to_owned(),
        source,
    };
    let trajectories = mcap_reader::decode_mcap(&bytes).map_err(convert)?;
    let rrd = rrd_writer::encode_rrd(&trajectories).map_err(convert)?;
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let partial = dir.join(format!(".{}.{}", std::process::id(), fnv1a(&bytes)));
    std::fs::write(&partial, rrd).map_err(io(&partial))?;
    std::fs::rename(&partial, &out).map_err(io(&out))?;
    Ok(out)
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
        assert!(e.to_string().contains(MCAP_FILE), "{e}");
        std::fs::write(dir.join("notes.txt"), b"x").unwrap();
        assert!(rrd_for(&dir.join("notes.txt")).is_err());
        std::fs::write(dir.join(MCAP_FILE), b"not an mcap file").unwrap();
        let e = rrd_for(&dir).unwrap_err();
        assert!(matches!(e, ViewError::Convert { .. }), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_cell_s_mcap_becomes_an_rrd_of_its_scenarios_once() {
        use crate::test_episodes::{small_env, strombom_trajectories};
        let dir = scratch("convert");
        let trajectories = strombom_trajectories(small_env(80), &[7, 8]);
        std::fs::write(
            dir.join(MCAP_FILE),
            crate::mcap_writer::encode_mcap(&trajectories).unwrap(),
        )
        .unwrap();
        let rrd = rrd_for(&dir).unwrap();
        assert!(rrd.starts_with(std::env::temp_dir().join("shepherd-view")));
        assert_eq!(
            rrd_for(&dir.join(MCAP_FILE)).unwrap(),
            rrd,
            "the same file, once"
        );
        // One recording per scenario, as the SDK's decoder reads it.
        let bytes = std::fs::read(&rrd).unwrap();
        let mut stores = std::collections::BTreeSet::new();
        for msg in re_log_encoding::DecoderApp::decode_lazy(&bytes[..]) {
            if let re_sdk::log::LogMsg::ArrowMsg(store, _) = msg.expect("a valid .rrd stream") {
                stores.insert(format!("{store:?}"));
            }
        }
        assert_eq!(stores.len(), trajectories.len(), "{stores:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
