//! `expand`: every cell of a plan (id, axis values, config hash) and the counts per
//! stage, without running anything; `--configs` prints each cell's resolved config.

use crate::plan::Plan;
use crate::spec::InputRule;
use std::fmt::Write;

/// The text `expand` prints.
pub fn render(plan: &Plan, configs: bool) -> String {
    let mut out = String::new();
    let w = &mut out;
    let _ = writeln!(w, "experiment {}", plan.experiment);
    if !plan.description.is_empty() {
        let _ = writeln!(w, "  {}", plan.description.trim());
    }
    for set in &plan.eval_sets {
        let _ = writeln!(
            w,
            "eval set {}: {} scenarios, seed {}",
            set.name, set.scenarios, set.seed
        );
    }
    for stage in &plan.stages {
        let _ = writeln!(
            w,
            "\nstage {} (kind {}): {} cells",
            stage.name,
            stage.kind.name(),
            stage.cells.len()
        );
        if !stage.depends_on.is_empty() {
            let _ = writeln!(w, "  needs: {}", stage.depends_on.join(", "));
        }
        for rule in &stage.inputs {
            let _ = writeln!(w, "  input {}", describe(rule));
        }
        let width = stage.cells.iter().map(|c| c.id.len()).max().unwrap_or(0);
        for cell in &stage.cells {
            let axes: Vec<String> = cell.axes.iter().map(|(a, v)| format!("{a}={v}")).collect();
            let _ = writeln!(
                w,
                "  {:width$}  {}  {}",
                cell.id,
                &cell.config_hash[..12],
                axes.join(" ")
            );
            if configs {
                for line in cell.config_text.lines() {
                    let _ = writeln!(w, "      {line}");
                }
            }
        }
    }
    let _ = writeln!(w, "\ncells per stage:");
    let width = plan.stages.iter().map(|s| s.name.len()).max().unwrap_or(0);
    for stage in &plan.stages {
        let _ = writeln!(w, "  {:width$}  {:>5}", stage.name, stage.cells.len());
    }
    let _ = writeln!(w, "  {:width$}  {:>5}", "total", plan.cells().count());
    out
}

/// An input rule in words.
fn describe(rule: &InputRule) -> String {
    let mut s = format!("{} ← ", rule.name);
    if rule.each {
        s.push_str("each cell of ");
    } else if let Some(top) = rule.top {
        let _ = write!(s, "top {top} of ");
    } else {
        s.push_str("all cells of ");
    }
    s.push_str(&rule.from);
    if let Some(c) = rule.condition {
        let _ = write!(s, " [condition = {}]", c.as_str());
    }
    if let Some(by) = &rule.rank_by {
        let order = match rule.order {
            crate::spec::RankOrder::Highest => "highest",
            crate::spec::RankOrder::Lowest => "lowest",
        };
        let _ = write!(s, " ranked by mean {by} ({order} first)");
        if let Some(then) = &rule.then_by {
            let _ = write!(s, ", ties by mean {then} (lowest first)");
        }
    }
    s
}
