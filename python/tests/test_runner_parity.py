"""The same scenario from Python and from the runner gives the same trajectory.

Each test replays, through the Python envs, the scenarios a cell of the tiny experiment of
``conftest.py`` evaluated (``reset(seed=scenario_seed)``), with the same dog, and compares
what the runner wrote: every scenario's outcome and step count (hundreds of chaotic steps,
which any difference in a single bit would change), every decision of the options, and the
recorded trajectory of the first scenario (``top_view.json``, positions stored as ``f32``)
frame by frame.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import polars as pl
import pytest

import shepherd


def table(cell: Path, name: str) -> pl.DataFrame:
    return pl.read_parquet(cell / f"{name}.parquet")


def push_policy_file(store: Path, evaluated_id: str) -> Path:
    """The ``policy.bin`` behind a ``push-eval`` cell (its ``each`` input's)."""
    exp = shepherd.read_experiment(store)
    trained = exp.cells[evaluated_id].config["each_input"]
    return exp.cells[trained].file("policy.bin")


@pytest.mark.parametrize("preset", ["simplified", "main"])
def test_strombom_dog_replays_the_runners_trajectories(runner_store: Path, preset: str) -> None:
    cell = runner_store / "strombom" / f"env.preset-{preset}"
    rows = table(cell, "evaluation")
    env = shepherd.LowLevelHerdingEnv(preset=preset)
    recorded = json.loads((cell / "top_view.json").read_text())
    for row in rows.iter_rows(named=True):
        env.reset(seed=row["scenario_seed"])
        frames = {0: env.positions()}
        while True:
            _, _, terminated, truncated, info = env.step(env.strombom_action())
            if row["scenario"] == 0:
                frames[env.steps] = env.positions()
            if terminated or truncated:
                break
        assert (info["is_success"], info["steps"]) == (row["success"], row["steps"]), row
        if row["scenario"] == 0:
            assert len(recorded["steps"]) > 10 and recorded["steps"][-1] == row["steps"]
            assert recorded["goal"] == list(frames[0]["goal"])
            for k, step in enumerate(recorded["steps"]):
                pos = frames[step]
                assert np.float32(pos["dog"]).tolist() == np.float32(recorded["dog"][k]).tolist()
                sheep = np.array([s[k] for s in recorded["sheep"]], dtype=np.float32)
                assert np.array_equal(pos["sheep"].astype(np.float32), sheep), step


def test_push_env_replays_the_push_evaluation(runner_store: Path) -> None:
    cell = runner_store / "push-eval" / "curriculum" / "seed-00"
    policy = shepherd.load_push_policy(str(push_policy_file(runner_store, "push-eval/curriculum/seed-00")))
    env = shepherd.PushEnv()
    rows = table(cell, "evaluation")
    assert rows["success"].sum() > 0, "a policy that never succeeds would test little"
    for row in rows.iter_rows(named=True):
        env.reset(seed=row["scenario_seed"])
        while True:
            p = env.positions()
            action = policy.act(p["dog"], p["sheep"], p["target"], env.side)
            _, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        assert (info["is_success"], info["steps"]) == (row["success"], row["length"]), row


def test_herding_env_replays_the_drive_only_selector(runner_store: Path) -> None:
    cell = runner_store / "selector-eval" / "selector-drive-only"
    manifest = json.loads((cell / "manifest.json").read_text())
    evaluated = manifest["inputs"][0]["cells"][0]["cell"]
    env = shepherd.HerdingEnv(push_policy=push_policy_file(runner_store, evaluated))
    rows, decisions = table(cell, "evaluation"), table(cell, "decisions")
    for row in rows.iter_rows(named=True):
        _, info = env.reset(seed=row["scenario_seed"])
        assert info["clusters"] == row["initial_clusters"]
        taus, held = [], []
        while True:
            _, _, terminated, truncated, info = env.step(1)
            taus.append(info["tau"])
            held.append(info["held_at_start"])
            if terminated or truncated:
                break
        ours = (info["is_success"], info["steps"], info["decisions"], info["ended_by"])
        assert ours == (row["success"], row["steps"], row["decisions"], row["ended_by"]), row
        logged = decisions.filter(pl.col("scenario") == row["scenario"]).sort("index")
        assert taus == logged["tau"].to_list()
        assert held == logged["held_at_start"].to_list()
        assert set(logged["mode"]) == {"drive"}
