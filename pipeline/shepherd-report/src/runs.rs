//! The usable cells read into typed runs: training curves, evaluation outcomes and decision
//! logs, each tagged with its cell, its group (who and variant, see [`crate::group`]) and
//! the settings a section may select by (Table 1 reading, basis). Every contract column is
//! read here, so a table that breaks the contract fails before anything is drawn; the
//! optional columns are read when present. A `selector-eval` cell becomes one run per push
//! policy.
//!
//! Longer than most files here (about 560 lines) for one reason: each stage kind's reader is
//! a short function, and keeping them beside the run types they fill keeps the contract's
//! every column read in one place.

use std::collections::BTreeMap;

use crate::contract::{
    TableReader, TableSpec, MODE_DECISIONS, MODE_EPISODES, MODE_EVAL, MODE_EVALUATION, MODE_TRAIN,
    PUSH_EPISODES, PUSH_EVAL, PUSH_EVALUATION, PUSH_STROMBOM, PUSH_TRAIN, SELECTOR_DECISIONS,
    SELECTOR_EVAL, SELECTOR_EVALUATION, STROMBOM_EVAL, STROMBOM_EVALUATION,
};
use crate::error::ReportError;
use crate::group::{Group, Grouping};
use crate::input::{CellInput, ExperimentInput};
use crate::inventory::Inventory;

/// The settings of a cell a section selects by, each from its axis or, failing that, its
/// resolved configuration summary.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Settings {
    /// The stage's name.
    pub stage: String,
    /// Table 1's reading, `sheep.preset` (docs/model.md §1).
    pub sheep_preset: Option<String>,
    /// When sheep respond, `sheep.respond` (`always` unless stated).
    pub sheep_respond: Option<String>,
    /// The push basis, `basis.kind` (`raw-eq3` is Eq. 3's raw state).
    pub basis_kind: Option<String>,
    /// The sheep model, `sheep.model` (Eq. 2 unless stated; docs/model.md §9.1).
    pub sheep_model: Option<String>,
}

impl Settings {
    pub fn of(cell: &CellInput) -> Self {
        Settings {
            stage: cell.stage.clone(),
            sheep_preset: setting(cell, "sheep.preset"),
            sheep_respond: setting(cell, "sheep.respond"),
            basis_kind: setting(cell, "basis.kind"),
            sheep_model: setting(cell, "sheep.model"),
        }
    }
}

/// A cell's value of `key`: its axis, else its configuration summary.
pub fn setting(cell: &CellInput, key: &str) -> Option<String> {
    cell.axes
        .get(key)
        .or_else(|| cell.config_summary.get(key))
        .cloned()
}

/// One push training run, in episode order.
#[derive(Debug, Clone)]
pub struct PushTrainRun {
    pub cell_id: String,
    pub group: Group,
    pub settings: Settings,
    /// Algorithm 1's start `D⁰_aβ = R_πβ + d₀`, from `sheep.r_dog` and `curriculum.d0`
    /// of the configuration summary, when both are there.
    pub d0_start: Option<f64>,
    /// Eq. 6 per episode.
    pub normalized_reward: Vec<f64>,
    pub success: Vec<bool>,
    /// Scenario complexity `D_aβ + D_ab` of each episode's initial state.
    pub complexity: Vec<f64>,
    /// The curriculum bounds in force, `D⁰_aβ + D⁰_ab`.
    pub bound: Vec<f64>,
}

/// One mode-selection training run, main-env episodes in order.
#[derive(Debug, Clone)]
pub struct ModeTrainRun {
    pub cell_id: String,
    pub group: Group,
    pub settings: Settings,
    pub main_reward: Vec<f64>,
    pub main_success: Vec<bool>,
    /// Training episodes in the simplified env before main (the curriculum's 500).
    pub simplified_episodes: usize,
}

/// One policy's (or the Strömbom dog's) evaluation in one env.
#[derive(Debug, Clone)]
pub struct EvalRun {
    pub cell_id: String,
    pub group: Group,
    pub settings: Settings,
    /// `None` for push (one env), `simplified` or `main` for mode selection.
    pub env: Option<String>,
    pub scenario: Vec<u64>,
    pub success: Vec<bool>,
    /// Episode length (push) or task time in low-level steps (mode), per scenario.
    pub length: Vec<f64>,
    /// Mode decisions per scenario (learned mode policies and reference selectors).
    pub decisions: Option<Vec<f64>>,
    /// Which limit ended each scenario (`success`, `decisions`, `steps`), if recorded.
    pub ended_by: Option<Vec<String>>,
    /// Clusters of each scenario's start, if recorded.
    pub initial_clusters: Option<Vec<f64>>,
    /// The rank of the push policy a reference selector drove (`selector-eval` only).
    pub push_policy: Option<u32>,
}

/// How a reference selector's run id names the push policy after its cell's id:
/// `drive-only/single (push policy 2)`.
const PUSH_POLICY_SUFFIX: &str = " (push policy ";

/// The cell a run id (of an [`EvalRun`] or a [`DecisionLog`]) comes from.
pub fn cell_of(run_id: &str) -> &str {
    run_id
        .split_once(PUSH_POLICY_SUFFIX)
        .map_or(run_id, |(cell, _)| cell)
}

impl EvalRun {
    /// Share of scenarios solved, in percent.
    pub fn success_rate(&self) -> f64 {
        100.0 * self.success.iter().filter(|s| **s).count() as f64 / self.success.len() as f64
    }

    /// Mean length over every scenario (failures count at the length they ran, T_max).
    pub fn mean_length(&self) -> f64 {
        self.length.iter().sum::<f64>() / self.length.len() as f64
    }

    /// Mean length over the solved scenarios; NaN when none was solved.
    pub fn mean_length_solved(&self) -> f64 {
        let solved: Vec<f64> = self
            .length
            .iter()
            .zip(&self.success)
            .filter(|(_, s)| **s)
            .map(|(l, _)| *l)
            .collect();
        if solved.is_empty() {
            f64::NAN
        } else {
            solved.iter().sum::<f64>() / solved.len() as f64
        }
    }

    pub fn mean_decisions(&self) -> Option<f64> {
        self.decisions
            .as_ref()
            .map(|d| d.iter().sum::<f64>() / d.len() as f64)
    }
}

/// One evaluation episode's decisions, for Fig 4.
#[derive(Debug, Clone)]
pub struct EpisodeDecisions {
    /// The episode's task time in steps.
    pub steps: f64,
    pub success: bool,
    /// Which limit ended it, if recorded.
    pub ended_by: Option<String>,
    /// `(start_step, is_collect)` in decision order.
    pub decisions: Vec<(f64, bool)>,
    /// Per decision, whether its option's Eq. 4 already held when it started, if recorded.
    pub held_at_start: Option<Vec<bool>>,
    /// Per decision, whether the chooser's mode was refused (`options.held = "refuse"`),
    /// if recorded.
    pub refused: Option<Vec<bool>>,
    /// Per decision, the flock's geometry when it was taken (`geometry = true`), if
    /// recorded.
    pub geometry: Option<Vec<FlockGeometry>>,
}

/// The flock at a decision: clusters, ‖LCCM − P_G‖, the LCCM's distance to the nearest
/// other cluster's centroid (0 for one cluster).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlockGeometry {
    pub clusters: f64,
    pub lccm_goal: f64,
    pub cluster_gap: f64,
}

/// The decision log of one mode policy in one env.
#[derive(Debug, Clone)]
pub struct DecisionLog {
    pub cell_id: String,
    pub group: Group,
    pub env: String,
    pub episodes: Vec<EpisodeDecisions>,
}

/// Everything the report computes from.
#[derive(Debug, Default)]
pub struct Runs {
    pub push_train: Vec<PushTrainRun>,
    pub push_eval: Vec<EvalRun>,
    pub mode_train: Vec<ModeTrainRun>,
    pub mode_eval: Vec<EvalRun>,
    pub mode_decisions: Vec<DecisionLog>,
    /// Reference selectors, one run per (cell, push policy).
    pub selector_eval: Vec<EvalRun>,
    pub selector_decisions: Vec<DecisionLog>,
    pub strombom_eval: Vec<EvalRun>,
}

impl Runs {
    pub fn read(input: &ExperimentInput, inventory: &Inventory<'_>) -> Result<Self, ReportError> {
        let grouping = Grouping::of(&input.cells);
        let g = |cell: &CellInput| grouping.group(cell);
        let mut runs = Runs::default();
        for cell in inventory.cells(PUSH_TRAIN) {
            runs.push_train.push(read_push_train(cell, g(cell))?);
        }
        for cell in [PUSH_EVAL, PUSH_STROMBOM]
            .into_iter()
            .flat_map(|kind| inventory.cells(kind))
        {
            runs.push_eval.push(read_push_eval(cell, g(cell))?);
        }
        for cell in inventory.cells(MODE_TRAIN) {
            runs.mode_train.push(read_mode_train(cell, g(cell))?);
        }
        for cell in inventory.cells(MODE_EVAL) {
            let (evals, logs) =
                read_herding_eval(cell, g(cell), &MODE_EVALUATION, &MODE_DECISIONS)?;
            runs.mode_eval.extend(evals);
            runs.mode_decisions.extend(logs);
        }
        for cell in inventory.cells(SELECTOR_EVAL) {
            let (evals, logs) =
                read_herding_eval(cell, g(cell), &SELECTOR_EVALUATION, &SELECTOR_DECISIONS)?;
            runs.selector_eval.extend(evals);
            runs.selector_decisions.extend(logs);
        }
        for cell in inventory.cells(STROMBOM_EVAL) {
            runs.strombom_eval.push(read_strombom_eval(cell, g(cell))?);
        }
        Ok(runs)
    }

    /// Envs of the mode evaluation, `simplified` before `main` before others.
    pub fn mode_envs(&self) -> Vec<String> {
        let mut envs: Vec<String> = self
            .mode_eval
            .iter()
            .filter_map(|r| r.env.clone())
            .chain(self.selector_eval.iter().filter_map(|r| r.env.clone()))
            .chain(self.strombom_eval.iter().filter_map(|r| r.env.clone()))
            .collect();
        envs.sort_by_key(|e| (env_rank(e), e.clone()));
        envs.dedup();
        envs
    }
}

/// The decision logs grouped by (env, group): envs in report order, groups in theirs.
pub fn logs_by_env_and_group(logs: &[DecisionLog]) -> Vec<(String, Group, Vec<&DecisionLog>)> {
    let mut keys: Vec<(u8, String, Group)> = logs
        .iter()
        .map(|l| (env_rank(&l.env), l.env.clone(), l.group.clone()))
        .collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .map(|(_, env, group)| {
            let members = logs
                .iter()
                .filter(|l| l.env == env && l.group == group)
                .collect();
            (env, group, members)
        })
        .collect()
}

/// Report order of the mode-selection envs (docs/model.md §3, Table 3).
pub fn env_rank(env: &str) -> u8 {
    match env {
        "simplified" => 0,
        "main" => 1,
        _ => 2,
    }
}

/// A reader of a contract table of a usable cell (the inventory checked it is there).
fn reader<'a>(cell: &'a CellInput, spec: &TableSpec) -> TableReader<'a> {
    let (name, frame) = spec
        .find(cell)
        .expect("usable cells have every contract table");
    TableReader::new(&cell.cell_id, name, frame)
}

/// Row order by the given key column (episode or scenario), stable.
fn order_by(key: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..key.len()).collect();
    order.sort_by(|a, b| key[*a].total_cmp(&key[*b]));
    order
}

fn pick<T: Clone>(values: &[T], order: &[usize]) -> Vec<T> {
    order.iter().map(|i| values[*i].clone()).collect()
}

fn read_push_train(cell: &CellInput, group: Group) -> Result<PushTrainRun, ReportError> {
    let t = reader(cell, &PUSH_EPISODES);
    let order = order_by(&t.numbers("episode")?);
    let d_ab = t.numbers("d_ab")?;
    let d_a_dog = t.numbers("d_a_dog")?;
    let b_ab = t.numbers("bound_d_ab")?;
    let b_a_dog = t.numbers("bound_d_a_dog")?;
    // Read (and so check) the remaining contract columns even where unused.
    t.numbers("reward")?;
    t.numbers("length")?;
    let number = |key: &str| {
        cell.config_summary
            .get(key)
            .and_then(|v| v.parse::<f64>().ok())
    };
    Ok(PushTrainRun {
        cell_id: cell.cell_id.clone(),
        group,
        settings: Settings::of(cell),
        d0_start: number("sheep.r_dog")
            .zip(number("curriculum.d0"))
            .map(|(r, d)| r + d),
        normalized_reward: pick(&t.numbers("normalized_reward")?, &order),
        success: pick(&t.flags("success")?, &order),
        complexity: order.iter().map(|i| d_ab[*i] + d_a_dog[*i]).collect(),
        bound: order.iter().map(|i| b_ab[*i] + b_a_dog[*i]).collect(),
    })
}

fn read_push_eval(cell: &CellInput, group: Group) -> Result<EvalRun, ReportError> {
    let t = reader(cell, &PUSH_EVALUATION);
    let scenario = t.numbers("scenario")?;
    let order = order_by(&scenario);
    Ok(EvalRun {
        cell_id: cell.cell_id.clone(),
        group,
        settings: Settings::of(cell),
        env: None,
        scenario: order.iter().map(|i| scenario[*i] as u64).collect(),
        success: pick(&t.flags("success")?, &order),
        length: pick(&t.numbers("length")?, &order),
        decisions: None,
        ended_by: None,
        initial_clusters: None,
        push_policy: None,
    })
}

fn read_mode_train(cell: &CellInput, group: Group) -> Result<ModeTrainRun, ReportError> {
    let t = reader(cell, &MODE_EPISODES);
    let order = order_by(&t.numbers("episode")?);
    let env = pick(&t.texts("env")?, &order);
    let reward = pick(&t.numbers("reward")?, &order);
    let success = pick(&t.flags("success")?, &order);
    for column in ["decisions", "steps", "collect", "drive"] {
        t.numbers(column)?;
    }
    let main: Vec<usize> = (0..env.len()).filter(|i| env[*i] == "main").collect();
    Ok(ModeTrainRun {
        cell_id: cell.cell_id.clone(),
        group,
        settings: Settings::of(cell),
        main_reward: pick(&reward, &main),
        main_success: pick(&success, &main),
        simplified_episodes: env.iter().filter(|e| *e == "simplified").count(),
    })
}

/// One logged decision: index, start step, collect?, Eq. 4 held at its start?
/// One logged decision: index, start step, collect, and the optional columns.
struct LoggedDecision {
    index: f64,
    start: f64,
    collect: bool,
    held: Option<bool>,
    refused: Option<bool>,
    geometry: Option<FlockGeometry>,
}

/// `mode-eval` and `selector-eval`: one run (and decision log) per env, and per push
/// policy when the table has that column (selector-eval requires it).
fn read_herding_eval(
    cell: &CellInput,
    group: Group,
    eval_spec: &TableSpec,
    decision_spec: &TableSpec,
) -> Result<(Vec<EvalRun>, Vec<DecisionLog>), ReportError> {
    let by_policy = eval_spec.columns.iter().any(|(c, _)| *c == "push_policy");
    let t = reader(cell, eval_spec);
    let scenario = t.numbers("scenario")?;
    let order = order_by(&scenario);
    let env = pick(&t.texts("env")?, &order);
    let success = pick(&t.flags("success")?, &order);
    let steps = pick(&t.numbers("steps")?, &order);
    let decisions = pick(&t.numbers("decisions")?, &order);
    let ended_by = t.optional_texts("ended_by")?.map(|v| pick(&v, &order));
    let clusters = t
        .optional_numbers("initial_clusters")?
        .map(|v| pick(&v, &order));
    let policy: Vec<Option<u32>> = if by_policy {
        pick(&t.numbers("push_policy")?, &order)
            .into_iter()
            .map(|p| Some(p as u32))
            .collect()
    } else {
        vec![None; order.len()]
    };
    let scenario = pick(&scenario, &order);

    let d = reader(cell, decision_spec);
    let d_scenario = d.numbers("scenario")?;
    let d_env = d.texts("env")?;
    let d_index = d.numbers("index")?;
    let d_start = d.numbers("start_step")?;
    let d_mode = d.texts("mode")?;
    d.numbers("tau")?;
    let d_held = d.optional_flags("held_at_start")?;
    let d_refused = d.optional_flags("refused")?;
    let d_geometry = match (
        d.optional_numbers("clusters")?,
        d.optional_numbers("lccm_goal")?,
        d.optional_numbers("cluster_gap")?,
    ) {
        (Some(c), Some(g), Some(gap)) => Some((c, g, gap)),
        _ => None,
    };
    let d_policy: Vec<Option<u32>> = if by_policy {
        d.numbers("push_policy")?
            .into_iter()
            .map(|p| Some(p as u32))
            .collect()
    } else {
        vec![None; d_scenario.len()]
    };
    let mut logged: BTreeMap<(String, Option<u32>, u64), Vec<LoggedDecision>> = BTreeMap::new();
    for i in 0..d_scenario.len() {
        let is_collect = match d_mode[i].as_str() {
            "collect" => true,
            "drive" => false,
            other => {
                return Err(ReportError::Table {
                    cell: cell.cell_id.clone(),
                    table: decision_spec.table.to_string(),
                    problem: format!("column `mode` has `{other}`, expected collect or drive"),
                })
            }
        };
        logged
            .entry((d_env[i].clone(), d_policy[i], d_scenario[i] as u64))
            .or_default()
            .push(LoggedDecision {
                index: d_index[i],
                start: d_start[i],
                collect: is_collect,
                held: d_held.as_ref().map(|h| h[i]),
                refused: d_refused.as_ref().map(|r| r[i]),
                geometry: d_geometry.as_ref().map(|(c, g, gap)| FlockGeometry {
                    clusters: c[i],
                    lccm_goal: g[i],
                    cluster_gap: gap[i],
                }),
            });
    }

    let mut keys: Vec<(u8, String, Option<u32>)> = env
        .iter()
        .zip(&policy)
        .map(|(e, p)| (env_rank(e), e.clone(), *p))
        .collect();
    keys.sort();
    keys.dedup();
    let mut evals = Vec::new();
    let mut logs = Vec::new();
    for (_, e, p) in keys {
        let rows: Vec<usize> = (0..env.len())
            .filter(|i| env[*i] == e && policy[*i] == p)
            .collect();
        let episodes = rows
            .iter()
            .map(|i| {
                let mut decisions = logged
                    .remove(&(e.clone(), p, scenario[*i] as u64))
                    .unwrap_or_default();
                decisions.sort_by(|a, b| a.index.total_cmp(&b.index));
                EpisodeDecisions {
                    steps: steps[*i],
                    success: success[*i],
                    ended_by: ended_by.as_ref().map(|v| v[*i].clone()),
                    decisions: decisions.iter().map(|d| (d.start, d.collect)).collect(),
                    held_at_start: d_held
                        .as_ref()
                        .map(|_| decisions.iter().map(|d| d.held.unwrap_or(false)).collect()),
                    refused: d_refused.as_ref().map(|_| {
                        decisions
                            .iter()
                            .map(|d| d.refused.unwrap_or(false))
                            .collect()
                    }),
                    geometry: d_geometry
                        .as_ref()
                        .map(|_| decisions.iter().filter_map(|d| d.geometry).collect()),
                }
            })
            .collect();
        let cell_id = match p {
            Some(k) => format!("{}{PUSH_POLICY_SUFFIX}{k})", cell.cell_id),
            None => cell.cell_id.clone(),
        };
        logs.push(DecisionLog {
            cell_id: cell_id.clone(),
            group: group.clone(),
            env: e.clone(),
            episodes,
        });
        evals.push(EvalRun {
            cell_id,
            group: group.clone(),
            settings: Settings::of(cell),
            env: Some(e),
            scenario: rows.iter().map(|i| scenario[*i] as u64).collect(),
            success: pick(&success, &rows),
            length: pick(&steps, &rows),
            decisions: Some(pick(&decisions, &rows)),
            ended_by: ended_by.as_ref().map(|v| pick(v, &rows)),
            initial_clusters: clusters.as_ref().map(|v| pick(v, &rows)),
            push_policy: p,
        });
    }
    Ok((evals, logs))
}

fn read_strombom_eval(cell: &CellInput, group: Group) -> Result<EvalRun, ReportError> {
    let t = reader(cell, &STROMBOM_EVALUATION);
    let scenario = t.numbers("scenario")?;
    let order = order_by(&scenario);
    Ok(EvalRun {
        cell_id: cell.cell_id.clone(),
        group,
        settings: Settings::of(cell),
        env: Some(strombom_env(cell)),
        scenario: order.iter().map(|i| scenario[*i] as u64).collect(),
        success: pick(&t.flags("success")?, &order),
        length: pick(&t.numbers("steps")?, &order),
        decisions: None,
        ended_by: t.optional_texts("ended_by")?.map(|v| pick(&v, &order)),
        initial_clusters: t
            .optional_numbers("initial_clusters")?
            .map(|v| pick(&v, &order)),
        push_policy: None,
    })
}

/// The env of a Strömbom cell: its `env` axis, or the runner's parameter axis
/// `env.preset`; without either the run still shows, under a name that says so.
fn strombom_env(cell: &CellInput) -> String {
    ["env", "env.preset"]
        .iter()
        .find_map(|k| cell.axes.get(*k))
        .cloned()
        .unwrap_or_else(|| "(no env axis)".to_string())
}
