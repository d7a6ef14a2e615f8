#!/usr/bin/env python3
"""Independent check of a squirm MCAP log segment with the reference Python readers.

Reads the segment with the PyPI `mcap` package (through the summary and chunk indexes, and
again linearly, record by record), checks that each schema record holds exactly the bytes of
its file in schemas/, validates every message against its JSON Schema with `jsonschema`,
checks per-channel sequences, time stamps and counts against the statistics record and the
expectations given on the command line.

    pip install mcap jsonschema
    python3 tests/python/check_mcap.py DIR/log/segment-0000.mcap [--expect TOPIC=COUNT]...

Exit status: 0 all checks pass; 1 a check failed; 2 bad usage or missing packages.
"""

import argparse
import collections
import json
import pathlib
import sys

try:
    import jsonschema
    from mcap.reader import NonSeekingReader, make_reader
except ImportError as error:
    print(f"error: {error}; install the readers with: pip install mcap jsonschema", file=sys.stderr)
    sys.exit(2)

SCHEMA_FILES = {
    "squirm.Diagnostics": "diagnostics.json",
    "squirm.Particles": "particles.json",
    "squirm.Obstacles": "obstacles.json",
    "squirm.FieldPlane": "field_plane.json",
    "foxglove.SceneUpdate": "foxglove.SceneUpdate.json",
    "foxglove.Grid": "foxglove.Grid.json",
}
SQUIRM_SCHEMAS = {"squirm.Diagnostics", "squirm.Particles", "squirm.Obstacles", "squirm.FieldPlane"}


class CheckFailed(Exception):
    pass


def require(condition, message):
    if not condition:
        raise CheckFailed(message)


def load_validators(summary, schemas_dir):
    validators = {}
    for schema_id, schema in summary.schemas.items():
        require(schema.encoding == "jsonschema", f"schema {schema.name}: encoding {schema.encoding!r}")
        file_name = SCHEMA_FILES.get(schema.name)
        require(file_name is not None, f"unknown schema name {schema.name!r}")
        file_bytes = (schemas_dir / file_name).read_bytes()
        require(schema.data == file_bytes, f"schema {schema.name}: record bytes differ from schemas/{file_name}")
        document = json.loads(file_bytes)
        validator_class = jsonschema.validators.validator_for(document)
        validator_class.check_schema(document)
        validators[schema_id] = (schema.name, validator_class(document))
    return validators


def check_segment(path, schemas_dir, expectations):
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        require(summary is not None, "no summary section")
        require(summary.statistics is not None, "no statistics record")
        require(len(summary.chunk_indexes) > 0, "no chunk indexes")
        for index in summary.chunk_indexes:
            require(index.compression == "zstd", f"chunk at {index.chunk_start_offset}: compression {index.compression!r}")
        validators = load_validators(summary, schemas_dir)
        for channel in summary.channels.values():
            require(channel.message_encoding == "json", f"{channel.topic}: encoding {channel.message_encoding!r}")
            require(channel.schema_id in validators, f"{channel.topic}: no schema")

        metadata = {record.name: dict(record.metadata) for record in reader.iter_metadata()}
        require("squirm" in metadata, "no squirm metadata record")
        require(metadata["squirm"].get("version"), "squirm metadata has no version")
        require("config" in metadata["squirm"], "squirm metadata has no config")

        counts = collections.Counter()
        next_sequence = {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            topic = channel.topic
            name, validator = validators[channel.schema_id]
            document = json.loads(message.data)
            errors = sorted(validator.iter_errors(document), key=lambda error: list(error.path))
            if errors:
                error = errors[0]
                where = "/".join(str(part) for part in error.path)
                raise CheckFailed(f"{topic} message {message.sequence}: {where}: {error.message[:200]}")
            require(message.log_time == message.publish_time, f"{topic}: log time differs from publish time")
            if channel.id in next_sequence:
                require(message.sequence == next_sequence[channel.id],
                        f"{topic}: sequence {message.sequence}, expected {next_sequence[channel.id]}")
            next_sequence[channel.id] = message.sequence + 1
            if name in SQUIRM_SCHEMAS:
                # log time = round(time * 1e9); checked to half a nanosecond plus rounding.
                require(abs(message.log_time - document["time"] * 1e9) <= 0.5 + 1e-6 * document["time"],
                        f"{topic} step {document['step']}: log time {message.log_time} is not time * 1e9")
            counts[channel.id] += 1

        statistics = summary.statistics
        for channel_id, count in statistics.channel_message_counts.items():
            require(counts[channel_id] == count,
                    f"{summary.channels[channel_id].topic}: read {counts[channel_id]} messages, statistics say {count}")
        require(sum(counts.values()) == statistics.message_count, "message count differs from statistics")

    with open(path, "rb") as stream:
        linear = collections.Counter(channel.id for _, channel, _ in NonSeekingReader(stream).iter_messages())
    require(linear == counts, "the linear reader and the indexed reader disagree")

    by_topic = {summary.channels[channel_id].topic: count for channel_id, count in counts.items()}
    for topic in summary.channels.values():
        by_topic.setdefault(topic.topic, 0)
    for topic, expected in expectations.items():
        require(by_topic.get(topic) == expected, f"{topic}: {by_topic.get(topic)} messages, expected {expected}")
    return by_topic


def parse_expectation(text):
    topic, separator, count = text.rpartition("=")
    if not separator or not topic or not count.isdigit():
        raise argparse.ArgumentTypeError(f"expected TOPIC=COUNT, got {text!r}")
    return topic, int(count)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("segment", type=pathlib.Path)
    parser.add_argument("--schemas", type=pathlib.Path,
                        default=pathlib.Path(__file__).resolve().parent.parent.parent / "schemas")
    parser.add_argument("--expect", type=parse_expectation, action="append", default=[],
                        metavar="TOPIC=COUNT", help="the number of messages a channel must hold")
    arguments = parser.parse_args()
    try:
        by_topic = check_segment(arguments.segment, arguments.schemas, dict(arguments.expect))
    except CheckFailed as failure:
        print(f"error: {arguments.segment}: {failure}", file=sys.stderr)
        return 1
    except Exception as failure:  # a reader error is a failed check, reported on one line
        print(f"error: {arguments.segment}: {type(failure).__name__}: {failure}", file=sys.stderr)
        return 1
    for topic, count in sorted(by_topic.items()):
        print(f"{topic}: {count} messages valid")
    print(f"ok: {arguments.segment}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
