"""The Gymnasium ids: ``gymnasium.make("shepherd/Push-v0", **kwargs)`` and so on, keyword
arguments as the classes take them; ``gymnasium.make_vec("shepherd/LowLevelHerding-v0",
num_envs=B, vectorization_mode="vector_entry_point")`` builds the Rust-stepped batch."""

from __future__ import annotations

import gymnasium as gym

#: id → (entry point, vector entry point or None).
ENVS = {
    "shepherd/Push-v0": ("shepherd.push:PushEnv", None),
    "shepherd/Herding-v0": ("shepherd.herding:HerdingEnv", None),
    "shepherd/LowLevelHerding-v0": (
        "shepherd.low_level:LowLevelHerdingEnv",
        "shepherd.vector:LowLevelHerdingVectorEnv",
    ),
}


def register_envs() -> None:
    """Registers every id once (importing ``shepherd`` again does nothing)."""
    for env_id, (entry_point, vector_entry_point) in ENVS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point=entry_point,
            vector_entry_point=vector_entry_point,
            disable_env_checker=False,
        )
