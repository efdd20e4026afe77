//! The usable cells read into typed runs: training curves, evaluation outcomes and decision
//! logs, each tagged with its cell and group. Every contract column is read here, so a
//! table that breaks the contract fails before anything is drawn.

use std::collections::BTreeMap;

use crate::contract::{
    TableReader, TableSpec, MODE_DECISIONS, MODE_EPISODES, MODE_EVAL, MODE_EVALUATION, MODE_TRAIN,
    PUSH_EPISODES, PUSH_EVAL, PUSH_EVALUATION, PUSH_TRAIN, STROMBOM_EVAL, STROMBOM_EVALUATION,
};
use crate::error::ReportError;
use crate::group::Group;
use crate::input::CellInput;
use crate::inventory::Inventory;

/// One push training run, in episode order.
#[derive(Debug, Clone)]
pub struct PushTrainRun {
    pub cell_id: String,
    pub group: Group,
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
    /// `None` for push (one env), `simplified` or `main` for mode selection.
    pub env: Option<String>,
    pub scenario: Vec<u64>,
    pub success: Vec<bool>,
    /// Episode length (push) or task time in low-level steps (mode), per scenario.
    pub length: Vec<f64>,
    /// Mode decisions per scenario (learned mode policies only).
    pub decisions: Option<Vec<f64>>,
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
    /// `(start_step, is_collect)` in decision order.
    pub decisions: Vec<(f64, bool)>,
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
    pub strombom_eval: Vec<EvalRun>,
}

impl Runs {
    pub fn read(inventory: &Inventory<'_>) -> Result<Self, ReportError> {
        let mut runs = Runs::default();
        for cell in inventory.cells(PUSH_TRAIN) {
            runs.push_train.push(read_push_train(cell)?);
        }
        for cell in inventory.cells(PUSH_EVAL) {
            runs.push_eval.push(read_push_eval(cell)?);
        }
        for cell in inventory.cells(MODE_TRAIN) {
            runs.mode_train.push(read_mode_train(cell)?);
        }
        for cell in inventory.cells(MODE_EVAL) {
            let (evals, logs) = read_mode_eval(cell)?;
            runs.mode_eval.extend(evals);
            runs.mode_decisions.extend(logs);
        }
        for cell in inventory.cells(STROMBOM_EVAL) {
            runs.strombom_eval.push(read_strombom_eval(cell)?);
        }
        Ok(runs)
    }

    /// Envs of the mode evaluation, `simplified` before `main` before others.
    pub fn mode_envs(&self) -> Vec<String> {
        let mut envs: Vec<String> = self
            .mode_eval
            .iter()
            .filter_map(|r| r.env.clone())
            .chain(self.strombom_eval.iter().filter_map(|r| r.env.clone()))
            .collect();
        envs.sort_by_key(|e| (env_rank(e), e.clone()));
        envs.dedup();
        envs
    }
}

/// Report order of the mode-selection envs (SPEC §3, Table 3).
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

fn read_push_train(cell: &CellInput) -> Result<PushTrainRun, ReportError> {
    let t = reader(cell, &PUSH_EPISODES);
    let order = order_by(&t.numbers("episode")?);
    let d_ab = t.numbers("d_ab")?;
    let d_a_dog = t.numbers("d_a_dog")?;
    let b_ab = t.numbers("bound_d_ab")?;
    let b_a_dog = t.numbers("bound_d_a_dog")?;
    // Read (and so check) the remaining contract columns even where unused.
    t.numbers("reward")?;
    t.numbers("length")?;
    Ok(PushTrainRun {
        cell_id: cell.cell_id.clone(),
        group: Group::of_axes(&cell.axes),
        normalized_reward: pick(&t.numbers("normalized_reward")?, &order),
        success: pick(&t.flags("success")?, &order),
        complexity: order.iter().map(|i| d_ab[*i] + d_a_dog[*i]).collect(),
        bound: order.iter().map(|i| b_ab[*i] + b_a_dog[*i]).collect(),
    })
}

fn read_push_eval(cell: &CellInput) -> Result<EvalRun, ReportError> {
    let t = reader(cell, &PUSH_EVALUATION);
    let scenario = t.numbers("scenario")?;
    let order = order_by(&scenario);
    Ok(EvalRun {
        cell_id: cell.cell_id.clone(),
        group: Group::of_axes(&cell.axes),
        env: None,
        scenario: order.iter().map(|i| scenario[*i] as u64).collect(),
        success: pick(&t.flags("success")?, &order),
        length: pick(&t.numbers("length")?, &order),
        decisions: None,
    })
}

fn read_mode_train(cell: &CellInput) -> Result<ModeTrainRun, ReportError> {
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
        group: Group::of_axes(&cell.axes),
        main_reward: pick(&reward, &main),
        main_success: pick(&success, &main),
        simplified_episodes: env.iter().filter(|e| *e == "simplified").count(),
    })
}

/// `(index, start_step, is_collect)` of one logged decision.
type LoggedDecision = (f64, f64, bool);

fn read_mode_eval(cell: &CellInput) -> Result<(Vec<EvalRun>, Vec<DecisionLog>), ReportError> {
    let t = reader(cell, &MODE_EVALUATION);
    let scenario = t.numbers("scenario")?;
    let order = order_by(&scenario);
    let env = pick(&t.texts("env")?, &order);
    let success = pick(&t.flags("success")?, &order);
    let steps = pick(&t.numbers("steps")?, &order);
    let decisions = pick(&t.numbers("decisions")?, &order);
    let scenario = pick(&scenario, &order);

    let d = reader(cell, &MODE_DECISIONS);
    let d_scenario = d.numbers("scenario")?;
    let d_env = d.texts("env")?;
    let d_index = d.numbers("index")?;
    let d_start = d.numbers("start_step")?;
    let d_mode = d.texts("mode")?;
    d.numbers("tau")?;
    let mut logged: BTreeMap<(String, u64), Vec<LoggedDecision>> = BTreeMap::new();
    for i in 0..d_scenario.len() {
        let is_collect = match d_mode[i].as_str() {
            "collect" => true,
            "drive" => false,
            other => {
                return Err(ReportError::Table {
                    cell: cell.cell_id.clone(),
                    table: MODE_DECISIONS.table.to_string(),
                    problem: format!("column `mode` has `{other}`, expected collect or drive"),
                })
            }
        };
        logged
            .entry((d_env[i].clone(), d_scenario[i] as u64))
            .or_default()
            .push((d_index[i], d_start[i], is_collect));
    }

    let group = Group::of_axes(&cell.axes);
    let mut envs: Vec<String> = env.clone();
    envs.sort_by_key(|e| (env_rank(e), e.clone()));
    envs.dedup();
    let mut evals = Vec::new();
    let mut logs = Vec::new();
    for e in envs {
        let rows: Vec<usize> = (0..env.len()).filter(|i| env[*i] == e).collect();
        let episodes = rows
            .iter()
            .map(|i| {
                let mut decisions = logged
                    .remove(&(e.clone(), scenario[*i] as u64))
                    .unwrap_or_default();
                decisions.sort_by(|a, b| a.0.total_cmp(&b.0));
                EpisodeDecisions {
                    steps: steps[*i],
                    decisions: decisions.iter().map(|(_, s, c)| (*s, *c)).collect(),
                }
            })
            .collect();
        logs.push(DecisionLog {
            cell_id: cell.cell_id.clone(),
            group: group.clone(),
            env: e.clone(),
            episodes,
        });
        evals.push(EvalRun {
            cell_id: cell.cell_id.clone(),
            group: group.clone(),
            env: Some(e),
            scenario: rows.iter().map(|i| scenario[*i] as u64).collect(),
            success: pick(&success, &rows),
            length: pick(&steps, &rows),
            decisions: Some(pick(&decisions, &rows)),
        });
    }
    Ok((evals, logs))
}

fn read_strombom_eval(cell: &CellInput) -> Result<EvalRun, ReportError> {
    let t = reader(cell, &STROMBOM_EVALUATION);
    let scenario = t.numbers("scenario")?;
    let order = order_by(&scenario);
    Ok(EvalRun {
        cell_id: cell.cell_id.clone(),
        group: Group::Strombom,
        env: Some(strombom_env(cell)),
        scenario: order.iter().map(|i| scenario[*i] as u64).collect(),
        success: pick(&t.flags("success")?, &order),
        length: pick(&t.numbers("steps")?, &order),
        decisions: None,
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
