//! The two tables every mode-selection evaluation writes (`mode-eval`, `selector-eval`):
//! `evaluation` (`scenario, scenario_seed, env, success, steps, decisions, ended_by,
//! initial_clusters`, one row per scenario and env) and `decisions` (`scenario, env,
//! index, start_step, mode, tau, held_at_start`, one row per decision). A selector cell,
//! which drives several push policies, adds `push_policy` (the policy's rank) to both.
//! Two optional groups of `decisions` columns, written only when asked for (so the tables of
//! cells that do not ask stay as they were): `refused` (under `options.held = "refuse"`)
//! and the flock's geometry at each decision, `clusters, lccm_goal, cluster_gap`
//! (`geometry = true`).

use crate::stage::CellRun;
use polars::prelude::*;
use shepherd_mode::{ModeDecisionRow, ModeEvalRow};
use shepherd_report::contract;

/// The rows of one evaluation, with the push policy's rank when there are several.
#[derive(Default)]
pub struct ModeTables {
    pub rows: Vec<ModeEvalRow>,
    pub decisions: Vec<ModeDecisionRow>,
    /// Per row and per decision: the rank of the push policy (selector cells only).
    pub row_policy: Vec<u32>,
    pub decision_policy: Vec<u32>,
    /// Write the `refused` column.
    pub refused: bool,
    /// Write the geometry columns.
    pub geometry: bool,
}

impl ModeTables {
    /// Empty tables with the optional columns `options.held` and `geometry` ask for.
    pub fn new(held: shepherd_mode::options::Held, geometry: bool) -> Self {
        ModeTables {
            refused: !held.is_run(),
            geometry,
            ..ModeTables::default()
        }
    }

    /// Adds one evaluation's rows, made with push policy `rank` if given.
    pub fn extend(
        &mut self,
        (rows, decisions): (Vec<ModeEvalRow>, Vec<ModeDecisionRow>),
        rank: Option<u32>,
    ) {
        if let Some(rank) = rank {
            self.row_policy
                .extend(std::iter::repeat_n(rank, rows.len()));
            self.decision_policy
                .extend(std::iter::repeat_n(rank, decisions.len()));
        }
        self.rows.extend(rows);
        self.decisions.extend(decisions);
    }

    /// Writes `evaluation.parquet` and `decisions.parquet`; `seeds` are the eval set's.
    pub fn write(&self, cell: &CellRun<'_>, seeds: &[u64]) -> anyhow::Result<()> {
        let (rows, decisions) = (&self.rows, &self.decisions);
        let mut evaluation = df!(
            "scenario" => rows.iter().map(|r| r.scenario).collect::<Vec<_>>(),
            "scenario_seed" => rows.iter().map(|r| seeds[r.scenario as usize]).collect::<Vec<_>>(),
            "env" => rows.iter().map(|r| r.env.as_str()).collect::<Vec<_>>(),
            "success" => rows.iter().map(|r| r.success).collect::<Vec<_>>(),
            "steps" => rows.iter().map(|r| r.steps).collect::<Vec<_>>(),
            "decisions" => rows.iter().map(|r| r.decisions).collect::<Vec<_>>(),
            "ended_by" => rows.iter().map(|r| r.ended_by).collect::<Vec<_>>(),
            "initial_clusters" => rows.iter().map(|r| r.initial_clusters).collect::<Vec<_>>(),
        )?;
        let mut log = df!(
            "scenario" => decisions.iter().map(|d| d.scenario).collect::<Vec<_>>(),
            "env" => decisions.iter().map(|d| d.env.as_str()).collect::<Vec<_>>(),
            "index" => decisions.iter().map(|d| d.index).collect::<Vec<_>>(),
            "start_step" => decisions.iter().map(|d| d.start_step).collect::<Vec<_>>(),
            "mode" => decisions.iter().map(|d| d.mode).collect::<Vec<_>>(),
            "tau" => decisions.iter().map(|d| d.tau).collect::<Vec<_>>(),
            "held_at_start" => decisions.iter().map(|d| d.held_at_start).collect::<Vec<_>>(),
        )?;
        if self.refused {
            let refused: Vec<bool> = decisions.iter().map(|d| d.refused).collect();
            log.with_column(Column::new("refused".into(), refused))?;
        }
        if self.geometry {
            let clusters: Vec<u32> = decisions.iter().map(|d| d.clusters).collect();
            let lccm_goal: Vec<f64> = decisions.iter().map(|d| d.lccm_goal).collect();
            let gap: Vec<f64> = decisions.iter().map(|d| d.cluster_gap).collect();
            log.with_column(Column::new("clusters".into(), clusters))?;
            log.with_column(Column::new("lccm_goal".into(), lccm_goal))?;
            log.with_column(Column::new("cluster_gap".into(), gap))?;
        }
        if !self.row_policy.is_empty() {
            evaluation.with_column(Column::new("push_policy".into(), &self.row_policy))?;
            log.with_column(Column::new("push_policy".into(), &self.decision_policy))?;
        }
        let (evaluation_spec, decisions_spec) = if self.row_policy.is_empty() {
            (&contract::MODE_EVALUATION, &contract::MODE_DECISIONS)
        } else {
            (
                &contract::SELECTOR_EVALUATION,
                &contract::SELECTOR_DECISIONS,
            )
        };
        cell.write_table(evaluation_spec, &mut evaluation)?;
        cell.write_table(decisions_spec, &mut log)
    }
}
