"""Golden values for shepherd-report's statistics, computed with scipy.stats and numpy.

Run from the crate directory (with scipy and numpy installed, e.g. in a venv):

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install scipy numpy
    /tmp/venv/bin/python tools/golden_stats.py > tests/golden_stats.json

Each case is a fixed pair of samples; tests/golden_stats.rs recomputes every value in Rust
and compares. The methods named here are the ones the Rust code mirrors.
"""

import json
import math
import sys

import numpy as np
import scipy
from scipy import stats, special

CASES = {
    # Continuous, unequal sizes (n <= 8 would make mannwhitneyu's "auto" pick "exact";
    # the asymptotic method is requested explicitly everywhere).
    "continuous_unequal_n": (
        [12.1, 14.3, 9.8, 11.0, 13.7, 15.2, 10.4],
        [8.9, 10.1, 7.5, 11.3, 9.0, 8.2, 10.8, 9.9, 7.1],
    ),
    # Fifteen per-run success rates per condition, with ties (as in the push evaluation).
    "success_rates_15_runs": (
        [0.91, 0.88, 0.97, 0.93, 0.85, 0.97, 0.90, 0.92, 0.88, 0.97, 0.86, 0.94, 0.91, 0.89, 0.95],
        [0.02, 0.00, 0.05, 0.01, 0.00, 0.03, 0.00, 0.02, 0.04, 0.00, 0.01, 0.00, 0.06, 0.02, 0.01],
    ),
    # Fifteen per-run mean task times, close conditions (as in the mode evaluation).
    "task_times_15_runs": (
        [1650.2, 1802.5, 1711.0, 1590.3, 1888.8, 1702.1, 1655.4, 1760.9, 1699.0, 1810.2,
         1620.7, 1745.3, 1688.8, 1730.1, 1701.6],
        [1690.0, 1755.4, 1702.2, 1640.8, 1799.9, 1711.3, 1688.1, 1721.0, 1733.3, 1670.6,
         1698.5, 1740.2, 1705.9, 1715.5, 1682.4],
    ),
    # Heavy ties, small samples.
    "heavy_ties": ([1, 1, 2, 2, 3], [2, 2, 3, 3, 3, 4]),
    # Scenario-level success (0/1) of a learned policy against the Strömbom dog.
    "binary_scenarios": (
        [1] * 27 + [0] * 3,
        [1] * 14 + [0] * 6,
    ),
}

QUANTILES = [0.025, 0.25, 0.5, 0.975]


def describe(x):
    x = np.asarray(x, dtype=float)
    return {
        "mean": float(np.mean(x)),
        "sd": float(np.std(x, ddof=1)),
        "se": float(stats.sem(x)),
        "median": float(np.median(x)),
        "iqm": float(stats.trim_mean(x, 0.25)),
        # Hyndman & Fan type 8, statrs' quantile rule.
        "quantiles_r8": [float(np.quantile(x, q, method="median_unbiased")) for q in QUANTILES],
    }


def hedges_g(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    na, nb = len(a), len(b)
    dof = na + nb - 2
    sp = math.sqrt(((na - 1) * np.var(a, ddof=1) + (nb - 1) * np.var(b, ddof=1)) / dof)
    j = special.gamma(dof / 2) / (math.sqrt(dof / 2) * special.gamma((dof - 1) / 2))
    return float(j * (np.mean(a) - np.mean(b)) / sp)


def main():
    out = {
        "generator": "tools/golden_stats.py",
        "scipy": scipy.__version__,
        "numpy": np.__version__,
        "quantile_levels": QUANTILES,
        "cases": {},
    }
    for name, (a, b) in CASES.items():
        welch = stats.ttest_ind(a, b, equal_var=False)
        mwu = stats.mannwhitneyu(a, b, alternative="two-sided", method="asymptotic",
                                 use_continuity=True)
        n1n2 = len(a) * len(b)
        out["cases"][name] = {
            "a": [float(v) for v in a],
            "b": [float(v) for v in b],
            "describe_a": describe(a),
            "describe_b": describe(b),
            "welch": {"t": float(welch.statistic), "df": float(welch.df), "p": float(welch.pvalue)},
            "mann_whitney": {"u": float(mwu.statistic), "p": float(mwu.pvalue)},
            "hedges_g": hedges_g(a, b),
            # Probability of improvement (higher better) = U1 / (n1 n2).
            "prob_improvement_higher": float(mwu.statistic) / n1n2,
        }
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
