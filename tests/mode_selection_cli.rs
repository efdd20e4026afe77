//! Integration tests of the mode-selection protocol of docs/model.md §3 over the real binary:
//! sampled and greedy evaluation as a grid axis, the drive offset inherited (matched, not
//! crossed) from the training cell, the reference selectors on the same push policies, and
//! the refusals of bad values (exit 2, file:line:col, the accepted values) before anything
//! is written; worlds whose flock starts as k groups, with `options.held` and the decision
//! geometry logged.

use std::fs;
use std::path::{Path, PathBuf};

mod common;
use common::{text, Case};

/// A cell's directory in the `modes` experiment.
fn cell(case: &Case, id: &str) -> PathBuf {
    case.artifacts().join("modes").join(id)
}

/// Push training (`seeds` curriculum runs of 20 episodes) and evaluation, the push
/// policies every mode-selection spec below builds on.
fn push_stages(seeds: u32) -> String {
    format!(
        r#"[[stage]]
name = "push-train"
kind = "push-train"
grid = {{ seeds = {seeds}, conditions = ["curriculum"] }}
params = {{ episodes = 20 }}

[[stage]]
name = "push-eval"
kind = "push-eval"
params = {{ eval_set = "push" }}
[[stage.inputs]]
name = "policy"
from = "push-train"
each = true
"#
    )
}

/// Push training and evaluation, mode training over a drive-offset axis, its evaluation
/// over `actions` (its grid given), and the reference selectors (`selector` lists them):
/// all tiny.
fn spec(mode_eval_grid: &str, selector: &str) -> String {
    let push = push_stages(2);
    format!(
        r#"experiment = "modes"
[eval_sets.push]
scenarios = 3
[eval_sets.herding]
scenarios = 3

{push}
[[stage]]
name = "mode-train"
kind = "mode-train"
grid = {{ seeds = 1, conditions = ["non-curriculum"], params = {{ "options.drive_offset" = [0.0, 0.5] }} }}
params = {{ main_episodes = 2, main = {{ preset = "simplified", t_max_decisions = 6 }} }}
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
condition = "curriculum"
rank_by = "evaluation.success"
then_by = "evaluation.length"
top = 2

[[stage]]
name = "mode-eval"
kind = "mode-eval"
grid = {{ params = {{ {mode_eval_grid} }} }}
params = {{ eval_set = "herding", record = 0, main = {{ preset = "simplified", t_max_decisions = 6 }} }}
[[stage.inputs]]
name = "policy"
from = "mode-train"
each = true

[[stage]]
name = "selector-eval"
kind = "selector-eval"
grid = {{ params = {{ selector = [{selector}], "options.drive_offset" = [0.0, 0.5] }} }}
params = {{ eval_set = "herding", record = 0, main = {{ preset = "simplified", t_max_decisions = 6 }} }}
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
condition = "curriculum"
rank_by = "evaluation.success"
then_by = "evaluation.length"
top = 2
"#
    )
}

const MODE_EVAL_GRID: &str =
    r#"actions = ["sample", "greedy"], "options.drive_offset" = [0.0, 0.5]"#;

fn parquet_columns(path: &Path) -> String {
    // The column names stand in the Parquet footer as plain text.
    String::from_utf8_lossy(&fs::read(path).unwrap()).into_owned()
}

#[test]
fn actions_cross_the_inherited_drive_offset_is_matched_and_selectors_share_push_policies() {
    let case = Case::new(&spec(MODE_EVAL_GRID, r#""drive-only", "uniform""#));
    let expand = case.shepherd(&["expand"]);
    assert!(expand.status.success(), "{}", text(&expand));
    let listing = String::from_utf8_lossy(&expand.stdout);
    // 2 offsets × 2 actions, not 2 × 2 × 2: the offset comes from the training cell.
    assert!(
        listing
            .lines()
            .any(|l| l.split_whitespace().take(2).eq(["mode-eval", "4"])),
        "{listing}"
    );
    let out = case.shepherd(&["run"]);
    assert!(out.status.success(), "{}", text(&out));
    for offset in ["0.0", "0.5"] {
        let train = format!("mode-train/non-curriculum/options.drive_offset-{offset}/seed-00");
        for actions in ["sample", "greedy"] {
            let dir = cell(
                &case,
                &format!(
                "mode-eval/non-curriculum/options.drive_offset-{offset}/seed-00/actions-{actions}"
            ),
            );
            let config = fs::read_to_string(dir.join("config.toml")).unwrap();
            assert!(
                config.contains(&format!("drive_offset = {offset}")),
                "{config}"
            );
            assert!(
                config.contains(&format!("actions = \"{actions}\"")),
                "{config}"
            );
            assert!(config.contains(&train), "{config}");
            let evaluation = parquet_columns(&dir.join("evaluation.parquet"));
            for column in ["ended_by", "initial_clusters"] {
                assert!(evaluation.contains(column), "{column} in {}", dir.display());
            }
            assert!(parquet_columns(&dir.join("decisions.parquet")).contains("held_at_start"));
        }
        for selector in ["drive-only", "uniform"] {
            let dir = cell(
                &case,
                &format!("selector-eval/selector-{selector}/options.drive_offset-{offset}"),
            );
            let manifest = fs::read_to_string(dir.join("manifest.json")).unwrap();
            // The same two push policies, in the same order, as mode training's.
            let train_manifest =
                fs::read_to_string(cell(&case, &train).join("manifest.json")).unwrap();
            let inputs = |m: &str| {
                m.match_indices("push-eval/curriculum/seed-0")
                    .map(|(i, _)| m[i..i + 29].to_string())
                    .collect::<Vec<_>>()
            };
            assert_eq!(inputs(&manifest), inputs(&train_manifest), "{manifest}");
            assert_eq!(inputs(&manifest).len(), 2);
            assert!(parquet_columns(&dir.join("evaluation.parquet")).contains("push_policy"));
        }
    }
    // A second run recomputes nothing and the tables stay.
    let again = case.shepherd(&["run"]);
    assert!(again.status.success(), "{}", text(&again));
}

#[test]
fn learning_curves_leave_every_trained_policy_and_table_as_without_them() {
    let plain = Case::new(&spec(MODE_EVAL_GRID, r#""drive-only""#));
    let curves = spec(MODE_EVAL_GRID, r#""drive-only""#)
        .replace(
            "[eval_sets.herding]",
            "[eval_sets.curve]\nscenarios = 2\n[eval_sets.herding]",
        )
        .replace(
            "params = { episodes = 20 }",
            "params = { episodes = 20, eval_every = 8, curve_eval_set = \"curve\" }",
        )
        .replace(
            "params = { main_episodes = 2,",
            "params = { eval_every = 1, curve_eval_set = \"curve\", main_episodes = 2,",
        );
    let traced = Case::new(&curves);
    for case in [&plain, &traced] {
        let out = case.shepherd(&["run"]);
        assert!(out.status.success(), "{}", text(&out));
    }
    // Every output but the curves (and manifests, configs: the keys are in them) is the
    // same bytes: training never sees its checkpoints.
    let outputs = |case: &Case| {
        common::files(&case.artifacts().join("modes"))
            .into_iter()
            .filter(|(name, _)| {
                name.ends_with(".bin")
                    || (name.ends_with(".parquet") && !name.ends_with("learning_curve.parquet"))
            })
            .collect::<std::collections::BTreeMap<_, _>>()
    };
    let (a, b) = (outputs(&plain), outputs(&traced));
    assert!(
        a.keys().any(|k| k.starts_with("mode-train/")),
        "{:?}",
        a.keys()
    );
    assert_eq!(a, b);
    for (id, columns) in [
        ("push-train/curriculum/seed-00", "bound_d_ab"),
        (
            "mode-train/non-curriculum/options.drive_offset-0.5/seed-00",
            "mean_steps",
        ),
    ] {
        let table = cell(&traced, id).join("learning_curve.parquet");
        assert!(
            parquet_columns(&table).contains(columns),
            "{}",
            table.display()
        );
        assert!(!cell(&plain, id).join("learning_curve.parquet").exists());
    }
}

#[test]
fn an_inherited_axis_without_the_upstream_value_is_refused() {
    let case = Case::new(&spec(
        r#"actions = ["sample"], "options.drive_offset" = [0.0]"#,
        r#""drive-only""#,
    ));
    let out = case.shepherd(&["expand"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("spec.toml:"), "{err}");
    assert!(err.contains("options.drive_offset = 0.5"), "{err}");
}

#[test]
fn unknown_selector_actions_and_preset_are_spec_errors_listing_the_values() {
    let bad_selector = Case::new(&spec(MODE_EVAL_GRID, r#""drive-first""#));
    let bad_actions = Case::new(&spec(
        r#"actions = ["softmax"], "options.drive_offset" = [0.0, 0.5]"#,
        r#""uniform""#,
    ));
    let retired = Case::new(&spec(MODE_EVAL_GRID, r#""uniform""#).replace(
        "params = { episodes = 20 }",
        r#"params = { episodes = 20, sheep = { preset = "paper-4-55" } }"#,
    ));
    for (case, needles) in [
        (
            &bad_selector,
            vec!["drive-first", "drive-only", "collect-only", "uniform"],
        ),
        (&bad_actions, vec!["softmax", "sample", "greedy"]),
        (&retired, vec!["paper-4-55", "\"paper\"", "paper-45-5"]),
    ] {
        for command in ["expand", "run"] {
            let out = case.shepherd(&[command]);
            assert_eq!(out.status.code(), Some(2), "{command}: {}", text(&out));
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains("spec.toml:"), "file:line:col: {err}");
            for needle in &needles {
                assert!(err.contains(needle), "{needle:?} in {err}");
            }
            assert!(!case.artifacts().exists(), "{command} wrote artifacts");
        }
    }
}

/// A tiny experiment in k-group worlds (k = 1, the paper's square, and k = 3): 15 sheep on
/// L = 200, push and mode training of a few episodes, greedy evaluation with
/// `options.held` run and refuse, decision geometry, and the Strömbom dog.
fn groups_spec() -> String {
    let push = push_stages(1);
    let world =
        r#"{ preset = "simplified", side = 200.0, start = "groups", budget_rule = "per-group" }"#;
    format!(
        r#"experiment = "modes"
[eval_sets.push]
scenarios = 2
[eval_sets.herding]
scenarios = 6

{push}
[[stage]]
name = "mode-train"
kind = "mode-train"
grid = {{ seeds = 1, conditions = ["non-curriculum"], params = {{ "main.groups" = [1, 3] }} }}
params = {{ main_episodes = 1, main = {world} }}
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
condition = "curriculum"
rank_by = "evaluation.success"
top = 1

[[stage]]
name = "mode-eval"
kind = "mode-eval"
grid = {{ params = {{ "main.groups" = [1, 3], actions = ["sample", "greedy"], "options.held" = ["run", "refuse"] }} }}
params = {{ eval_set = "herding", record = 0, geometry = true, main = {world} }}
[[stage.inputs]]
name = "policy"
from = "mode-train"
each = true

[[stage]]
name = "strombom"
kind = "strombom-eval"
grid.params."env.groups" = [1, 3]
params = {{ eval_set = "herding", env = {world} }}
"#
    )
}

fn read_table(path: &Path) -> polars::prelude::DataFrame {
    use polars::prelude::*;
    ParquetReader::new(fs::File::open(path).unwrap())
        .finish()
        .unwrap()
}

#[test]
fn group_worlds_start_as_k_clusters_with_a_budget_per_group_and_refusals_logged() {
    let case = Case::new(&groups_spec());
    case.run(&[]);
    for k in [1u32, 3] {
        let strombom = cell(&case, &format!("strombom/env.groups-{k}"));
        let config = fs::read_to_string(strombom.join("config.toml")).unwrap();
        // k = 1 is the paper's square: nothing about the start is written.
        assert_eq!(config.contains("start = \"groups\""), k > 1, "{config}");
        assert!(
            config.contains(&format!("t_max_decisions = {}", 150 * k)),
            "{config}"
        );
        let train = format!("mode-train/non-curriculum/main.groups-{k}/seed-00");
        for held in ["run", "refuse"] {
            let dir = cell(
                &case,
                &format!("mode-eval/non-curriculum/main.groups-{k}/seed-00/actions-greedy/options.held-{held}"),
            );
            let config = fs::read_to_string(dir.join("config.toml")).unwrap();
            assert!(config.contains(&train), "{config}");
            let decisions = read_table(&dir.join("decisions.parquet"));
            let names: Vec<&str> = decisions
                .get_column_names()
                .iter()
                .map(|s| s.as_str())
                .collect();
            assert_eq!(names.contains(&"refused"), held == "refuse", "{names:?}");
            for column in ["clusters", "lccm_goal", "cluster_gap"] {
                assert!(names.contains(&column), "{column} in {names:?}");
            }
        }
        // Every scenario of the set starts as exactly k clusters, for every selector.
        for dir in [
            strombom.clone(),
            cell(
                &case,
                &format!("mode-eval/non-curriculum/main.groups-{k}/seed-00/actions-greedy/options.held-run"),
            ),
        ] {
            let evaluation = read_table(&dir.join("evaluation.parquet"));
            let clusters = evaluation.column("initial_clusters").unwrap();
            let clusters = clusters.cast(&polars::prelude::DataType::UInt32).unwrap();
            let clusters: Vec<u32> = clusters.u32().unwrap().into_no_null_iter().collect();
            assert_eq!(clusters, vec![k; 6], "{}", dir.display());
        }
    }
    // The report's split-world studies: every table written, the refusals counted.
    let out = case.shepherd(&["report"]);
    assert!(out.status.success(), "{}", text(&out));
    let tables = case.dir.path().join("reports/modes/tables");
    for table in [
        "split_summary",
        "split_paired",
        "split_held",
        "split_collect_fifths",
        "split_drive_by_goal",
        "split_drive_by_gap",
        "split_refusals",
    ] {
        let path = tables.join(format!("{table}.csv"));
        assert!(path.exists(), "{}", path.display());
    }
    let refusals = fs::read_to_string(tables.join("split_refusals.csv")).unwrap();
    assert!(refusals.contains("options.held=refuse"), "{refusals}");
    assert!(!refusals.contains("options.held=run"), "{refusals}");
    // The ledger: the sub-cluster claim tested run by run at k = 3 where the split
    // decisions reach the bin (one run: below the rule's five, so no verdict); no paper-world
    // row, 15 sheep not being Table 3's world; the greedy explanation per world from the
    // held = refuse / run pairs.
    let claims = fs::read_to_string(tables.join("claims.csv")).unwrap();
    let rows =
        |needle: &str| -> Vec<&str> { claims.lines().filter(|l| l.contains(needle)).collect() };
    assert!(
        rows("or when they are very distant from each other").is_empty(),
        "{claims}"
    );
    assert!(rows("first fifth of scenario time").is_empty(), "{claims}");
    let far = rows("when they are very distant from each other\"");
    assert_eq!(far.len(), 1, "{claims}");
    assert!(far[0].contains("at k = 3") && far[0].contains("fewer than 5 runs"));
    assert!(rows("very close to the goal\"").len() <= 1, "{claims}");
    let greedy = rows("greedy evaluation fails because the argmax");
    assert_eq!(greedy.len(), 2, "k = 1 and k = 3: {claims}");
    assert!(
        greedy.iter().all(|l| l.contains("tables/split_held.csv")),
        "{claims}"
    );
}

#[test]
fn bad_start_layouts_and_held_values_are_spec_errors_listing_the_values() {
    let base = groups_spec();
    let cases = [
        (
            base.replace("start = \"groups\"", "start = \"spiral\""),
            vec!["spiral", "square", "groups", "scattered"],
        ),
        (
            base.replace(
                "\"main.groups\" = [1, 3] } }",
                "\"main.groups\" = [1, 0] } }",
            ),
            vec!["groups = 0", "at least 1"],
        ),
        (
            base.replace("[1, 3]", "[1, 9]"),
            vec!["9 groups", "do not fit", "3 × 3"],
        ),
        (
            base.replace(
                "\"options.held\" = [\"run\", \"refuse\"]",
                "\"options.held\" = [\"skip\"]",
            ),
            vec!["skip", "run", "refuse"],
        ),
    ];
    for (spec, needles) in cases {
        Case::new(&spec).refused(&needles);
    }
}

/// Every kind of this pipeline run as `--cell-index` tasks, as a Slurm array runs them
/// (each task reading its cell and inputs from the plan index the first full run wrote):
/// the last cell of each stage removed and recomputed by its task gives the bytes of the
/// full run's.
#[test]
fn every_stage_s_task_recomputes_its_cell_as_a_full_run_does() {
    let case = Case::new(&spec(MODE_EVAL_GRID, r#""drive-only""#));
    let out = case.shepherd(&["run"]);
    assert!(out.status.success(), "{}", text(&out));
    let root = case.artifacts().join("modes");
    assert!(
        root.join(".plan").is_dir(),
        "the full run wrote the plan index"
    );
    let before = common::files(&root);
    let expanded = case.shepherd(&["expand"]);
    let listing = String::from_utf8_lossy(&expanded.stdout).into_owned();
    for (stage, count) in [
        ("push-train", 2),
        ("push-eval", 2),
        ("mode-train", 2),
        ("mode-eval", 4),
        ("selector-eval", 2),
    ] {
        assert!(listing.contains(&format!("stage {stage} (kind {stage}): {count} cells")));
        let last = (count - 1).to_string();
        // The last cell of the stage, as the plan lists it.
        let id = listing
            .lines()
            .filter_map(|l| l.split_whitespace().next())
            .rfind(|id| id.starts_with(&format!("{stage}/")))
            .unwrap()
            .to_string();
        let rel = id.strip_prefix(&format!("{stage}/")).unwrap();
        fs::remove_dir_all(root.join(stage).join(rel)).unwrap();
        let out = case.shepherd(&["run", "--stage", stage, "--cell-index", &last]);
        assert!(out.status.success(), "{stage}: {}", text(&out));
        assert!(
            text(&out).contains("computed 1 cells"),
            "{stage}: {}",
            text(&out)
        );
    }
    let after = common::files(&root);
    let results = |files: &std::collections::BTreeMap<String, Vec<u8>>| {
        files
            .iter()
            .filter(|(name, _)| name.ends_with(".parquet") || name.ends_with(".bin"))
            .map(|(n, b)| (n.clone(), b.clone()))
            .collect::<std::collections::BTreeMap<_, _>>()
    };
    assert_eq!(results(&before), results(&after));
}

/// Push policies over Eq. 2's one sheep, then mode selection, the reference selectors and
/// the Strömbom dog over Strömbom et al. (2014)'s agents (`sheep.model`): all tiny, five
/// runs so that the report tests the learned group against the dog.
fn strombom_world_spec(mode_eval_sheep: &str) -> String {
    let world = r#"{ n_sheep = 8, side = 60.0, goal_radius = 10.0, t_max_decisions = 6 }"#;
    let sheep = r#"{ model = "strombom-2014", n_nearest = "all" }"#;
    let push = push_stages(1);
    format!(
        r#"experiment = "modes"
[eval_sets.push]
scenarios = 2
[eval_sets.herding]
scenarios = 3

{push}
[[stage]]
name = "mode-train"
kind = "mode-train"
grid = {{ seeds = 5, conditions = ["non-curriculum"] }}
params = {{ main_episodes = 1, main = {world}, sheep = {sheep} }}
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
condition = "curriculum"
rank_by = "evaluation.success"
top = 1

[[stage]]
name = "mode-eval"
kind = "mode-eval"
params = {{ eval_set = "herding", record = 0, main = {world}, sheep = {mode_eval_sheep} }}
[[stage.inputs]]
name = "policy"
from = "mode-train"
each = true

[[stage]]
name = "selector-eval"
kind = "selector-eval"
grid = {{ params = {{ selector = ["drive-only"] }} }}
params = {{ eval_set = "herding", record = 0, main = {world}, sheep = {sheep} }}
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
condition = "curriculum"
rank_by = "evaluation.success"
top = 1

[[stage]]
name = "strombom"
kind = "strombom-eval"
params = {{ eval_set = "herding", record = 0, env = {world}, sheep = {sheep} }}
"#
    )
}

#[test]
fn learned_dogs_over_strombom_s_agents_meet_the_strombom_dog_and_the_ledger_says_the_task_changed()
{
    let sheep = r#"{ model = "strombom-2014", n_nearest = "all" }"#;
    let case = Case::new(&strombom_world_spec(sheep));
    case.run(&["--jobs", "2"]);
    // The model is written into the resolved configuration (so into the config hash).
    let config = fs::read_to_string(cell(&case, "strombom/single").join("config.toml")).unwrap();
    assert!(config.contains("model = \"strombom-2014\""), "{config}");
    assert!(config.contains("n_nearest = \"all\"") && !config.contains("preset = \"paper\""));
    // The same cells on one thread: the same evaluations, to the byte.
    let again = Case::new(&strombom_world_spec(sheep));
    again.run(&["--jobs", "1"]);
    for id in [
        "mode-eval/non-curriculum/seed-03",
        "selector-eval/selector-drive-only",
        "strombom/single",
    ] {
        let table = |c: &Case| fs::read(cell(c, id).join("evaluation.parquet")).unwrap();
        assert_eq!(table(&case), table(&again), "{id}");
    }
    let report = case.shepherd(&["report"]);
    assert!(report.status.success(), "{}", text(&report));
    let claims =
        fs::read_to_string(case.dir.path().join("reports/modes/tables/claims.csv")).unwrap();
    let row = claims
        .lines()
        .find(|l| l.contains("adapt to changes in the task"))
        .unwrap_or_else(|| panic!("no adaptation row in:\n{claims}"));
    assert!(row.contains("sheep.model = strombom-2014"), "{row}");
    assert!(row.contains("Strömbom dog"), "{row}");
    // The paper's claims about herding its own sheep are not tested over other sheep.
    let mode = claims
        .lines()
        .find(|l| l.contains("mode selection without the curriculum succeeds"))
        .unwrap_or_else(|| panic!("no mode-success row in:\n{claims}"));
    assert!(
        mode.contains(
            "not testable here: the herding envs' sheep are `sheep.model = strombom-2014`"
        ),
        "{mode}"
    );
    // The header says which cells ran over the other model (the push cells did not).
    let md = fs::read_to_string(case.dir.path().join("reports/modes/report.md")).unwrap();
    assert!(
        md.contains("12 of 14 cells run over another sheep model than Eq. 2"),
        "{}",
        &md[..md.len().min(2_000)]
    );

    // An evaluation over Eq. 2 sheep of a selector trained over Strömbom's agents is refused.
    let eq2 = Case::new(&strombom_world_spec("{ preset = \"paper\" }"));
    let out = eq2.shepherd(&["run"]);
    assert!(!out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("a policy is evaluated in the world it was trained in"));
}
