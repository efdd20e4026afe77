//! What the runner's `report` stage hands this crate: a plain in-memory description of an
//! experiment's cells and their tables (the runner reads the Parquet files; this crate
//! never touches the artifact store).

use std::collections::BTreeMap;

use polars::prelude::DataFrame;

/// One cell of the experiment grid: one run of one stage.
#[derive(Debug, Clone, Default)]
pub struct CellInput {
    /// The stage's name in the experiment file (e.g. `push-train`).
    pub stage: String,
    /// The stage kind, which fixes the table contract (see [`crate::contract`]):
    /// `push-train`, `push-eval`, `mode-train`, `mode-eval`, `selector-eval` or
    /// `strombom-eval`; any other kind is listed as not analysed.
    pub kind: String,
    /// Readable id, e.g. `push/curriculum/seed-03`.
    pub cell_id: String,
    /// Grid axis values, e.g. `condition = curriculum`, `seed = 3`, `policy = strombom`,
    /// and parameter axes such as `actions = sample`, `options.drive_offset = 0.2`,
    /// `selector = drive-only`, `sheep.preset = paper-45-5`, `env.preset = main` (see
    /// [`crate::group`] for how they make groups).
    pub axes: BTreeMap<String, String>,
    /// Whether the runner found the cell complete (manifest present, checksums verified).
    /// Incomplete cells are listed as missing and never enter a statistic.
    pub complete: bool,
    /// The cell's tables by name (`episodes`, `evaluation`, `decisions`).
    pub tables: BTreeMap<String, DataFrame>,
    /// Wall time of the cell, from its manifest.
    pub wall_seconds: Option<f64>,
    /// The upstream cell this one was made from (`each = true` input), e.g. the training
    /// cell of an evaluation: `mode-train-n50/curriculum/seed-00`.
    pub each_input: Option<String>,
    pub config_hash: String,
    /// Resolved configuration worth showing a reader (preset, features, step sizes,
    /// retargeting rule, ...), key → value.
    pub config_summary: BTreeMap<String, String>,
}

/// The whole experiment as the report sees it.
#[derive(Debug, Clone, Default)]
pub struct ExperimentInput {
    pub name: String,
    /// The experiment file's `description`, the report's first sentence.
    pub description: String,
    pub git_revision: String,
    /// A description of the machine (cores, CPU model), shown in the report.
    pub machine: String,
    /// The sum of the cells' wall times (from their manifests), if measured: the compute
    /// they took, each cell on one core.
    pub total_wall_seconds: Option<f64>,
    /// Elapsed wall time of the run that made the cells: from the first cell's start to the
    /// last cell's end (from their manifests), if measured.
    pub elapsed_wall_seconds: Option<f64>,
    pub cells: Vec<CellInput>,
    /// One evaluation trajectory to draw from above (optional).
    pub trajectory: Option<TrajectoryInput>,
    /// Recorded episodes by cell id, of the cells [`crate::recordings_wanted`] names (the
    /// runner reads their recordings); the report's episode players are drawn from them.
    pub recordings: BTreeMap<String, Vec<RecordedEpisode>>,
}

/// One recorded evaluation episode, as the cell's recording holds it (every
/// `record_every`-th step and the last).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordedEpisode {
    /// The scenario's index in the cell's evaluation set.
    pub scenario_index: u32,
    /// `main` or `simplified`.
    pub env: String,
    /// L: the field is `[0, L]²`.
    pub field_size: f64,
    pub goal: (f64, f64),
    pub goal_radius: f64,
    pub frames: Vec<RecordedFrame>,
}

/// The state after `step` low-level steps.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordedFrame {
    pub step: u32,
    pub sheep: Vec<(f32, f32)>,
    /// Cluster label per sheep.
    pub clusters: Vec<u32>,
    pub dog: (f32, f32),
    /// The option running: collect (true) or drive, and its P_a → P_b.
    pub option: Option<RecordedOption>,
}

/// A running option.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RecordedOption {
    pub collect: bool,
    pub p_a: (f32, f32),
    pub p_b: (f32, f32),
}

/// Positions of one evaluation episode, for the top-view figure.
#[derive(Debug, Clone, Default)]
pub struct TrajectoryInput {
    /// Caption, e.g. `mode/curriculum/seed-00, main env, scenario 7`.
    pub title: String,
    /// Side L of the square drawn, `[origin, origin + L]²` (the field `[0, L]²`).
    pub field_size: f64,
    /// The drawn square's lower corner (0 for a field; below 0 for Strömbom et al.
    /// (2014)'s unenclosed plane, where agents may pass the target at the origin).
    pub origin: f64,
    /// Goal centre `P_G` and radius `R_G`.
    pub goal: (f64, f64),
    pub goal_radius: f64,
    /// Low-level steps the episode took (the positions below may be a subsample of them).
    pub steps: u32,
    /// The dog's position at each drawn frame, from the start to the end.
    pub dog: Vec<(f64, f64)>,
    /// `sheep[i][t]`: sheep i's position at drawn frame t.
    pub sheep: Vec<Vec<(f64, f64)>>,
}

/// Tunable choices of the report; [`Default`] is what `render_report` uses.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// Trailing moving-average window of the training curves, in episodes; `None` picks
    /// `clamp(episodes / 50, 1, 100)`. The window used is stated in every caption.
    pub smoothing_window: Option<usize>,
    /// Bootstrap resamples per interval.
    pub bootstrap_resamples: usize,
    /// Seed of every bootstrap stream (mixed with the quantity's label).
    pub bootstrap_seed: u64,
    /// Number of equal intervals of scenario time in Fig 4 (the paper uses five).
    pub mode_intervals: usize,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            smoothing_window: None,
            bootstrap_resamples: 10_000,
            bootstrap_seed: 0x5EED_2022,
            mode_intervals: 5,
        }
    }
}
