"""Bad arguments raise ``ValueError`` naming the parameter."""

from __future__ import annotations

from pathlib import Path

import pytest

import shepherd


@pytest.mark.parametrize(
    ("make", "name"),
    [
        (lambda: shepherd.LowLevelHerdingEnv(n_sheep=-1), "n_sheep"),
        (lambda: shepherd.LowLevelHerdingEnv(n_sheep=0), "n_sheep"),
        (lambda: shepherd.HerdingEnv(n_sheep=-5), "n_sheep"),
        (lambda: shepherd.LowLevelHerdingVectorEnv(4, n_sheep=-1), "n_sheep"),
        (lambda: shepherd.LowLevelHerdingEnv(preset="huge"), "preset"),
        (lambda: shepherd.HerdingEnv(preset="paper"), "preset"),
        (lambda: shepherd.PushEnv(sheep="paper-4-55"), "sheep"),
        (lambda: shepherd.LowLevelHerdingEnv(sheep="papr"), "sheep"),
        (lambda: shepherd.LowLevelHerdingEnv(sheep={"r_dog": -1.0}), "sheep.r_dog"),
        (lambda: shepherd.LowLevelHerdingEnv(sheep={"v_dgo": 1.0}), "sheep.v_dgo"),
        (lambda: shepherd.LowLevelHerdingEnv(sheep={"respond": "never"}), "sheep.respond"),
        (lambda: shepherd.LowLevelHerdingEnv(sheep=3), "sheep"),
        (lambda: shepherd.LowLevelHerdingEnv(side=-1.0), "side"),
        (lambda: shepherd.LowLevelHerdingEnv(goal_radius=150.0), "goal_radius"),
        (lambda: shepherd.LowLevelHerdingEnv(tau_max=0), "tau_max"),
        (lambda: shepherd.PushEnv(t_max=0), "t_max"),
        (lambda: shepherd.PushEnv(goal_radius=40.0), "goal_radius"),
        (lambda: shepherd.PushEnv(curriculum={"theta": 2.0}), "curriculum.theta"),
        (lambda: shepherd.PushEnv(curriculum={"omga": 3}), "curriculum"),
        (lambda: shepherd.HerdingEnv(retarget="never"), "retarget"),
        (lambda: shepherd.HerdingEnv(push_normalisation="x"), "push_normalisation"),
        (lambda: shepherd.HerdingEnv(drive_offset=-0.1), "drive_offset"),
        (lambda: shepherd.HerdingEnv(gamma=1.5), "gamma"),
    ],
)
def test_bad_parameters_name_themselves(make, name: str) -> None:
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        make()


def test_an_unknown_preset_lists_the_accepted_ones() -> None:
    with pytest.raises(ValueError, match="paper-044-5-5"):
        shepherd.LowLevelHerdingEnv(sheep="nope")
    with pytest.raises(ValueError, match="simplified"):
        shepherd.LowLevelHerdingEnv(preset="nope")


@pytest.mark.parametrize(
    "content",
    [b"", b"SHPOLICY", b"PK\x03\x04 not a policy at all", b"SHPOLICY\x04\x00\x00\x00\xff\xff\x00\x00{"],
)
def test_a_corrupt_policy_file_is_refused_naming_it(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "policy.bin"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="push_policy") as e:
        shepherd.HerdingEnv(push_policy=path)
    assert str(path) in str(e.value)
    with pytest.raises(ValueError, match="push_policy"):
        shepherd.load_push_policy(str(path))


def test_a_missing_policy_file_is_a_file_not_found_error(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        shepherd.HerdingEnv(push_policy=tmp_path / "absent.bin")


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, "3"])
def test_bad_seeds_are_refused(seed) -> None:
    with pytest.raises(ValueError, match="seed"):
        shepherd.LowLevelHerdingEnv(preset="simplified").reset(seed=seed)


def test_a_bad_mode_is_refused() -> None:
    env = shepherd.HerdingEnv(preset="simplified")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(2)
