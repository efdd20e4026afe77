"""Shared fixtures: a tiny experiment run by the real ``shepherd`` runner, for the tests
that hold the Python envs and ``read_experiment`` to the runner's own outputs.

The runner binary is ``$SHEPHERD_BIN``, else ``target/debug/shepherd`` or
``target/release/shepherd`` under the repository (``cargo test --workspace``, which CI runs
first, builds the debug one). Without one, those tests are skipped, saying so.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

#: The pipeline of ``experiments/quick.toml`` at the smallest size that still has every
#: table the cross-checks read: a push policy and its evaluation, a drive-only selector
#: driven by it, a short mode training and its evaluation, and the Strömbom dog on both
#: envs with the first scenario recorded at every step.
TINY_SPEC = """
experiment = "pytest-tiny"

[eval_sets.push]
scenarios = 12

[eval_sets.herding]
scenarios = 4

[[stage]]
name = "push-train"
kind = "push-train"
grid = { seeds = 1, conditions = ["curriculum"] }
params = { episodes = 400 }

[[stage]]
name = "push-eval"
kind = "push-eval"
params = { eval_set = "push" }
[[stage.inputs]]
name = "policy"
from = "push-train"
each = true

[[stage]]
name = "selector-eval"
kind = "selector-eval"
grid = { params = { selector = ["drive-only"] } }
params = { eval_set = "herding", record = 0 }
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
condition = "curriculum"
rank_by = "evaluation.success"
then_by = "evaluation.length"
top = 1

[[stage]]
name = "mode-train"
kind = "mode-train"
grid = { seeds = 1, conditions = ["curriculum"] }
params = { simplified_episodes = 3, main_episodes = 2 }
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
condition = "curriculum"
rank_by = "evaluation.success"
then_by = "evaluation.length"
top = 1

[[stage]]
name = "mode-eval"
kind = "mode-eval"
grid = { params = { actions = ["sample", "greedy"] } }
params = { eval_set = "herding", record = 0 }
[[stage.inputs]]
name = "policy"
from = "mode-train"
each = true

[[stage]]
name = "strombom"
kind = "strombom-eval"
grid.params."env.preset" = ["simplified", "main"]
params = { eval_set = "herding", record = 1, record_every = 1 }
"""


def shepherd_binary() -> Path | None:
    """The runner binary to run, if there is one."""
    given = os.environ.get("SHEPHERD_BIN")
    if given:
        return Path(given)
    for profile in ("debug", "release"):
        candidate = REPO / "target" / profile / "shepherd"
        if candidate.is_file():
            return candidate
    return None


@pytest.fixture(scope="session")
def shepherd_bin() -> Path:
    """The runner binary (skips the test, saying why, without one)."""
    binary = shepherd_binary()
    if binary is None:
        pytest.skip("no shepherd runner binary (cargo build -p shepherd-runner, or SHEPHERD_BIN)")
    return binary


@pytest.fixture(scope="session")
def runner_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``artifacts/pytest-tiny`` as the runner writes it (session-wide, read-only)."""
    binary = shepherd_binary()
    if binary is None:
        pytest.skip(
            "no shepherd runner binary: build it with `cargo build -p shepherd-runner` "
            "(or `cargo test --workspace`), or set SHEPHERD_BIN"
        )
    root = tmp_path_factory.mktemp("runner")
    spec = root / "pytest-tiny.toml"
    spec.write_text(TINY_SPEC)
    run = subprocess.run(
        [str(binary), "run", str(spec), "--jobs", "2", "--artifacts", str(root / "artifacts")],
        capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0, f"shepherd run failed:\n{run.stdout}\n{run.stderr}"
    return root / "artifacts" / "pytest-tiny"


@pytest.fixture
def store_copy(runner_store: Path, tmp_path: Path) -> Path:
    """A private copy of the runner's store, to damage."""
    copy = tmp_path / "pytest-tiny"
    shutil.copytree(runner_store, copy)
    return copy


@pytest.fixture(scope="session")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A Strömbom evaluation's ``trajectories.mcap`` as the runner writes it (one scenario)."""
    binary = shepherd_binary()
    if binary is None:
        pytest.skip("no shepherd runner binary (cargo build -p shepherd-runner, or SHEPHERD_BIN)")
    root = tmp_path_factory.mktemp("recording")
    spec = root / "rec.toml"
    spec.write_text(
        'experiment = "rec"\n[eval_sets.herding]\nscenarios = 1\n'
        '[[stage]]\nname = "strombom"\nkind = "strombom-eval"\n'
        'params = { eval_set = "herding", record = 1 }\n'
    )
    run = subprocess.run(
        [str(binary), "run", str(spec), "--jobs", "1", "--artifacts", str(root / "artifacts")],
        capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0, run.stderr
    return next((root / "artifacts").rglob("*.mcap"))
