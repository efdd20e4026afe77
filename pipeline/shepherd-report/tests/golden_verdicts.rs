//! The verdict rule's statistics against golden values from scipy.stats and statsmodels
//! (`tools/golden_verdicts.py` wrote `tests/golden_verdicts.json`; see the script for the
//! functions): the run-level paired t-test and Welch's test with their t intervals, the
//! equivalence tests (TOST) and the Holm adjustment, to 1e-9.

use serde_json::Value;
use shepherd_report::stats::{
    holm, paired_t_test, tost_paired, tost_welch, welch_difference, TTest, Tost,
};

fn golden() -> Value {
    serde_json::from_str(include_str!("golden_verdicts.json")).expect("golden_verdicts.json parses")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn num(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

#[track_caller]
fn close(ours: f64, theirs: f64, what: &str) {
    let tol = 1e-12 + 1e-9 * theirs.abs();
    assert!(
        (ours - theirs).abs() <= tol,
        "{what}: ours {ours:e}, golden {theirs:e}"
    );
}

fn check(name: &str, case: &Value, test: TTest, tost: Tost) {
    let what = |s: &str| format!("{name}/{s}");
    close(
        test.mean_difference,
        num(&case["mean_difference"]),
        &what("mean difference"),
    );
    close(test.t, num(&case["t"]), &what("t"));
    close(test.df, num(&case["df"]), &what("df"));
    close(test.p, num(&case["p"]), &what("p"));
    let ci = floats(&case["ci"]);
    close(test.ci.0, ci[0], &what("ci low"));
    close(test.ci.1, ci[1], &what("ci high"));
    close(tost.p, num(&case["tost_p"]), &what("tost p"));
    close(tost.t_low, num(&case["tost_t_low"]), &what("tost t low"));
    close(tost.p_low, num(&case["tost_p_low"]), &what("tost p low"));
    close(tost.t_upp, num(&case["tost_t_upp"]), &what("tost t upp"));
    close(tost.p_upp, num(&case["tost_p_upp"]), &what("tost p upp"));
}

#[test]
fn the_run_level_paired_test_and_its_tost_match_scipy_and_statsmodels() {
    let g = golden();
    let cases = g["paired"].as_object().expect("paired cases");
    assert!(cases.len() >= 3);
    for (name, case) in cases {
        let (a, b) = (floats(&case["a"]), floats(&case["b"]));
        let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
        let m = num(&case["margin"]);
        check(name, case, paired_t_test(&d), tost_paired(&d, -m, m));
    }
}

#[test]
fn welch_over_runs_and_its_tost_match_scipy_and_statsmodels() {
    let g = golden();
    let cases = g["independent"].as_object().expect("independent cases");
    assert!(cases.len() >= 2);
    for (name, case) in cases {
        let (a, b) = (floats(&case["a"]), floats(&case["b"]));
        let m = num(&case["margin"]);
        check(
            name,
            case,
            welch_difference(&a, &b),
            tost_welch(&a, &b, -m, m),
        );
    }
}

#[test]
fn holm_matches_statsmodels_multipletests() {
    let g = golden();
    let ours = holm(&floats(&g["holm"]["p"]));
    let theirs = floats(&g["holm"]["adjusted"]);
    assert_eq!(ours.len(), theirs.len());
    for (i, (o, t)) in ours.iter().zip(&theirs).enumerate() {
        close(*o, *t, &format!("holm[{i}]"));
    }
}
