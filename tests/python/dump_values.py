#!/usr/bin/env python3
"""Decoded values of a squirm segment as the PyPI `mcap` reader sees them, for comparison with
squirm's own reader (tests/python_reader_on_a_real_run.rs).

    python3 tests/python/dump_values.py DIR/log/segment-0000.mcap

Prints one JSON object a message, in file order: the topic, the step and time, and per
channel the values compared: /diagnostics its kinetic energy and mean velocity; /particles and
/obstacles every body's id, position and velocity (and an obstacle's quaternion); /fields/*
the sample count and the first, middle and last values of u, w and p, decoded from base64.
Other channels (Foxglove's) print only their topic.
"""

import base64
import json
import struct
import sys

from mcap.reader import make_reader


def decoded(text):
    data = base64.b64decode(text)
    return struct.unpack(f"<{len(data) // 8}d", data)


def values(topic, record):
    if topic == "/diagnostics":
        return {"kinetic_energy": record["kinetic_energy"], "mean_velocity": record["mean_velocity"]}
    if topic in ("/particles", "/obstacles"):
        bodies = record["particles" if topic == "/particles" else "obstacles"]
        keys = ["id", "position", "velocity"] + (["quaternion"] if topic == "/obstacles" else [])
        return {"bodies": [{key: body[key] for key in keys} for body in bodies]}
    if topic.startswith("/fields/"):
        picked = {}
        for name in ("u", "w", "p"):
            array = decoded(record[name])
            picked[name] = [len(array), array[0], array[len(array) // 2], array[-1]]
        return picked
    return None


with open(sys.argv[1], "rb") as stream:
    for schema, channel, message in make_reader(stream).iter_messages(log_time_order=False):
        line = {"topic": channel.topic}
        if not channel.topic.startswith("/foxglove"):
            record = json.loads(message.data)
            line.update(step=record["step"], time=record["time"], values=values(channel.topic, record))
        print(json.dumps(line))
