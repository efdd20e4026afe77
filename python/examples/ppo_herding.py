"""Stable-Baselines3 PPO on ``shepherd.HerdingEnv`` (sub-task 2: collect or drive), then its
evaluation on the scenarios ``experiments/paper.toml`` evaluates every selector on.

PPO picks an option at every decision (Eq. 5 in, collect/drive out, as the paper's mode
agent did); the options are run by a push policy: a trained ``policy.bin`` of a
``push-train`` cell (``--push-policy``), or the built-in scripted pusher. After
``--decisions`` decisions of training, the frozen policy (``--actions sample``, the paper
comparison, or ``greedy``) and the drive-only reference selector are scored on the first
``--scenarios`` of paper.toml's 100 ``herding`` scenarios (``shepherd.eval_set_seeds``), the
same ones the runner's ``mode-eval`` and ``selector-eval`` cells meet, so the printout sits
beside ``reports/paper/``'s rows.

    pip install "./python[sb3]"
    python python/examples/ppo_herding.py --decisions 4000 --scenarios 20
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import shepherd


def evaluate(env: shepherd.HerdingEnv, choose, seeds: list[int]) -> dict[str, float]:
    """Success rate and mean task time (low-level steps, solved episodes) on ``seeds``."""
    solved, steps = 0, []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        while True:
            obs, _, terminated, truncated, info = env.step(choose(obs))
            if terminated or truncated:
                break
        if terminated:
            solved += 1
            steps.append(info["steps"])
    return {
        "success": solved / len(seeds),
        "steps": float(np.mean(steps)) if steps else float("nan"),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--decisions", type=int, default=4000, help="training decisions")
    parser.add_argument("--scenarios", type=int, default=100, help="evaluation scenarios (≤ 100)")
    parser.add_argument("--preset", default="main", choices=["main", "simplified"])
    parser.add_argument("--push-policy", help="a push-train cell's policy.bin (default: scripted)")
    parser.add_argument("--actions", default="sample", choices=["sample", "greedy"])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    try:
        from stable_baselines3 import PPO
    except ImportError:
        raise SystemExit('this example needs Stable-Baselines3: pip install "./python[sb3]"') from None

    kwargs = dict(preset=args.preset, push_policy=args.push_policy)
    env = shepherd.HerdingEnv(**kwargs)
    # PPO discounts per decision: 0.99 ≈ 0.999^τ_max, a full-length option's discount
    # (info["discount"] holds each option's own γ^τ, for learners that use it).
    model = PPO("MlpPolicy", env, n_steps=512, batch_size=128, gamma=0.99, seed=args.seed, verbose=0)
    started = time.perf_counter()
    model.learn(total_timesteps=args.decisions)
    print(f"trained PPO for {args.decisions} decisions in {time.perf_counter() - started:.1f} s")

    seeds = shepherd.eval_set_seeds("paper", "herding", 100)[: args.scenarios]
    eval_env = shepherd.HerdingEnv(**kwargs)
    deterministic = args.actions == "greedy"
    ppo = evaluate(eval_env, lambda obs: int(model.predict(obs, deterministic=deterministic)[0]), seeds)
    drive = evaluate(eval_env, lambda obs: 1, seeds)
    print(f"evaluation on paper.toml's first {len(seeds)} herding scenarios ({args.preset} env):")
    print("| selector | success | task time (solved, steps) |")
    print("|---|---:|---:|")
    print(f"| PPO, {args.actions} | {ppo['success']:.0%} | {ppo['steps']:.0f} |")
    print(f"| drive-only | {drive['success']:.0%} | {drive['steps']:.0f} |")


if __name__ == "__main__":
    main()
