//! swarm-size.toml's shape at toy size: selectors trained at N = 50 evaluated at N = 50
//! (L = 200) and N = 200 (L = 400), selectors trained at N = 200 at N = 200, the Strömbom
//! dog in both worlds, eight scenarios each, outcomes set by hand.
//!
//! | world | trained at 50 (5 runs) | trained at 200 (5 runs) | Strömbom |
//! |---|---|---|---|
//! | N = 50 | every scenario, 300 steps | – | every scenario, 300 steps |
//! | N = 200 | every scenario, 1,000 steps | scenarios 0–3, 1,200 steps; 4–7 fail | every one fails (7,000) |

use shepherd_report::{CellInput, ExperimentInput};

use super::mode_train;
use super::variants::{axes, herding_cell, strombom_cell, Outcome};

pub const SCENARIOS: u32 = 8;

/// N, L, and the budget T_max·τ_max = budget/10 · 10 of a cell's main env.
fn world(c: &mut CellInput, prefix: &str, n: u32, side: &str) {
    let budget = if n == 50 { 3500 } else { 7000 };
    for (key, value) in [("t_max_decisions", budget / 10), ("tau_max", 10)] {
        c.config_summary
            .insert(format!("{prefix}.{key}"), value.to_string());
    }
    c.config_summary
        .insert(format!("{prefix}.n_sheep"), n.to_string());
    c.config_summary
        .insert(format!("{prefix}.side"), side.to_string());
    c.config_summary
        .insert("eval_set".to_string(), "herding".to_string());
}

fn outcomes(solved: impl Fn(u32) -> Option<u32>, budget: u32) -> Vec<Outcome> {
    (0..SCENARIOS)
        .map(|s| match solved(s) {
            Some(steps) => Outcome::new(s, true, steps),
            None => Outcome::new(s, false, budget),
        })
        .collect()
}

fn trained(n: u32, seed: u32) -> CellInput {
    let mut c = mode_train("curriculum", seed);
    c.stage = format!("mode-train-n{n}");
    c.cell_id = format!("mode-train-n{n}/curriculum/seed-{seed:02}");
    c.config_summary
        .insert("main.n_sheep".to_string(), n.to_string());
    c
}

fn learned(stage: &str, from: &CellInput, n: u32, side: &str, o: &[Outcome]) -> CellInput {
    let seed = from.axes["seed"].clone();
    let mut grid = vec![("condition", "curriculum"), ("seed", seed.as_str())];
    let n_text = n.to_string();
    if stage == "transfer-eval" {
        grid.push(("main.n_sheep", n_text.as_str()));
    }
    let id = format!("{stage}/curriculum/seed-{seed}/{n}");
    let mut c = herding_cell(stage, "mode-eval", &id, axes(&grid), o, true);
    c.each_input = Some(from.cell_id.clone());
    world(&mut c, "main", n, side);
    c
}

pub fn swarm_like() -> ExperimentInput {
    let mut cells = Vec::new();
    // Five runs each: the fewest the report's rule tests.
    let at50: Vec<CellInput> = (0..5).map(|s| trained(50, s)).collect();
    let at200: Vec<CellInput> = (0..5).map(|s| trained(200, s)).collect();
    for t in &at50 {
        cells.push(learned(
            "transfer-eval",
            t,
            50,
            "200.0",
            &outcomes(|_| Some(300), 3500),
        ));
        cells.push(learned(
            "transfer-eval",
            t,
            200,
            "400.0",
            &outcomes(|_| Some(1000), 7000),
        ));
    }
    for t in &at200 {
        let o = outcomes(|s| (s < 4).then_some(1200), 7000);
        cells.push(learned("own-eval-n200", t, 200, "400.0", &o));
    }
    for (n, side, o) in [
        (50, "200.0", outcomes(|_| Some(300), 3500)),
        (200, "400.0", outcomes(|_| None, 7000)),
    ] {
        let n_text = n.to_string();
        let mut c = strombom_cell(
            "strombom",
            &format!("strombom/env.n_sheep-{n}"),
            // The runner adds `env.preset` to a Strömbom cell's axes (its env).
            axes(&[("env.n_sheep", n_text.as_str()), ("env.preset", "main")]),
            &o,
        );
        world(&mut c, "env", n, side);
        cells.push(c);
    }
    cells.extend(at50);
    cells.extend(at200);
    ExperimentInput {
        name: "swarm-like".to_string(),
        description: "toy swarm-size study".to_string(),
        git_revision: "0000000".to_string(),
        machine: "test machine".to_string(),
        total_wall_seconds: None,
        elapsed_wall_seconds: None,
        cells,
        trajectory: None,
        recordings: Default::default(),
    }
}
