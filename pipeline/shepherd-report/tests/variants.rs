//! Variants, reference selectors, the optional columns and Table 1's readings: the report
//! keeps parameter axes and stages apart, pairs the learned selector with the references
//! per scenario (numbers checked by hand), and regenerates docs/model.md §1's evidence table.

mod synthetic;

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

use shepherd_report::{ExperimentInput, ReportOptions};
use synthetic::variants;
use synthetic::written::write_report_with;

fn quick() -> ReportOptions {
    ReportOptions {
        bootstrap_resamples: 500,
        ..ReportOptions::default()
    }
}

/// RFC 4180 fields (quoted fields may hold commas).
fn parse_line(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// A CSV table as rows of header → value.
fn table(dir: &Path, stem: &str) -> Vec<BTreeMap<String, String>> {
    let text = fs::read_to_string(dir.join(format!("tables/{stem}.csv")))
        .unwrap_or_else(|_| panic!("tables/{stem}.csv is written"));
    let mut lines = text.lines();
    let header = parse_line(lines.next().expect("a header"));
    lines
        .map(|l| header.iter().cloned().zip(parse_line(l)).collect())
        .collect()
}

fn num(row: &BTreeMap<String, String>, column: &str) -> f64 {
    row.get(column)
        .unwrap_or_else(|| panic!("column {column} in {row:?}"))
        .parse()
        .unwrap_or(f64::NAN)
}

#[track_caller]
fn close(a: f64, b: f64) {
    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
}

fn report(input: &ExperimentInput) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().expect("a temp dir");
    let summary = write_report_with(input, dir.path(), &quick()).expect("the report is written");
    let md = fs::read_to_string(summary.report_md).unwrap();
    (dir, md)
}

#[test]
fn the_paired_table_matches_the_hand_computed_case() {
    let (dir, md) = report(&variants::paired_case());
    let rows = table(dir.path(), "selector_paired");
    let find = |reference: &str, metric: &str| {
        rows.iter()
            .find(|r| {
                r["learned"] == "curriculum" && r["reference"] == reference && r["metric"] == metric
            })
            .unwrap_or_else(|| panic!("a row for {reference}, {metric}"))
            .clone()
    };
    // Run level: each learned run's mean against drive-only's per-scenario means
    // [100, 100, 200/3, 100] (mean 275/3): both runs solve 3 of 4, so both differ by
    // 75 − 275/3 = −50/3 and the difference has no variance.
    let s = find("drive-only", "success rate (%)");
    assert_eq!((s["runs"].as_str(), s["scenarios"].as_str()), ("2", "4"));
    close(num(&s, "mean learned"), 75.0);
    close(num(&s, "mean reference"), (300.0 + 200.0 / 3.0) / 4.0);
    close(
        num(&s, "mean difference (learned − reference)"),
        -50.0 / 3.0,
    );
    // Two runs are fewer than five: no test, whatever the p.
    assert_eq!(s["verdict"], "not tested (fewer than 5 runs)");
    assert_eq!(s["Holm p"], "", "not a member of the family: {s:?}");
    // Steps (no budget recorded, so failures count as run): learned runs 1025 and 1060
    // against drive-only's (500 + 4250/3)/4; differences 545.83 and 580.83: mean 1690/3,
    // SE = 35/2, t = (1690/3)/(35/2), df = 1.
    let t = find(
        "drive-only",
        "steps to the goal (a failure at the full budget)",
    );
    close(num(&t, "mean learned"), 1042.5);
    close(num(&t, "mean reference"), (500.0 + 4250.0 / 3.0) / 4.0);
    close(
        num(&t, "mean difference (learned − reference)"),
        1690.0 / 3.0,
    );
    close(num(&t, "t"), (1690.0 / 3.0) / 17.5);
    close(num(&t, "df"), 1.0);
    assert_eq!(t["verdict"], "not tested (fewer than 5 runs)");
    assert!(
        md.contains("curriculum: against drive-only (drive-only): success not tested (fewer than 5 runs) (mean difference −16.67 points"),
        "{md}"
    );
    // The reference selector is three runs, one per push policy.
    let summary = table(dir.path(), "selector_summary");
    let drive_only = summary.iter().find(|r| r["group"] == "drive-only").unwrap();
    assert_eq!(drive_only["runs"], "3");
    close(num(drive_only, "success (%)"), 100.0 * 11.0 / 12.0);
}

#[test]
fn push_ablation_stages_are_three_variants_not_one_pool() {
    let (dir, md) = report(&variants::push_ablations_like());
    let rows = table(dir.path(), "push_evaluation");
    let success: BTreeMap<String, f64> = rows
        .iter()
        .filter(|r| r["metric"] == "success rate (%)")
        .map(|r| (r["group"].clone(), num(r, "mean")))
        .collect();
    let groups: Vec<&str> = success.keys().map(String::as_str).collect();
    assert_eq!(
        groups,
        [
            "curriculum · push-eval-frame",
            "curriculum · push-eval-frame-walls",
            "curriculum · push-eval-raw-eq3",
            "non-curriculum · push-eval-frame",
            "non-curriculum · push-eval-frame-walls",
            "non-curriculum · push-eval-raw-eq3",
        ]
    );
    assert!(
        success["curriculum · push-eval-frame-walls"] > success["curriculum · push-eval-raw-eq3"]
    );
    for r in rows.iter().filter(|r| r["metric"] == "success rate (%)") {
        assert_eq!(r["runs"], "2", "{r:?}");
    }
    // Curriculum vs non-curriculum within each stage, never across.
    let cmp = table(dir.path(), "push_comparisons");
    let pairs: Vec<(String, String)> = cmp
        .iter()
        .filter(|r| r["metric"] == "success rate (%)")
        .map(|r| (r["A"].clone(), r["B"].clone()))
        .collect();
    assert_eq!(pairs.len(), 3);
    for (a, b) in pairs {
        assert_eq!(a.replace("curriculum", "non-curriculum"), b);
    }
    let training = table(dir.path(), "push_training");
    assert!(training
        .iter()
        .any(|r| r["group"] == "curriculum · push-train-raw-eq3"));
    // No default push-eval stage: the paper's push rows have no number of ours.
    let paper = table(dir.path(), "paper_comparison");
    let push = paper.iter().find(|r| r["sub-task"] == "push").unwrap();
    assert_eq!(
        (push["group"].as_str(), push["ours: mean"].as_str()),
        ("curriculum", "")
    );
    assert!(md.contains("Not run yet: the experiment has no `mode-eval` cell."));
}

#[test]
fn variants_selectors_and_greedy_are_reported_apart() {
    let (dir, md) = report(&variants::paper_like());
    assert!(md.contains(
        "Mode selection faithful and improved, sampled and greedy, beside the reference selectors. \
         Table 1 (docs/model.md §1) is read as `paper` (reading B"
    ));
    let faithful = "curriculum · actions=sample · options.drive_offset=0.0";
    let paper = table(dir.path(), "paper_comparison");
    let mode: Vec<(String, String, String)> = paper
        .iter()
        .filter(|r| r["sub-task"] == "mode, main env" && r["quantity"] == "success (%)")
        .map(|r| {
            (
                r["group"].clone(),
                r["variant's role"].clone(),
                r["paper: mean"].clone(),
            )
        })
        .collect();
    assert_eq!(mode[0].0, faithful);
    assert!(mode[0].1.starts_with("faithful") && mode[0].2 == "94.7");
    let roles: Vec<&str> = mode
        .iter()
        .map(|m| m.1.split(' ').next().unwrap())
        .collect();
    assert_eq!(
        roles,
        [
            "faithful",
            "faithful",
            "greedy",
            "greedy",
            "improved:",
            "improved:",
            "improved:",
            "improved:"
        ]
    );
    assert!(mode
        .iter()
        .filter(|m| m.1.starts_with("improved"))
        .all(|m| m.2.is_empty()));

    let summary = table(dir.path(), "mode_evaluation_main");
    for g in [
        faithful,
        "drive-only · options.drive_offset=0.2",
        "uniform · options.drive_offset=0.0",
        "Strömbom",
    ] {
        assert!(
            summary.iter().any(|r| r["group"] == g),
            "{g} in the main-env summary"
        );
    }
    let comparisons = table(dir.path(), "mode_comparisons_main");
    for r in comparisons.iter().filter(|r| r["unit"] == "runs") {
        assert_eq!(r["A"].replace("curriculum", "non-curriculum"), r["B"]);
    }
    assert_eq!(
        comparisons
            .iter()
            .filter(|r| r["unit"] == "runs" && r["metric"] == "success rate (%)")
            .count(),
        4
    );

    // Pairs only within a drive offset: the improved learner meets drive-only at 0.2.
    let paired = table(dir.path(), "selector_paired");
    for r in &paired {
        let offset = |label: &str| label.contains("drive_offset=0.2");
        if r["reference"] != "Strömbom" {
            assert_eq!(offset(&r["learned"]), offset(&r["reference"]), "{r:?}");
        }
    }
    assert_eq!(
        paired.len(),
        8 * 4 * 2,
        "8 learned groups × (3 selectors + Strömbom) × 2 metrics"
    );

    let gain = table(dir.path(), "selector_offset_gain");
    assert_eq!(gain.len(), 4 * 2, "4 improved groups × 2 metrics");
    for r in &gain {
        close(
            num(r, "gain (learned k − learned 0)"),
            num(r, "offset (drive-only k − drive-only 0)")
                + num(r, "mode selection at k (learned k − drive-only k)")
                - num(r, "mode selection at 0 (learned 0 − drive-only 0)"),
        );
    }

    // Fig 4's table holds the reference selectors too; collect-only always collects.
    let shares = table(dir.path(), "mode_decisions");
    let collect_only: Vec<f64> = shares
        .iter()
        .filter(|r| r["group"] == "collect-only · options.drive_offset=0.0")
        .map(|r| num(r, "collect share of decisions (%)"))
        .filter(|v| !v.is_nan())
        .collect();
    assert!(!collect_only.is_empty());

    // Why greedy fails: one-step options, repeats and limits, greedy beside sampled.
    let choices = table(dir.path(), "mode_choices");
    let row = |g: &str| choices.iter().find(|r| r["group"] == g).unwrap().clone();
    let greedy = row("curriculum · actions=greedy · options.drive_offset=0.0");
    close(num(&greedy, "one-step options (%)"), 100.0 * 5.0 / 6.0);
    close(num(&greedy, "decisions repeating the previous (%)"), 100.0);
    close(num(&greedy, "longest identical run, mean"), 6.0);
    assert_eq!(greedy["failed episodes"], greedy["failed: T_max decisions"]);
    assert_eq!(greedy["failed: step budget"], "0");
    let sample = row(faithful);
    close(num(&sample, "one-step options (%)"), 0.0);
    close(num(&sample, "decisions repeating the previous (%)"), 25.0);
    assert_eq!(sample["failed episodes"], sample["failed: step budget"]);
    assert!(md.contains("Why greedy fails"));
    assert!(md.contains(
        "main env, curriculum · actions=greedy · options.drive_offset=0.0: greedy, one-step \
         options (Eq. 4 held at the start) 83.3 % of 240 options; longest run of identical \
         choices 6.0 decisions per episode on average, 6 at most; decisions repeating the \
         previous one 100.0 %; failed episodes 29, ended at T_max decisions 29, on the step \
         budget 0; sampled (curriculum · actions=sample · options.drive_offset=0.0), one-step \
         options (Eq. 4 held at the start) 0.0 % of 200 options"
    ));
    assert!(dir.path().join("figures/fig4_mode_decisions.svg").exists());
}

#[test]
fn the_readings_table_is_rebuilt_from_the_cells() {
    let (dir, md) = report(&variants::readings_like());
    assert!(md.contains("## Table 1 readings, from this experiment's cells"));
    assert!(
        md.contains("`sheep.respond` = `dog-in-range`"),
        "the header says so"
    );
    let rows = table(dir.path(), "readings");
    let keys: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r["sheep.preset"].as_str(), r["sheep.respond"].as_str()))
        .collect();
    assert_eq!(
        keys,
        [
            ("paper-45-5", "always"),
            ("paper", "always"),
            ("paper", "dog-in-range"),
            ("paper-044-5-5", "always")
        ]
    );
    let column = |c: &str| rows.iter().map(|r| num(r, c)).collect::<Vec<f64>>();
    assert_eq!(column("D⁰_aβ = R_πβ + d₀"), [46.0, 5.0, 5.0, 6.0]);
    assert_eq!(
        column("Strömbom, main: success (%)"),
        [0.0, 100.0, 25.0, 0.0]
    );
    assert_eq!(column("Strömbom, main: steps (solved)")[1], 650.0);
    assert_eq!(column("Strömbom, simplified: success (%)"), [100.0; 4]);
    assert_eq!(
        column("main-env scenarios starting as > 1 cluster (%)"),
        [75.0, 0.0, 0.0, 75.0]
    );
    assert_eq!(
        column("mode selector, main env success, curriculum (%)"),
        [50.0, 100.0, 50.0, 50.0]
    );
    let raw = column("raw Eq. 3 push training success, curriculum (%)");
    assert!(raw[0].is_finite() && raw[2].is_nan(), "{raw:?}");
    assert!(
        column("default push evaluation success, non-curriculum (%)")
            .iter()
            .all(|v| v.is_finite())
    );
    // Each reading's learned groups meet the Strömbom dog of their own reading only.
    let cmp = table(dir.path(), "mode_comparisons_main");
    for r in cmp.iter().filter(|r| r["B"].starts_with("Strömbom")) {
        let preset = |l: &str| {
            l.split("sheep.preset=")
                .nth(1)
                .map(|p| p.split(' ').next().unwrap_or("").to_string())
        };
        assert_eq!(preset(&r["A"]), preset(&r["B"]), "{r:?}");
        assert_eq!(
            r["A"].contains("dog-in-range"),
            r["B"].contains("dog-in-range"),
            "{r:?}"
        );
    }
}

#[test]
fn unknown_kinds_are_not_analysed_and_absent_columns_not_recorded() {
    let mut input = synthetic::experiment();
    let mut bench = synthetic::cell("bench", "bench-eval", "bench/single", Default::default());
    bench.tables.insert(
        "evaluation".to_string(),
        synthetic::push_eval_frame(0.5, "b", 0),
    );
    input.cells.push(bench);
    let (dir, md) = report(&input);
    assert!(
        md.contains("Not analysed (stage kinds this report does not know; their cells are listed under provenance only): kind `bench-eval`, stage `bench` (1 cell(s))."),
        "{md}"
    );
    // The old tables have no held_at_start / ended_by: said, not invented.
    assert!(md.contains("one-step options (Eq. 4 held at the start) not recorded of"));
    assert!(md.contains("on the step budget not recorded"));
    let choices = table(dir.path(), "mode_choices");
    assert!(choices.iter().all(|r| r["one-step options (%)"].is_empty()));
    // No selector-eval cell: not a missing stage of the protocol, but said in its section.
    assert!(md.contains("Not run yet: the experiment has no `selector-eval` cell."));
}

#[test]
fn a_selector_table_without_push_policy_breaks_the_contract() {
    let mut input = variants::paired_case();
    let cell = input
        .cells
        .iter_mut()
        .find(|c| c.kind == "selector-eval")
        .unwrap();
    let frame = cell.tables.get_mut("evaluation").unwrap();
    *frame = frame.drop("push_policy").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let err = write_report_with(&input, dir.path(), &quick()).unwrap_err();
    assert!(
        err.to_string().starts_with(
            "cell `selector-eval/drive-only`, table `evaluation`: column `push_policy` is missing"
        ),
        "{err}"
    );
}

#[test]
fn the_swarm_section_sorts_worlds_and_families_and_pairs_only_within_a_world() {
    let (dir, md) = report(&synthetic::swarm::swarm_like());
    assert!(
        md.contains("## Swarm size and density (beyond the paper)"),
        "{md}"
    );
    let rows = table(dir.path(), "swarm_size");
    let row = |family: &str, n: &str| {
        rows.iter()
            .find(|r| r["family"] == family && r["N"] == n)
            .unwrap_or_else(|| panic!("a row for {family} at N = {n}: {rows:?}"))
            .clone()
    };
    let transferred = "curriculum, trained at N = 50";
    close(num(&row(transferred, "200"), "success (%)"), 100.0);
    close(num(&row(transferred, "200"), "steps, solved"), 1000.0);
    close(
        num(&row("curriculum, trained at N = 200", "200"), "success (%)"),
        50.0,
    );
    close(num(&row("Strömbom", "200"), "success (%)"), 0.0);
    assert_eq!(row("Strömbom", "50")["density"], "Table 3 (main)");
    assert_eq!(row(transferred, "200")["density"], "constant");
    // Paired within the world only, run by run: at N = 200 each of the five transferred
    // runs solves every scenario the Strömbom dog fails, +100 points without variance
    // (t = ∞, p = 0, as scipy); at N = 50 they are equal on every scenario, which is
    // equivalence within ±2 points, never a "better".
    let paired = table(dir.path(), "swarm_paired");
    let at = |n: &str, metric: &str| {
        paired
            .iter()
            .find(|r| {
                r["family"] == transferred
                    && r["against"] == "Strömbom"
                    && r["N"] == n
                    && r["metric"] == metric
            })
            .unwrap_or_else(|| panic!("a paired row at N = {n}, {metric}"))
            .clone()
    };
    let s = at("200", "success rate (%)");
    close(num(&s, "mean difference"), 100.0);
    assert_eq!(s["runs"], "5");
    assert_eq!(s["verdict"], "better");
    close(num(&s, "Holm p"), 0.0);
    assert_eq!(at("50", "success rate (%)")["verdict"], "equivalent");
    // Three learned (family, world) points, each against its own world's dog, two metrics.
    assert_eq!(paired.len(), 6, "{paired:?}");
    // The transfer: trained at 200 against trained at 50, at N = 200: −50 points.
    let transfer = table(dir.path(), "swarm_transfer");
    let t = transfer
        .iter()
        .find(|r| r["metric"] == "success rate (%)")
        .expect("a transfer row");
    assert_eq!(t["family"], "curriculum, trained at N = 200");
    assert_eq!(t["against"], transferred);
    close(num(t, "mean difference"), -50.0);
    assert!(md.contains("the transferred selector does better"), "{md}");
    // Against the dog run by run (not 40 pooled scenarios against 8): five units per
    // learned group, and the N = 200 success gap is a verdict.
    let dog = table(dir.path(), "strombom_run_level");
    assert!(!dog.is_empty());
    assert!(dog.iter().all(|r| r["runs"] == "5"), "{dog:?}");
    assert!(
        dog.iter()
            .any(|r| r["metric"] == "success rate (%)" && r["verdict"] == "better"),
        "{dog:?}"
    );
    // The ledger's swarm row: at the largest N, each learned family against the dog.
    let claims = fs::read_to_string(dir.path().join("tables/claims.csv")).unwrap();
    let large: Vec<&str> = claims
        .lines()
        .filter(|l| l.contains("handle large swarms"))
        .collect();
    assert_eq!(large.len(), 2, "{claims}");
    assert!(large.iter().all(|l| l.contains(",reproduced,")), "{claims}");
    // The generic Strömbom comparison never pairs a learned world with another world's dog.
    for r in table(dir.path(), "strombom_paired") {
        let learned_at_200 = r
            .values()
            .any(|v| v.contains("main.n_sheep=200") || v.contains("own-eval-n200"));
        let dog_at_50 = r.values().any(|v| v.contains("env.n_sheep=50"));
        assert!(!(learned_at_200 && dog_at_50), "{r:?}");
    }
}

#[test]
fn three_dogs_play_side_by_side_on_the_recorded_scenarios() {
    let input = variants::paper_like();
    let wanted = shepherd_report::recordings_wanted(&input).unwrap();
    // The learned run of the first curriculum group (sampled, offset 0) whose mean time is
    // the lower median of its two runs, drive-only at offset 0, the Strömbom dog.
    assert_eq!(wanted.len(), 3, "{wanted:?}");
    assert!(wanted[0].starts_with("mode-eval/curriculum/offset-0.0/sample/seed-"));
    assert_eq!(wanted[1], "selector-eval/drive-only/offset-0.0");
    assert_eq!(wanted[2], "strombom/main");
    // Without recordings the section is left out.
    let (_, md) = report(&input);
    assert!(!md.contains("## Episodes side by side"));

    let (dir, md) = report(&variants::with_recordings(input));
    assert!(md.contains("## Episodes side by side"));
    assert!(md.contains(&format!(
        "whose mean task time is the median of the group's 2 runs, `{}`",
        wanted[0]
    )));
    for k in 0..3 {
        assert!(md.contains(&format!("*Scenario {k} plays in `report.html`")));
        assert!(dir
            .path()
            .join(format!("figures/episode_scenario_{k}.png"))
            .is_file());
    }
    let rows = table(dir.path(), "episodes");
    assert_eq!(rows.len(), 3);
    let html = fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert_eq!(html.matches("<figure class=\"player\" id=").count(), 3);
    assert_eq!(html.matches("\"use strict\"").count(), 1, "the script once");
    for fetch in ["<script src", "<link", "src=\"http", "import("] {
        assert!(!html.contains(fetch), "nothing fetched: {fetch}");
    }
    // The data of the first player: three lanes, the last lane's frames as recorded, in
    // tenths of a field unit.
    let start = html
        .find("<script type=\"application/json\" class=\"data\">")
        .unwrap();
    let rest = &html[start..];
    let json = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    let data: serde_json::Value = serde_json::from_str(json).unwrap();
    let lanes = data["lanes"].as_array().unwrap();
    assert_eq!(lanes.len(), 3);
    let last = &lanes[2];
    let episode = variants::recorded_episode(0, 30);
    assert_eq!(
        last["steps"].as_array().unwrap().len(),
        episode.frames.len()
    );
    let f = &episode.frames[7];
    assert_eq!(last["dog"][14], (f64::from(f.dog.0) * 10.0).round() as i64);
    assert_eq!(
        last["sheep"][7][1],
        (f64::from(f.sheep[0].1) * 10.0).round() as i64
    );
    assert_eq!(last["option"][7][0], i64::from(f.option.unwrap().collect));
}
