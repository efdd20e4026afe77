"""``shepherd.HerdingEnv``: sub-task 2 of Hussein et al. (docs/model.md §3) as a semi-MDP.

Every step is one decision, ``0`` = collect (push the sheep furthest from the flock's centre
towards the largest cluster's centre) or ``1`` = drive (push that centre to the goal), and
runs the option to its end (Eq. 4 for its P_a and P_b, τ_max steps, or the episode's end)
with a push policy: a trained ``policy.bin`` of a ``push-train`` cell, or the built-in
scripted pusher (one unit behind P_a). The observation is Eq. 5, the reward the option's
(+30 on success, else −0.005·τ; also ``info["option_reward"]``); ``info["discount"]`` is
its γ^τ (γ = 0.999 per step), ``info["tau"]`` its length. Success (Eq. 1) terminates;
T_max decisions or the T_max·τ_max step budget truncate. The options run exactly as in the
runner's ``mode-train``, ``mode-eval`` and ``selector-eval`` cells.
"""

from __future__ import annotations

import math
import os
from typing import Any

import gymnasium as gym
import numpy as np

from . import _core
from ._params import SheepSpec, env_overrides, sheep_arg
from ._seeding import check_seed, first_seed

#: The Eq. 5 components, in order.
MODE_STATE_NAMES = (
    "mean_neighbours",
    "sd_neighbours",
    "dog_to_furthest",
    "sheep_to_goal",
    "sheep_to_dog",
    "sheep_to_furthest",
)


def read_push_policy(path: str | os.PathLike[str]) -> bytes:
    """The bytes of a ``policy.bin``; a corrupt one is refused when the env is built."""
    with open(path, "rb") as f:
        return f.read()


class HerdingEnv(gym.Env):
    """Sub-task 2: choose collect or drive; each step runs one option (docs/model.md §3).

    Args:
        preset: Table 3's row, ``"main"`` (L = 200, N = 50) or ``"simplified"`` (50, 15).
        side, n_sheep, goal_radius, t_max_decisions, tau_max: override the preset's values.
        sheep: a Table 1 preset name or a dict of overrides. It should be the world the push
            policy was trained in.
        push_policy: the path of a trained ``policy.bin``; ``None`` for the scripted pusher.
        retarget: ``"option-start"`` (default) or ``"every-step"`` (docs/model.md §3).
        push_normalisation: ``"trained-l"`` (default) or ``"env-l"``.
        drive_offset: the drive option's offset k (not in the paper; 0 = docs/model.md §3).
        gamma: the discount per low-level step (``info["discount"]`` = γ^τ).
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
        push_policy: str | os.PathLike[str] | None = None,
        retarget: str = "option-start",
        push_normalisation: str = "trained-l",
        drive_offset: float = 0.0,
        gamma: float = 0.999,
    ) -> None:
        overrides = env_overrides(
            side=side, n_sheep=n_sheep, goal_radius=goal_radius,
            t_max_decisions=t_max_decisions, tau_max=tau_max,
        )
        policy = None if push_policy is None else read_push_policy(push_policy)
        try:
            self._core = _core.HerdingCore(
                preset, overrides, sheep_arg(sheep), policy, retarget, push_normalisation,
                drive_offset, gamma,
            )
        except ValueError as e:
            if str(e).startswith("push_policy:"):
                raise ValueError(f"push_policy: {os.fspath(push_policy)}: {str(e)[13:]}") from None
            raise
        self.parameters = _core.herding_parameters(preset, overrides)
        high = np.array([1.0, 1.0] + [math.sqrt(2.0) + 1e-9] * 4)
        self.observation_space = gym.spaces.Box(0.0, high, shape=(6,), dtype=np.float64)
        self.action_space = gym.spaces.Discrete(2)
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
        return obs, {"scenario_seed": scenario_seed, "clusters": self._core.clusters}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Runs option ``action`` (0 = collect, 1 = drive) to its end."""
        obs, info = self._core.step(int(action))
        info["mode"] = "drive" if int(action) == 1 else "collect"
        info["is_success"] = info["terminated"]
        info["option_reward"] = info["reward"]
        return obs, info.pop("reward"), info.pop("terminated"), info.pop("truncated"), info

    def positions(self) -> dict[str, Any]:
        """The sheep (``[N, 2]``), the dog, the goal centre and radius, in field units."""
        (gx, gy), radius = self._core.goal
        return {
            "sheep": self._core.sheep_positions(),
            "dog": self._core.dog,
            "goal": (gx, gy),
            "goal_radius": radius,
        }
