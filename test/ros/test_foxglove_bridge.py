"""foxglove_bridge as its own process: a WebSocket client on loopback gets odometry and /tf as CDR.

The client speaks the Foxglove WebSocket protocol (JSON ``advertise`` / ``subscribe``,
binary message-data frames: opcode 1, subscription id, log time, payload) with the
``websockets`` library; payloads are decoded with rosbags' Jazzy typestore from
the advertised ``ros2msg`` schema alone.
"""

from __future__ import annotations

import asyncio
import json
import re
import struct
import threading
import time
from pathlib import Path

import pytest
import websockets
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from dp_interfaces import convert
from dp_interfaces.topics import TOPICS

pytestmark = pytest.mark.graph

SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]


def _port(proc, timeout: float = 30.0) -> int:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        m = re.search(r"ws://127\.0\.0\.1:(\d+)", proc.log_text())
        if m:
            return int(m.group(1))
        assert proc.alive, proc.log_text()
        time.sleep(0.1)
    pytest.fail(f"bridge did not report its port:\n{proc.log_text()}")


def _typestore_from(schema_name: str, schema: str):
    """A typestore built from the ros2msg schema text alone (as the Foxglove app does)."""
    ts = get_typestore(Stores.EMPTY)
    types = {}
    parts = schema.split("=" * 80 + "\n")
    types.update(get_types_from_msg(parts[0], schema_name))
    for part in parts[1:]:
        head, body = part.split("\n", 1)
        assert head.startswith("MSG: ")
        types.update(get_types_from_msg(body, head[5:].strip()))
    ts.register(types)
    return ts


async def _client(port: int, wanted: list[str], n: int) -> dict[str, list[bytes]]:
    got: dict[str, list[bytes]] = {w: [] for w in wanted}
    async with websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=SUBPROTOCOLS) as ws:
        channels: dict[str, dict] = {}
        subs: dict[int, str] = {}
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and any(len(v) < n for v in got.values()):
            frame = await asyncio.wait_for(ws.recv(), timeout=10.0)
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg.get("op") == "advertise":
                    for ch in msg["channels"]:
                        channels[ch["topic"]] = ch
                    new = [
                        {"id": len(subs) + 1 + i, "channelId": channels[t]["id"]}
                        for i, t in enumerate(t for t in wanted if t in channels and t not in subs.values())
                    ]
                    for s in new:
                        subs[s["id"]] = next(t for t, c in channels.items() if c["id"] == s["channelId"])
                    if new:
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))
                continue
            assert frame[0] == 1, frame[:1]  # message data
            sub_id, _log_time = struct.unpack_from("<IQ", frame, 1)
            got[subs[sub_id]].append(bytes(frame[13:]))
        got["_channels"] = channels  # type: ignore[assignment]
    return got


def test_client_subscribes_and_decodes_odometry_and_tf(node_group, ros):
    proc = node_group.start("dp_vessel_sim", "foxglove_bridge", ros_args=["-p", "port:=0"])
    port = _port(proc)
    pub = TOPICS.odom.publisher(ros.node)
    stop = threading.Event()

    def publish() -> None:
        k = 0
        while not stop.is_set():
            pub.publish(convert.odometry_msg([float(k), 2.0, 0.5], [0.1, 0.0, 0.0], 100.0 + 0.1 * k))
            k += 1
            time.sleep(0.05)

    th = threading.Thread(target=publish, daemon=True)
    th.start()
    try:
        got = asyncio.run(_client(port, ["/dp/vessel/odom", "/tf"], 3))
    finally:
        stop.set()
        th.join(2.0)
    channels = got.pop("_channels")
    odom_ch = channels["/dp/vessel/odom"]
    assert odom_ch["encoding"] == "cdr" and odom_ch["schemaEncoding"] == "ros2msg"
    assert odom_ch["schemaName"] == "nav_msgs/msg/Odometry"
    assert "/dp/setpoint" not in channels and "/dp/controller/setpoint" in channels
    ts = _typestore_from(odom_ch["schemaName"], odom_ch["schema"])
    odoms = [ts.deserialize_cdr(b, "nav_msgs/msg/Odometry") for b in got["/dp/vessel/odom"]]
    assert len(odoms) >= 3
    assert all(o.header.frame_id == "map" and o.child_frame_id == "base_link" for o in odoms)
    xs = [o.pose.pose.position.y for o in odoms]  # north (k) is ENU y
    assert xs == sorted(xs) and all(float(x).is_integer() for x in xs)
    tf_ch = channels["/tf"]
    tts = _typestore_from(tf_ch["schemaName"], tf_ch["schema"])
    tfs = [tts.deserialize_cdr(b, "tf2_msgs/msg/TFMessage") for b in got["/tf"]]
    assert tfs and tfs[0].transforms[0].header.frame_id == "map"
    assert tfs[0].transforms[0].child_frame_id == "base_link"
    tr = tfs[-1].transforms[0].transform.translation
    assert float(tr.y).is_integer() and tr.x == pytest.approx(2.0)  # the odometry's pose: east 2 m
    assert proc.alive, proc.log_text()


def test_layout_file_names_served_topics():
    layout = json.loads((Path(__file__).resolve().parents[2] / "foxglove" / "dp_layout.json").read_text())
    text = json.dumps(layout)
    for topic in ("/dp/vessel/odom", "/dp/controller/setpoint", "/dp/thrusters/command", "/tf"):
        assert topic in text, topic
