//! The learning-curve keys shared by `push-train` and `mode-train`: `eval_every = K`
//! (episodes; 0, the default, turns checkpoints off) and `curve_eval_set`, the declared eval
//! set the frozen policy is scored on every K episodes. Both keys are left out of the
//! resolved config while off, so a stage without a curve keeps its config hash.

use crate::stage::{CellRun, PlanContext};
use shepherd_learn::Checkpoints;
use shepherd_sim::ParamError;

/// serde's `skip_serializing_if` for `eval_every`: off is not written.
pub fn is_off(every: &usize) -> bool {
    *every == 0
}

/// Checks the two keys against the run's `budget` of training episodes and returns the eval
/// sets a cell uses (none while off).
pub fn plan(
    every: usize,
    eval_set: Option<&str>,
    budget: usize,
    ctx: &PlanContext<'_>,
) -> Result<Vec<String>, ParamError> {
    match (every, eval_set) {
        (0, None) => Ok(Vec::new()),
        (0, Some(name)) => Err(ParamError::new(
            "curve_eval_set",
            format!("{name:?}"),
            "is used only with eval_every > 0 (0 turns the learning curve off)",
        )),
        (_, None) => Err(ParamError::new(
            "eval_every",
            every.to_string(),
            "needs curve_eval_set, the eval set the checkpoints are scored on",
        )),
        (k, Some(_)) if k > budget => Err(ParamError::new(
            "eval_every",
            k.to_string(),
            format!("must be at most the run's {budget} training episodes"),
        )),
        (_, Some(name)) => Ok(vec![ctx.eval_set("curve_eval_set", name)?.name.clone()]),
    }
}

/// The checkpoints of a running cell.
pub fn checkpoints(
    every: usize,
    eval_set: Option<&str>,
    cell: &CellRun<'_>,
) -> anyhow::Result<Checkpoints> {
    Ok(match eval_set {
        Some(name) if every > 0 => Checkpoints {
            every,
            seeds: cell.eval_set(name)?.scenario_seeds(),
        },
        _ => Checkpoints::off(),
    })
}

#[cfg(test)]
mod tests {
    use crate::plan::{plan, Plan};
    use crate::source::SpecSource;

    fn plan_of(stage_params: &str) -> Plan {
        let text = format!(
            "experiment = \"c\"\n[eval_sets.curve]\nscenarios = 3\n[[stage]]\nname = \"push\"\nkind = \"push-train\"\nparams = {{ episodes = 20{stage_params} }}\n"
        );
        let source = SpecSource {
            file: "t.toml".into(),
            text,
        };
        plan(&source, &crate::load::load(&source).unwrap()).unwrap()
    }

    #[test]
    fn off_leaves_the_resolved_config_and_its_hash_as_without_the_keys() {
        let cell = |p: &str| plan_of(p).cells().next().unwrap().clone();
        let without = cell("");
        let off = cell(", eval_every = 0");
        assert_eq!(off.config_hash, without.config_hash);
        assert_eq!(off.config_text, without.config_text);
        assert!(!without.config_text.contains("eval_every"));
        assert!(!without.config_text.contains("curve"));
        assert!(without.work.eval_sets.is_empty());

        let on = cell(", eval_every = 10, curve_eval_set = \"curve\"");
        assert_ne!(on.config_hash, without.config_hash);
        assert!(
            on.config_text.contains("eval_every = 10"),
            "{}",
            on.config_text
        );
        assert_eq!(on.work.eval_sets, ["curve"]);
    }
}
