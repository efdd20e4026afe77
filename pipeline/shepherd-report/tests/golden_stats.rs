//! The statistics against golden values from scipy.stats and numpy
//! (`tools/golden_stats.py` wrote `tests/golden_stats.json`; see the script for methods).

use serde_json::Value;
use shepherd_report::stats::{
    describe, hedges_g, interquartile_mean, mann_whitney_u, probability_of_improvement,
    quantile_r8, welch_t_test, Better, BootstrapSpec,
};

fn golden() -> Value {
    serde_json::from_str(include_str!("golden_stats.json")).expect("golden_stats.json parses")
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
        "{what}: ours {ours:e}, scipy {theirs:e}"
    );
}

fn cases() -> Vec<(String, Value)> {
    let g = golden();
    g["cases"]
        .as_object()
        .expect("cases")
        .iter()
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect()
}

#[test]
fn descriptive_statistics_match_numpy_and_scipy() {
    let levels = floats(&golden()["quantile_levels"]);
    for (name, case) in cases() {
        for side in ["a", "b"] {
            let x = floats(&case[side]);
            let want = &case[format!("describe_{side}")];
            let d = describe(&x, &BootstrapSpec::new(&name, 10));
            let what = |s: &str| format!("{name}/{side}/{s}");
            close(d.mean, num(&want["mean"]), &what("mean"));
            close(d.sd, num(&want["sd"]), &what("sd"));
            close(d.se, num(&want["se"]), &what("se"));
            close(d.median, num(&want["median"]), &what("median"));
            close(d.iqm, num(&want["iqm"]), &what("iqm"));
            close(interquartile_mean(&x), num(&want["iqm"]), &what("iqm"));
            for (q, theirs) in levels.iter().zip(floats(&want["quantiles_r8"])) {
                close(quantile_r8(&x, *q), theirs, &what(&format!("quantile {q}")));
            }
        }
    }
}

#[test]
fn welch_t_test_matches_scipy_ttest_ind_unequal_var() {
    for (name, case) in cases() {
        let (a, b) = (floats(&case["a"]), floats(&case["b"]));
        let w = welch_t_test(&a, &b);
        close(w.t, num(&case["welch"]["t"]), &format!("{name}/t"));
        close(w.df, num(&case["welch"]["df"]), &format!("{name}/df"));
        close(w.p, num(&case["welch"]["p"]), &format!("{name}/p"));
    }
}

#[test]
fn mann_whitney_matches_scipy_asymptotic_with_continuity() {
    for (name, case) in cases() {
        let (a, b) = (floats(&case["a"]), floats(&case["b"]));
        let m = mann_whitney_u(&a, &b);
        close(m.u, num(&case["mann_whitney"]["u"]), &format!("{name}/U"));
        close(m.p, num(&case["mann_whitney"]["p"]), &format!("{name}/p"));
    }
}

#[test]
fn effect_sizes_match_the_reference_formulas() {
    for (name, case) in cases() {
        let (a, b) = (floats(&case["a"]), floats(&case["b"]));
        close(
            hedges_g(&a, &b),
            num(&case["hedges_g"]),
            &format!("{name}/g"),
        );
        let poi = num(&case["prob_improvement_higher"]);
        close(
            probability_of_improvement(&a, &b, Better::Higher),
            poi,
            &format!("{name}/PoI"),
        );
        close(
            probability_of_improvement(&a, &b, Better::Lower),
            1.0 - poi,
            &format!("{name}/PoI lower"),
        );
    }
}
