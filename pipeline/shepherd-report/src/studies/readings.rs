//! docs/model.md §1's evidence for the reading of Table 1, regenerated from this experiment's own
//! cells when they hold more than one `sheep.preset` (experiments/readings.toml): per
//! reading (and per `sheep.respond`), Algorithm 1's start, the Strömbom dog in both envs,
//! raw Eq. 3 push training, the default push evaluation, the learned mode selector, and how
//! often a main-env scenario starts as more than one cluster.

use std::collections::BTreeSet;

use super::paper::Role;
use super::{Builder, Inputs, Study};
use crate::error::ReportError;
use crate::group::Who;
use crate::input::ExperimentInput;
use crate::runs::{setting, EvalRun, PushTrainRun, Runs, Settings};
use crate::table::{Table, Value};
use crate::training::percent;

/// (preset, respond) of a cell: `(not stated)` without a preset, `always` without a
/// respond rule (Eq. 2 as written, docs/model.md §1's default).
type Reading = (String, String);

fn reading_of(settings: &Settings) -> Reading {
    (
        settings
            .sheep_preset
            .clone()
            .unwrap_or_else(|| "(not stated)".to_string()),
        settings
            .sheep_respond
            .clone()
            .unwrap_or_else(|| "always".to_string()),
    )
}

/// docs/model.md §1's order: A, B, C, then any other.
pub fn rank(preset: &str) -> u8 {
    match preset {
        "paper-45-5" => 0,
        "paper" => 1,
        "paper-044-5-5" => 2,
        _ => 3,
    }
}

/// A push cell on Eq. 3's raw state: `basis.kind = raw-eq3` (axis or configuration), or,
/// for a push-eval cell that states no basis (its basis is its upstream policy's), a stage
/// whose name says `raw-eq3`.
pub fn is_raw_eq3(settings: &Settings) -> bool {
    match settings.basis_kind.as_deref() {
        Some(kind) => kind == "raw-eq3",
        None => settings.stage.contains("raw-eq3"),
    }
}

fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        f64::NAN
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

/// Pooled over runs: success (%) and mean steps of the solved scenarios.
fn pooled(runs: &[&EvalRun]) -> (f64, f64) {
    let success: Vec<bool> = runs.iter().flat_map(|r| r.success.clone()).collect();
    let solved: Vec<f64> = runs
        .iter()
        .flat_map(|r| {
            r.length
                .iter()
                .zip(&r.success)
                .filter(|(_, s)| **s)
                .map(|(l, _)| *l)
        })
        .collect();
    (mean(&percent(&success)), mean(&solved))
}

/// docs/model.md §1's readings of Table 1 side by side.
pub struct Readings;

impl Study for Readings {
    const NAME: &'static str = "readings";
    type Findings<'a> = &'a Inputs<'a>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        Ok(inputs)
    }

    fn write(b: &mut Builder<'_>, inputs: &Self::Findings<'_>) -> Result<(), ReportError> {
        write(b, inputs.experiment, inputs.runs);
        Ok(())
    }
}

fn write(b: &mut Builder<'_>, input: &ExperimentInput, runs: &Runs) {
    let presets: BTreeSet<String> = input
        .cells
        .iter()
        .filter_map(|c| setting(c, "sheep.preset"))
        .collect();
    if presets.len() < 2 {
        return;
    }
    b.heading(2, "Table 1 readings, from this experiment's cells");
    let mut readings: Vec<Reading> = input
        .cells
        .iter()
        .map(|c| reading_of(&Settings::of(c)))
        .filter(|(preset, _)| presets.contains(preset))
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    readings.sort_by(|a, b| (rank(&a.0), &a.0, &a.1).cmp(&(rank(&b.0), &b.0, &b.1)));

    let mut t = Table::new(
        "readings",
        "docs/model.md §1's evidence table, per reading of Table 1 (and per sheep.respond)",
        &[
            "sheep.preset",
            "sheep.respond",
            "D⁰_aβ = R_πβ + d₀",
            "Strömbom, main: success (%)",
            "Strömbom, main: steps (solved)",
            "Strömbom, simplified: success (%)",
            "Strömbom, simplified: steps (solved)",
            "raw Eq. 3 push training success, curriculum (%)",
            "raw Eq. 3 push training success, non-curriculum (%)",
            "default push evaluation success, curriculum (%)",
            "default push evaluation success, non-curriculum (%)",
            "mode selector, main env success, curriculum (%)",
            "mode selector, main env success, non-curriculum (%)",
            "main-env scenarios starting as > 1 cluster (%)",
        ],
    )
    .with_note(
        "D⁰_aβ from the push-train cells' `sheep.r_dog` + `curriculum.d0`. Strömbom: pooled \
         over its scenarios. Raw Eq. 3 push training (cells whose basis.kind is raw-eq3): \
         success over all training episodes, mean over runs. Default push evaluation: the \
         push-eval cells not on the raw state, mean over runs. Mode selector: sampled \
         modes, no drive offset, mean over runs. Clusters: the Strömbom main-env cells' \
         `initial_clusters` (connected components of distance < R_Λ at the start). A dash: \
         not in this experiment, or not recorded.",
    );
    let mut clusters_recorded = false;
    for reading in &readings {
        let of = |s: &Settings| &reading_of(s) == reading;
        let push_train: Vec<&PushTrainRun> =
            runs.push_train.iter().filter(|r| of(&r.settings)).collect();
        let d0: Vec<f64> = push_train
            .iter()
            .filter(|r| r.group.who == Who::Curriculum)
            .filter_map(|r| r.d0_start)
            .collect();
        let strombom = |env: &str| -> Vec<&EvalRun> {
            runs.strombom_eval
                .iter()
                .filter(|r| of(&r.settings) && r.env.as_deref() == Some(env))
                .collect()
        };
        let (main_success, main_steps) = pooled(&strombom("main"));
        let (simple_success, simple_steps) = pooled(&strombom("simplified"));
        let raw_training = |who: Who| {
            mean(
                &push_train
                    .iter()
                    .filter(|r| r.group.who == who && is_raw_eq3(&r.settings))
                    .map(|r| mean(&percent(&r.success)))
                    .collect::<Vec<_>>(),
            )
        };
        let push_eval = |who: Who| {
            mean(
                &runs
                    .push_eval
                    .iter()
                    .filter(|r| of(&r.settings) && r.group.who == who && !is_raw_eq3(&r.settings))
                    .map(EvalRun::success_rate)
                    .collect::<Vec<_>>(),
            )
        };
        let mode = |who: Who| {
            mean(
                &runs
                    .mode_eval
                    .iter()
                    .filter(|r| {
                        of(&r.settings)
                            && r.group.who == who
                            && r.env.as_deref() == Some("main")
                            && Role::of(&r.group) == Some(Role::Faithful)
                    })
                    .map(EvalRun::success_rate)
                    .collect::<Vec<_>>(),
            )
        };
        let starts: Vec<f64> = strombom("main")
            .iter()
            .filter_map(|r| r.initial_clusters.as_ref())
            .flatten()
            .map(|c| if *c > 1.0 { 100.0 } else { 0.0 })
            .collect();
        clusters_recorded |= !starts.is_empty();
        t.push(vec![
            Value::text(reading.0.clone()),
            Value::text(reading.1.clone()),
            Value::Num(mean(&d0)),
            Value::Num(main_success),
            Value::Num(main_steps),
            Value::Num(simple_success),
            Value::Num(simple_steps),
            Value::Num(raw_training(Who::Curriculum)),
            Value::Num(raw_training(Who::NonCurriculum)),
            Value::Num(push_eval(Who::Curriculum)),
            Value::Num(push_eval(Who::NonCurriculum)),
            Value::Num(mode(Who::Curriculum)),
            Value::Num(mode(Who::NonCurriculum)),
            Value::Num(mean(&starts)),
        ]);
    }
    b.table(t);
    if !clusters_recorded {
        b.paragraph(
            "The clusters of the main-env starts are not recorded: no Strömbom main-env \
             table has `initial_clusters`.",
        );
    }
}
