//! Integration tests of `shepherd report` and the `report` stage on small experiment
//! specs (issue 7): a Strömbom evaluation run and reported (Markdown and HTML naming the
//! stage and its cells), missing and corrupt cells named with why, a report stage whose
//! current report the command keeps, and an experiment with nothing run refused with exit
//! status 2 and nothing written.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_shepherd");

/// A temporary working directory with a spec file in it; `reports/` and `artifacts/`
/// land beside it.
struct Case {
    dir: tempfile::TempDir,
    spec: PathBuf,
}

impl Case {
    fn new(spec_text: &str) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let spec = dir.path().join("spec.toml");
        fs::write(&spec, spec_text).unwrap();
        Case { dir, spec }
    }

    fn path(&self, rel: &str) -> PathBuf {
        self.dir.path().join(rel)
    }

    fn shepherd(&self, args: &[&str]) -> Output {
        Command::new(BIN)
            .arg(args[0])
            .arg(&self.spec)
            .args(&args[1..])
            .current_dir(self.dir.path())
            .stdin(Stdio::null())
            .output()
            .unwrap()
    }

    fn ok(&self, args: &[&str]) -> String {
        let out = self.shepherd(args);
        assert!(out.status.success(), "{args:?} failed: {}", text(&out));
        String::from_utf8_lossy(&out.stdout).into_owned()
    }
}

fn text(out: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn read(path: &Path) -> String {
    fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The Strömbom dog on 3 short simplified-env scenarios, two replicates; `extra` adds
/// stages.
fn spec(experiment: &str, extra: &str) -> String {
    format!(
        r#"experiment = "{experiment}"

[eval_sets.herding]
scenarios = 3

[[stage]]
name = "baseline"
kind = "strombom-eval"
grid.seeds = 2
[stage.params]
eval_set = "herding"
env = {{ preset = "simplified", t_max_decisions = 20 }}
{extra}"#
    )
}

const REPORT_STAGE: &str =
    "\n[[stage]]\nname = \"summary\"\nkind = \"report\"\nneeds = [\"baseline\"]\n";

#[test]
fn a_strombom_run_is_reported_in_markdown_and_html() {
    let case = Case::new(&spec("tiny", ""));
    case.ok(&["run"]);
    let out = case.ok(&["report"]);
    assert!(out.contains("report written to reports/tiny"), "{out}");
    assert!(out.contains("2 cells used"), "{out}");
    assert!(out.contains("elapsed wall time in the report"), "{out}");
    assert!(out.contains("core-hours"), "{out}");
    assert!(out.contains("0 cells missing"), "{out}");

    let dir = case.path("reports/tiny");
    let md = read(&dir.join("report.md"));
    let html = read(&dir.join("report.html"));
    for doc in [&md, &html] {
        assert!(doc.contains("tiny"), "names the experiment");
        assert!(doc.contains("baseline/seed-00"), "names the cells");
        assert!(doc.contains("baseline/seed-01"));
        assert!(doc.contains("strombom-eval"), "names the stage's kind");
        assert!(doc.contains("logical CPUs"), "states the machine");
    }
    // The resolved params, flattened, are the configuration shown.
    assert!(md.contains("env.t_max_decisions"), "{md}");
    let tables: Vec<String> = fs::read_dir(dir.join("tables"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(tables.iter().any(|t| t == "strombom.csv"), "{tables:?}");
    assert!(read(&dir.join("tables/cells.csv")).contains("baseline/seed-01"));

    // --out writes elsewhere.
    let out = case.ok(&["report", "--out", "elsewhere"]);
    assert!(out.contains("report written to elsewhere"), "{out}");
    assert!(case.path("elsewhere/report.html").is_file());
}

#[test]
fn missing_and_corrupt_cells_are_named_with_why() {
    let case = Case::new(&spec("holes", ""));
    case.ok(&["run"]);

    // A flipped byte: the store's checksum check names it, the report leaves it out.
    let table = case.path("artifacts/holes/baseline/seed-00/evaluation.parquet");
    let mut bytes = fs::read(&table).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0xff;
    fs::write(&table, bytes).unwrap();
    let out = case.ok(&["report"]);
    assert!(out.contains("1 cells used"), "{out}");
    assert!(
        out.contains("missing  baseline/seed-00: corrupt: evaluation.parquet fails its checksum"),
        "{out}"
    );
    let md = read(&case.path("reports/holes/report.md"));
    let section = md
        .split("## Missing or incomplete cells")
        .nth(1)
        .expect("a missing-cells section");
    let section = &section[..section.find("\n## ").unwrap_or(section.len())];
    assert!(section.contains("`baseline/seed-00`"), "{md}");
    assert!(!section.contains("`baseline/seed-01`"), "{md}");
    assert!(read(&case.path("reports/holes/report.html")).contains("baseline/seed-00"));

    // The other cell gone too: no complete cell, refused with the store's reasons.
    fs::remove_dir_all(case.path("artifacts/holes/baseline/seed-01")).unwrap();
    let out = case.shepherd(&["report"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no complete cell"), "{err}");
    assert!(
        err.contains("baseline/seed-00: corrupt: evaluation.parquet fails"),
        "{err}"
    );
    assert!(err.contains("baseline/seed-01: not run"), "{err}");
}

#[test]
fn the_report_stage_writes_the_report_and_the_command_keeps_it_only_while_cells_and_code_are_current(
) {
    let case = Case::new(&spec("staged", REPORT_STAGE));
    let out = case.ok(&["run"]);
    assert!(out.contains("computed 3 cells"), "{out}");
    let record: serde_json::Value = serde_json::from_str(&read(
        &case.path("artifacts/staged/summary/single/report.json"),
    ))
    .unwrap();
    assert_eq!(record["out_dir"], "reports/staged");
    assert_eq!(record["cells_read"].as_array().unwrap().len(), 2);
    assert!(record["files"]
        .as_array()
        .unwrap()
        .iter()
        .any(|f| f == "report.md"));
    let md = case.path("reports/staged/report.md");
    assert!(read(&md).contains("baseline/seed-01"));

    // Nothing changed: the command keeps the stage's report.
    let before = fs::metadata(&md).unwrap().modified().unwrap();
    let out = case.ok(&["report"]);
    assert!(
        out.contains("is current (written by stage cell summary/single); kept"),
        "{out}"
    );
    assert_eq!(fs::metadata(&md).unwrap().modified().unwrap(), before);
    assert!(case.shepherd(&["verify"]).status.success());

    // The report as other rendering code would have written it (a caption changed, its
    // sources' digest with it): the cells are the same, yet the command rewrites it.
    let current = read(&md);
    let at = current
        .find(", sources ")
        .expect("the report names its renderer's sources")
        + ", sources ".len();
    let digest = &current[at..at + 16];
    assert!(digest.chars().all(|c| c.is_ascii_hexdigit()), "{digest}");
    let edited = current.replace(digest, "0000000000000000").replace(
        "Reproduction of Hussein",
        "A caption of older code: Hussein",
    );
    assert_ne!(edited, current);
    fs::write(&md, &edited).unwrap();
    let out = case.ok(&["report"]);
    assert!(out.contains("report written to reports/staged"), "{out}");
    assert_eq!(read(&md), current, "the report is the current code's again");
    let out = case.ok(&["report"]);
    assert!(out.contains("kept"), "{out}");

    // A cell recomputed to the same bytes by another build: the digests are the same, the
    // revisions the header names are not, so the command rewrites the report.
    let manifest = case.path("artifacts/staged/baseline/seed-00/manifest.json");
    let mut m: serde_json::Value = serde_json::from_str(&read(&manifest)).unwrap();
    m["provenance"]["git_revision"] = "0123456789abcdef0123456789abcdef01234567".into();
    m["provenance"]["git_dirty"] = false.into();
    fs::write(&manifest, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    let out = case.ok(&["report"]);
    assert!(out.contains("report written to reports/staged"), "{out}");
    assert!(
        read(&md).contains("0123456789abcdef0123456789abcdef01234567 (1 cells)"),
        "the header names the new revision"
    );
    let out = case.ok(&["report"]);
    assert!(out.contains("kept"), "{out}");

    // A cell gone: the record is out of date, the command writes a fresh report.
    fs::remove_dir_all(case.path("artifacts/staged/baseline/seed-00")).unwrap();
    let out = case.ok(&["report"]);
    assert!(out.contains("report written to reports/staged"), "{out}");
    assert!(out.contains("missing  baseline/seed-00: not run"), "{out}");
}

#[test]
fn a_run_into_another_artifacts_directory_reports_beside_it_not_into_the_working_directory() {
    let case = Case::new(&spec("staged", REPORT_STAGE));
    let out = case.ok(&["run", "--artifacts", "scratch/store"]);
    assert!(out.contains("computed 3 cells"), "{out}");
    assert!(case.path("scratch/reports/staged/report.md").is_file());
    assert!(
        !case.path("reports").exists(),
        "the working directory's reports/ was written"
    );
    let out = case.ok(&["report", "--artifacts", "scratch/store"]);
    assert!(out.contains("scratch/reports/staged"), "{out}");
    assert!(!case.path("reports").exists());
}

#[test]
fn nothing_run_is_refused_and_nothing_is_written() {
    let case = Case::new(&spec("empty", REPORT_STAGE));
    let out = case.shepherd(&["report"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.starts_with("error: no report written"), "{err}");
    assert!(
        err.contains("experiment `empty` has no complete cell to report on"),
        "{err}"
    );
    assert!(err.contains("baseline/seed-00"), "{err}");
    assert!(
        !case.path("reports").exists(),
        "a report directory was made"
    );
    assert!(
        !case.path("artifacts").exists(),
        "an artifacts directory was made"
    );
}

/// Strömbom et al. (2014)'s model, small: a two-N map with tracks, a two-point distance
/// study, reported as the map, its boundary, the distance table and the figures; the map's
/// counts are the cells' runs; a bad n or distance is refused before anything runs.
#[test]
fn the_strombom_2014_model_is_run_and_reported_as_a_success_map() {
    use polars::prelude::SerReader;
    let spec = r#"experiment = "s2014"

[eval_sets.map]
scenarios = 4

[[stage]]
name = "map-n10"
kind = "strombom-2014"
params = { eval_set = "map", n_agents = 10, max_steps = 1500, tracks = true }
grid.params = { n_nearest = [1, 9] }

[[stage]]
name = "map-n12"
kind = "strombom-2014"
params = { eval_set = "map", n_agents = 12, max_steps = 1500 }
grid.params = { n_nearest = [1, 11] }

[[stage]]
name = "distance"
kind = "strombom-2014"
params = { eval_set = "map", n_agents = 10, n_nearest = 9, start = "distance", max_steps = 1500 }
grid.params = { distance = [20.0, 60.0] }
"#;
    let case = Case::new(spec);
    case.ok(&["run"]);
    case.ok(&["report"]);
    let dir = case.path("reports/s2014");
    let md = read(&dir.join("report.md"));
    assert!(md.contains("Strömbom et al. (2014)'s own model"), "{md}");
    for f in [
        "fig_strombom_2014_map.svg",
        "fig_strombom_2014_distance.png",
    ] {
        assert!(dir.join("figures").join(f).is_file(), "{f}");
    }
    let map = read(&dir.join("tables/strombom_2014_map.csv"));
    let rows: Vec<&str> = map.lines().skip(1).collect();
    assert_eq!(rows.len(), 4, "{map}");
    assert!(
        rows.iter()
            .all(|r| r.starts_with("table1 · max_steps = 1500,")),
        "{map}"
    );
    // The herded counts of N = 10 are the `success` counts of its cells' tables.
    let column = |k: usize| -> Vec<String> {
        rows.iter()
            .filter(|r| r.split(',').nth(1) == Some("10"))
            .map(|r| r.split(',').nth(k).unwrap().to_string())
            .collect()
    };
    let herded: usize = column(4).iter().map(|v| v.parse::<usize>().unwrap()).sum();
    let mut counted = 0;
    let stage = case.path("artifacts/s2014/map-n10");
    for cell in fs::read_dir(&stage).unwrap() {
        let file = fs::File::open(cell.unwrap().path().join("runs.parquet")).unwrap();
        let frame = polars::prelude::ParquetReader::new(file).finish().unwrap();
        counted += frame.column("success").unwrap().bool().unwrap().num_trues();
    }
    assert_eq!(herded, counted, "{map}");
    assert_eq!(column(3), ["4", "4"], "{map}");
    let distance = read(&dir.join("tables/strombom_2014_distance.csv"));
    assert_eq!(distance.lines().count(), 3, "{distance}");
    assert!(
        read(&dir.join("tables/strombom_2014_boundary.csv"))
            .lines()
            .count()
            == 3
    );

    for (bad, needle) in [
        ("n_nearest = [1, 10]", "n_nearest"),
        ("n_nearest = [1], distance = [5.0]", "distance"),
        ("n_nearest = [1], r_s = [0.0]", "r_s"),
    ] {
        let case = Case::new(&spec.replacen("n_nearest = [1, 9]", bad, 1));
        let out = case.shepherd(&["run"]);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(needle),
            "{}",
            text(&out)
        );
        assert!(!case.path("artifacts").exists());
    }
}
