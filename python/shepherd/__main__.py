"""``python -m shepherd``: a first look. The Strömbom dog herds the first scenarios of
``experiments/paper.toml``'s evaluation set through ``LowLevelHerdingEnv`` (the same
scenarios, outcomes and step counts as the runner's ``strombom`` cells), then a short
throughput measurement of the vector env."""

from __future__ import annotations

import argparse
import time

import numpy as np

import shepherd


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", type=int, default=5)
    args = parser.parse_args()
    env = shepherd.LowLevelHerdingEnv(preset="main")
    print(f"The Strömbom dog, main env (N = 50, L = 200), "
          f"paper.toml's herding scenarios 0–{args.scenarios - 1}")
    for k, seed in enumerate(shepherd.eval_set_seeds("paper", "herding", args.scenarios)):
        env.reset(seed=seed)
        while True:
            _, _, terminated, truncated, info = env.step(env.strombom_action())
            if terminated or truncated:
                break
        outcome = "all sheep in the goal" if terminated else "budget spent"
        print(f"  scenario {k} (seed {seed}): {outcome} after {info['steps']} steps")
    vec = shepherd.LowLevelHerdingVectorEnv(64)
    vec.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(64, 2))
    started, steps = time.perf_counter(), 0
    while time.perf_counter() - started < 1.0:
        vec.step(actions)
        steps += 64
    print(f"LowLevelHerdingVectorEnv, B = 64: {steps / (time.perf_counter() - started):,.0f} env steps/s")


if __name__ == "__main__":
    main()
