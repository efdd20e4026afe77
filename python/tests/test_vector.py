"""The Rust-stepped batch against B single envs, step by step and across autoresets."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import shepherd


def test_env_i_is_the_single_env_seeded_s_plus_i_across_autoresets() -> None:
    b, steps = 4, 400
    # A small budget, so episodes end (truncated) and autoreset within the run.
    kwargs = dict(preset="simplified", n_sheep=6, t_max_decisions=10, tau_max=10)
    vec = shepherd.LowLevelHerdingVectorEnv(b, **kwargs)
    singles = [shepherd.LowLevelHerdingEnv(**kwargs) for _ in range(b)]
    rng = np.random.default_rng(0)
    obs, info = vec.reset(seed=100)
    assert list(info["scenario_seed"]) == [100 + i for i in range(b)]
    expected = [env.reset(seed=100 + i)[0] for i, env in enumerate(singles)]
    assert np.array_equal(obs, np.stack(expected))
    ended = [False] * b
    resets = 0
    for _ in range(steps):
        actions = rng.uniform(-1, 1, size=(b, 2))
        obs, rewards, terminated, truncated, _ = vec.step(actions)
        for i, env in enumerate(singles):
            if ended[i]:
                # Next-step autoreset: this call reset env i and ignored its action.
                want, r, te, tr = env.reset()[0], 0.0, False, False
                resets += 1
            else:
                want, r, te, tr, _ = env.step(actions[i])
            assert np.array_equal(obs[i], want)
            assert (rewards[i], terminated[i], truncated[i]) == (r, te, tr)
            ended[i] = te or tr
    assert resets >= b


def test_strombom_actions_herd_the_batch() -> None:
    vec = shepherd.LowLevelHerdingVectorEnv(3, preset="simplified")
    single = shepherd.LowLevelHerdingEnv(preset="simplified")
    vec.reset(seed=[7, 8, 9])
    single.reset(seed=8)
    done = np.zeros(3, dtype=bool)
    for _ in range(1500):
        actions = vec.strombom_actions()
        if not done[1]:
            assert np.array_equal(actions[1], single.strombom_action())
            single.step(actions[1])
        terminated = vec.step(actions)[2]
        done |= terminated
        if done.all():
            break
    assert done.all(), "the Strömbom dog solves these simplified-env scenarios"


def test_copy_false_returns_the_buffers_copy_true_does_not() -> None:
    shared = shepherd.LowLevelHerdingVectorEnv(2, preset="simplified", copy=False)
    shared.reset(seed=0)
    a = shared.step(np.zeros((2, 2)))[0]
    b = shared.step(np.zeros((2, 2)))[0]
    assert a is b
    copied = shepherd.LowLevelHerdingVectorEnv(2, preset="simplified")
    copied.reset(seed=0)
    a = copied.step(np.zeros((2, 2)))[0]
    b = copied.step(np.zeros((2, 2)))[0]
    assert a is not b and not np.array_equal(a, b)


def test_reset_mask_resets_only_the_masked_envs() -> None:
    vec = shepherd.LowLevelHerdingVectorEnv(2, preset="simplified")
    before, _ = vec.reset(seed=[1, 2])
    vec.step(np.ones((2, 2)))
    after, info = vec.reset(seed=[3, None], options={"reset_mask": [True, False]})
    assert np.array_equal(after[0], shepherd.LowLevelHerdingEnv(preset="simplified").reset(seed=3)[0])
    assert not np.array_equal(after[1], before[1])  # env 1 kept its stepped state
    assert info["scenario_seed"][0] == 3


def test_make_vec_builds_the_rust_batch() -> None:
    vec = gym.make_vec(
        "shepherd/LowLevelHerding-v0", num_envs=5, vectorization_mode="vector_entry_point",
        preset="simplified",
    )
    assert isinstance(vec.unwrapped, shepherd.LowLevelHerdingVectorEnv)
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (5, 4 + 2 * 15) and obs in vec.observation_space
    obs, rewards, *_ = vec.step(vec.action_space.sample())
    assert rewards.shape == (5,) and obs in vec.observation_space


def test_bad_batches_are_refused_naming_the_argument() -> None:
    with pytest.raises(ValueError, match="num_envs"):
        shepherd.LowLevelHerdingVectorEnv(0)
    vec = shepherd.LowLevelHerdingVectorEnv(2, preset="simplified")
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="actions"):
        vec.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="seed"):
        vec.reset(seed=[1, 2, 3])
