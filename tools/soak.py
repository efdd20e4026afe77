#!/usr/bin/env python3
"""Faults under concurrency: several `shepherd run` processes on one store, each killed with
SIGKILL at random moments and restarted, round after round; then one undisturbed run to
finish, `verify`, and every output file compared byte for byte with an undisturbed run's
into a store of its own: every table, policy, resolved config and MCAP recording.

    python3 tools/soak.py [--bin target/release/shepherd] [--spec experiments/quick.toml]
                          [--rounds 50] [--runners 3] [--seed 1] [--window 0.8]

Each round removes a random 30–100 % of the complete cells (so that there is work), starts
--runners processes (each with --jobs 1 or 2, drawn), waits a random time up to --window
(default 0.8) of the undisturbed run's duration, and kills every one still running with
SIGKILL.
Prints one line per round and a summary; exit status 0 when the final store verifies and
equals the reference, 1 otherwise.
"""

import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path


# What a run must reproduce byte for byte: every table, policy, resolved config and MCAP
# recording (manifests and the report stage's pages hold timings; Rerun recordings carry
# random ids).
KEPT = (".parquet", ".bin", ".mcap")


def outputs(store):
    """Every file of a store that a run must reproduce exactly, by relative path."""
    files = {}
    for path in sorted(Path(store).rglob("*")):
        rel = path.relative_to(store)
        if not path.is_file() or rel.parts[0] in (".claims", ".partial", ".slurm", ".plan"):
            continue
        if path.suffix in KEPT or path.name == "config.toml":
            files[str(rel)] = path.read_bytes()
    return files


def run(argv, cwd):
    return subprocess.run(argv, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", default="target/release/shepherd")
    ap.add_argument("--spec", default="experiments/quick.toml")
    ap.add_argument("--rounds", type=int, default=50)
    ap.add_argument("--runners", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--window",
        type=float,
        default=0.8,
        help="kill within this share of the undisturbed run's time (the removed cells take "
        "less than a whole run; a late kill finds every runner done)",
    )
    args = ap.parse_args()
    binary, spec = os.path.abspath(args.bin), os.path.abspath(args.spec)
    if not os.access(binary, os.X_OK):
        sys.exit(f"{args.bin}: no such executable (cargo build --release -p shepherd-runner)")
    rng = random.Random(args.seed)
    # Every runner works in a temporary directory, its stores inside it (a spec's report
    # stage writes reports/<experiment>/ beside the store, never into the checkout).
    root = Path(tempfile.mkdtemp(prefix="soak-"))
    try:
        reference, store = root / "reference", root / "store"
        started = time.monotonic()
        done = run([binary, "run", spec, "--jobs", "2", "--artifacts", str(reference)], root)
        if done.returncode != 0:
            sys.exit(f"the reference run failed:\n{done.stderr.decode()[-2000:]}")
        duration = time.monotonic() - started
        print(f"reference run: {duration:.1f} s", flush=True)
        kills = 0
        for r in range(1, args.rounds + 1):
            # Work for every round: a random share of the complete cells is removed (as a
            # user may), so the runners recompute them while they are killed.
            cells = sorted(m.parent for m in store.rglob("manifest.json")) if store.exists() else []
            for cell in rng.sample(cells, int(len(cells) * rng.uniform(0.3, 1.0))):
                shutil.rmtree(cell, ignore_errors=True)
            procs = [
                subprocess.Popen(
                    [binary, "run", spec, "--jobs", str(rng.choice([1, 2])), "--artifacts", str(store)],
                    cwd=root,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
                for _ in range(args.runners)
            ]
            time.sleep(rng.uniform(0.05, args.window * duration))
            killed = 0
            for p in procs:
                if p.poll() is None:
                    p.send_signal(signal.SIGKILL)
                    killed += 1
                p.wait()
            kills += killed
            cells = sum(1 for _ in store.rglob("manifest.json")) if store.exists() else 0
            print(f"round {r:3}: {killed} of {len(procs)} runners killed; {cells} cells complete", flush=True)
        final = run([binary, "run", spec, "--jobs", "2", "--artifacts", str(store)], root)
        verify = run([binary, "verify", spec, "--artifacts", str(store)], root)
        a, b = outputs(reference), outputs(store)
        differ = sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))
        print(f"{args.rounds} rounds, {kills} runners killed with SIGKILL; final run exit "
              f"{final.returncode}, verify exit {verify.returncode}; {len(a)} reference files, "
              f"{len(differ)} differ")
        for k in differ[:20]:
            print(f"  differs: {k}")
        ok = final.returncode == 0 and verify.returncode == 0 and not differ
        return 0 if ok else 1
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
