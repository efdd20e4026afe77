#!/usr/bin/env python3
"""What recording costs the evaluation cells of an experiment that records.

    python3 tools/recording_cost.py experiments/paper.toml artifacts [--repeats 3] [--bin B]

Copies the experiment's complete store (everything upstream of the evaluations must be
complete there) into a scratch directory, then runs the recording evaluation stages
(`mode-eval`, `selector-eval`, `strombom-eval` kinds) again and again, alternating two
variants of the spec: as written, and with `record = 0` in those stages. Each run deletes
those stages' cells first and runs with `--jobs 1`; a cell's time is its manifest's
`timings.wall_s` (the work, not the file sync), and a stage's time is the sum over its
cells of each cell's fastest run. Prints one row per stage: the time without recording,
with it, and the difference in percent. The report stage is left out of both variants.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

RECORDING_KINDS = ("mode-eval", "selector-eval", "strombom-eval")


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def write_spec(spec: dict, path: Path) -> None:
    """`spec` as TOML (the subset experiment specs use)."""
    lines = []
    for key, value in spec.items():
        if not isinstance(value, (dict, list)) or (isinstance(value, list) and key != "stage"):
            lines.append(f"{key} = {toml_value(value)}")
    for key, value in spec.items():
        if isinstance(value, dict):
            for name, table in value.items():
                lines.append(f"[{key}.{name}]")
                lines += [f"{k} = {toml_value(v)}" for k, v in table.items()]
    for stage in spec.get("stage", []):
        lines.append("[[stage]]")
        inputs = stage.get("inputs", [])
        lines += [f"{k} = {toml_value(v)}" for k, v in stage.items() if k != "inputs"]
        for i in inputs:
            lines.append("[[stage.inputs]]")
            lines += [f"{k} = {toml_value(v)}" for k, v in i.items()]
    path.write_text("\n".join(lines) + "\n")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec", type=Path)
    ap.add_argument("artifacts", type=Path)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--bin", type=Path, default=Path("target/release/shepherd"))
    args = ap.parse_args()
    spec = tomllib.loads(args.spec.read_text())
    name = spec["experiment"]
    stages = [s for s in spec["stage"] if s["kind"] != "report"]
    recording = [s["name"] for s in stages if s["kind"] in RECORDING_KINDS]
    if not recording:
        print(f"{args.spec}: no recording stage", file=sys.stderr)
        return 2
    source = args.artifacts / name
    if not source.is_dir():
        print(f"{source}: no store of {name} (run the experiment first)", file=sys.stderr)
        return 2
    scratch = Path(tempfile.mkdtemp(prefix="recording-cost-"))
    try:
        shutil.copytree(source, scratch / name, ignore=shutil.ignore_patterns(".plan", *recording))
        variants = {}
        for label, record in (("recorded", None), ("unrecorded", 0)):
            s = dict(spec, stage=[dict(x) for x in stages])
            if record is not None:
                for stage in s["stage"]:
                    if stage["name"] in recording:
                        stage["params"] = dict(stage.get("params", {}), record=record)
            path = scratch / f"{label}.toml"
            write_spec(s, path)
            variants[label] = path
        best: dict[str, dict[str, float]] = {label: {} for label in variants}
        for r in range(args.repeats):
            for label, path in variants.items():
                for stage in recording:
                    shutil.rmtree(scratch / name / stage, ignore_errors=True)
                done = subprocess.run([str(args.bin), "run", str(path), "--jobs", "1",
                                       "--artifacts", str(scratch)], capture_output=True, text=True)
                if done.returncode != 0:
                    print(done.stdout, done.stderr, file=sys.stderr)
                    return 1
                for stage in recording:
                    for m in (scratch / name / stage).rglob("manifest.json"):
                        cell = str(m.parent.relative_to(scratch / name))
                        wall = json.loads(m.read_text())["timings"]["wall_s"]
                        best[label][cell] = min(best[label].get(cell, wall), wall)
                print(f"run {r + 1}/{args.repeats} {label} done", file=sys.stderr)
        print("| stage (cells) | `record = 0` | as written | difference |")
        print("|---|---:|---:|---:|")
        for stage in recording:
            cells = [c for c in best["recorded"] if c.startswith(stage + "/")]
            off = sum(best["unrecorded"][c] for c in cells)
            on = sum(best["recorded"][c] for c in cells)
            print(f"| `{stage}` ({len(cells)}) | {off:.2f} s | {on:.2f} s | {100 * (on - off) / off:+.1f} % |")
        total_off = sum(best["unrecorded"].values())
        total_on = sum(best["recorded"].values())
        print(f"| all ({len(best['recorded'])}) | {total_off:.2f} s | {total_on:.2f} s | "
              f"{100 * (total_on - total_off) / total_off:+.1f} % |")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
