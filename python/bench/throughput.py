"""Throughput of the Python environments (a measurement, not a test).

Steps per second of ``LowLevelHerdingEnv`` through ``step()`` and of the Rust-stepped
``LowLevelHerdingVectorEnv`` (B envs per call), of ``PushEnv`` and of ``HerdingEnv``
(decisions and the low-level steps inside them), each timed in wall time and in CPU time of
this process (one thread), with random actions drawn before the clock starts. With
``--shepherd-gym PYTHON`` it then measures the public ``shepherd_gym`` env (buntyke/shepherd_gym,
``ShepherdEnv(continuous=True, num_sheep=N)``) in that interpreter, back to back in the
same run: its env module is loaded by path, since the package's ``__init__`` imports torch
and tensorboardX for its imitation utilities; each of its steps is three simulation updates.

    python bench/throughput.py --sheep 50 --batch 64 [--shepherd-gym /path/to/venv/bin/python]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

import shepherd

SHEPHERD_GYM = r"""
import importlib.util, json, site, sys, time, warnings
import numpy as np
warnings.filterwarnings("ignore")
path = next(p for p in (s + "/shepherd_gym/envs/shepherd_env.py" for s in site.getsitepackages())
            if __import__("os").path.exists(p))
spec = importlib.util.spec_from_file_location("shepherd_env", path)
module = importlib.util.module_from_spec(spec)
spec.loader.exec_module(module)
n, seconds = int(sys.argv[1]), float(sys.argv[2])
env = module.ShepherdEnv(continuous=True, num_sheep=n)
env.seed(0)
env.reset()
actions = np.random.default_rng(0).uniform(-np.pi, np.pi, size=(1 << 16, 1))
steps, wall, cpu = 0, time.perf_counter(), time.process_time()
while time.perf_counter() - wall < seconds:
    for k in range(100):
        done = env.step(actions[(steps + k) & 0xFFFF])[2]
        if done:
            env.reset()
    steps += 100
print(json.dumps({"steps": steps, "wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu}))
"""


def timed(run, seconds: float) -> dict[str, float]:
    """Calls ``run(k)`` (k steps) until ``seconds`` of wall time have passed."""
    steps, wall, cpu = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - wall < seconds:
        steps += run(steps)
    return {"steps": steps, "wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu}


def single_low_level(n: int, seconds: float) -> dict[str, float]:
    env = shepherd.LowLevelHerdingEnv(n_sheep=n, side=200.0 * (n / 50) ** 0.5 if n > 50 else None)
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(1 << 16, 2)).astype(np.float32)

    def run(done: int) -> int:
        for k in range(1000):
            _, _, terminated, truncated, _ = env.step(actions[(done + k) & 0xFFFF])
            if terminated or truncated:
                env.reset()
        return 1000

    return timed(run, seconds)


def vector_low_level(n: int, b: int, seconds: float, copy: bool) -> dict[str, float]:
    env = shepherd.LowLevelHerdingVectorEnv(
        b, n_sheep=n, side=200.0 * (n / 50) ** 0.5 if n > 50 else None, copy=copy
    )
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(256, b, 2))

    def run(done: int) -> int:
        for k in range(20):
            env.step(actions[(done // b + k) % 256])
        return 20 * b

    return timed(run, seconds)


def push(seconds: float) -> dict[str, float]:
    env = shepherd.PushEnv()
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(1 << 16, 2)).astype(np.float32)

    def run(done: int) -> int:
        for k in range(1000):
            _, _, terminated, truncated, _ = env.step(actions[(done + k) & 0xFFFF])
            if terminated or truncated:
                env.reset()
        return 1000

    return timed(run, seconds)


def herding(seconds: float) -> dict[str, float]:
    env = shepherd.HerdingEnv()
    env.reset(seed=0)
    modes = np.random.default_rng(0).integers(0, 2, size=1 << 16)
    low_level = [0]

    def run(done: int) -> int:
        for k in range(100):
            _, _, terminated, truncated, info = env.step(modes[(done + k) & 0xFFFF])
            low_level[0] += info["tau"]
            if terminated or truncated:
                env.reset()
        return 100

    out = timed(run, seconds)
    out["low_level_steps"] = low_level[0]
    return out


def shepherd_gym(python: str, n: int, seconds: float) -> dict[str, float]:
    run = subprocess.run([python, "-c", SHEPHERD_GYM, str(n), str(seconds)],
                         capture_output=True, text=True, check=True)
    return json.loads(run.stdout.strip().splitlines()[-1])


def cpu_model() -> str:
    """The CPU's model name (Linux), else the machine type."""
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.machine()


def rate(m: dict[str, float], key: str = "steps") -> tuple[float, float]:
    return m[key] / m["wall"], m[key] / m["cpu"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sheep", type=int, default=50, help="N (the main env's 50 by default)")
    parser.add_argument("--batch", type=int, default=64, help="B of the vector env")
    parser.add_argument("--seconds", type=float, default=3.0, help="per measurement")
    parser.add_argument("--shepherd-gym", metavar="PYTHON", help="an interpreter with shepherd_gym")
    args = parser.parse_args()
    print(f"# {cpu_model()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, shepherd SIMD path {shepherd._core.SIMD_PATH}")
    print(f"# N = {args.sheep}, B = {args.batch}, {args.seconds} s per row; steps/s (wall) and "
          "steps per CPU-second")
    rows = [
        (f"LowLevelHerdingEnv.step(), N = {args.sheep}", single_low_level(args.sheep, args.seconds)),
        (f"LowLevelHerdingVectorEnv, B = {args.batch}, N = {args.sheep}",
         vector_low_level(args.sheep, args.batch, args.seconds, copy=True)),
        (f"LowLevelHerdingVectorEnv, B = {args.batch}, N = {args.sheep}, copy=False",
         vector_low_level(args.sheep, args.batch, args.seconds, copy=False)),
        ("PushEnv.step()", push(args.seconds)),
    ]
    decisions = herding(args.seconds)
    rows.append(("HerdingEnv.step() (decisions, scripted pusher)", decisions))
    if args.shepherd_gym:
        rows.append((f"shepherd_gym ShepherdEnv.step(), N = {args.sheep}",
                     shepherd_gym(args.shepherd_gym, args.sheep, args.seconds)))
    print("| env | steps/s (wall) | steps per CPU-second |")
    print("|---|---:|---:|")
    for name, m in rows:
        wall, cpu = rate(m)
        print(f"| {name} | {wall:,.0f} | {cpu:,.0f} |")
    wall, cpu = rate(decisions, "low_level_steps")
    print(f"| HerdingEnv, low-level steps inside the options | {wall:,.0f} | {cpu:,.0f} |")
    if args.shepherd_gym:
        gym_steps = rows[-1][1]
        updates = {**gym_steps, "updates": 3 * gym_steps["steps"]}
        wall, cpu = rate(updates, "updates")
        print(f"| shepherd_gym, its simulation updates (3 per step) | {wall:,.0f} | {cpu:,.0f} |")
        ours = [rate(rows[k][1])[1] for k in (1, 0)]
        print(f"# per CPU-second, vector env / shepherd_gym: {ours[0] / rate(gym_steps)[1]:,.0f}x "
              f"per step, {ours[0] / cpu:,.0f}x per simulation update; single env: "
              f"{ours[1] / rate(gym_steps)[1]:,.0f}x, {ours[1] / cpu:,.0f}x")


if __name__ == "__main__":
    sys.exit(main())
