//! The experiment as the report sees it: every planned cell of every stage,
//! complete or missing by the store's own verification ([`Store::check`], plus the
//! recorded-inputs check of `verify`), with its Parquet tables, axes, wall time, config
//! hash and a flattened summary of its resolved params — the
//! [`shepherd_report::ExperimentInput`] that `shepherd report` and the `report` stage hand
//! to [`shepherd_report::write_report`].
//!
//! One translation happens here and nowhere else: a `strombom-eval` cell without an
//! `env.preset` axis gets one from its resolved params, so the report can name its
//! environment. Cells of `report` stages are left out: a report
//! is a view over the other cells, not data for one.

use crate::manifest::Manifest;
use crate::plan::{CellPlan, Plan};
use crate::store::{self, CellState, Store};
use crate::tables::read_parquet;
use anyhow::Context;
use serde::Serialize;
use shepherd_report::{CellInput, ExperimentInput};
use std::collections::{BTreeMap, HashMap};

/// The kind name of the report stage (its cells are not reported on).
pub const REPORT_KIND: &str = "report";
use shepherd_report::contract::STROMBOM_EVAL;

/// The experiment as gathered, and what the store said about each cell.
pub struct Gathered {
    /// What the report crate is given.
    pub input: ExperimentInput,
    /// Complete cells, in plan order: id and outputs digest.
    pub complete: Vec<UsedCell>,
    /// Cells the store does not hold complete, in plan order, with the runner's reason.
    pub missing: Vec<MissingCell>,
}

/// A complete cell the report read.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct UsedCell {
    /// Its id.
    pub cell: String,
    /// Its manifest's outputs digest when read.
    pub outputs_digest: String,
}

/// A cell left out, and why.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct MissingCell {
    /// Its id.
    pub cell: String,
    /// Why it is not used (the store's words, or the report's).
    pub reason: String,
}

/// Reads every cell of `plan` (but those of `report` stages) from `store`. The caller
/// holds whatever lock the store needs; a store directory that does not exist yet gives
/// an experiment whose every cell is missing.
pub fn gather(plan: &Plan, store: &Store) -> anyhow::Result<Gathered> {
    let mut cells = Vec::new();
    let mut complete = Vec::new();
    let mut missing = Vec::new();
    let mut manifests: HashMap<&str, Manifest> = HashMap::new();
    for stage in plan.stages.iter().filter(|s| s.kind.name() != REPORT_KIND) {
        for cell in &stage.cells {
            let state = match store.check(cell) {
                CellState::Complete(m) => match changed_input(&m, &manifests) {
                    Some(input) => Err(format!("its input {input} changed since it ran")),
                    None => Ok(m),
                },
                CellState::Missing => Err("not run".to_string()),
                CellState::Stale(why) => Err(format!("stale: {why}")),
                CellState::Corrupt(why) => Err(format!("corrupt: {why}")),
            };
            let mut input = cell_input(cell, stage.kind.name())?;
            match state {
                Ok(m) => {
                    read_complete(&mut input, store, cell, &m)?;
                    complete.push(UsedCell {
                        cell: cell.id.clone(),
                        outputs_digest: m.outputs_digest.clone(),
                    });
                    manifests.insert(cell.id.as_str(), *m);
                }
                Err(reason) => missing.push(MissingCell {
                    cell: cell.id.clone(),
                    reason,
                }),
            }
            cells.push(input);
        }
    }
    let total_wall_seconds =
        (!manifests.is_empty()).then(|| manifests.values().map(|m| m.timings.wall_s).sum::<f64>());
    // The first cell's start to the last cell's end: the elapsed time of the run (or runs)
    // that made the cells.
    let elapsed_wall_seconds = (!manifests.is_empty()).then(|| {
        let t = manifests.values().map(|m| &m.timings);
        let start = t
            .clone()
            .map(|t| t.started_unix_s)
            .fold(f64::INFINITY, f64::min);
        let end = t
            .map(|t| t.started_unix_s + t.wall_s)
            .fold(f64::NEG_INFINITY, f64::max);
        end - start
    });
    let trajectory = top_view(plan, store, &manifests)?;
    let mut input = ExperimentInput {
        name: plan.experiment.clone(),
        description: plan.description.clone(),
        git_revision: git_revisions(manifests.values()),
        machine: crate::machine::describe(),
        total_wall_seconds,
        elapsed_wall_seconds,
        cells,
        trajectory,
        recordings: BTreeMap::new(),
    };
    input.recordings = recordings(plan, store, &manifests, &input)?;
    Ok(Gathered {
        input,
        complete,
        missing,
    })
}

/// The first recorded input of `m` whose upstream outputs differ now (as `verify` checks).
/// Upstream cells come first in plan order, so their manifests are in `seen` if complete.
fn changed_input(m: &Manifest, seen: &HashMap<&str, Manifest>) -> Option<String> {
    m.inputs
        .iter()
        .flat_map(|i| &i.cells)
        .find(|r| {
            seen.get(r.cell.as_str())
                .is_none_or(|u| u.outputs_digest != r.outputs_digest)
        })
        .map(|r| r.cell.clone())
}

/// A cell as the report names it, before its tables are read: kind, axes, the planned
/// config hash and the summary of its planned params (what a missing cell would have run).
fn cell_input(cell: &CellPlan, kind: &str) -> anyhow::Result<CellInput> {
    let mut axes: BTreeMap<String, String> = cell.axes.iter().cloned().collect();
    if let Some(replicate) = cell.replicate {
        axes.entry("seed".into())
            .or_insert_with(|| replicate.to_string());
    }
    if kind == STROMBOM_EVAL && !axes.contains_key("env") {
        if let Some(preset) = cell
            .params()
            .get("env")
            .and_then(|e| e.get("preset"))
            .and_then(toml::Value::as_str)
        {
            axes.entry("env.preset".into())
                .or_insert_with(|| preset.to_string());
        }
    }
    Ok(CellInput {
        stage: cell.stage.clone(),
        kind: kind.to_string(),
        cell_id: cell.id.clone(),
        axes,
        complete: false,
        tables: BTreeMap::new(),
        wall_seconds: None,
        each_input: cell.each_input.clone(),
        config_hash: cell.config_hash.clone(),
        config_summary: config_summary(&cell.config_text)
            .with_context(|| format!("while reading the planned config of {}", cell.id))?,
    })
}

/// Fills a complete cell: its tables, its wall time and hash from the manifest, and the
/// summary of the `config.toml` stored with it.
fn read_complete(
    input: &mut CellInput,
    store: &Store,
    cell: &CellPlan,
    m: &Manifest,
) -> anyhow::Result<()> {
    let dir = store.cell_dir(cell);
    for name in m.files.keys() {
        if let Some(table) = name.strip_suffix(".parquet") {
            let frame = read_parquet(&dir.join(name))
                .with_context(|| format!("while reading cell {}", cell.id))?;
            input.tables.insert(table.to_string(), frame);
        }
    }
    let config = dir.join(store::CONFIG);
    let text = std::fs::read_to_string(&config)
        .with_context(|| format!("while reading {}", config.display()))?;
    input.config_summary =
        config_summary(&text).with_context(|| format!("while reading {}", config.display()))?;
    input.complete = true;
    input.wall_seconds = Some(m.timings.wall_s);
    input.config_hash = m.config_hash.clone();
    Ok(())
}

/// A resolved `config.toml` as dotted keys → values: every field of `params` (preset,
/// features and basis, step sizes, retargeting rule, …) and the size of each eval set.
pub fn config_summary(config_text: &str) -> anyhow::Result<BTreeMap<String, String>> {
    let config: toml::Table = toml::from_str(config_text)?;
    let mut summary = BTreeMap::new();
    if let Some(toml::Value::Table(params)) = config.get("params") {
        flatten("", params, &mut summary);
    }
    if let Some(toml::Value::Array(sets)) = config.get("eval_sets") {
        for set in sets {
            if let (Some(name), Some(n)) = (
                set.get("name").and_then(toml::Value::as_str),
                set.get("scenarios"),
            ) {
                summary.insert(format!("eval_sets.{name}.scenarios"), n.to_string());
            }
        }
    }
    Ok(summary)
}

fn flatten(prefix: &str, table: &toml::Table, out: &mut BTreeMap<String, String>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(inner) => flatten(&path, inner, out),
            toml::Value::String(s) => {
                out.insert(path, s.clone());
            }
            other => {
                out.insert(path, other.to_string());
            }
        }
    }
}

/// The git revision(s) the complete cells were computed at, with `(dirty)` where tracked
/// files had uncommitted changes; several are listed with their cell counts.
fn git_revisions<'a>(manifests: impl Iterator<Item = &'a Manifest>) -> String {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for m in manifests {
        let p = &m.provenance;
        let revision = match (&p.git_revision, p.git_dirty) {
            (Some(r), Some(true)) => format!("{r} (dirty)"),
            (Some(r), _) => r.clone(),
            (None, _) => "unknown (not in a git repository)".to_string(),
        };
        *counts.entry(revision).or_default() += 1;
    }
    match counts.len() {
        0 => "none (no complete cell)".to_string(),
        1 => counts.keys().next().cloned().unwrap_or_default(),
        _ => counts
            .iter()
            .map(|(r, n)| format!("{r} ({n} cells)"))
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// The sheep of a cell's recorded env: `main.n_sheep` (mode selection) or `env.n_sheep`
/// (the Strömbom dog), 0 when the params do not say.
fn recorded_sheep(cell: &CellPlan) -> i64 {
    ["main", "env"]
        .iter()
        .find_map(|env| cell.params().get(*env)?.get("n_sheep")?.as_integer())
        .unwrap_or(0)
}

/// The top view of the first recorded trajectory of the complete evaluation cell that
/// recorded one with the most sheep: among equals, `mode-eval` cells before
/// `strombom-eval` cells (mode selection before the Strömbom dog), in plan order.
fn top_view(
    plan: &Plan,
    store: &Store,
    complete: &HashMap<&str, Manifest>,
) -> anyhow::Result<Option<shepherd_report::TrajectoryInput>> {
    let recorded = ["mode-eval", "strombom-eval"].into_iter().flat_map(|kind| {
        plan.stages
            .iter()
            .filter(move |s| s.kind.name() == kind)
            .flat_map(|s| s.cells.iter())
    });
    let path = recorded
        .filter(|c| complete.contains_key(c.id.as_str()))
        .map(|c| {
            (
                recorded_sheep(c),
                store.cell_dir(c).join(shepherd_record::TOP_VIEW_FILE),
            )
        })
        .filter(|(_, path)| path.exists())
        // The first of the largest (`max_by_key` would keep the last).
        .reduce(|best, next| if next.0 > best.0 { next } else { best })
        .map(|(_, path)| path);
    let Some(path) = path else {
        return Ok(None);
    };
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path)?)
        .with_context(|| format!("while reading {}", path.display()))?;
    let pair = |p: &serde_json::Value| (p[0].as_f64().unwrap_or(0.0), p[1].as_f64().unwrap_or(0.0));
    let list = |p: &serde_json::Value| {
        p.as_array()
            .map_or(Vec::new(), |a| a.iter().map(pair).collect())
    };
    Ok(Some(shepherd_report::TrajectoryInput {
        title: v["title"].as_str().unwrap_or_default().to_owned(),
        field_size: v["field_size"].as_f64().unwrap_or(0.0),
        origin: 0.0,
        goal: pair(&v["goal"]),
        goal_radius: v["goal_radius"].as_f64().unwrap_or(0.0),
        steps: v["steps"]
            .as_array()
            .and_then(|s| s.last())
            .and_then(|s| s.as_u64())
            .unwrap_or(0) as u32,
        dog: list(&v["dog"]),
        sheep: v["sheep"]
            .as_array()
            .map_or(Vec::new(), |s| s.iter().map(list).collect()),
    }))
}

/// The recorded episodes of the cells the report plays ([`shepherd_report::recordings_wanted`]),
/// each recording checked against its manifest's SHA-256 before it is decoded.
fn recordings(
    plan: &Plan,
    store: &Store,
    complete: &HashMap<&str, Manifest>,
    input: &ExperimentInput,
) -> anyhow::Result<BTreeMap<String, Vec<shepherd_report::RecordedEpisode>>> {
    // An input the report cannot read (no complete cell, a table off its contract) gets no
    // recordings: rendering it then fails with the report's own error.
    let Ok(wanted) = shepherd_report::recordings_wanted(input) else {
        return Ok(BTreeMap::new());
    };
    let mut out = BTreeMap::new();
    for id in wanted {
        let (Some(cell), Some(m)) = (plan.cell(&id), complete.get(id.as_str())) else {
            continue;
        };
        let Some(entry) = m.files.get(shepherd_record::MCAP_FILE) else {
            continue;
        };
        let path = store.cell_dir(cell).join(shepherd_record::MCAP_FILE);
        let bytes =
            std::fs::read(&path).with_context(|| format!("while reading {}", path.display()))?;
        if crate::hash::sha256_hex(&bytes) != entry.sha256 {
            anyhow::bail!(
                "{} differs from its manifest's checksum: run `shepherd verify`",
                path.display()
            );
        }
        let trajectories = shepherd_record::mcap_reader::decode_mcap(&bytes)
            .with_context(|| format!("while reading {}", path.display()))?;
        out.insert(id, trajectories.iter().map(recorded_episode).collect());
    }
    Ok(out)
}

/// A decoded trajectory as the report takes it.
fn recorded_episode(t: &shepherd_record::Trajectory) -> shepherd_report::RecordedEpisode {
    let xy = |p: shepherd_sim::Vec2| (p.x as f32, p.y as f32);
    shepherd_report::RecordedEpisode {
        scenario_index: t.meta.scenario_index,
        env: t.world.env.clone(),
        field_size: t.world.side,
        goal: (t.world.goal.centre.x, t.world.goal.centre.y),
        goal_radius: t.world.goal.radius,
        frames: t
            .frames
            .iter()
            .map(|f| shepherd_report::RecordedFrame {
                step: f.step,
                sheep: f.sheep.iter().copied().map(xy).collect(),
                clusters: f.clusters.clone(),
                dog: xy(f.dog),
                option: f.option.and_then(|o| {
                    let collect = match o.mode {
                        shepherd_record::OptionMode::Collect => true,
                        shepherd_record::OptionMode::Drive => false,
                        shepherd_record::OptionMode::Push => return None,
                    };
                    Some(shepherd_report::RecordedOption {
                        collect,
                        p_a: xy(o.p_a),
                        p_b: xy(o.p_b),
                    })
                }),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stage::CellWork;

    fn planned(stage: &str, axes: &[(&str, &str)], params: &str) -> CellPlan {
        let params: toml::Table = toml::from_str(params).unwrap();
        let config = toml::Table::from_iter([("params".to_string(), toml::Value::Table(params))]);
        let config_text = toml::to_string(&config).unwrap();
        CellPlan {
            id: format!("{stage}/single"),
            stage: stage.into(),
            rel: "single".into(),
            seed: 1,
            condition: None,
            replicate: Some(4),
            axes: axes
                .iter()
                .map(|(a, v)| (a.to_string(), v.to_string()))
                .collect(),
            each_input: None,
            work: CellWork::default(),
            config_text,
            config_hash: "h".into(),
            tail: 0,
        }
    }

    #[test]
    fn a_cell_keeps_its_kind_and_gets_its_replicate_as_seed() {
        let cell = planned("push-ref", &[], "eval_set = \"push\"");
        let input = cell_input(&cell, shepherd_report::contract::PUSH_STROMBOM).unwrap();
        assert_eq!(input.kind, shepherd_report::contract::PUSH_STROMBOM);
        assert!(!input.axes.contains_key("policy"));
        assert_eq!(input.axes["seed"], "4");
        assert!(!input.complete);
        assert_eq!(input.config_summary["eval_set"], "push");
    }

    #[test]
    fn a_strombom_cell_is_named_by_its_preset_when_not_an_axis() {
        let fixed = planned("s", &[], "[env]\npreset = \"simplified\"");
        let input = cell_input(&fixed, STROMBOM_EVAL).unwrap();
        assert_eq!(input.kind, STROMBOM_EVAL);
        assert_eq!(input.axes["env.preset"], "simplified");
        let axis = planned("s", &[("env.preset", "main")], "[env]\npreset = \"main\"");
        assert_eq!(
            cell_input(&axis, STROMBOM_EVAL).unwrap().axes["env.preset"],
            "main"
        );
    }

    #[test]
    fn params_flatten_to_dotted_keys_with_eval_set_sizes() {
        let text = r#"
experiment = "x"
stage = "s"
[[eval_sets]]
name = "herding"
scenarios = 4
seed = "12"
[params]
eval_set = "herding"
[params.env]
preset = "main"
n_sheep = 50
[params.learn]
alpha = 0.01
"#;
        let s = config_summary(text).unwrap();
        assert_eq!(s["env.preset"], "main");
        assert_eq!(s["env.n_sheep"], "50");
        assert_eq!(s["learn.alpha"], "0.01");
        assert_eq!(s["eval_set"], "herding");
        assert_eq!(s["eval_sets.herding.scenarios"], "4");
        assert!(!s.contains_key("experiment"));
    }
}
