"""The three environments against Gymnasium's checker, seeding, and their spaces."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import shepherd

ENVS = {
    "push": lambda: shepherd.PushEnv(),
    "push-curriculum": lambda: shepherd.PushEnv(curriculum=True),
    "herding-main": lambda: shepherd.HerdingEnv(),
    "herding-simplified": lambda: shepherd.HerdingEnv(preset="simplified", drive_offset=0.2),
    "low-level-main": lambda: shepherd.LowLevelHerdingEnv(),
    "low-level-small": lambda: shepherd.LowLevelHerdingEnv(preset="simplified", n_sheep=3),
}


@pytest.mark.parametrize("name", sorted(ENVS))
def test_check_env_passes(name: str) -> None:
    check_env(ENVS[name](), skip_render_check=True)


@pytest.mark.parametrize("env_id", sorted(shepherd.registration.ENVS))
def test_registered_ids_make_checked_envs(env_id: str) -> None:
    env = gym.make(env_id)
    obs, _ = env.reset(seed=3)
    assert obs in env.observation_space
    obs, *_ = env.step(env.action_space.sample())
    assert obs in env.observation_space


def test_keyword_arguments_reach_the_env() -> None:
    env = gym.make("shepherd/LowLevelHerding-v0", preset="simplified", n_sheep=7, sheep="paper-45-5")
    assert env.observation_space.shape == (4 + 2 * 7,)
    assert env.unwrapped.parameters["side"] == 50.0
    assert shepherd.HerdingEnv(preset="main", tau_max=4).parameters["tau_max"] == 4


def rollout(env: gym.Env, seed: int, steps: int, actions_seed: int = 0) -> list[np.ndarray]:
    """Observations of a rollout from reset(seed=seed) with seeded random actions,
    resetting without a seed when an episode ends."""
    env.action_space.seed(actions_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        out.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(obs)
    return out


@pytest.mark.parametrize("name", ["push", "push-curriculum", "herding-simplified", "low-level-small"])
def test_same_seed_same_trajectory_other_seed_another(name: str) -> None:
    steps = 40 if name.startswith("herding") else 600
    a = rollout(ENVS[name](), seed=11, steps=steps)
    b = rollout(ENVS[name](), seed=11, steps=steps)
    c = rollout(ENVS[name](), seed=12, steps=steps)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not np.array_equal(a[0], c[0])


def test_reset_seed_names_the_scenario_and_later_resets_derive_from_it() -> None:
    env = shepherd.LowLevelHerdingEnv(preset="simplified")
    _, info = env.reset(seed=5)
    assert info["scenario_seed"] == 5
    _, info = env.reset()
    assert info["scenario_seed"] == shepherd.derive_indexed(5, 1)
    _, info = env.reset()
    assert info["scenario_seed"] == shepherd.derive_indexed(5, 2)
    # A scenario seed replays its scenario, whatever came before.
    first, _ = shepherd.LowLevelHerdingEnv(preset="simplified").reset(seed=shepherd.derive_indexed(5, 2))
    again, _ = env.reset(seed=shepherd.derive_indexed(5, 2))
    assert np.array_equal(first, again)


def test_unseeded_envs_differ() -> None:
    a, _ = shepherd.LowLevelHerdingEnv().reset()
    b, _ = shepherd.LowLevelHerdingEnv().reset()
    assert not np.array_equal(a, b)


def test_eval_set_seeds_are_the_runners() -> None:
    # Pinned from a runner's config.toml: quick.toml's herding set has seed 17757263682503802458.
    set_seed = shepherd.derive_seed(shepherd.derive_seed(0, "quick"), "eval-set/herding")
    assert set_seed == 17757263682503802458
    assert shepherd.eval_set_seeds("quick", "herding", 3) == [
        shepherd.derive_indexed(set_seed, i) for i in range(3)
    ]


def test_herding_info_reports_the_option() -> None:
    env = shepherd.HerdingEnv(preset="simplified")
    env.reset(seed=1)
    _, reward, terminated, truncated, info = env.step(1)
    assert 1 <= info["tau"] <= 10 and info["mode"] == "drive"
    assert info["discount"] == pytest.approx(0.999 ** info["tau"], rel=1e-15)
    assert reward == info["option_reward"] == (30.0 if terminated else pytest.approx(-0.005 * info["tau"]))
    assert info["steps"] == info["tau"] and info["decisions"] == 1


def test_herding_episode_ends_within_its_budgets() -> None:
    env = shepherd.HerdingEnv(preset="simplified", t_max_decisions=5)
    env.reset(seed=2)
    for k in range(1, 6):
        _, _, terminated, truncated, info = env.step(0)
        if terminated or truncated:
            break
    assert terminated or (truncated and info["ended_by"] in ("decisions", "steps"))
    assert info["decisions"] == k <= 5
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_push_env_rewards_and_eq3() -> None:
    env = shepherd.PushEnv()
    obs, _ = env.reset(seed=4)
    p = env.positions()
    (dx, dy), (ax, ay), (bx, by) = p["dog"], p["sheep"], p["target"]
    assert np.array_equal(obs, np.array([dx - bx, dy - by, ax - bx, ay - by]) / 60.0)
    _, reward, terminated, _, _ = env.step(np.zeros(2))
    assert reward == (15.0 - 0.06 if terminated else -0.06)


def test_the_curriculum_starts_near_and_grows() -> None:
    env = shepherd.PushEnv(curriculum={"omega": 2, "theta": 0.4})
    _, info = env.reset(seed=0)
    assert info["bound_d_a_dog"] == pytest.approx(4.0 + 1.0)
    assert info["bound_d_ab"] == pytest.approx(2.2 + 1.0)
    p = env.positions()
    assert np.hypot(p["sheep"][0] - p["dog"][0], p["sheep"][1] - p["dog"][1]) <= 5.0
    # The Strömbom pusher solves these near scenarios; two successes grow the bounds.
    policy_free_growth = []
    for _ in range(6):
        while True:
            pos = env.positions()
            a, b, dog = (np.array(pos[k]) for k in ("sheep", "target", "dog"))
            behind = a + (a - b) / max(np.linalg.norm(a - b), 1e-12) * 0.4
            _, _, terminated, truncated, _ = env.step(np.clip((behind - dog) / 1.5, -1, 1))
            if terminated or truncated:
                break
        _, info = env.reset()
        policy_free_growth.append(info["bound_d_ab"])
    assert policy_free_growth[-1] > 2.2 + 1.0
