"""The ``/scene`` and ``/log`` topics of a recording against Foxglove's own schemas: every
message of a Strömbom evaluation's ``trajectories.mcap`` validates against
``foxglove.SceneUpdate`` or ``foxglove.Log`` as the ``@foxglove/schemas`` package publishes them in JSON Schema (version 2.1.0, generated
from the Foxglove SDK), fetched from the npm registry and checked against its published
SHA-512; and the schemas the recording carries are those. Skipped, saying why, where the
registry cannot be reached.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import re
import tarfile
import urllib.request
from pathlib import Path

import pytest

PACKAGE = "https://registry.npmjs.org/@foxglove/schemas/-/schemas-2.1.0.tgz"
INTEGRITY = "sha512-Av19oG2AdRG5k/36iR/44bRrQB8fI7B5kad1gamXg9morMzklYlhl9+s578eXCR/V8RIeUo+zoUIf1UUt6gyZQ=="


@pytest.fixture(scope="module")
def foxglove_schemas() -> dict[str, dict]:
    """The package's JSON schemas by name (``SceneUpdate``, ``Log``)."""
    try:
        with urllib.request.urlopen(PACKAGE, timeout=60) as response:
            tarball = response.read()
    except OSError as e:
        pytest.skip(f"cannot fetch {PACKAGE}: {e}")
    digest = "sha512-" + base64.b64encode(hashlib.sha512(tarball).digest()).decode()
    assert digest == INTEGRITY, f"{PACKAGE}: {digest}, the registry publishes {INTEGRITY}"
    with tarfile.open(fileobj=io.BytesIO(tarball)) as archive:
        source = archive.extractfile("package/dist/jsonschema/index.js").read().decode()
    # The module assigns each schema as a JSON literal: `exports.SceneUpdate = {...};`.
    schemas = {}
    for name in ("SceneUpdate", "Log"):
        found = re.search(rf"exports\.{name} = (\{{.*?\n\}});", source, re.S)
        assert found, f"no {name} schema in the package"
        schemas[name] = json.loads(found.group(1))
    return schemas


@pytest.fixture(scope="module")
def scene_update_schema(foxglove_schemas: dict[str, dict]) -> dict:
    return foxglove_schemas["SceneUpdate"]


def test_every_scene_message_validates_against_foxglove_s_schema(
    recording: Path, scene_update_schema: dict
) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    from mcap.reader import make_reader

    validator = jsonschema.Draft202012Validator(scene_update_schema)
    count, with_arrow = 0, 0
    with open(recording, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages(topics=["/scene"]):
            assert schema.name == "foxglove.SceneUpdate"
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            assert json.loads(schema.data) == scene_update_schema
            body = json.loads(message.data)
            errors = sorted(validator.iter_errors(body), key=lambda e: list(e.path))
            assert not errors, f"message {count}: {errors[0].message} at {list(errors[0].path)}"
            entity = body["entities"][0]
            assert entity["frame_id"] == "field"
            t = entity["timestamp"]
            assert t["sec"] * 1_000_000_000 + t["nsec"] == message.log_time
            with_arrow += bool(entity["arrows"])
            count += 1
    assert count > 0, "no /scene message"
    assert with_arrow > 0, "the Strömbom dog's options drew no arrow"


def test_every_log_message_validates_against_foxglove_s_schema(
    recording: Path, foxglove_schemas: dict[str, dict]
) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    from mcap.reader import make_reader

    validator = jsonschema.Draft202012Validator(foxglove_schemas["Log"])
    messages = []
    with open(recording, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=["/log"]):
            assert schema.name == "foxglove.Log" and schema.encoding == "jsonschema"
            assert json.loads(schema.data) == foxglove_schemas["Log"]
            body = json.loads(message.data)
            errors = list(validator.iter_errors(body))
            assert not errors, f"{body}: {errors[0].message}"
            t = body["timestamp"]
            assert t["sec"] * 1_000_000_000 + t["nsec"] == message.log_time
            messages.append(body["message"])
    assert messages[0].startswith("scenario 0 (evaluation scenario 0, seed ")
    assert " ends at step " in messages[-1]
    assert any(m.startswith(("collect from step", "drive from step")) for m in messages)
