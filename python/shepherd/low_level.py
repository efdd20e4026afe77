"""``shepherd.LowLevelHerdingEnv``: sub-task 2 at the dog's level, one velocity a step.

Observation: every position divided by L, ``[x_β, y_β, x_G, y_G, x_1, y_1, …, x_N, y_N]``,
a ``Box(0, 1, (4 + 2N,), float64)`` (the goal radius is fixed per env: ``goal_radius``).
Action: the dog's velocity ``(a_x, a_y) ∈ [−1, 1]²`` (times V_β). Reward −0.005 a step and
+30 on the step that meets Eq. 1 (every sheep inside the goal disc), which terminates;
T_max·τ_max steps (3,500 in the main env, the budget every dog gets in docs/model.md §3) truncate.
``strombom_action()`` is the Strömbom dog's action for the current state (the baseline).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from . import _core
from ._params import SheepSpec, env_overrides, sheep_arg
from ._seeding import check_seed, first_seed


def observation_space(n_sheep: int) -> gym.spaces.Box:
    """The low-level observation space for ``n_sheep`` sheep."""
    return gym.spaces.Box(0.0, 1.0, shape=(4 + 2 * n_sheep,), dtype=np.float64)


ACTION_SPACE = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)


class LowLevelHerdingEnv(gym.Env):
    """Herd N sheep into the goal, one dog step at a time (docs/model.md §1, §3).

    Args:
        preset: Table 3's row, ``"main"`` (L = 200, N = 50) or ``"simplified"`` (50, 15).
        side, n_sheep, goal_radius, t_max_decisions, tau_max: override the preset's values
            (the step budget is ``t_max_decisions · tau_max``).
        sheep: a Table 1 preset name or a dict of overrides.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        *,
        preset: str = "main",
        side: float | None = None,
        n_sheep: int | None = None,
        goal_radius: float | None = None,
        t_max_decisions: int | None = None,
        tau_max: int | None = None,
        sheep: SheepSpec = "paper",
    ) -> None:
        overrides = env_overrides(
            side=side, n_sheep=n_sheep, goal_radius=goal_radius,
            t_max_decisions=t_max_decisions, tau_max=tau_max,
        )
        self._core = _core.LowLevelCore(preset, overrides, sheep_arg(sheep))
        self.parameters = _core.herding_parameters(preset, overrides)
        self.observation_space = observation_space(self.parameters["n_sheep"])
        self.action_space = ACTION_SPACE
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
        return obs, {"scenario_seed": scenario_seed}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One dog step: positions after it, reward, Eq. 1 (terminated), budget (truncated)."""
        obs, reward, terminated, truncated = self._core.step(float(action[0]), float(action[1]))
        if terminated or truncated:
            return obs, reward, terminated, truncated, {
                "is_success": terminated, "steps": self._core.steps,
            }
        return obs, reward, terminated, truncated, {}

    def strombom_action(self) -> np.ndarray:
        """The Strömbom dog's action for the current state (docs/model.md §5, default distances)."""
        return np.array(self._core.strombom_action())

    @property
    def steps(self) -> int:
        """Steps taken in the current episode."""
        return self._core.steps

    def positions(self) -> dict[str, Any]:
        """The sheep (``[N, 2]``), the dog, the goal centre and radius, in field units."""
        (gx, gy), radius = self._core.goal
        return {
            "sheep": self._core.sheep_positions(),
            "dog": self._core.dog,
            "goal": (gx, gy),
            "goal_radius": radius,
        }
