"""Gymnasium environments on the Rust shepherding simulator, and the runner's artifacts.

A Python face of the reproduction of Hussein et al., "Autonomous Swarm Shepherding Using
Curriculum-Based Reinforcement Learning" (AAMAS 2022). Every step runs in Rust
(``shepherd._core``: shepherd-sim, shepherd-learn, shepherd-mode), bit for bit the code the
experiment runner ``shepherd`` runs.

| what | class | Gymnasium id |
|---|---|---|
| sub-task 1, pushing one sheep (docs/model.md §2) | ``PushEnv`` | ``shepherd/Push-v0`` |
| sub-task 2, collect/drive options (docs/model.md §3) | ``HerdingEnv`` | ``shepherd/Herding-v0`` |
| sub-task 2, the dog's velocity every step | ``LowLevelHerdingEnv`` | ``shepherd/LowLevelHerding-v0`` |
| B of those stepped in Rust | ``LowLevelHerdingVectorEnv`` | ``make_vec("shepherd/LowLevelHerding-v0", …)`` |

``read_experiment(path)`` reads an artifact store (``artifacts/<experiment>``) into polars
frames after checking every checksum as ``shepherd verify`` does (needs ``polars``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from . import _core
from ._core import PushPolicy, derive_indexed, derive_seed, eval_set_seeds, sheep_presets
from ._params import SheepSpec
from .herding import MODE_STATE_NAMES, HerdingEnv
from .low_level import LowLevelHerdingEnv
from .push import PushEnv
from .registration import register_envs
from .vector import LowLevelHerdingVectorEnv

if TYPE_CHECKING:
    from .artifacts import ArtifactError, Experiment

__all__ = [
    "ArtifactError",
    "Experiment",
    "HerdingEnv",
    "LowLevelHerdingEnv",
    "LowLevelHerdingVectorEnv",
    "MODE_STATE_NAMES",
    "PushEnv",
    "PushPolicy",
    "SheepSpec",
    "derive_indexed",
    "derive_seed",
    "eval_set_seeds",
    "load_push_policy",
    "read_experiment",
    "sheep_presets",
    "verify_experiment",
]

#: ``shepherd_sim::RESULTS_VERSION`` of the simulator built into this package.
RESULTS_VERSION: int = _core.RESULTS_VERSION


def load_push_policy(path: str) -> PushPolicy:
    """A trained push policy from a ``policy.bin`` (acts greedily: ``policy.act(...)``)."""
    with open(path, "rb") as f:
        data = f.read()
    try:
        return PushPolicy.from_bytes(data)
    except ValueError as e:
        raise ValueError(f"push_policy: {path}: {str(e)[13:]}") from None


def read_experiment(path: str, **kwargs: Any) -> Experiment:
    """Every stage's tables of an artifact store as polars frames (``shepherd.artifacts``)."""
    from .artifacts import read_experiment as read

    return read(path, **kwargs)


def verify_experiment(path: str) -> list[str]:
    """Checks an artifact store as ``shepherd verify`` does (``shepherd.artifacts``)."""
    from .artifacts import verify_experiment as verify

    return verify(path)


def __getattr__(name: str) -> Any:
    if name in ("ArtifactError", "Experiment"):
        from . import artifacts

        return getattr(artifacts, name)
    raise AttributeError(f"module 'shepherd' has no attribute {name!r}")


register_envs()
