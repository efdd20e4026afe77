//! An evaluation meets its policy in the world the policy was trained in. An evaluation
//! stage has its own `sheep` (and, for mode selection, `options`) parameters, with the
//! defaults of SPEC; left at the default under a training stage that changed them, the
//! policy would be scored under other physics without a word. So evaluation cells compare
//! those keys with the training cell's resolved `config.toml` and refuse to run on a
//! difference, naming both. A rule of the decision rather than of the world
//! (`options.held`) is left out of the comparison: a policy may be evaluated under either.

use crate::stage::InputCell;
use anyhow::{bail, Context};
use serde::Serialize;

/// Sub-keys an evaluation may set apart from its training.
const DECISION_RULES: &[(&str, &str)] = &[("options", "held")];

/// `value` (the parameter `key`) without its [`DECISION_RULES`].
fn world_part(key: &str, value: Option<&toml::Value>) -> Option<toml::Value> {
    let mut value = value?.clone();
    if let toml::Value::Table(table) = &mut value {
        for (_, rule) in DECISION_RULES.iter().filter(|(k, _)| *k == key) {
            table.remove(*rule);
        }
    }
    Some(value)
}

/// Fails unless every `(key, value)` of `ours` equals `params.<key>` in the resolved
/// configuration of `trained` (the cell that produced the policy).
pub fn check(
    cell_id: &str,
    trained: &InputCell,
    ours: &[(&str, toml::Value)],
) -> anyhow::Result<()> {
    let path = trained.file("config.toml");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("while reading {}", path.display()))?;
    let config: toml::Table =
        toml::from_str(&text).with_context(|| format!("while reading {}", path.display()))?;
    let params = config.get("params").and_then(toml::Value::as_table);
    for (key, ours) in ours {
        let theirs = params.and_then(|p| p.get(*key));
        if world_part(key, theirs) != world_part(key, Some(ours)) {
            let theirs = theirs.map_or_else(|| "absent".to_owned(), ToString::to_string);
            bail!(
                "cell {cell_id}: params.{key} = {ours} differs from the training cell {} \
                 ({}: params.{key} = {theirs}); a policy is evaluated in the world it was \
                 trained in, so give the evaluation stage the same `{key}`",
                trained.id,
                path.display()
            );
        }
    }
    Ok(())
}

/// A parameter as the TOML value its resolved configuration holds.
pub fn value(parameter: &impl Serialize) -> anyhow::Result<toml::Value> {
    toml::Value::try_from(parameter).context("while comparing with the training cell")
}
