"""``read_experiment`` and ``verify_experiment`` on the runner's own store, on a store written
here, and on damaged copies: every mismatch is an ``ArtifactError`` naming the file."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import polars as pl
import pytest

import shepherd
from shepherd.artifacts import ArtifactError, outputs_digest


def test_every_table_of_every_stage_with_the_cells_axes(runner_store: Path) -> None:
    exp = shepherd.read_experiment(runner_store)
    assert set(exp) == {"push-train", "push-eval", "selector-eval", "mode-train", "mode-eval", "strombom"}
    assert set(exp["mode-eval"]) == {"evaluation", "decisions"}
    # Each frame holds every row of every cell's file.
    for stage, tables in exp.items():
        for name, frame in tables.items():
            files = sorted(runner_store.joinpath(stage).rglob(f"{name}.parquet"))
            assert frame.height == sum(pl.read_parquet(f).height for f in files), (stage, name)
    evaluation = exp["mode-eval"]["evaluation"]
    # Its own axis, and those inherited from the training cell it evaluates.
    assert evaluation.columns[:4] == ["cell", "condition", "actions", "seed"]
    assert set(evaluation["actions"]) == {"sample", "greedy"}
    assert set(evaluation["condition"]) == {"curriculum"} and set(evaluation["seed"]) == {0}
    assert set(exp["strombom"]["evaluation"]["env.preset"]) == {"simplified", "main"}
    cells = exp.cell_frame()
    assert cells.height == len(exp.cells) == 8
    assert shepherd.verify_experiment(runner_store) == [f"ok {c}" for c in sorted(exp.cells)]


def damaged(store: Path) -> Path:
    return store / "strombom" / "env.preset-main"


def test_a_changed_byte_names_the_file(store_copy: Path) -> None:
    target = damaged(store_copy) / "evaluation.parquet"
    data = bytearray(target.read_bytes())
    data[len(data) // 2] ^= 1
    target.write_bytes(bytes(data))
    with pytest.raises(ArtifactError, match="evaluation.parquet: fails its checksum") as e:
        shepherd.read_experiment(store_copy)
    assert str(target) in str(e.value)


def test_nothing_outside_a_cell_is_read_as_part_of_it(store_copy: Path, tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    outside.mkdir()
    table = damaged(store_copy) / "evaluation.parquet"
    (outside / "evaluation.parquet").write_bytes(table.read_bytes())
    table.unlink()
    table.symlink_to(outside / "evaluation.parquet")
    manifest = store_copy / "push-eval" / "curriculum" / "seed-00" / "manifest.json"
    (outside / "manifest.json").write_bytes(manifest.read_bytes())
    manifest.unlink()
    manifest.symlink_to(outside / "manifest.json")
    with pytest.raises(ArtifactError) as e:
        shepherd.verify_experiment(store_copy)
    problems = "\n".join(e.value.problems)
    assert f"{table}: unexpected entry in the cell" in problems
    assert f"{manifest}: a symbolic link where the store keeps its own files" in problems


def test_missing_extra_and_incomplete_cells_are_named(store_copy: Path) -> None:
    (damaged(store_copy) / "top_view.json").unlink()
    (store_copy / "push-eval" / "curriculum" / "seed-00" / "notes.txt").write_text("x")
    (store_copy / "mode-eval" / "curriculum" / "seed-00" / "actions-sample" / "manifest.json").unlink()
    with pytest.raises(ArtifactError) as e:
        shepherd.verify_experiment(store_copy)
    problems = "\n".join(e.value.problems)
    assert "top_view.json: missing" in problems
    assert "notes.txt: not in manifest.json" in problems
    assert "actions-sample/manifest.json: missing, the cell is incomplete" in problems


def test_an_upstream_cell_recomputed_since_is_a_mismatch(store_copy: Path) -> None:
    # Rewrite push-eval's table and manifest consistently: the cell itself verifies, but the
    # cells that read it recorded its old outputs digest.
    cell = store_copy / "push-eval" / "curriculum" / "seed-00"
    pl.read_parquet(cell / "evaluation.parquet").head(3).write_parquet(cell / "evaluation.parquet")
    manifest = json.loads((cell / "manifest.json").read_text())
    data = (cell / "evaluation.parquet").read_bytes()
    manifest["files"]["evaluation.parquet"] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    manifest["outputs_digest"] = outputs_digest(manifest["files"])
    (cell / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ArtifactError, match="input push-eval/curriculum/seed-00 changed since"):
        shepherd.read_experiment(store_copy)


def write_cell(root: Path, stage: str, rel: str, axes: dict, table: pl.DataFrame, **config) -> None:
    """A cell as the runner lays it out: config.toml, a table, manifest.json."""
    cell = root / stage / rel
    cell.mkdir(parents=True)
    lines = [f'cell = "{stage}/{rel}"', f'stage = "{stage}"']
    lines += [f'{k} = "{v}"' for k, v in config.items()]
    lines += ["[axes]"] + [f'"{k}" = {json.dumps(v)}' for k, v in axes.items()]
    (cell / "config.toml").write_text("\n".join(lines) + "\n")
    table.write_parquet(cell / "evaluation.parquet")
    files = {}
    for f in sorted(cell.iterdir()):
        data = f.read_bytes()
        files[f.name] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    manifest = {
        "format": 1, "experiment": "synthetic", "stage": stage, "cell": f"{stage}/{rel}",
        "kind": "strombom-eval", "config_hash": files["config.toml"]["sha256"], "seed": 2**64 - 1,
        "inputs": [], "files": files, "outputs_digest": outputs_digest(files),
        "provenance": {"package_version": "0", "git_revision": None, "git_dirty": None},
        "timings": {"started_unix_s": 0.0, "wall_s": 0.5, "episodes": 1, "episodes_per_s": 2.0},
    }
    (cell / "manifest.json").write_text(json.dumps(manifest))


def test_a_store_written_here_reads_with_its_axes(tmp_path: Path) -> None:
    root = tmp_path / "synthetic"
    for preset, steps in (("main", [500, 600]), ("simplified", [50])):
        frame = pl.DataFrame({"scenario": range(len(steps)), "steps": steps})
        write_cell(root, "strombom", f"env.preset-{preset}", {"env.preset": preset}, frame)
    (root / ".partial").mkdir()  # the runner's own directories are not cells
    exp = shepherd.read_experiment(root)
    frame = exp["strombom"]["evaluation"].sort("steps")
    assert frame.columns == ["cell", "env.preset", "scenario", "steps"]
    assert frame["env.preset"].to_list() == ["simplified", "main", "main"]
    assert exp.cell_frame()["seed"].to_list() == [2**64 - 1] * 2
    with pytest.raises(KeyError, match="strombom"):
        exp["push-eval"]


def test_nothing_to_read_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(ArtifactError, match="no such directory"):
        shepherd.read_experiment(tmp_path / "absent")
    with pytest.raises(ArtifactError, match="no cells"):
        shepherd.read_experiment(tmp_path)
