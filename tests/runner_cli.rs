//! Integration tests of the `shepherd` binary on small experiment specs: every bad input
//! (exit status 2, the file, line and column, key path and value named, nothing written),
//! resuming over corrupted artifacts, crash safety under kill -9, a full disk, a read-only
//! directory, many runners on one store (claims), provenance, determinism across thread
//! counts and SIMD paths, and sharding. (One long file: a catalogue of independent cases,
//! each its own small spec, kept in one test binary because every binary links the runner
//! with polars and rerun; the shared harness is `tests/common`.)

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{assert_same_tables, files, text, Case, BIN};

/// The outputs of a run: every file but manifests (which hold timings) and locks; the
/// recordings included (cells write no Rerun file, whose SDK stamps random ids and the time).
fn outputs(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    files(dir)
        .into_iter()
        .filter(|(name, _)| !name.ends_with("manifest.json") && !name.contains(".lock"))
        .collect()
}

/// Asserts two runs' outputs are byte-identical, naming the files that differ.
fn assert_same_outputs(a: &Path, b: &Path) {
    let (a, b) = (outputs(a), outputs(b));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    let differ: Vec<&String> = a.keys().filter(|k| a[*k] != b[*k]).collect();
    assert!(differ.is_empty(), "files differ: {differ:?}");
}

/// A small valid experiment: the Strömbom dog on a few short simplified-env scenarios.
fn small_spec(experiment: &str, cells: &str) -> String {
    spec_with_env(
        experiment,
        cells,
        "preset = \"simplified\", t_max_decisions = 20",
    )
}

/// The same in the main env (about 20 ms per scenario): slow enough to interrupt.
fn slow_spec(experiment: &str, cells: &str) -> String {
    spec_with_env(experiment, cells, "preset = \"main\"")
}

fn spec_with_env(experiment: &str, cells: &str, env: &str) -> String {
    format!(
        r#"experiment = "{experiment}"

[eval_sets.herding]
scenarios = 4

[[stage]]
name = "strombom"
kind = "strombom-eval"
{cells}
[stage.params]
eval_set = "herding"
env = {{ {env} }}
"#
    )
}

const HEADER: &str = "experiment = \"bad\"\n[eval_sets.herding]\nscenarios = 2\n";

// ---- bad input ----

#[test]
fn malformed_toml_names_line_and_column() {
    let case = Case::new(&format!("{HEADER}[[stage]\nname = \"a\"\n"));
    case.refused(&["spec.toml:4:", "malformed TOML"]);
}

#[test]
fn slurm_values_that_could_leave_their_sbatch_line_are_refused() {
    // In the spec: a spec error naming the file, line and key, nothing written.
    for (key, value, why) in [
        ("partition", r#""gpu\nrm -rf ~""#, "'\\n'"),
        ("account", r#""lab; echo hi""#, "';'"),
        ("time", r#""$(date)""#, "'$'"),
        ("extra", r#"["--mem=4G", "--comment=$(id)"]"#, "'$'"),
        ("extra", r#"["--mem=4G\necho hi"]"#, "'\\n'"),
        ("extra", r#"["rm -rf ~"]"#, "starting with '-'"),
    ] {
        let case = Case::new(&format!(
            "{HEADER}[slurm]\n{key} = {value}\n[[stage]]\nname = \"s\"\nkind = \"strombom-eval\"\nparams = {{ eval_set = \"herding\" }}\n"
        ));
        case.refused(&["spec.toml:5:", &format!("slurm.{key}"), why]);
    }
    // As flags: refused before any script is written or printed, exit 2.
    let case = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"s\"\nkind = \"strombom-eval\"\nparams = {{ eval_set = \"herding\" }}\n"
    ));
    for (flag, value) in [
        ("--partition", "gpu\nrm -rf ~"),
        ("--account", "a;b"),
        ("--time", "`date`"),
        ("--sbatch-line", "--comment=$(id)"),
    ] {
        let out = case.shepherd(&["slurm", "--dry-run", &format!("{flag}={value}")]);
        assert_eq!(out.status.code(), Some(2), "{flag}: {}", text(&out));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag.trim_start_matches('-')), "{flag}: {err}");
        assert!(
            out.stdout.is_empty(),
            "{flag} printed a script: {}",
            text(&out)
        );
        assert!(!case.artifacts().exists(), "{flag} wrote artifacts");
    }
    // A legitimate setting passes.
    let out = case.shepherd(&[
        "slurm",
        "--dry-run",
        "--partition",
        "gpu-a100",
        "--sbatch-line=--constraint=\"intel&avx512\"",
    ]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("#SBATCH --partition=gpu-a100"));
}

#[test]
fn unknown_keys_are_refused_at_any_depth() {
    let top = Case::new(&format!("{HEADER}experimnt = \"typo\"\n"));
    top.refused(&["spec.toml:4:1", "`experimnt`", "unknown field `experimnt`"]);

    let deep = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\n[stage.params]\neval_set = \"herding\"\n[stage.params.env]\npreset = \"simplified\"\nn_shep = 3\n"
    ));
    deep.refused(&[
        "spec.toml:11:1",
        "`stage[0].params.env.n_shep` = 3",
        "unknown field `n_shep`",
    ]);

    let grid = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\ngrid.seed = 3\n"
    ));
    grid.refused(&["spec.toml:7:", "stage[0].grid.seed", "unknown field `seed`"]);
}

#[test]
fn wrong_types_name_the_key_and_value() {
    let seeds = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\ngrid.seeds = \"three\"\nparams.eval_set = \"herding\"\n"
    ));
    seeds.refused(&[
        "spec.toml:7:",
        "`stage[0].grid.seeds` = \"three\"",
        "invalid type",
    ]);

    let param = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\nparams.eval_set = \"herding\"\nparams.env.n_sheep = \"many\"\n"
    ));
    param.refused(&[
        "spec.toml:8:",
        "`stage[0].params.env.n_sheep` = \"many\"",
        "invalid type",
    ]);
}

#[test]
fn out_of_range_values_are_refused() {
    let scenarios = Case::new("experiment = \"bad\"\n[eval_sets.herding]\nscenarios = 0\n");
    scenarios.refused(&[
        "spec.toml:3:1",
        "`eval_sets.herding.scenarios` = 0",
        "at least 1",
    ]);

    let sheep = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\nparams.eval_set = \"herding\"\nparams.env.n_sheep = 0\n"
    ));
    sheep.refused(&[
        "spec.toml:8:",
        "`stage[0].params.env.n_sheep` = 0",
        "at least 1",
    ]);

    // A value set by a grid axis is located at the axis entry.
    let axis = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\nparams.eval_set = \"herding\"\ngrid.params.\"sheep.v_dog\" = [1.5, -2.0]\n"
    ));
    axis.refused(&[
        "spec.toml:8:",
        "stage[0].params.sheep.v_dog",
        "stage[0].grid.params.\"sheep.v_dog\"[1]",
        "-2.0",
        "> 0",
    ]);

    let set = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\nparams.eval_set = \"nowhere\"\n"
    ));
    set.refused(&[
        "spec.toml:7:",
        "`stage[0].params.eval_set` = \"nowhere\"",
        "no such eval set",
    ]);
}

#[test]
fn a_sheep_model_that_cannot_move_the_flock_is_refused() {
    let stage = |kind: &str, sheep: &str| {
        Case::new(&format!(
            "{HEADER}[[stage]]\nname = \"a\"\nkind = \"{kind}\"\nparams.eval_set = \"herding\"\nparams.sheep = {{ {sheep} }}\n"
        ))
    };
    stage("strombom-eval", "model = \"strombom-2014\", n_nearest = 50").refused(&[
        "spec.toml:8:",
        "stage[0].params.sheep.n_nearest",
        "1 <= n <= N - 1 = 49",
    ]);
    stage("strombom-eval", "model = \"strombom-2014\", n_nearest = 0")
        .refused(&["stage[0].params.sheep.n_nearest", "N - 1 = 49"]);
    stage("strombom-eval", "model = \"strombom-2014\"")
        .refused(&["spec.toml:8:", "sheep.n_nearest is required"]);
    stage("strombom-eval", "model = \"strombom-2015\"").refused(&[
        "spec.toml:8:",
        "strombom-2015",
        "strombom-2014",
    ]);
    stage(
        "strombom-eval",
        "model = \"strombom-2014\", n_nearest = 9, preset = \"paper\"",
    )
    .refused(&["spec.toml:8:", "does not apply with sheep.model"]);
    stage(
        "strombom-eval",
        "model = \"strombom-2014\", n_nearest = 9, r_dog = 0.0",
    )
    .refused(&["stage[0].params.sheep.r_dog", "> 0"]);
    stage(
        "strombom-eval",
        "model = \"strombom-2014\", n_nearest = 9, respond = \"dog-in-range\"",
    )
    .refused(&["stage[0].params.sheep.respond", "Eq. 2's sheep only"]);
    stage("strombom-eval", "n_nearest = 9").refused(&[
        "spec.toml:8:",
        "sheep.n_nearest applies only with sheep.model",
    ]);
    stage(
        "strombom-eval",
        "model = \"strombom-2014\", n_nearest = \"most\"",
    )
    .refused(&["spec.toml:8:", "\"most\"", "\"all\""]);
    // The push sub-task has one sheep, which has no neighbour to be attracted to.
    Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"push-train\"\nparams.episodes = 2\nparams.sheep = {{ model = \"strombom-2014\", n_nearest = 1 }}\n"
    ))
    .refused(&["stage[0].params.sheep.n_nearest", "N - 1 = 0"]);
}

#[test]
fn impossible_worlds_of_the_size_rules_are_refused_naming_the_cell() {
    let stage = |grid: &str, env: &str| {
        Case::new(&format!(
            "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\nparams.eval_set = \"herding\"\nparams.env = {{ {env} }}\n{grid}\n"
        ))
    };
    // N = 0 under a rule that computes L from N.
    stage(
        "grid.params.\"env.n_sheep\" = [10, 0]",
        "side_rule = \"constant-density\"",
    )
    .refused(&[
        "stage[0].params.env",
        "n_sheep = 0",
        "(cell a/env.n_sheep-0)",
    ]);
    // L ≤ 0, set by an axis.
    stage("grid.params.\"env.side\" = [200.0, 0.0]", "n_sheep = 20").refused(&[
        "stage[0].params.env.side",
        "> 0",
        "(cell a/env.side-0.0)",
    ]);
    // A goal wider than the field: R_G = √(5·5000) = 158 on L = 200.
    stage(
        "grid.params.\"env.n_sheep\" = [50, 5000]",
        "goal_rule = \"sqrt-5n\"",
    )
    .refused(&[
        "env.goal_radius",
        "must fit in the field",
        "(cell a/env.n_sheep-5000)",
    ]);
    // A rule beside the value it computes.
    stage("", "side = 100.0, side_rule = \"constant-density\"")
        .refused(&["stage[0].params.env", "give one of them, not both"]);
}

#[test]
fn learning_curve_keys_out_of_place_are_refused() {
    let spec = |params: &str| {
        Case::new(&format!(
            "{HEADER}[[stage]]\nname = \"push\"\nkind = \"push-train\"\nparams = {{ episodes = 20, {params} }}\n"
        ))
    };
    spec("eval_every = 5").refused(&[
        "spec.toml:7:",
        "`stage[0].params.eval_every` = 5",
        "needs curve_eval_set",
    ]);
    spec("curve_eval_set = \"herding\"").refused(&[
        "spec.toml:7:",
        "`stage[0].params.curve_eval_set` = \"herding\"",
        "only with eval_every > 0",
    ]);
    spec("eval_every = 50, curve_eval_set = \"herding\"").refused(&[
        "`stage[0].params.eval_every` = 50",
        "at most the run's 20 training episodes",
    ]);
    spec("eval_every = 5, curve_eval_set = \"nowhere\"").refused(&[
        "`stage[0].params.curve_eval_set` = \"nowhere\"",
        "no such eval set",
    ]);
}

#[test]
fn an_experiment_without_stages_is_refused() {
    let case = Case::new("experiment = \"empty\"\n[eval_sets.herding]\nscenarios = 2\n");
    case.refused(&["no `[[stage]]`", "nothing to run"]);
}

#[test]
fn unknown_stage_kinds_are_refused() {
    let case = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"sheep-dance\"\n"
    ));
    case.refused(&[
        "spec.toml:6:1",
        "`stage[0].kind` = \"sheep-dance\"",
        "unknown stage kind",
        "strombom-eval",
    ]);
}

#[test]
fn dependency_cycles_are_refused() {
    let stage = |name: &str, needs: &str| {
        format!("[[stage]]\nname = \"{name}\"\nkind = \"strombom-eval\"\nneeds = [\"{needs}\"]\nparams.eval_set = \"herding\"\n")
    };
    let case = Case::new(&format!(
        "{HEADER}{}{}{}",
        stage("a", "c"),
        stage("b", "a"),
        stage("c", "b")
    ));
    case.refused(&[
        "spec.toml:7:",
        "stage[0].needs",
        "dependency cycle: a → c → b → a",
    ]);
}

#[test]
fn missing_upstream_stages_are_refused() {
    let case = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\nneeds = [\"ghost\"]\n"
    ));
    case.refused(&[
        "spec.toml:7:",
        "`stage[0].needs[0]` = \"ghost\"",
        "missing upstream stage",
    ]);
    let input = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"report\"\n[[stage.inputs]]\nname = \"x\"\nfrom = \"ghost\"\n"
    ));
    input.refused(&[
        "spec.toml:9:",
        "`stage[0].inputs[0].from` = \"ghost\"",
        "missing upstream",
    ]);
}

#[test]
fn a_ranking_by_a_column_the_upstream_kind_does_not_write_is_refused() {
    let spec = |rank_by: &str| {
        format!(
            "{HEADER}[[stage]]\nname = \"base\"\nkind = \"strombom-eval\"\ngrid.seeds = 2\nparams.eval_set = \"herding\"\n\
             [[stage]]\nname = \"best\"\nkind = \"mode-train\"\n[[stage.inputs]]\nname = \"push_policy\"\nfrom = \"base\"\n\
             rank_by = \"{rank_by}\"\ntop = 1\n"
        )
    };
    Case::new(&spec("scenarios.stepz")).refused(&[
        "spec.toml:15:",
        "`stage[1].inputs[0].rank_by` = \"scenarios.stepz\"",
        "writes no such column",
        "evaluation.steps",
    ]);
    let ok = Case::new(&spec("evaluation.steps"));
    let out = ok.shepherd(&["expand"]);
    assert!(out.status.success(), "{}", text(&out));
}

#[test]
fn duplicate_cell_ids_are_refused() {
    let seeds = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\ngrid.seeds = [1, 2, 1]\nparams.eval_set = \"herding\"\n"
    ));
    seeds.refused(&[
        "spec.toml:7:",
        "stage[0].grid.seeds[2]",
        "duplicate cell id",
    ]);

    let values = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\ngrid.params.\"strombom.collect_offset\" = [0.5, 0.50]\nparams.eval_set = \"herding\"\n"
    ));
    values.refused(&[
        "stage[0].grid.params.\"strombom.collect_offset\"[1]",
        "duplicate cell id",
    ]);

    let stages = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\nparams.eval_set = \"herding\"\n[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\nparams.eval_set = \"herding\"\n"
    ));
    stages.refused(&[
        "spec.toml:9:",
        "`stage[1].name` = \"a\"",
        "duplicate stage name",
    ]);
}

#[test]
fn names_with_separators_or_dots_are_refused() {
    for name in ["../escape", "a/b", "..", "a\\\\b"] {
        let case = Case::new(&format!("experiment = \"{name}\"\n"));
        case.refused(&["spec.toml:1:1", "`experiment`", "path separators and `..`"]);
    }
    let stage = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"x/../y\"\nkind = \"strombom-eval\"\n"
    ));
    stage.refused(&["spec.toml:5:", "`stage[0].name` = \"x/../y\""]);
    let value = Case::new(&format!(
        "{HEADER}[[stage]]\nname = \"a\"\nkind = \"strombom-eval\"\nparams.eval_set = \"herding\"\ngrid.params.\"env.preset\" = [\"../main\"]\n"
    ));
    value.refused(&[
        "stage[0].grid.params.\"env.preset\"[0]",
        "cannot be part of a cell id",
    ]);
}

#[test]
fn an_unwritable_artifacts_directory_is_refused() {
    let case = Case::new(&small_spec("ok", ""));
    let blocker = case.dir.path().join("not-a-dir");
    fs::write(&blocker, "a file").unwrap();
    let out = Command::new(BIN)
        .arg("run")
        .arg(&case.spec)
        .arg("--artifacts")
        .arg(blocker.join("artifacts"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        err.contains("cannot create the artifacts directory") && err.contains("not-a-dir"),
        "{err}"
    );
    assert_eq!(fs::read(&blocker).unwrap(), b"a file");
}

#[test]
fn bad_arguments_exit_with_status_2() {
    let case = Case::new(&small_spec("ok", ""));
    for args in [&["run", "--shard", "3/2"][..], &["run", "--jobs", "0"][..]] {
        let out = case.shepherd(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out));
    }
    assert!(!case.artifacts().exists());
}

#[test]
fn kinds_prints_each_kind_s_parameters_and_refuses_an_unknown_kind() {
    let out = Command::new(BIN)
        .args(["kinds", "strombom-eval"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(printed.starts_with("## `strombom-eval`"), "{printed}");
    assert!(
        printed.contains("| `env.n_sheep` | integer | `50` | N: number of sheep. |"),
        "{printed}"
    );
    let out = Command::new(BIN)
        .args(["kinds", "no-such-kind"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("strombom-eval"), "{}", text(&out));
}

#[test]
fn evaluation_in_other_physics_than_training_fails_naming_both() {
    let spec = |eval_sheep: &str| {
        format!(
            r#"experiment = "world"
[eval_sets.push]
scenarios = 2

[[stage]]
name = "push-train"
kind = "push-train"
grid = {{ seeds = 1, conditions = ["curriculum"] }}
params = {{ episodes = 3, sheep = {{ preset = "paper-45-5" }} }}

[[stage]]
name = "push-eval"
kind = "push-eval"
params = {{ eval_set = "push"{eval_sheep} }}
[[stage.inputs]]
name = "policy"
from = "push-train"
each = true
"#
        )
    };
    let case = Case::new(&spec(""));
    let out = case.shepherd(&["run"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    for needle in [
        "push-eval/curriculum/seed-00",
        "params.sheep",
        "push-train/curriculum/seed-00",
        "config.toml",
        "r_dog = 45.0",
        "r_dog = 4.0",
    ] {
        assert!(err.contains(needle), "expected {needle:?} in: {err}");
    }
    assert!(!case
        .artifacts()
        .join("world/push-eval/curriculum/seed-00/manifest.json")
        .exists());
    fs::write(&case.spec, spec(", sheep = { preset = \"paper-45-5\" }")).unwrap();
    case.run(&[]);
}

// ---- the artifact store ----

#[test]
fn nothing_outside_a_cell_is_read_as_part_of_it() {
    let case = Case::new(&small_spec("escape", "grid.seeds = 2"));
    case.run(&[]);
    let before = outputs(&case.artifacts());
    let store = case.artifacts().join("escape/strombom");
    let outside = case.dir.path().join("outside");
    fs::create_dir_all(&outside).unwrap();
    let recomputed = |cell: &str, why: &str| {
        let verify = case.shepherd(&["verify"]);
        assert_eq!(verify.status.code(), Some(1), "{}", text(&verify));
        let said = String::from_utf8_lossy(&verify.stderr).into_owned();
        assert!(
            said.contains(&format!("MISMATCH strombom/{cell}")) && said.contains(why),
            "{said}"
        );
        let out = String::from_utf8_lossy(&case.run(&[]).stdout).into_owned();
        assert!(out.contains(&format!("recompute strombom/{cell}")), "{out}");
        assert!(outputs(&case.artifacts()) == before, "outputs changed");
        assert!(case.shepherd(&["verify"]).status.success());
    };

    // A file replaced by a symbolic link to an identical copy outside the store.
    let table = store.join("seed-00/evaluation.parquet");
    fs::copy(&table, outside.join("evaluation.parquet")).unwrap();
    fs::remove_file(&table).unwrap();
    std::os::unix::fs::symlink(outside.join("evaluation.parquet"), &table).unwrap();
    recomputed("seed-00", "unexpected entry");

    // The manifest, and then the whole cell directory, as links to identical copies.
    let manifest = store.join("seed-01/manifest.json");
    fs::copy(&manifest, outside.join("manifest.json")).unwrap();
    fs::remove_file(&manifest).unwrap();
    std::os::unix::fs::symlink(outside.join("manifest.json"), &manifest).unwrap();
    recomputed("seed-01", "symbolic link");
    let cell = store.join("seed-01");
    let copy = outside.join("seed-01");
    fs::create_dir_all(&copy).unwrap();
    for f in fs::read_dir(&cell).unwrap() {
        let f = f.unwrap();
        fs::copy(f.path(), copy.join(f.file_name())).unwrap();
    }
    fs::remove_dir_all(&cell).unwrap();
    std::os::unix::fs::symlink(&copy, &cell).unwrap();
    recomputed("seed-01", "symbolic link");

    // A manifest that names a file outside its cell: the name is not in the directory.
    let manifest = store.join("seed-00/manifest.json");
    let named = fs::read_to_string(&manifest).unwrap().replacen(
        "\"evaluation.parquet\"",
        "\"../../../outside/evaluation.parquet\"",
        1,
    );
    fs::write(&manifest, named).unwrap();
    recomputed("seed-00", "../../../outside/evaluation.parquet is missing");
}

#[test]
fn resume_recomputes_corrupted_truncated_and_changed_cells() {
    let case = Case::new(&small_spec("resume", "grid.seeds = 3"));
    case.run(&["--jobs", "2"]);
    let cell = case.artifacts().join("resume/strombom/seed-01");
    let table = cell.join("evaluation.parquet");
    let good = fs::read(&table).unwrap();
    let before = outputs(&case.artifacts());

    // Flip one byte: verify reports it, the next run recomputes that cell only.
    let mut bad = good.clone();
    bad[good.len() / 2] ^= 0xff;
    fs::write(&table, &bad).unwrap();
    let out = case.shepherd(&["verify"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let report = String::from_utf8_lossy(&out.stderr);
    assert!(
        report.contains("MISMATCH strombom/seed-01: evaluation.parquet fails its checksum"),
        "{report}"
    );
    let out = String::from_utf8_lossy(&case.run(&[]).stdout).into_owned();
    assert!(
        out.contains("recompute strombom/seed-01: evaluation.parquet fails its checksum"),
        "{out}"
    );
    assert!(
        out.contains("skip     strombom/seed-00 (complete)"),
        "{out}"
    );
    assert!(out.contains("computed 1 cells, skipped 2"), "{out}");
    assert!(outputs(&case.artifacts()) == before, "outputs changed");

    // Truncate the table, and separately the manifest.
    fs::write(&table, &good[..good.len() / 3]).unwrap();
    let manifest = case
        .artifacts()
        .join("resume/strombom/seed-02/manifest.json");
    let m = fs::read(&manifest).unwrap();
    fs::write(&manifest, &m[..m.len() / 2]).unwrap();
    let out = String::from_utf8_lossy(&case.run(&[]).stdout).into_owned();
    assert!(
        out.contains("recompute strombom/seed-01: evaluation.parquet fails"),
        "{out}"
    );
    assert!(out.contains("recompute strombom/seed-02: "), "{out}");
    assert!(out.contains("manifest.json is unreadable"), "{out}");
    assert!(outputs(&case.artifacts()) == before, "outputs changed");

    // A cell without a manifest is incomplete.
    fs::remove_file(cell.join("manifest.json")).unwrap();
    let out = String::from_utf8_lossy(&case.run(&[]).stdout).into_owned();
    assert!(
        out.contains("recompute strombom/seed-01: incomplete: no manifest.json"),
        "{out}"
    );

    // A changed config recomputes, saying so; --force recomputes everything.
    let changed = small_spec(
        "resume",
        "grid.seeds = 3\n[stage.params.strombom]\ncollect_offset = 2.0",
    );
    fs::write(&case.spec, changed).unwrap();
    let out = String::from_utf8_lossy(&case.run(&[]).stdout).into_owned();
    assert!(
        out.contains("recompute strombom/seed-00: config changed (hash "),
        "{out}"
    );
    let out = String::from_utf8_lossy(&case.run(&["--force"]).stdout).into_owned();
    assert!(out.contains("computed 3 cells, skipped 0"), "{out}");
    let out = case.shepherd(&["verify"]);
    assert!(out.status.success(), "{}", text(&out));
}

#[test]
fn cells_record_the_binary_s_revision_and_run_and_verify_name_other_revisions() {
    let case = Case::new(&small_spec("revision", ""));
    case.run(&[]);
    let manifest_path = case
        .artifacts()
        .join("revision/strombom/single/manifest.json");
    let manifest = fs::read_to_string(&manifest_path).unwrap();
    // The revision embedded at build time: this checkout's HEAD (the tests run in it).
    let head = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let head = String::from_utf8_lossy(&head.stdout).trim().to_string();
    if !head.is_empty() {
        assert!(manifest.contains(&head), "{manifest}");
    }
    // A cell made by another binary stays complete, and both commands say so.
    let other = "0123456789abcdef0123456789abcdef01234567";
    let edited = manifest.replace(
        &manifest[manifest.find("\"git_revision\"").unwrap()..]
            .split_once(',')
            .unwrap()
            .0
            .to_string(),
        &format!("\"git_revision\": \"{other}\""),
    );
    assert_ne!(edited, manifest);
    fs::write(&manifest_path, edited).unwrap();
    let out = case.run(&[]);
    let said = text(&out);
    assert!(said.contains("skipped 1 complete"), "{said}");
    assert!(said.contains("made by revision 0123456789ab"), "{said}");
    let verify = case.shepherd(&["verify"]);
    assert!(verify.status.success(), "{}", text(&verify));
    let said = text(&verify);
    assert!(said.contains("made by revision 0123456789ab"), "{said}");
    assert!(
        said.contains("1 verified cells were made by another revision"),
        "{said}"
    );
}

#[test]
fn cells_hold_config_tables_and_a_verified_manifest() {
    let case = Case::new(&small_spec(
        "layout",
        "grid.params.\"env.preset\" = [\"simplified\", \"main\"]",
    ));
    // `env` sets the preset in params already: an axis on it is refused as ambiguous.
    let out = case.shepherd(&["expand"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(String::from_utf8_lossy(&out.stderr).contains("give a value in one place"));

    let case = Case::new(&small_spec("layout", "grid.seeds = 2"));
    case.run(&[]);
    let cell = case.artifacts().join("layout/strombom/seed-00");
    let mut names: Vec<String> = fs::read_dir(&cell)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // The evaluation's table, and the recordings of its first 3 scenarios (the default K).
    assert_eq!(
        names,
        [
            "config.toml",
            "evaluation.parquet",
            "manifest.json",
            "top_view.json",
            "trajectories.mcap"
        ]
    );
    let config = fs::read_to_string(cell.join("config.toml")).unwrap();
    for resolved in [
        "n_sheep = 15",
        "t_max_decisions = 20",
        "record = 3",
        "record_every = 10",
        "v_dog = 1.5",
        "[[eval_sets]]",
    ] {
        assert!(config.contains(resolved), "{config}");
    }
    let manifest: serde_json::Value =
        serde_json::from_slice(&fs::read(cell.join("manifest.json")).unwrap()).unwrap();
    for key in [
        "config_hash",
        "seed",
        "provenance",
        "timings",
        "files",
        "outputs_digest",
    ] {
        assert!(manifest.get(key).is_some(), "{key} in {manifest}");
    }
    assert_eq!(
        manifest["provenance"]["package_version"],
        env!("CARGO_PKG_VERSION")
    );
    assert_eq!(
        manifest["files"]["config.toml"]["sha256"],
        manifest["config_hash"]
    );
    // Eval scenarios are shared: both cells list the same scenario seeds.
    let seeds = |cell: &str| {
        let path = case.artifacts().join("layout/strombom").join(cell);
        let config = fs::read_to_string(path.join("config.toml")).unwrap();
        config.split("[[eval_sets]]").nth(1).unwrap().to_string()
    };
    assert_eq!(seeds("seed-00"), seeds("seed-01"));
    assert!(!case.artifacts().join("layout/.partial").exists());
}

// ---- crash safety, many runners ----

#[test]
fn kill_9_mid_run_then_rerun_gives_identical_outputs() {
    let spec = slow_spec("crash", "grid.seeds = 8");
    let reference = Case::new(&spec);
    reference.run(&["--jobs", "2"]);

    let case = Case::new(&spec);
    for kill_after in [1, 4] {
        let mut child = Command::new(BIN)
            .arg("run")
            .arg(&case.spec)
            .args(["--jobs", "2", "--artifacts"])
            .arg(case.artifacts())
            .stdout(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let stage = case.artifacts().join("crash/strombom");
        loop {
            let done = fs::read_dir(&stage)
                .map(|d| {
                    d.filter(|e| e.as_ref().unwrap().path().join("manifest.json").exists())
                        .count()
                })
                .unwrap_or(0);
            if done >= kill_after || start.elapsed() > Duration::from_secs(60) {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
    }
    let out = String::from_utf8_lossy(&case.run(&["--jobs", "1"]).stdout).into_owned();
    assert!(out.contains("skip"), "some cells survived the kills: {out}");
    assert!(
        !out.contains("computed 0 cells"),
        "the kills interrupted the run: {out}"
    );
    assert_same_outputs(&case.artifacts(), &reference.artifacts());
    assert!(case.shepherd(&["verify"]).status.success());
    assert!(!case.artifacts().join("crash/.partial").exists());
}

#[test]
fn a_full_disk_names_the_file_leaves_no_complete_cell_and_the_rerun_matches() {
    // The file-size limit stands in for a full disk: writes past 2 KiB fail with EFBIG
    // (SIGXFSZ ignored), as they would with ENOSPC.
    // `record = 0` lands in the trailing `[stage.params]`.
    let spec = format!("{}record = 0\n", small_spec("full", "grid.seeds = 2"))
        .replace("scenarios = 4", "scenarios = 60");
    let case = Case::new(&spec);
    let limited = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f 2; exec \"{BIN}\" run \"$0\" --artifacts \"$1\" --jobs 1"
        ))
        .arg(&case.spec)
        .arg(case.artifacts())
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(limited.status.code(), Some(1), "{}", text(&limited));
    let err = String::from_utf8_lossy(&limited.stderr);
    assert!(
        err.contains("cannot write") && err.contains(".partial/strombom/seed-0"),
        "names the file: {err}"
    );
    let complete: Vec<String> = files(&case.artifacts())
        .into_keys()
        .filter(|f| f.ends_with("manifest.json"))
        .collect();
    assert!(complete.is_empty(), "no cell looks complete: {complete:?}");
    // Space is back: the run resumes and writes what an undisturbed run writes.
    case.run(&[]);
    let fresh = Case::new(&spec);
    fresh.run(&[]);
    assert_same_outputs(&case.artifacts(), &fresh.artifacts());
}

/// Sets `dir` and everything below it read-only (`true`) or writable again.
fn set_read_only(dir: &Path, read_only: bool) {
    use std::os::unix::fs::PermissionsExt;
    for entry in walk(dir) {
        let mode = if entry.is_dir() { 0o755 } else { 0o644 };
        let mode = if read_only { mode & 0o555 } else { mode };
        fs::set_permissions(&entry, fs::Permissions::from_mode(mode)).unwrap();
    }
}

/// `dir` and every path below it, directories after their contents.
fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if dir.is_dir() {
        for entry in fs::read_dir(dir).unwrap() {
            out.extend(walk(&entry.unwrap().path()));
        }
    }
    out.push(dir.to_path_buf());
    out
}

#[test]
fn a_read_only_artifacts_directory_is_refused_by_name_and_the_run_resumes() {
    let spec = small_spec("readonly", "grid.seeds = 2");
    let case = Case::new(&spec);
    case.run(&[]);
    let experiment = case.artifacts().join("readonly");
    fs::remove_dir_all(experiment.join("strombom/seed-01")).unwrap();
    let before = files(&case.artifacts());
    set_read_only(&experiment, true);
    // Root ignores file modes; without CAP_DAC_OVERRIDE it meets them as a user would.
    let as_user = if running_as_root() {
        "setpriv --bounding-set=-dac_override,-dac_read_search "
    } else {
        ""
    };
    let refused = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "exec {as_user}\"{BIN}\" run \"$0\" --artifacts \"$1\" --jobs 1"
        ))
        .arg(&case.spec)
        .arg(case.artifacts())
        .stdin(Stdio::null())
        .output()
        .unwrap();
    set_read_only(&experiment, false);
    assert_eq!(refused.status.code(), Some(2), "{}", text(&refused));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains(&experiment.display().to_string()) && err.contains("ermission denied"),
        "names the directory and the reason: {err}"
    );
    assert_eq!(
        files(&case.artifacts()),
        before,
        "nothing was written or removed"
    );
    // Writable again: the run computes the missing cell and matches an undisturbed run.
    let out = case.run(&[]);
    assert!(text(&out).contains("computed 1 cells"), "{}", text(&out));
    let fresh = Case::new(&spec);
    fresh.run(&[]);
    assert_same_outputs(&case.artifacts(), &fresh.artifacts());
}

/// Whether the tests run as root (CI containers do).
fn running_as_root() -> bool {
    let out = Command::new("id").arg("-u").output().unwrap();
    String::from_utf8_lossy(&out.stdout).trim() == "0"
}

/// The cells a run's output says it computed (`done     <cell>  …`).
fn computed_cells(out: &std::process::Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.strip_prefix("done     "))
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect()
}

#[test]
fn two_runners_on_one_store_compute_each_cell_once_and_match_one_runner() {
    let shared = tempfile::tempdir().unwrap();
    let spawn = || {
        let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/quick.toml");
        Command::new(BIN)
            .arg("run")
            .arg(spec)
            .args(["--jobs", "1", "--artifacts"])
            .arg(shared.path().join("artifacts"))
            .current_dir(shared.path())
            .env_remove("SHEPHERD_SIMD")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert!(a.status.success(), "{}", text(&a));
    assert!(b.status.success(), "{}", text(&b));
    let (done_a, done_b) = (computed_cells(&a), computed_cells(&b));
    let twice: Vec<&String> = done_a.iter().filter(|c| done_b.contains(c)).collect();
    assert!(twice.is_empty(), "computed by both runners: {twice:?}");
    let single = tempfile::tempdir().unwrap();
    let one = run_quick(single.path(), None);
    assert!(one.status.success(), "{}", text(&one));
    assert_eq!(
        done_a.len() + done_b.len(),
        computed_cells(&one).len(),
        "together the two runners computed every cell"
    );
    assert_same_tables(
        &shared.path().join("artifacts"),
        &single.path().join("artifacts"),
        50,
    );
    assert!(!shared.path().join("artifacts/quick/.claims").exists());
}

#[test]
fn a_cell_claimed_by_a_live_runner_is_waited_for_then_taken_over_when_it_dies() {
    let case = Case::new(&small_spec("claims", "grid.seeds = 2"));
    // A live process (this test's child `sleep`) holds seed-01's claim.
    let mut holder = Command::new("sleep").arg("30").spawn().unwrap();
    let stat = fs::read_to_string(format!("/proc/{}/stat", holder.id())).unwrap();
    let start: u64 = stat[stat.rfind(')').unwrap() + 1..]
        .split_whitespace()
        .nth(19)
        .unwrap()
        .parse()
        .unwrap();
    let claim = case
        .artifacts()
        .join("claims/.claims/strombom/seed-01.claim");
    fs::create_dir_all(claim.parent().unwrap()).unwrap();
    let host = fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    fs::write(
        &claim,
        format!(
            r#"{{"host":"{}","pid":{},"process_start":{start},"claimed_unix_s":0.0}}"#,
            host.trim(),
            holder.id()
        ),
    )
    .unwrap();
    let waiting = Command::new(BIN)
        .arg("run")
        .arg(&case.spec)
        .args(["--jobs", "1", "--artifacts"])
        .arg(case.artifacts())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    // The runner computes seed-00, then waits on seed-01 while its holder lives.
    let done = case
        .artifacts()
        .join("claims/strombom/seed-00/manifest.json");
    let start_wait = Instant::now();
    while !done.exists() && start_wait.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    assert!(!case.artifacts().join("claims/strombom/seed-01").exists());
    holder.kill().unwrap();
    holder.wait().unwrap();
    let out = waiting.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let said = text(&out);
    assert!(
        said.contains("wait     strombom/seed-01: claimed by pid"),
        "{said}"
    );
    assert!(
        said.contains("take over strombom/seed-01:") && said.contains("has exited"),
        "{said}"
    );
    assert!(case.shepherd(&["verify"]).status.success());
}

// ---- determinism, sharding ----

#[test]
fn one_and_two_threads_give_identical_tables() {
    let spec = small_spec(
        "det",
        "grid.seeds = 3\ngrid.params.\"strombom.collect_offset\" = [1.0, 3.0]",
    );
    let one = Case::new(&spec);
    let two = Case::new(&spec);
    one.run(&["--jobs", "1"]);
    two.run(&["--jobs", "2"]);
    let tables = outputs(&one.artifacts());
    assert_eq!(tables.keys().filter(|k| k.ends_with(".parquet")).count(), 6);
    assert_same_outputs(&one.artifacts(), &two.artifacts());
}

#[test]
fn shards_partition_the_cells_and_match_an_unsharded_run() {
    let spec = format!(
        "{}\n[[stage]]\nname = \"after\"\nkind = \"strombom-eval\"\nneeds = [\"strombom\"]\nparams.eval_set = \"herding\"\nparams.env.t_max_decisions = 10\n",
        small_spec("shards", "grid.seeds = 5")
    );
    let whole = Case::new(&spec);
    whole.run(&[]);
    let sharded = Case::new(&spec);
    let stage = sharded.artifacts().join("shards/strombom");
    let cells = |dir: &Path| -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .map(|d| {
                d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        v.sort();
        v
    };
    let out = String::from_utf8_lossy(&sharded.run(&["--shard", "1/2"]).stdout).into_owned();
    let first = cells(&stage);
    assert_eq!(first, ["seed-00", "seed-02", "seed-04"], "{out}");
    assert!(out.contains("waiting: stage after"), "{out}");
    sharded.run(&["--shard", "2/2"]);
    let both = cells(&stage);
    assert_eq!(both.len(), 5);
    assert!(first.iter().all(|c| both.contains(c)));
    // The dependent stage's one cell (plan position 5) belongs to shard 2/2, which ran
    // after shard 1 completed its part: everything is there, identical to one run.
    assert_same_outputs(&sharded.artifacts(), &whole.artifacts());
}

#[test]
fn expand_lists_cells_and_counts_without_running() {
    let case = Case::new(&small_spec("exp", "grid.seeds = 12"));
    let out = case.shepherd(&["expand"]);
    assert!(out.status.success(), "{}", text(&out));
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("strombom/seed-00"), "{s}");
    assert!(s.contains("strombom/seed-11"), "{s}");
    assert!(s.contains("strombom     12"), "{s}");
    assert!(!case.artifacts().exists());
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments");
    for spec in [
        "paper.toml",
        "quick.toml",
        "push-ablations.toml",
        "readings.toml",
    ] {
        let out = Command::new(BIN)
            .arg("expand")
            .arg(root.join(spec))
            .output()
            .unwrap();
        assert!(out.status.success(), "{spec}: {}", text(&out));
    }
    let paper = Command::new(BIN)
        .arg("expand")
        .arg(root.join("paper.toml"))
        .output()
        .unwrap();
    let s = String::from_utf8_lossy(&paper.stdout);
    for (stage, count) in [
        ("push-train", "30"),
        ("push-eval", "30"),
        ("push-strombom", "1"),
        ("mode-train", "60"),
        ("mode-eval", "120"),
        ("selector-eval", "6"),
        ("strombom", "2"),
    ] {
        let listed = s.lines().any(|l| {
            let mut words = l.split_whitespace();
            words.next() == Some(stage) && words.next() == Some(count)
        });
        assert!(listed, "{stage} {count}: {s}");
    }
    assert!(
        !s.contains("record-"),
        "recordings are made by the evaluations: {s}"
    );
}

/// `shepherd run experiments/quick.toml` into `artifacts`, with `SHEPHERD_SIMD` set to
/// `simd` (unset for `None`).
fn run_quick(dir: &Path, simd: Option<&str>) -> std::process::Output {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/quick.toml");
    let mut cmd = Command::new(BIN);
    cmd.arg("run")
        .arg(spec)
        .arg("--artifacts")
        .arg(dir.join("artifacts"))
        .args(["--jobs", "2"])
        .current_dir(dir)
        .stdin(Stdio::null())
        .env_remove("SHEPHERD_SIMD");
    if let Some(simd) = simd {
        cmd.env("SHEPHERD_SIMD", simd);
    }
    cmd.output().unwrap()
}

#[test]
fn the_portable_and_the_fastest_simd_path_give_identical_tables_on_quick() {
    let (portable, fastest) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for (dir, simd) in [(&portable, Some("portable")), (&fastest, None)] {
        let out = run_quick(dir.path(), simd);
        assert!(out.status.success(), "{simd:?}: {}", text(&out));
    }
    assert_same_tables(
        &portable.path().join("artifacts"),
        &fastest.path().join("artifacts"),
        50,
    );
    // Each manifest names the path its cell ran on.
    let manifest = |dir: &Path| {
        files(&dir.join("artifacts"))
            .into_iter()
            .find(|(name, _)| name.contains("mode-train") && name.ends_with("manifest.json"))
            .map(|(_, bytes)| String::from_utf8(bytes).unwrap())
            .unwrap()
    };
    assert!(manifest(portable.path()).contains("\"simd\": \"portable\""));
    assert!(!manifest(fastest.path()).contains("\"simd\": \"portable\""));
}

#[test]
fn an_unknown_simd_path_is_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_quick(dir.path(), Some("avx1024"));
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("SHEPHERD_SIMD") && err.contains("avx1024"),
        "{err}"
    );
    assert!(!dir.path().join("artifacts").exists(), "nothing written");
}

/// A `--cell-index` task looks at its own cell and the inputs it takes, not at the whole
/// upstream stage: an `each` evaluation runs once its own policy is complete, whatever the
/// state of the stage's other policies (here never computed, then corrupted), and refuses
/// to run while its own policy is missing.
#[test]
fn a_cell_index_task_reads_only_the_inputs_it_takes() {
    let case = Case::new(
        r#"experiment = "task"
[eval_sets.one]
scenarios = 1

[[stage]]
name = "train"
kind = "push-train"
grid = { seeds = 3, conditions = ["curriculum"] }
params = { episodes = 1 }

[[stage]]
name = "eval"
kind = "push-eval"
params = { eval_set = "one" }
[[stage.inputs]]
name = "policy"
from = "train"
each = true
"#,
    );
    let complete = |stage: &str| -> Vec<String> {
        let dir = case.artifacts().join("task").join(stage);
        let mut found: Vec<String> = fs::read_dir(&dir)
            .into_iter()
            .flatten()
            .flatten()
            .flat_map(|c| fs::read_dir(c.path()).into_iter().flatten().flatten())
            .filter(|cell| cell.path().join("manifest.json").is_file())
            .map(|cell| cell.file_name().to_string_lossy().into_owned())
            .collect();
        found.sort();
        found
    };
    let task =
        |stage: &str, index: &str| case.shepherd(&["run", "--stage", stage, "--cell-index", index]);
    let out = task("eval", "2");
    assert!(!out.status.success(), "{}", text(&out));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("did not run"),
        "{}",
        text(&out)
    );
    assert!(task("train", "2").status.success());
    assert_eq!(complete("train"), ["seed-02"]);
    let out = task("eval", "2");
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(complete("eval"), ["seed-02"]);
    // Another policy of the stage, complete and then damaged: the task of seed 2 neither
    // reads nor recomputes it.
    assert!(task("train", "0").status.success());
    let policy = case
        .artifacts()
        .join("task/train/curriculum/seed-00/policy.bin");
    fs::write(&policy, b"damaged").unwrap();
    let out = task("eval", "2");
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("skip"), "{}", text(&out));
    assert_eq!(fs::read(&policy).unwrap(), b"damaged");
    // The first task planned in full and wrote the plan index, which the later ones read;
    // without it a task plans in full again and writes it back.
    let index = case.artifacts().join("task/.plan");
    assert_eq!(fs::read_dir(&index).unwrap().count(), 1);
    fs::remove_dir_all(&index).unwrap();
    let out = task("eval", "2");
    assert!(text(&out).contains("skip"), "{}", text(&out));
    assert_eq!(fs::read_dir(&index).unwrap().count(), 1);
}
