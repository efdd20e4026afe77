//! Trajectory logs of shepherding episodes. The simulator returns data and knows
//! nothing of file formats; this crate turns what the runner captured into files that
//! standard tools open:
//!
//! 1. while an episode runs, the runner captures a [`Frame`] per step ([`Frame::capture`] in a
//!    `run_episode_observed` callback, or a [`TrajectoryRecorder`]; for the Strömbom dog,
//!    [`record_strombom_episode`] does it all) into a [`Trajectory`];
//! 2. after the episodes, [`write_cell_recordings`] writes a cell's trajectories as
//!    `trajectories.mcap` ([`mcap_writer`]), `trajectories.rrd` ([`rrd_writer`]) and the
//!    first one's `top_view.json` ([`top_view_json`], for the report), each atomically
//!    ([`atomic`]);
//! 3. [`view::view`] opens a cell's `.rrd` in the Rerun viewer, or says how to install it.
//!
//! [`top_view`] draws a trajectory as an SVG picture (the README figure).

#![forbid(unsafe_code)]

pub mod atomic;
pub mod capture;
pub mod error;
pub mod json;
pub mod mcap_writer;
pub mod rrd_writer;
pub mod strombom_episode;
pub mod top_view;
pub mod top_view_json;
pub mod trajectory;
pub mod view;

#[cfg(test)]
mod test_episodes;

pub use capture::TrajectoryRecorder;
pub use error::RecordError;
pub use strombom_episode::record_strombom_episode;
pub use top_view_json::TOP_VIEW_FILE;
pub use trajectory::{ActiveOption, Frame, OptionMode, Trajectory, TrajectoryMeta, WorldInfo};

use std::path::{Path, PathBuf};

/// The MCAP recording's file name in a cell directory.
pub const MCAP_FILE: &str = "trajectories.mcap";
/// The Rerun recording's file name in a cell directory.
pub const RRD_FILE: &str = "trajectories.rrd";

/// The files [`write_cell_recordings`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordingFiles {
    pub mcap: PathBuf,
    pub rrd: PathBuf,
    /// `None` when there was no trajectory to show.
    pub top_view: Option<PathBuf>,
}

/// Writes `trajectories` (a cell's recorded scenarios, in order) as [`MCAP_FILE`] and
/// [`RRD_FILE`] in `cell_dir`, and the first one as [`TOP_VIEW_FILE`], each atomically. On
/// error, no file that failed is left under its final name (one written before a failing one
/// stays; the caller fails the cell anyway).
pub fn write_cell_recordings(
    cell_dir: &Path,
    trajectories: &[Trajectory],
) -> Result<RecordingFiles, RecordError> {
    let files = RecordingFiles {
        mcap: cell_dir.join(MCAP_FILE),
        rrd: cell_dir.join(RRD_FILE),
        top_view: trajectories.first().map(|_| cell_dir.join(TOP_VIEW_FILE)),
    };
    mcap_writer::write_mcap(&files.mcap, trajectories)?;
    rrd_writer::write_rrd(&files.rrd, trajectories)?;
    if let (Some(path), Some(first)) = (&files.top_view, trajectories.first()) {
        atomic::write_atomically(path, &top_view_json::encode_top_view(first))?;
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_episodes::{small_env, strombom_trajectories};

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "shepherd-record-cell-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_cell_gets_the_three_files_and_nothing_else() {
        let dir = scratch("ok");
        let trajectories = strombom_trajectories(small_env(120), &[1, 2]);
        let files = write_cell_recordings(&dir, &trajectories).unwrap();
        assert_eq!(files.mcap, dir.join(MCAP_FILE));
        assert_eq!(files.rrd, dir.join(RRD_FILE));
        assert_eq!(files.top_view, Some(dir.join(TOP_VIEW_FILE)));
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, [TOP_VIEW_FILE, MCAP_FILE, RRD_FILE]);
        let mcap = std::fs::read(&files.mcap).unwrap();
        assert_eq!(mcap, mcap_writer::encode_mcap(&trajectories).unwrap());
        assert!(std::fs::metadata(&files.rrd).unwrap().len() > 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_cell_fails_with_the_path_and_leaves_no_file() {
        // Tests run as root, so a read-only directory would not stop the write; a regular
        // file standing where the cell directory should be does.
        let dir = scratch("unwritable");
        let cell = dir.join("cell");
        std::fs::write(&cell, b"not a directory").unwrap();
        let trajectories = strombom_trajectories(small_env(20), &[1]);
        let e = write_cell_recordings(&cell, &trajectories).unwrap_err();
        let message = e.to_string();
        assert!(
            message.contains(&*cell.join(MCAP_FILE).to_string_lossy()),
            "{message}"
        );
        assert!(matches!(e, RecordError::Write { .. }));
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(names.len(), 1, "only the stand-in file");
        assert_eq!(std::fs::read(&cell).unwrap(), b"not a directory");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
