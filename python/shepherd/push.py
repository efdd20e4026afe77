"""``shepherd.PushEnv``: sub-task 1 of Hussein et al. (docs/model.md §2), one sheep pushed to a target.

Observation: Eq. 3, ``((x_β − x_b), (y_β − y_b), (x_a − x_b), (y_a − y_b)) / L``, a
``Box(−1, 1, (4,), float64)``. Action: the dog's velocity ``(a_x, a_y) ∈ [−1, 1]²`` (times
V_β). Reward −0.06 a step and +15 on the step that meets Eq. 4 (‖P_a − P_b‖ < R_G), which
terminates the episode; T_max steps truncate it. Scenarios are drawn unrestricted (the
evaluation draw of §6.1.2) or, with ``curriculum=True``, within Algorithm 1's bounds, which
grow as the recent success rate exceeds θ (every finished episode counts; one reset before
its end does not).
"""

from __future__ import annotations

from typing import Any, Mapping

import gymnasium as gym
import numpy as np

from . import _core
from ._params import SheepSpec, sheep_arg
from ._seeding import check_seed, first_seed

#: Algorithm 1's parameters of Table 2.
CURRICULUM_DEFAULTS = {"d0": 1.0, "theta": 0.8, "omega": 30, "delta": 0.3}


def _curriculum_arg(curriculum: bool | Mapping[str, float]) -> tuple | None:
    if curriculum is False or curriculum is None:
        return None
    values = dict(CURRICULUM_DEFAULTS)
    if isinstance(curriculum, Mapping):
        unknown = set(curriculum) - set(values)
        if unknown:
            raise ValueError(
                f"curriculum: unknown parameter(s) {sorted(unknown)}; expected {sorted(values)}"
            )
        values.update(curriculum)
    elif curriculum is not True:
        raise ValueError(f"curriculum: {curriculum!r} must be a bool or a dict of {sorted(values)}")
    return (float(values["d0"]), float(values["theta"]), values["omega"], float(values["delta"]))


class PushEnv(gym.Env):
    """Sub-task 1: push one sheep to a target (docs/model.md §2, Table 2 defaults).

    Args:
        side: L, the field's side.
        goal_radius: R_G of Eq. 4.
        t_max: T_max, steps per episode.
        step_reward, success_reward: the rewards of docs/model.md §2.
        sheep: a Table 1 preset name or a dict of overrides (see ``shepherd.SheepSpec``).
        curriculum: ``True`` for Algorithm 1 with Table 2's d₀, θ, ω, δ, or a dict of them.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        *,
        side: float = 60.0,
        goal_radius: float = 2.2,
        t_max: int = 250,
        step_reward: float = -0.06,
        success_reward: float = 15.0,
        sheep: SheepSpec = "paper",
        curriculum: bool | Mapping[str, float] = False,
    ) -> None:
        self._core = _core.PushCore(
            side, goal_radius, t_max, step_reward, success_reward, sheep_arg(sheep),
            _curriculum_arg(curriculum),
        )
        self.observation_space = gym.spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._seeded = False

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode; ``seed`` names its scenario (see ``shepherd._seeding``)."""
        seed = None if seed is None else check_seed(seed)
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = first_seed(self.np_random)
        self._seeded = True
        obs, scenario_seed = self._core.reset(seed)
        d_ab, d_a_dog = self._core.bounds
        return obs, {"scenario_seed": scenario_seed, "bound_d_ab": d_ab, "bound_d_a_dog": d_a_dog}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One dog step: Eq. 3 after it, the reward, Eq. 4 (terminated), T_max (truncated)."""
        obs, reward, terminated, truncated = self._core.step(float(action[0]), float(action[1]))
        info: dict[str, Any] = {}
        if terminated or truncated:
            info = {
                "is_success": terminated,
                "steps": self._core.steps,
                "episode_return": self._core.episode_return,
                "normalized_return": self._core.normalized_return,
            }
        return obs, reward, terminated, truncated, info

    def positions(self) -> dict[str, tuple[float, float]]:
        """The dog (P_β), the sheep (P_a) and the target (P_b), in field units."""
        c = self._core
        return {"dog": c.dog, "sheep": c.sheep, "target": c.target}

    @property
    def side(self) -> float:
        """L."""
        return self._core.side
