"""``shepherd.LowLevelHerdingVectorEnv``: B ``LowLevelHerdingEnv`` stepped in Rust in one call.

Actions are read from, and observations, rewards, terminations and truncations written into,
numpy arrays without a copy on the Rust side; with ``copy=False`` ``step`` returns those
buffers themselves (overwritten by the next call), with ``copy=True`` (the default, as in
Gymnasium's ``SyncVectorEnv``) copies of them. Env ``i`` behaves exactly as a single env
reset with the same seeds: ``reset(seed=s)`` seeds env ``i`` with ``s + i`` (a list gives
one seed per env). Autoreset is Gymnasium's next-step mode: the call after an env's episode
ends resets it (reward 0) and ignores its action.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from ._params import SheepSpec, env_overrides, sheep_arg
from ._seeding import check_seed
from .low_level import ACTION_SPACE, observation_space


class LowLevelHerdingVectorEnv(VectorEnv):
    """``num_envs`` low-level herding envs (see ``LowLevelHerdingEnv`` for the arguments)."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 64,
        *,
        preset: str = "main",
        side: float | None = None,
        n_sheep: int | None = None,
        goal_radius: float | None = None,
        t_max_decisions: int | None = None,
        tau_max: int | None = None,
        sheep: SheepSpec = "paper",
        copy: bool = True,
    ) -> None:
        overrides = env_overrides(
            side=side, n_sheep=n_sheep, goal_radius=goal_radius,
            t_max_decisions=t_max_decisions, tau_max=tau_max,
        )
        self._core = _core.LowLevelBatch(num_envs, preset, overrides, sheep_arg(sheep))
        self.num_envs = self._core.num_envs
        self.parameters = _core.herding_parameters(preset, overrides)
        self.single_observation_space = observation_space(self.parameters["n_sheep"])
        self.single_action_space = ACTION_SPACE
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        b, width = self.num_envs, self._core.observation_len
        self._obs = np.zeros((b, width), dtype=np.float64)
        self._rewards = np.zeros(b, dtype=np.float64)
        self._terminated = np.zeros(b, dtype=np.bool_)
        self._truncated = np.zeros(b, dtype=np.bool_)
        self._copy = copy
        self._seeded = False

    def _seeds(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        b = self.num_envs
        if seed is None:
            if self._seeded:
                return [None] * b
            entropy = np.random.SeedSequence().generate_state(b, dtype=np.uint64)
            return [int(s) for s in entropy]
        if isinstance(seed, (int, np.integer)):
            return [check_seed(int(seed) + i) for i in range(b)]
        seeds = list(seed)
        if len(seeds) != b:
            raise ValueError(f"seed: {len(seeds)} seeds given for {b} envs")
        return [None if s is None else check_seed(s) for s in seeds]

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Resets every env (or those of ``options["reset_mask"]``); ``seed`` as above."""
        seeds = self._seeds(seed)
        self._seeded = True
        mask = None
        if options and "reset_mask" in options:
            mask = [bool(m) for m in np.asarray(options["reset_mask"])]
        scenario_seeds = self._core.reset(seeds, self._obs, mask)
        obs = self._obs.copy() if self._copy else self._obs
        return obs, {"scenario_seed": np.array(scenario_seeds, dtype=np.uint64)}

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One step of every env (next-step autoreset)."""
        actions = np.ascontiguousarray(actions, dtype=np.float64)
        self._core.step(actions, self._obs, self._rewards, self._terminated, self._truncated)
        if self._copy:
            return (self._obs.copy(), self._rewards.copy(), self._terminated.copy(),
                    self._truncated.copy(), {})
        return self._obs, self._rewards, self._terminated, self._truncated, {}

    def strombom_actions(self) -> np.ndarray:
        """The Strömbom dog's actions for every env's current state, ``[B, 2]``."""
        return self._core.strombom_actions()

    def steps(self) -> np.ndarray:
        """Steps taken in each env's current episode."""
        return np.array(self._core.steps(), dtype=np.uint32)
