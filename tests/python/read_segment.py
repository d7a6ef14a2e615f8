#!/usr/bin/env python3
"""The README's recipe for reading a squirm segment in Python, complete or torn.

    python3 tests/python/read_segment.py DIR/log/segment-0000.mcap

Prints one line per topic, "<topic> <messages> <first step> <last step>". A torn segment (the
writing process was killed) has no summary, so the indexed reader `make_reader` picks for a
file fails on it, and the non-seeking reader in its default log-time order yields nothing
(it sorts a chunk's messages before yielding them and stops at the tear). Read it in file
order: every message of every complete chunk comes out before the reader stops at the tear.
"""

import collections
import json
import sys

from mcap.exceptions import EndOfFile
from mcap.reader import NonSeekingReader

steps = collections.defaultdict(list)
with open(sys.argv[1], "rb") as stream:
    try:
        for schema, channel, message in NonSeekingReader(stream).iter_messages(log_time_order=False):
            record = json.loads(message.data)
            steps[channel.topic].append(record.get("step"))
    except EndOfFile:
        pass  # a torn segment: everything before the tear has been read

for topic, found in sorted(steps.items()):
    known = [step for step in found if step is not None]
    print(topic, len(found), min(known, default="-"), max(known, default="-"))
