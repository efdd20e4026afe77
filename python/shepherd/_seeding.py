"""How ``reset(seed=...)`` maps onto the simulator's streams.

A reset with seed ``s`` plays the scenario drawn from the Rust stream ``stream(s)``: the
runner draws evaluation scenario ``i`` from ``stream(scenario_seed_i)`` the same way, so a
``scenario_seed`` of an evaluation table, given to ``reset``, replays that scenario. The
``k``-th reset without a seed after it plays ``derive_indexed(s, k)``. An env never seeded
takes its first seed from Gymnasium's ``np_random`` (fresh entropy).
"""

from __future__ import annotations

import numpy as np

U64 = 2**64


def check_seed(seed: object, name: str = "seed") -> int:
    """``seed`` as a scenario seed (an int in [0, 2**64)), or ``ValueError`` naming it."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"{name}: {seed!r} is not an integer")
    seed = int(seed)
    if not 0 <= seed < U64:
        raise ValueError(f"{name}: {seed} is not in [0, 2**64)")
    return seed


def first_seed(np_random: np.random.Generator) -> int:
    """A scenario seed for an env reset without ever being given one."""
    return int(np_random.integers(0, 2**63, dtype=np.int64))
