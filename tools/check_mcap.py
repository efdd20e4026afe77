#!/usr/bin/env python3
"""Checks trajectory recordings (trajectories.mcap, written by pipeline/shepherd-record) with
the reference Python reader, the `mcap` package: the seven topics and their jsonschema schemas,
message counts per topic against the summary statistics and against each other, log times
that never go back, JSON bodies holding every field their schema requires, and the metadata
records (cell id, config hash, one record with the seed per scenario).

    python tools/check_mcap.py [PATH ...]   # files, cell directories or whole artifact trees

Exit status 0 when every file passes, 1 when one fails, 2 when no file is found.
"""

import json
import sys
from collections import Counter
from pathlib import Path

from mcap.reader import make_reader

TOPICS = {
    "/world": "shepherd.World",
    "/sheep": "shepherd.Sheep",
    "/dog": "shepherd.Dog",
    "/option": "shepherd.Option",
    "/metrics": "shepherd.Metrics",
    "/scene": "foxglove.SceneUpdate",
    "/log": "foxglove.Log",
}
PER_FRAME = ("/sheep", "/dog", "/metrics", "/scene")


class CheckFailed(Exception):
    pass


def require(condition, message):
    if not condition:
        raise CheckFailed(message)


def check(path):
    """Checks one file; returns a one-line summary or raises CheckFailed."""
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        require(summary is not None, "no summary section (not indexed)")
        require(summary.statistics is not None, "no statistics record")
        require(summary.chunk_indexes, "no chunk indexes (not chunked and indexed)")

        schemas = {s.id: s for s in summary.schemas.values()}
        by_topic = {c.topic: c for c in summary.channels.values()}
        require(set(by_topic) == set(TOPICS), f"topics {sorted(by_topic)}, expected {sorted(TOPICS)}")
        required = {}
        for topic, channel in by_topic.items():
            schema = schemas[channel.schema_id]
            require(schema.name == TOPICS[topic], f"{topic}: schema {schema.name!r}")
            require(schema.encoding == "jsonschema", f"{topic}: schema encoding {schema.encoding!r}")
            require(channel.message_encoding == "json", f"{topic}: message encoding {channel.message_encoding!r}")
            required[topic] = json.loads(schema.data)["required"]

        counts = Counter()
        last_time = 0
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            require(message.log_time >= last_time, f"{channel.topic}: log time goes back at sequence {message.sequence}")
            last_time = message.log_time
            body = json.loads(message.data)
            missing = [k for k in required[channel.topic] if k not in body]
            require(not missing, f"{channel.topic}: message {message.sequence} lacks {missing}")
            counts[channel.topic] += 1

        stats = summary.statistics
        require(sum(counts.values()) == stats.message_count,
                f"read {sum(counts.values())} messages, statistics say {stats.message_count}")
        for channel_id, n in stats.channel_message_counts.items():
            topic = summary.channels[channel_id].topic
            require(counts[topic] == n, f"{topic}: read {counts[topic]}, statistics say {n}")
        frames = counts["/sheep"]
        require(all(counts[t] == frames for t in PER_FRAME), f"per-frame topics disagree: {dict(counts)}")
        require(counts["/option"] <= frames, "more options than frames")
        # A start and an end per scenario, at most one option start per further frame.
        require(2 * counts["/world"] <= counts["/log"] <= frames + counts["/world"],
                f"/log: {counts['/log']} events for {counts['/world']} scenarios of {frames} frames")

        metadata = list(reader.iter_metadata())
        recording = [m for m in metadata if m.name == "shepherd.recording"]
        scenarios = [m for m in metadata if m.name == "shepherd.scenario"]
        require(len(recording) == 1, "no shepherd.recording metadata record")
        for key in ("cell_id", "config_hash"):
            require(key in recording[0].metadata, f"shepherd.recording lacks {key}")
        require(int(recording[0].metadata["scenarios"]) == len(scenarios) == counts["/world"],
                "scenario count disagrees between metadata and /world")
        for record in scenarios:
            require("scenario_seed" in record.metadata, "a shepherd.scenario record lacks scenario_seed")
        seeds = ",".join(m.metadata["scenario_seed"] for m in scenarios)

    return (f"{len(scenarios)} scenarios (seeds {seeds}), {frames} frames, "
            f"{stats.message_count} messages in {stats.chunk_count} chunks, "
            f"cell {recording[0].metadata['cell_id']!r}")


def recordings(paths):
    for p in map(Path, paths):
        if p.is_dir():
            yield from sorted(p.rglob("*.mcap"))
        else:
            yield p


def main(argv):
    files = list(recordings(argv or ["artifacts"]))
    if not files:
        print(f"check-mcap: no .mcap file under {' '.join(argv or ['artifacts'])}", file=sys.stderr)
        return 2
    failed = 0
    for path in files:
        try:
            print(f"ok   {path}: {check(path)}")
        except CheckFailed as e:
            failed += 1
            print(f"FAIL {path}: {e}")
        except Exception as e:  # an unreadable file fails its check, the others still run
            failed += 1
            print(f"FAIL {path}: {type(e).__name__}: {e}")
    print(f"check-mcap: {len(files) - failed} of {len(files)} files passed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
