//! The report's opening: what was run, where, from which revision, the missing cells and
//! absent stages.

use std::collections::{BTreeMap, BTreeSet};

use super::{Builder, Inputs, Study};
use crate::error::ReportError;
use crate::input::ExperimentInput;
use crate::inventory::Inventory;
use crate::runs::setting;

/// The opening.
pub struct Overview;

impl Study for Overview {
    const NAME: &'static str = "overview";
    type Findings<'a> = &'a Inputs<'a>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        Ok(inputs)
    }

    fn write(b: &mut Builder<'_>, inputs: &Self::Findings<'_>) -> Result<(), ReportError> {
        write(b, inputs.experiment, inputs.inventory);
        Ok(())
    }
}

/// Seconds as `1 h 02 min 03 s` / `4 min 05 s` / `6.0 s`.
pub fn duration(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "–".to_string();
    }
    let s = seconds.round() as u64;
    match (s / 3600, (s % 3600) / 60, s % 60) {
        (0, 0, _) => format!("{seconds:.1} s"),
        (0, m, s) => format!("{m} min {s:02} s"),
        (h, m, s) => format!("{h} h {m:02} min {s:02} s"),
    }
}

/// What a Table 1 preset reads the garbled row as (docs/model.md §1).
fn reading(preset: &str) -> Option<&'static str> {
    match preset {
        "paper" => Some("reading B, R_ππ R_πβ R_Λ = 0.4 4 55, the default"),
        "paper-45-5" => Some("reading A, 0.4 45 5"),
        "paper-044-5-5" => Some("reading C, 0.44 5 5"),
        "paper-literal" => Some("reading B with weights and speeds in the header's order"),
        _ => None,
    }
}

/// The experiment's description and the reading of Table 1 its cells use: the distinct
/// `sheep.preset` values (axis or configuration), and `sheep.respond` where not `always`.
pub fn header(input: &ExperimentInput) -> String {
    let description = input.description.trim();
    let mut out = if description.is_empty() {
        "The experiment file gives no description.".to_string()
    } else if description.ends_with('.') {
        description.to_string()
    } else {
        format!("{description}.")
    };
    let distinct = |key: &str| -> BTreeSet<String> {
        input.cells.iter().filter_map(|c| setting(c, key)).collect()
    };
    let models: Vec<String> = distinct("sheep.model")
        .into_iter()
        .filter(|m| m != "eq2")
        .collect();
    let other_model = input
        .cells
        .iter()
        .filter(|c| setting(c, "sheep.model").is_some_and(|m| m != "eq2"))
        .count();
    if other_model > 0 {
        let named: Vec<String> = models.iter().map(|m| format!("`{m}`")).collect();
        out += &format!(
            " {other_model} of {} cells run over another sheep model than Eq. 2 (`sheep.model` = \
             {}: Strömbom et al. (2014)'s agents, docs/model.md §9.1); Table 1's reading below \
             applies to the others.",
            input.cells.len(),
            named.join(", ")
        );
    }
    let presets = distinct("sheep.preset");
    if presets.is_empty() {
        out += " No cell states `sheep.preset` (Table 1's reading): the simulator's default \
                applies.";
    } else {
        let mut presets: Vec<&String> = presets.iter().collect();
        presets.sort_by_key(|p| (super::readings::rank(p), p.to_string()));
        let named: Vec<String> = presets
            .iter()
            .map(|p| match reading(p) {
                Some(r) => format!("`{p}` ({r})"),
                None => format!("`{p}`"),
            })
            .collect();
        out += &format!(" Table 1 (docs/model.md §1) is read as {}.", named.join(", "));
    }
    let respond: Vec<String> = distinct("sheep.respond")
        .into_iter()
        .filter(|r| r != "always")
        .map(|r| format!("`{r}`"))
        .collect();
    if !respond.is_empty() {
        out += &format!(
            " Some cells' sheep respond as `sheep.respond` = {} instead of `always` (Eq. 2 \
             at every step).",
            respond.join(", ")
        );
    }
    out
}

/// `elapsed wall time 8 min 2 s (first cell's start to last cell's end); cell time summed
/// 16 min 19 s, 0.27 core-hours`.
pub fn timing(input: &ExperimentInput) -> String {
    let elapsed = input.elapsed_wall_seconds.map_or(
        "elapsed wall time not measured".to_string(),
        |s| {
            format!(
                "elapsed wall time {} (the first cell's start to the last cell's end)",
                duration(s)
            )
        },
    );
    match input.total_wall_seconds {
        Some(s) => format!(
            "{elapsed}; cell time summed {}, a compute cost of {:.3} core-hours (each cell \
             on one core)",
            duration(s),
            s / 3600.0
        ),
        None => format!("{elapsed}; cell time not measured"),
    }
}

fn write(b: &mut Builder<'_>, input: &ExperimentInput, inventory: &Inventory<'_>) {
    b.paragraph(header(input));
    let used: usize = inventory.usable.values().map(Vec::len).sum();
    b.paragraph(format!(
        "Experiment `{}` at git revision `{}`, run on {}; {}. Generated by {} from {used} \
         complete cell(s); {} cell(s) missing or incomplete.",
        input.name,
        input.git_revision,
        if input.machine.is_empty() {
            "an unstated machine"
        } else {
            &input.machine
        },
        timing(input),
        crate::RENDERER,
        inventory.missing.len(),
    ));
    b.paragraph(
        "Reproduction of Hussein, Petraki, Elsawah and Abbass, \"Autonomous Swarm Shepherding \
         Using Curriculum-Based Reinforcement Learning\", AAMAS 2022. Every number below is \
         computed from this experiment's tables; the paper's own figures appear only where \
         labelled as the paper's.",
    );
    b.heading(2, "Missing or incomplete cells");
    if inventory.missing.is_empty() {
        b.paragraph("None: every cell of the experiment is complete.");
    } else {
        b.paragraph("These cells are left out of every statistic, figure and table below:");
        b.bullets(
            inventory
                .missing
                .iter()
                .map(|m| {
                    format!(
                        "`{}` (stage `{}`, kind `{}`): {}",
                        m.cell_id, m.stage, m.kind, m.reason
                    )
                })
                .collect(),
        );
    }
    if !inventory.not_run.is_empty() {
        let kinds: Vec<String> = inventory.not_run.iter().map(|k| format!("`{k}`")).collect();
        b.paragraph(format!(
            "Stages not run yet (no cell of that kind in the experiment): {}.",
            kinds.join(", ")
        ));
    }
    if !inventory.other.is_empty() {
        let mut stages: BTreeMap<(&str, &str), usize> = BTreeMap::new();
        for c in &inventory.other {
            *stages
                .entry((c.kind.as_str(), c.stage.as_str()))
                .or_default() += 1;
        }
        let listed: Vec<String> = stages
            .iter()
            .map(|((kind, stage), n)| format!("kind `{kind}`, stage `{stage}` ({n} cell(s))"))
            .collect();
        b.paragraph(format!(
            "Not analysed (stage kinds this report does not know; their cells are listed \
             under provenance only): {}.",
            listed.join("; ")
        ));
    }
}
