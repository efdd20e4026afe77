#!/usr/bin/env python3
"""The runner's own overhead at many cells: a generated experiment of cheap cells (push-train
with one episode over S seeds x 2 conditions, then push-eval of each policy on a one-scenario
set, each = true: 4S cells in a real two-stage DAG), timed command by command with the
`shepherd` binary: expand, a full run, a run with everything complete (skip), verify,
status, one `run --stage eval --cell-index I` task (the last stage's last cell, all
complete) as an array task runs it, reading its cell from the plan index a full run
writes, and the same task without an index (it plans the whole experiment, then writes
the index), and `slurm --dry-run`. Wall seconds and peak resident memory of each command,
as a Markdown table (docs/performance.md, "The runner at many cells").

    python3 tools/bench_runner.py [--bin target/release/shepherd] [--jobs 2] [CELLS ...]

CELLS (default 1000 10000 100000) are rounded down to a multiple of 4. Each size's store is
written under --dir (default a temporary directory, removed afterwards). Exit status 1
when a command fails.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

SPEC = """experiment = "runner-bench"
description = "The runner's overhead: {cells} cheap cells (tools/bench_runner.py)."

[eval_sets.one]
scenarios = 1

[[stage]]
name = "train"
kind = "push-train"
grid = {{ seeds = {seeds}, conditions = ["curriculum", "non-curriculum"] }}
params = {{ episodes = 1 }}

[[stage]]
name = "eval"
kind = "push-eval"
params = {{ eval_set = "one" }}
[[stage.inputs]]
name = "policy"
from = "train"
each = true
"""


def timed(argv):
    """Runs argv, output discarded; (wall seconds, peak RSS in MiB) of that process."""
    start = time.monotonic()
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.monotonic() - start
    err = proc.stderr.read().decode(errors="replace")
    proc.stderr.close()
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"{' '.join(argv)} exited with {code}:\n{err[-2000:]}")
    return wall, usage.ru_maxrss / 1024.0  # ru_maxrss is in KiB on Linux


def bench(binary, jobs, cells, root):
    seeds = cells // 4
    spec = os.path.join(root, f"runner-bench-{cells}.toml")
    with open(spec, "w") as f:
        f.write(SPEC.format(cells=4 * seeds, seeds=seeds))
    store = os.path.join(root, f"artifacts-{cells}")
    art = ["--artifacts", store]
    task = [binary, "run", spec, "--jobs", "1", "--stage", "eval", "--cell-index", str(2 * seeds - 1)] + art
    steps = [
        ("expand", [binary, "expand", spec]),
        ("full run", [binary, "run", spec, "--jobs", str(jobs)] + art),
        ("run, all complete", [binary, "run", spec, "--jobs", str(jobs)] + art),
        ("verify", [binary, "verify", spec] + art),
        ("status", [binary, "status", spec] + art),
        ("one --cell-index task", task),
        ("one task, no plan index", task),
        ("slurm --dry-run", [binary, "slurm", spec, "--dry-run"] + art),
    ]
    rows = []
    for name, argv in steps:
        if name == "one task, no plan index":
            shutil.rmtree(os.path.join(store, "runner-bench", ".plan"))
        wall, rss = timed(argv)
        rows.append((name, wall, rss))
        print(f"  {4 * seeds:>7} cells  {name:<22} {wall:9.2f} s  {rss:8.1f} MiB", file=sys.stderr)
    shutil.rmtree(store, ignore_errors=True)
    return 4 * seeds, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", default="target/release/shepherd")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--dir", default=None, help="where the stores go (default: a temporary directory)")
    ap.add_argument("cells", nargs="*", type=int, default=[1000, 10000, 100000])
    args = ap.parse_args()
    if not os.access(args.bin, os.X_OK):
        sys.exit(f"{args.bin}: no such executable (cargo build --release -p shepherd-runner)")
    if any(c < 4 for c in args.cells):
        sys.exit("CELLS: each size must be at least 4")
    root = args.dir or tempfile.mkdtemp(prefix="runner-bench-")
    os.makedirs(root, exist_ok=True)
    results = [bench(os.path.abspath(args.bin), args.jobs, c, root) for c in args.cells]
    if args.dir is None:
        shutil.rmtree(root, ignore_errors=True)
    names = [name for name, _, _ in results[0][1]]
    header = "| step | " + " | ".join(f"{c:,} cells" for c, _ in results) + " |"
    print(header)
    print("|---|" + "---:|" * len(results))
    for k, name in enumerate(names):
        cells = [f"{rows[k][1]:.2f} s, {rows[k][2]:.0f} MiB" for _, rows in results]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
