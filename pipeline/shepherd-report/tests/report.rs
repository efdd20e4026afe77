//! The whole report over a small synthetic experiment: every output written, missing cells
//! named and left out, absent stages said, bad input refused with a clear error.

mod synthetic;

use std::fs;

use polars::prelude::*;
use shepherd_report::{ExperimentInput, ReportError, ReportOptions};
use synthetic::written::{write_report, write_report_with};

fn quick() -> ReportOptions {
    ReportOptions {
        bootstrap_resamples: 500,
        ..ReportOptions::default()
    }
}

fn csv_rows(path: &std::path::Path) -> Vec<Vec<String>> {
    fs::read_to_string(path)
        .expect("the table exists")
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn writes_every_output_of_the_full_experiment() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let summary = write_report_with(&synthetic::experiment(), dir.path(), &quick())
        .expect("the report is written");
    assert!(summary.report_md.exists() && summary.report_html.exists());
    for stem in [
        "fig1_push_training",
        "fig2_mode_training",
        "fig3_mode_evaluation_main",
        "fig4_mode_decisions",
        "fig5_push_evaluation",
        "fig6_learned_vs_strombom",
        "fig7_trajectory",
    ] {
        for ext in ["svg", "png"] {
            let path = dir.path().join("figures").join(format!("{stem}.{ext}"));
            assert!(path.exists(), "{} is written", path.display());
        }
        let png = fs::read(dir.path().join("figures").join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    }
    for table in [
        "paper_comparison",
        "push_training",
        "push_evaluation",
        "push_comparisons",
        "mode_training",
        "mode_evaluation_main",
        "mode_evaluation_simplified",
        "mode_comparisons_main",
        "mode_decisions",
        "strombom",
        "configuration",
        "stage_wall_time",
        "cells",
    ] {
        assert!(
            dir.path()
                .join("tables")
                .join(format!("{table}.csv"))
                .exists(),
            "tables/{table}.csv is written"
        );
    }
    let html = fs::read_to_string(&summary.report_html).unwrap();
    assert!(html.contains("<svg"), "figures are inline");
    assert!(
        !html.contains("src=\"figures/"),
        "the HTML needs no other file"
    );
    assert_eq!(summary.not_run, Vec::<String>::new());
    // No temporary file is left behind.
    for sub in ["", "tables", "figures"] {
        for entry in fs::read_dir(dir.path().join(sub)).unwrap() {
            let name = entry.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!name.ends_with(".tmp"), "{name} left behind");
        }
    }
}

#[test]
fn missing_cells_are_named_and_never_averaged() {
    let dir = tempfile::tempdir().unwrap();
    let summary = write_report_with(&synthetic::experiment(), dir.path(), &quick()).unwrap();
    let missing: Vec<&str> = summary.missing.iter().map(|m| m.cell_id.as_str()).collect();
    assert_eq!(
        missing,
        [
            "push-eval/curriculum/seed-99",
            "mode-eval/non-curriculum/seed-98"
        ]
    );
    let md = fs::read_to_string(&summary.report_md).unwrap();
    assert!(md.contains(
        "`push-eval/curriculum/seed-99` (stage `push-eval`, kind `push-eval`): incomplete"
    ));
    assert!(md.contains("`mode-eval/non-curriculum/seed-98`"));
    assert!(md.contains("table(s) absent: decisions"));

    // The curriculum push success is the mean of the three complete runs only.
    let per_run = csv_rows(&dir.path().join("tables/push_evaluation_runs.csv"));
    let curriculum: Vec<f64> = per_run
        .iter()
        .filter(|r| r[1] == "curriculum")
        .map(|r| r[4].parse().unwrap())
        .collect();
    assert_eq!(curriculum.len(), synthetic::SEEDS as usize);
    let summary_rows = csv_rows(&dir.path().join("tables/push_evaluation.csv"));
    let row = summary_rows
        .iter()
        .find(|r| r[0] == "curriculum" && r[1] == "success rate (%)")
        .expect("a curriculum success row");
    assert_eq!(row[2], synthetic::SEEDS.to_string(), "runs");
    let mean: f64 = row[4].parse().unwrap();
    let expected = curriculum.iter().sum::<f64>() / curriculum.len() as f64;
    assert!((mean - expected).abs() < 1e-12 && mean < 100.0);
    // The mode evaluation likewise counts only complete non-curriculum runs.
    let mode_runs = csv_rows(&dir.path().join("tables/mode_evaluation_runs_main.csv"));
    assert!(!mode_runs
        .iter()
        .any(|r| r[0] == "mode-eval/non-curriculum/seed-98"));
    let cells = fs::read_to_string(dir.path().join("tables/cells.csv")).unwrap();
    assert!(cells.contains("push-eval/curriculum/seed-99,push-eval,push-eval,condition=curriculum seed=99,missing: incomplete"));
}

#[test]
fn stages_without_cells_are_reported_as_not_run_yet() {
    let mut input = synthetic::experiment();
    input.cells.retain(|c| c.kind.starts_with("push"));
    input.trajectory = None;
    let dir = tempfile::tempdir().unwrap();
    let summary = write_report_with(&input, dir.path(), &quick()).unwrap();
    assert_eq!(
        summary.not_run,
        ["mode-train", "mode-eval", "strombom-eval"]
    );
    let md = fs::read_to_string(&summary.report_md).unwrap();
    assert!(md.contains("Not run yet: the experiment has no `mode-train` cell."));
    assert!(md.contains("Not run yet: the experiment has no `mode-eval` cell."));
    assert!(dir.path().join("figures/fig1_push_training.svg").exists());
    assert!(!dir.path().join("figures/fig2_mode_training.svg").exists());
}

#[test]
fn a_stage_with_only_missing_cells_is_said_so() {
    let mut input = synthetic::experiment();
    for c in input.cells.iter_mut().filter(|c| c.kind == "mode-train") {
        c.complete = false;
    }
    let dir = tempfile::tempdir().unwrap();
    let md = fs::read_to_string(
        write_report_with(&input, dir.path(), &quick())
            .unwrap()
            .report_md,
    )
    .unwrap();
    assert!(md.contains("No complete `mode-train` cell yet (6 missing, listed above)"));
}

#[test]
fn zero_complete_cells_is_a_clear_error() {
    let mut input = synthetic::experiment();
    for c in &mut input.cells {
        c.complete = false;
    }
    let dir = tempfile::tempdir().unwrap();
    let err = write_report(&input, dir.path()).unwrap_err();
    assert!(matches!(err, ReportError::NoCompleteCells { .. }));
    let message = err.to_string();
    assert!(message.starts_with("experiment `synthetic` has no complete cell to report on (29 cell(s) given; missing: push/curriculum/seed-00 (incomplete"), "{message}");
    assert!(message.ends_with(", and 24 more)"), "{message}");
    assert!(!dir.path().join("report.md").exists(), "nothing is written");

    let empty = ExperimentInput {
        name: "empty".to_string(),
        ..ExperimentInput::default()
    };
    assert_eq!(
        write_report(&empty, dir.path()).unwrap_err().to_string(),
        "experiment `empty` has no complete cell to report on (0 cell(s) given)"
    );
}

#[test]
fn a_table_that_breaks_the_contract_names_cell_table_and_column() {
    let mut input = synthetic::experiment();
    let cell = input
        .cells
        .iter_mut()
        .find(|c| c.kind == "push-eval")
        .unwrap();
    let frame = cell.tables.get_mut("evaluation").unwrap();
    let as_text: Vec<String> = (0..frame.height()).map(|_| "yes".to_string()).collect();
    frame
        .with_column(Column::new("success".into(), as_text))
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let err = write_report_with(&input, dir.path(), &quick()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cell `push-eval/curriculum/seed-00`, table `evaluation`: column `success` should be Boolean, is str"
    );

    let mut input = synthetic::experiment();
    let cell = input
        .cells
        .iter_mut()
        .find(|c| c.kind == "mode-eval")
        .unwrap();
    let frame = cell.tables.get_mut("decisions").unwrap();
    *frame = frame.drop("tau").unwrap();
    let err = write_report_with(&input, dir.path(), &quick()).unwrap_err();
    assert!(
        err.to_string().starts_with("cell `mode-eval/curriculum/seed-00`, table `decisions`: column `tau` is missing (columns present: scenario, env, index, start_step, mode)"),
        "{err}"
    );
}

#[test]
fn the_report_is_deterministic() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let input = synthetic::experiment();
    write_report_with(&input, a.path(), &quick()).unwrap();
    write_report_with(&input, b.path(), &quick()).unwrap();
    for file in [
        "report.md",
        "report.html",
        "tables/push_evaluation.csv",
        "figures/fig4_mode_decisions.png",
    ] {
        assert_eq!(
            fs::read(a.path().join(file)).unwrap(),
            fs::read(b.path().join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn the_runners_strombom_table_shape_is_read_too() {
    // shepherd-runner's strombom-eval writes `evaluation` with a `scenario_seed` column
    // and names its env axis `env.preset`.
    let mut input = synthetic::experiment();
    input.trajectory = None;
    for cell in input.cells.iter_mut().filter(|c| c.kind == "strombom-eval") {
        let mut frame = cell.tables.remove("evaluation").unwrap();
        frame.rename("seed", "scenario_seed".into()).unwrap();
        cell.tables.insert("evaluation".to_string(), frame);
        let env = cell.axes.remove("env").unwrap();
        cell.axes.insert("env.preset".to_string(), env);
    }
    let dir = tempfile::tempdir().unwrap();
    write_report_with(&input, dir.path(), &quick()).unwrap();
    let strombom = fs::read_to_string(dir.path().join("tables/strombom.csv")).unwrap();
    assert!(strombom.contains("herding, simplified env"), "{strombom}");
    assert!(strombom.contains("herding, main env"), "{strombom}");
    let main = fs::read_to_string(dir.path().join("tables/mode_evaluation_main.csv")).unwrap();
    assert!(main.contains("Strömbom,success rate (%),1,20,"), "{main}");
}

#[test]
fn the_claims_ledger_opens_the_report_with_a_verdict_per_claim() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let summary = write_report_with(&synthetic::experiment(), dir.path(), &quick())
        .expect("the report is written");
    let md = fs::read_to_string(&summary.report_md).unwrap();
    let ledger = md
        .find("## Claims of the paper, and how they fare here")
        .expect("a ledger");
    // Right after the opening: before every study's section.
    let first_study = md.find("## The paper's numbers beside ours").unwrap();
    assert!(ledger < first_study);
    let text = fs::read_to_string(dir.path().join("tables/claims.csv")).unwrap();
    for claim in [
        "success of 91.3% (SD 4.8) in the push evaluation with the curriculum",
        "without the curriculum the agent could not learn to push",
        "mode selection with the curriculum succeeds in 94.7% (SD 4.04)",
        "task time of 1,710 steps (SD 581) with the curriculum",
        "the curriculum does not help mode selection (non-curriculum slightly faster)",
        "about 60% of the decisions collect in the first fifth of scenario time (main env)",
        "in the simplified env the policies rarely collect",
        "sub-clusters are driven without collecting them when at least one is very close",
    ] {
        let line = text
            .lines()
            .find(|l| l.contains(claim))
            .unwrap_or_else(|| panic!("a ledger row for {claim}: {text}"));
        assert!(
            [
                "reproduced",
                "not reproduced",
                "opposite",
                "not testable here"
            ]
            .iter()
            .any(|v| line.contains(v)),
            "{line}"
        );
        assert!(line.contains("tables/"), "names its source table: {line}");
    }
    // Fig. 4's rows rest on one value per run, in their own table; the paper's world cannot
    // show the sub-cluster claim, and the row says where it is tested.
    let sub = text
        .lines()
        .find(|l| l.contains("very distant from each other"))
        .unwrap();
    assert!(
        sub.contains("not testable here: in the paper's world (k = 1)")
            && sub.contains("split-starts"),
        "{sub}"
    );
    let first = text
        .lines()
        .find(|l| l.contains("first fifth of scenario time"))
        .unwrap();
    assert!(
        first.contains("one-sample") || first.contains("run-level"),
        "{first}"
    );
    let runs = csv_rows(&dir.path().join("tables/mode_collect_runs.csv"));
    assert!(runs.len() > 1, "one row per run: {runs:?}");
    assert!(
        runs[1..].iter().any(|r| r[0] == "main") && runs[1..].iter().any(|r| r[0] == "simplified")
    );
}

/// Push training cells of `condition` with a `learning_curve` table: checkpoints every 50
/// of 500 episodes, success rising at `rate` % per episode (capped at 100).
fn with_curve(condition: &str, seed: u32, rate: f64) -> shepherd_report::CellInput {
    let mut cell = synthetic::push_train(condition, seed);
    let episode: Vec<u32> = (0..=10).map(|k| 50 * k).collect();
    let success: Vec<f64> = episode
        .iter()
        .map(|e| (f64::from(*e) * rate).min(100.0) / 100.0)
        .collect();
    let n = episode.len();
    let curve = df!(
        "episode" => episode, "success" => success, "mean_steps" => vec![100.0; n],
        "bound_d_ab" => vec![10.0; n], "bound_d_a_dog" => vec![50.0; n]
    )
    .unwrap();
    cell.tables.insert("learning_curve".to_string(), curve);
    cell
}

#[test]
fn learning_curves_give_censored_episodes_to_threshold_and_run_level_contrasts() {
    let dir = tempfile::tempdir().unwrap();
    let mut input = synthetic::experiment();
    input.cells.retain(|c| c.kind != "push-train");
    for seed in 0..6 {
        // Curriculum reaches 90 % between episodes 150 and 200; non-curriculum never
        // within 500 (0.15 % per episode reaches 75 %).
        input
            .cells
            .push(with_curve("curriculum", seed, 0.5 + 0.02 * f64::from(seed)));
        input.cells.push(with_curve("non-curriculum", seed, 0.15));
    }
    write_report_with(&input, dir.path(), &quick()).unwrap();
    let report = fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("## Learning curves"), "{report}");
    let speed = csv_rows(&dir.path().join("tables/learning_speed_push.csv"));
    let row = |group: &str| speed.iter().find(|r| r[0] == group).unwrap().clone();
    // group, runs, horizon, reached, median, mean, ...
    assert_eq!(&row("curriculum")[1..4], ["6", "500", "6"]);
    assert_eq!(
        &row("non-curriculum")[1..6],
        ["6", "500", "0", "500", "500"]
    );
    let contrasts = csv_rows(&dir.path().join("tables/learning_speed_contrasts.csv"));
    assert_eq!(contrasts.len(), 3, "{contrasts:?}");
    for r in &contrasts[1..] {
        assert_eq!(r.last().unwrap(), "better", "{r:?}");
    }
    // The ledger: the push claim of §7 per contrast, reproduced where the curriculum is
    // faster by the rule.
    let claims = fs::read_to_string(dir.path().join("tables/claims.csv")).unwrap();
    let push: Vec<&str> = claims
        .lines()
        .filter(|l| l.contains("necessary to enable the efficient learning"))
        .collect();
    assert_eq!(push.len(), 2, "{claims}");
    assert!(
        push.iter()
            .all(|l| l.ends_with(",reproduced,tables/learning_speed_contrasts.csv")),
        "{claims}"
    );
    let curve = csv_rows(&dir.path().join("tables/learning_curve_push.csv"));
    assert_eq!(curve.len(), 1 + 2 * 11);
    assert!(dir.path().join("figures/learning_curve_push.svg").exists());

    // Without curve tables the study stays out of the report.
    let plain = tempfile::tempdir().unwrap();
    write_report_with(&synthetic::experiment(), plain.path(), &quick()).unwrap();
    let report = fs::read_to_string(plain.path().join("report.md")).unwrap();
    assert!(!report.contains("Learning curves"));
}
