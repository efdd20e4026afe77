"""Golden values for the verdict rule's statistics, computed with scipy.stats and statsmodels.

Run from the crate directory (with scipy, statsmodels and numpy installed, e.g. in a venv):

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install scipy statsmodels numpy
    /tmp/venv/bin/python tools/golden_verdicts.py > tests/golden_verdicts.json

tests/golden_verdicts.rs recomputes every value in Rust and compares to 1e-9: the paired
t-test (`ttest_rel`) and Welch's test (`ttest_ind(equal_var=False)`) with the 95% t interval
of the mean difference, the TOST (`ttost_paired`, `ttost_ind(usevar="unequal")`) and the Holm
adjustment (`multipletests(method="holm")`).
"""

import json
import sys

import numpy as np
import scipy
import statsmodels
from scipy import stats
from statsmodels.stats.multitest import multipletests
from statsmodels.stats.weightstats import ttost_ind, ttost_paired

# Per-run means of a learned group (a) against a reference's means on the same scenarios (b).
PAIRED = {
    # Fifteen runs' success (%) against the Strömbom dog's 100 on the same scenarios.
    "success_15_runs_vs_strombom": (
        [97.8, 98.0, 96.5, 99.0, 97.0, 98.5, 96.0, 99.5, 97.5, 98.0, 95.5, 98.5, 97.0, 99.0, 98.2],
        [100.0] * 15,
        2.0,
    ),
    # Fifteen runs' task time (steps, failures at the budget) against drive-only's.
    "time_15_runs_vs_drive_only": (
        [1710.2, 1802.5, 1690.0, 1650.3, 1888.8, 1702.1, 1655.4, 1760.9, 1699.0, 1810.2,
         1620.7, 1745.3, 1688.8, 1730.1, 1701.6],
        [1752.0, 1770.4, 1741.2, 1720.8, 1799.9, 1761.3, 1718.1, 1741.0, 1733.3, 1790.6,
         1698.5, 1760.2, 1725.9, 1745.5, 1722.4],
        86.0,
    ),
    # Five runs, close to the reference: equivalence within the margin.
    "five_runs_close": (
        [95.0, 95.5, 94.8, 95.2, 95.1],
        [95.0, 95.0, 95.0, 95.0, 95.0],
        2.0,
    ),
}

# Two learned groups of independent runs (the transfer: trained at N against trained at 50).
INDEPENDENT = {
    "transfer_time_15_vs_15": (
        [2210.0, 2305.5, 2150.2, 2280.9, 2199.1, 2250.0, 2320.4, 2188.8, 2230.3, 2270.7,
         2205.5, 2290.1, 2240.0, 2215.6, 2260.2],
        [2230.5, 2215.0, 2290.3, 2205.1, 2260.8, 2330.0, 2190.9, 2250.5, 2280.4, 2240.1,
         2300.7, 2220.2, 2270.6, 2235.9, 2255.3],
        112.0,
    ),
    "success_unequal_5_vs_8": (
        [88.0, 92.0, 90.0, 85.0, 91.0],
        [80.0, 86.0, 83.0, 79.0, 88.0, 84.0, 82.0, 85.0],
        2.0,
    ),
}

# A family of p-values with ties, values near the level, and the cap at 1.
HOLM = [
    0.049, 0.001, 0.2, 0.03, 0.03, 0.0004, 0.8, 0.012, 0.049, 0.5,
    0.07, 0.0101, 0.33, 0.9, 0.002, 0.04, 0.6, 0.015, 0.0, 1.0,
]


def t_interval(diff, se, df):
    half = stats.t.ppf(0.975, df) * se
    return [float(diff - half), float(diff + half)]


def paired_case(a, b, margin):
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = a - b
    r = stats.ttest_rel(a, b)
    n = len(d)
    se = np.std(d, ddof=1) / np.sqrt(n)
    p, lower, upper = ttost_paired(a, b, -margin, margin)
    return {
        "a": a.tolist(),
        "b": b.tolist(),
        "margin": margin,
        "mean_difference": float(np.mean(d)),
        "t": float(r.statistic),
        "df": float(n - 1),
        "p": float(r.pvalue),
        "ci": t_interval(np.mean(d), se, n - 1),
        "tost_p": float(p),
        "tost_t_low": float(lower[0]),
        "tost_p_low": float(lower[1]),
        "tost_t_upp": float(upper[0]),
        "tost_p_upp": float(upper[1]),
    }


def independent_case(a, b, margin):
    a, b = np.asarray(a, float), np.asarray(b, float)
    r = stats.ttest_ind(a, b, equal_var=False)
    va, vb = np.var(a, ddof=1) / len(a), np.var(b, ddof=1) / len(b)
    se = np.sqrt(va + vb)
    df = (va + vb) ** 2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1))
    diff = np.mean(a) - np.mean(b)
    p, lower, upper = ttost_ind(a, b, -margin, margin, usevar="unequal")
    return {
        "a": a.tolist(),
        "b": b.tolist(),
        "margin": margin,
        "mean_difference": float(diff),
        "t": float(r.statistic),
        "df": float(df),
        "p": float(r.pvalue),
        "ci": t_interval(diff, se, df),
        "tost_p": float(p),
        "tost_t_low": float(lower[0]),
        "tost_p_low": float(lower[1]),
        "tost_t_upp": float(upper[0]),
        "tost_p_upp": float(upper[1]),
    }


def main():
    out = {
        "generator": "tools/golden_verdicts.py",
        "scipy": scipy.__version__,
        "statsmodels": statsmodels.__version__,
        "numpy": np.__version__,
        "paired": {k: paired_case(*v) for k, v in PAIRED.items()},
        "independent": {k: independent_case(*v) for k, v in INDEPENDENT.items()},
        "holm": {
            "p": HOLM,
            "adjusted": [float(x) for x in multipletests(HOLM, method="holm")[1]],
        },
    }
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
