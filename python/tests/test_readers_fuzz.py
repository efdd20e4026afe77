"""The readers of the runner's files as Python opens them, fed damaged copies of real ones:
``policy.bin`` through ``shepherd.PushPolicy`` (what the herding envs load), a store's
``manifest.json``, ``config.toml`` and Parquet tables through ``read_experiment`` (verified
and not), and a recording through ``tools/check_mcap.py``. Each damaged file is an error
naming it (``ValueError`` for a policy, ``ArtifactError`` for a store, a ``FAIL`` line for a
recording), never another exception, a Rust panic surfacing as ``PanicException`` (a
``BaseException``, so it fails these tests) or a hang.

Cuts at a stride through each file, then flipped bytes and random bytes behind the file's
first bytes, ``SHEPHERD_FUZZ_CASES`` of each (default 40; ``just fuzz`` runs more).
"""

from __future__ import annotations

import contextlib
import io
import os
import random
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

import shepherd
from shepherd.artifacts import ArtifactError, read_experiment

CASES = int(os.environ.get("SHEPHERD_FUZZ_CASES", "40"))
ROOT = Path(__file__).resolve().parents[2]


def damaged(good: bytes, keep: int, seed: int) -> Iterator[bytes]:
    """Cuts at 64 offsets through ``good``, then ``CASES`` copies with 1-8 flipped bytes and
    ``CASES`` with random bytes behind its first ``keep``."""
    rng = random.Random(seed)
    for cut in range(0, len(good), max(1, len(good) // 64)):
        yield good[:cut]
    for _ in range(CASES):
        b = bytearray(good)
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(len(b))] ^= rng.randint(1, 255)
        yield bytes(b)
    for _ in range(CASES):
        yield good[:keep] + rng.randbytes(rng.randint(0, 2048))


def test_damaged_policies_are_value_errors(runner_store: Path) -> None:
    good = next(runner_store.glob("push-train/**/policy.bin")).read_bytes()
    assert shepherd.PushPolicy.from_bytes(good) is not None
    count = 0
    for b in damaged(good, 16, 1):
        try:
            shepherd.PushPolicy.from_bytes(b)
        except ValueError:
            pass
        count += 1
    print(f"policy.bin: {count} cases")


def _each_file(store: Path, suffix: str) -> list[Path]:
    return sorted(p for p in store.rglob(f"*{suffix}") if ".plan" not in p.parts)


@pytest.mark.parametrize("name", ["manifest.json", "config.toml", ".parquet"])
@pytest.mark.parametrize("verify", [True, False])
def test_a_damaged_store_file_is_an_artifact_error_naming_it(
    store_copy: Path, name: str, verify: bool
) -> None:
    target = _each_file(store_copy, name)[-1]
    good = target.read_bytes()
    count = 0
    for b in damaged(good, 4, hash((name, verify)) & 0xFFFF):
        target.write_bytes(b)
        try:
            read_experiment(store_copy, verify=verify)
        except ArtifactError as e:
            assert any(str(store_copy) in p for p in e.problems), e.problems
        count += 1
    target.write_bytes(good)
    read_experiment(store_copy, verify=verify)
    print(f"{name} (verify={verify}): {count} cases")


def test_a_damaged_recording_fails_its_check_naming_it(recording: Path, tmp_path: Path) -> None:
    pytest.importorskip("mcap")
    sys.path.insert(0, str(ROOT / "tools"))
    import check_mcap

    good = recording.read_bytes()
    scratch = tmp_path / "damaged.mcap"
    count = 0
    with contextlib.redirect_stdout(io.StringIO()) as said:
        assert check_mcap.main([str(recording)]) == 0
        for b in damaged(good, 8, 3):
            scratch.write_bytes(b)
            assert check_mcap.main([str(scratch)]) in (0, 1)
            count += 1
    failed = [line for line in said.getvalue().splitlines() if line.startswith("FAIL")]
    assert failed and all(str(scratch) in line for line in failed)
    print(f"trajectories.mcap: {count} cases")
