//! Trajectory logs of shepherding episodes. The simulator returns data and knows
//! nothing of file formats; this crate turns what the runner captured into files that
//! standard tools open:
//!
//! 1. while an episode runs, the runner captures a [`Frame`] per step ([`Frame::capture`] in a
//!    `run_episode_observed` callback, or a [`TrajectoryRecorder`]; for the Strömbom dog,
//!    [`record_strombom_episode`] does it all) into a [`Trajectory`];
//! 2. after the episodes, [`encode_cell_recordings`] encodes a cell's trajectories as
//!    `trajectories.mcap` ([`mcap_writer`]) and the first one's `top_view.json`
//!    ([`top_view_json`], for the report); the runner writes the bytes into the cell like
//!    every other output;
//! 3. [`view::view`] opens a cell's recording in the Rerun viewer, or says how to install
//!    it: the `.rrd` ([`rrd_writer`]) is made from the MCAP file when it is asked for
//!    ([`mcap_reader`]), not by the cell (it cost as much as the MCAP and the Rerun SDK
//!    stamps random ids and the time into it, so cells stay byte-deterministic).
//!
//! [`top_view`] draws a trajectory as an SVG picture (the README figure).

#![forbid(unsafe_code)]

pub mod capture;
pub mod error;
pub mod json;
pub mod log;
pub mod mcap_reader;
pub mod mcap_writer;
pub mod rrd_writer;
pub mod scene;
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

/// The MCAP recording's file name in a cell directory.
pub const MCAP_FILE: &str = "trajectories.mcap";
/// The Rerun recording's file name: written by `shepherd view` from a cell's MCAP file (cells
/// of earlier versions hold one themselves).
pub const RRD_FILE: &str = "trajectories.rrd";

/// A cell's recordings as (file name, bytes): [`MCAP_FILE`] of every trajectory (a cell's
/// recorded scenarios, in order) and the first one as [`TOP_VIEW_FILE`] (none without
/// trajectories).
pub fn encode_cell_recordings(
    trajectories: &[Trajectory],
) -> Result<Vec<(&'static str, Vec<u8>)>, RecordError> {
    let mut files = vec![(MCAP_FILE, mcap_writer::encode_mcap(trajectories)?)];
    if let Some(first) = trajectories.first() {
        files.push((TOP_VIEW_FILE, top_view_json::encode_top_view(first)));
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_episodes::{small_env, strombom_trajectories};

    #[test]
    fn a_cell_gets_the_two_files_and_nothing_else() {
        let trajectories = strombom_trajectories(small_env(120), &[1, 2]);
        let files = encode_cell_recordings(&trajectories).unwrap();
        let names: Vec<&str> = files.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, [MCAP_FILE, TOP_VIEW_FILE]);
        assert_eq!(files[0].1, mcap_writer::encode_mcap(&trajectories).unwrap());
        assert_eq!(files[1].1, top_view_json::encode_top_view(&trajectories[0]));
        assert_eq!(encode_cell_recordings(&[]).unwrap().len(), 1);
    }
}
