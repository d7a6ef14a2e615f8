#!/usr/bin/env python3
"""A real Foxglove WebSocket client for the live-view test (tests/live_view_serves_the_log.rs).

receive URL COUNT OUT.json
    connect with the Foxglove SDK server's subprotocol (foxglove.sdk.v1: the Foxglove WebSocket protocol with inline schemas), read serverInfo and the
    advertised channels, subscribe to /particles, and write the first COUNT messages (log time
    and payload) with the advertised channels to OUT.json.
compare SEGMENT.mcap OUT.json
    every received message equals, byte for byte, the segment's /particles message of the same
    log time (read with the Python mcap package); the advertised channels are the segment's.
"""
import asyncio, base64, json, struct, sys, time

import websockets
from mcap.reader import make_reader


async def receive(url, count):
    deadline = time.monotonic() + 60
    while True:
        try:
            socket = await websockets.connect(url, subprotocols=["foxglove.sdk.v1"], max_size=None)
            break
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.05)
    async with socket:
        channels = {}
        subscribed = False
        messages = []
        while len(messages) < count:
            frame = await asyncio.wait_for(socket.recv(), timeout=60)
            if isinstance(frame, str):
                op = json.loads(frame)
                if op["op"] == "advertise":
                    for channel in op["channels"]:
                        channels[channel["topic"]] = channel
                if not subscribed and "/particles" in channels:
                    subscription = {"id": 7, "channelId": channels["/particles"]["id"]}
                    await socket.send(json.dumps({"op": "subscribe", "subscriptions": [subscription]}))
                    subscribed = True
            elif frame[0] == 0x01:
                subscription, log_time = struct.unpack_from("<IQ", frame, 1)
                assert subscription == 7, subscription
                messages.append({"log_time": log_time, "payload": base64.b64encode(frame[13:]).decode()})
        return {"channels": channels, "messages": messages}


def compare(segment, received):
    logged = {}
    schemas = {}
    with open(segment, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for channel in summary.channels.values():
            schemas[channel.topic] = summary.schemas[channel.schema_id]
        for _schema, _channel, message in reader.iter_messages(topics=["/particles"]):
            logged[message.log_time] = message.data
    assert set(received["channels"]) == set(schemas), (sorted(received["channels"]), sorted(schemas))
    for topic, channel in received["channels"].items():
        assert channel["encoding"] == "json", channel
        assert channel["schemaName"] == schemas[topic].name, (topic, channel["schemaName"])
        assert channel["schema"].encode() == schemas[topic].data, topic
    for message in received["messages"]:
        payload = base64.b64decode(message["payload"])
        assert message["log_time"] in logged, f"log time {message['log_time']} is not in the log"
        assert payload == logged[message["log_time"]], f"payload at {message['log_time']} differs from the log"
    print(f"ok: {len(received['messages'])} live /particles messages equal the log; {len(schemas)} channels advertised")


if __name__ == "__main__":
    if sys.argv[1] == "receive":
        result = asyncio.run(receive(sys.argv[2], int(sys.argv[3])))
        with open(sys.argv[4], "w") as f:
            json.dump(result, f)
        print(f"received {len(result['messages'])}")
    else:
        with open(sys.argv[3]) as f:
            compare(sys.argv[2], json.load(f))
