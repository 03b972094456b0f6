"""bag_recorder as its own OS process: nothing lost, every message decodes, clean close on signals.

An in-test rclpy node publishes known numbers of messages at the demo rates
(odometry 20 Hz, JointState 10 Hz, best-effort NavSatFix 1 Hz and Imu 10 Hz,
a latched set point published before the recorder subscribes) on loopback in
a random ROS domain; the recorder is stopped with SIGINT (or SIGTERM), then
the bag is read back with rosbags' AnyReader and with the mcap +
mcap-ros2-support readers.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from geometry_msgs.msg import PoseStamped
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from nav_msgs.msg import Odometry
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState, NavSatFix

from dp_analysis import STANDARD_TOPICS
from dp_interfaces.topics import TOPICS
from dp_runtime.process import ExecutableNotFound, NodeProcess, ros_env, start_node

pytestmark = pytest.mark.graph

REPO = Path(__file__).resolve().parents[2]
RATE_HZ = 20.0  # odometry, the fastest stream
SECONDS = 3.0
# topic -> (message class, publish every k-th tick of RATE_HZ)
STREAMS = {
    "/dp/vessel/odom": (Odometry, 1),  # 20 Hz, reliable
    "/dp/thrusters/command": (JointState, 2),  # 10 Hz, reliable
    "/dp/sensors/gyro/imu": (Imu, 2),  # 10 Hz, best effort
    "/dp/sensors/gps/fix": (NavSatFix, 20),  # 1 Hz, best effort
}
TICKS = round(SECONDS * RATE_HZ)
SIM_T0 = 5000.0  # /clock (s) at the first tick, in the use_sim_time run
LEAD_TICKS = 10  # ticks published before the streams start (discovery settles, /clock arrives)
SETPOINT = "/dp/controller/setpoint"  # latched, as the controller republishes its set point
EXPECTED = {name: len(range(0, TICKS, k)) for name, (_, k) in STREAMS.items()} | {SETPOINT: 1}


def _message(cls, k: int):
    """Message number ``k`` of its stream, with ``k`` in a field and the stamp."""
    msg = cls()
    msg.header.stamp.sec = 1000 + k
    msg.header.frame_id = "map"
    if cls is Odometry:
        msg.pose.pose.position.x = float(k)
    elif cls is JointState:
        msg.name = ["azimuth_aft", "azimuth_fwd"]
        msg.position = [0.1, -0.2]
        msg.effort = [float(k), 2.0 * k]
    elif cls is NavSatFix:
        msg.latitude, msg.longitude = 58.0 + 1e-6 * k, 2.0
    elif cls is Imu:
        msg.orientation.w = 1.0
    return msg


@pytest.fixture
def domain(monkeypatch, domain_picker) -> int:
    """A random ROS domain on loopback, for this process and the recorder."""
    dom = domain_picker()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(dom))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return dom


def _start_recorder(domain: int, out: Path, log: Path, extra: tuple[str, ...] = ()) -> NodeProcess:
    """The installed executable (as ``ros2 run`` finds it), else the module from src/."""
    ros_args = ["-p", f"output:={out}", *extra]
    env = ros_env(domain_id=domain)
    try:
        return start_node("dp_vessel_sim", "bag_recorder", ros_args=ros_args, env=env, log_path=log)
    except ExecutableNotFound:
        pass  # workspace not built (colcon): run the source module, same process handling
    src = [str(REPO / "src" / p) for p in ("dp_core", "dp_interfaces", "dp_vessel_sim")]
    env["PYTHONPATH"] = os.pathsep.join([*src, env.get("PYTHONPATH", "")])
    cmd = [sys.executable, "-m", "dp_vessel_sim.bag_recorder", "--ros-args", *ros_args]
    with open(log, "ab") as fh:
        popen = subprocess.Popen(
            cmd,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=fh,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    return NodeProcess("dp_vessel_sim", "bag_recorder", popen, cmd, log)


class _Publisher:
    """In-test node with one publisher per stream, using the topic table's QoS."""

    def __init__(self, domain: int) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("bag_recorder_test", context=self.context)
        self.pubs = {
            name: self.node.create_publisher(cls, name, TOPICS[name].qos)
            for name, (cls, _) in STREAMS.items()
        }
        self.setpoint = TOPICS.active_setpoint.publisher(self.node)
        self.clock = TOPICS.clock.publisher(self.node)

    def wait_matched(self, proc: NodeProcess, timeout: float = 20.0) -> None:
        deadline = time.monotonic() + timeout
        pubs = [*self.pubs.values(), self.setpoint]
        while any(p.get_subscription_count() == 0 for p in pubs):
            assert proc.alive, f"recorder exited early:\n{proc.log_text()}"
            assert time.monotonic() < deadline, f"recorder did not subscribe:\n{proc.log_text()}"
            time.sleep(0.05)

    def publish_all(self, sim_time: bool) -> None:
        """``LEAD_TICKS`` quiet ticks, then the streams; with ``sim_time`` a /clock message every tick."""
        start = time.monotonic()
        for tick in range(-LEAD_TICKS, TICKS):
            if sim_time:
                clock = Clock()
                clock.clock.sec, clock.clock.nanosec = divmod(round((SIM_T0 + tick / RATE_HZ) * 1e9), 10**9)
                self.clock.publish(clock)
            for name, (cls, every) in STREAMS.items():
                if tick >= 0 and tick % every == 0:
                    self.pubs[name].publish(_message(cls, tick // every))
            time.sleep(max(0.0, start + (tick + LEAD_TICKS + 1) / RATE_HZ - time.monotonic()))

    def close(self) -> None:
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _record(
    domain: int, tmp_path: Path, stop_signal: int, sim_time: bool = False
) -> tuple[Path, NodeProcess, dict]:
    """Record the streams, stop the recorder with ``stop_signal``; returns (bag, process, type hashes)."""
    bag = tmp_path / "bag"
    pub = _Publisher(domain)
    proc = None
    try:
        pub.setpoint.publish(_message(PoseStamped, 0))  # latched before anyone listens
        extra = ("-p", "use_sim_time:=true") if sim_time else ()
        proc = _start_recorder(domain, bag, tmp_path / "recorder.log", extra)
        pub.wait_matched(proc)
        # Matching is seen by the publisher first: the lead ticks give the recorder's
        # side time too, or the first best-effort sample can reach a reader not yet matched.
        pub.publish_all(sim_time)
        time.sleep(0.5)  # let the last reliable samples arrive
        hashes = {
            name: str(pub.node.get_publishers_info_by_topic(name)[0].topic_type_hash)
            for name in (*STREAMS, SETPOINT)
        }
        os.killpg(proc.pid, stop_signal)
        assert proc.wait(10.0) == 0, proc.log_text()
    finally:
        if proc is not None:
            proc.stop()
        pub.close()
    return bag, proc, hashes


def _metadata(bag: Path) -> dict:
    return yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def test_sigint_closes_a_complete_bag_that_every_reader_decodes(domain, tmp_path):
    bag, proc, hashes = _record(domain, tmp_path, signal.SIGINT)
    meta = _metadata(bag)
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    by_topic = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    # default: every topic of the graph but the user's set point (the controller republishes it), + tf
    assert set(by_topic) == {t.resolved() for t in TOPICS.values() if t.key != "setpoint"} | {
        "/tf",
        "/tf_static",
    }
    assert meta["ros_distro"] == "jazzy"
    assert by_topic["/tf"]["message_count"] == EXPECTED["/dp/vessel/odom"]
    assert by_topic["/tf_static"]["message_count"] == 1
    for name, n in EXPECTED.items():
        assert by_topic[name]["message_count"] == n, (name, proc.log_text())
        # The embedded type hash is the one the publisher advertises on DDS.
        assert by_topic[name]["topic_metadata"]["type_description_hash"] == hashes[name]
    sensor = by_topic["/dp/sensors/gps/fix"]["topic_metadata"]["offered_qos_profiles"][0]
    assert sensor["reliability"] == "best_effort"
    latched = by_topic[SETPOINT]["topic_metadata"]["offered_qos_profiles"][0]
    assert latched["durability"] == "transient_local"

    # rosbags: every message decodes; counts and contents as published.
    counts: dict[str, int] = {}
    odom_x = []
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == "/dp/vessel/odom":
                odom_x.append(msg.pose.pose.position.x)
    assert {k: counts.get(k, 0) for k in EXPECTED} == EXPECTED
    assert odom_x == [float(k) for k in range(EXPECTED["/dp/vessel/odom"])]

    # mcap + mcap-ros2-support (what Foxglove-style tools use): ros2msg schemas, cdr messages.
    mcap_counts: dict[str, int] = {}
    with open(bag / "bag.mcap", "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        for c in summary.channels.values():  # rosbag2's MCAP channel metadata
            assert c.metadata["topic_type_hash"].startswith("RIHS01_"), c.topic
            if c.topic in hashes:
                assert c.metadata["topic_type_hash"] == hashes[c.topic], c.topic
        for _, channel, _, decoded in reader.iter_decoded_messages():
            mcap_counts[channel.topic] = mcap_counts.get(channel.topic, 0) + 1
            if channel.topic in ("/tf", "/tf_static"):
                assert decoded.transforms[0].header.frame_id in ("map", "base_link")
            else:
                assert decoded.header is not None
    assert {k: mcap_counts.get(k, 0) for k in EXPECTED} == EXPECTED
    assert "closed" in proc.log_text()


def test_sigterm_closes_the_bag_cleanly_and_sim_time_stamps(domain, tmp_path):
    bag, _, _ = _record(domain, tmp_path, signal.SIGTERM, sim_time=True)
    meta = _metadata(bag)
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
    assert {k: counts[k] for k in EXPECTED} == EXPECTED
    # Receive times are on the node clock, here /clock: within the published sim-time span.
    lo, hi = SIM_T0 - LEAD_TICKS / RATE_HZ, SIM_T0 + (TICKS + 1) / RATE_HZ
    with AnyReader([bag]) as reader:  # definitions embedded: no typestore needed
        stamps = [t for c, t, _ in reader.messages() if c.topic in STREAMS]
        assert sum(1 for _ in reader.messages()) == meta["message_count"]
    assert len(stamps) == sum(EXPECTED[k] for k in STREAMS)
    assert all(lo * 1e9 <= t <= hi * 1e9 for t in stamps), (min(stamps), max(stamps))


def test_bad_parameters_exit_2_with_one_line(domain, tmp_path):
    existing = tmp_path / "exists"
    existing.mkdir()
    cases = (
        ((), existing, "exists already"),
        (("-p", "topics:=[/dp/nope]"), tmp_path / "new", "unknown topic '/dp/nope'"),
    )
    for extra, out, reason in cases:
        log = tmp_path / f"{out.name}.log"
        proc = _start_recorder(domain, out, log, extra)
        try:
            assert proc.wait(20.0) == 2
        finally:
            proc.stop()
        lines = [line for line in proc.log_text().splitlines() if line.strip()]
        assert len(lines) == 1 and reason in lines[0], lines
    assert not (tmp_path / "new").exists()


def test_analysis_topic_table_matches_the_graph():
    for spec in STANDARD_TOPICS:
        assert spec.name in TOPICS, spec.name
        assert TOPICS[spec.name].type == spec.type, spec.name


def test_sigkill_loses_only_the_open_chunk_and_recover_restores_the_bag(domain, tmp_path):
    """SIGKILL the recorder mid-stream (sim time from /clock); ``dp-bag recover`` makes it readable."""
    from dp_analysis.bag_tool import main as bag_main

    bag = tmp_path / "bag"
    pub = _Publisher(domain)
    proc = None
    try:
        proc = _start_recorder(domain, bag, tmp_path / "recorder.log", ("-p", "use_sim_time:=true"))
        pub.wait_matched(proc)
        pub.publish_all(sim_time=True)
        last_sim_ns = round((SIM_T0 + (TICKS - 1) / RATE_HZ) * 1e9)
        time.sleep(0.3)  # the messages reach the recorder (not its disk: the open chunk stays open)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(10.0)
    finally:
        if proc is not None:
            proc.stop()
        pub.close()
    assert not (bag / "metadata.yaml").exists()
    assert bag_main(["recover", str(bag)]) == 0
    meta = _metadata(bag)
    assert meta["ros_distro"] == "jazzy"
    with AnyReader([bag]) as reader:
        stamps = [t for c, t, _ in reader.messages() if c.topic in STREAMS]
    with open(bag / "bag.mcap", "rb") as fh:
        assert sum(1 for _ in make_reader(fh).iter_messages()) == meta["message_count"]
    # Lost: at most the open chunk (0.5 s of log time) plus the /clock resolution (one tick).
    assert stamps and (last_sim_ns - max(stamps)) * 1e-9 <= 0.5 + 1.0 / RATE_HZ + 1e-6


def test_full_disk_one_error_no_traceback_bag_readable(domain, tmp_path):
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    mnt = tmp_path / "small"
    mnt.mkdir()
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mnt)], capture_output=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {res.stderr.decode().strip()}")
    pub = _Publisher(domain)
    proc = None
    try:
        proc = _start_recorder(domain, mnt / "bag", tmp_path / "recorder.log", ("-p", "use_sim_time:=false"))
        pub.wait_matched(proc)
        big = JointState()
        big.name = ["azimuth_aft", "azimuth_fwd"]
        big.position = [0.0] * 2000  # 16 kB per message: 2 MiB in about 130
        big.effort = [1.0, 2.0]
        end = time.monotonic() + 30.0
        while "recording stopped" not in proc.log_text() and time.monotonic() < end:
            for _ in range(20):
                pub.pubs["/dp/thrusters/command"].publish(big)
            time.sleep(0.05)
        for _ in range(50):  # more after the error: dropped, counted, nothing buffered
            pub.pubs["/dp/thrusters/command"].publish(big)
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)
        assert proc.wait(10.0) == 0, proc.log_text()
        log = proc.log_text()
        assert log.count("[ERROR]") == 1, log
        assert "Traceback" not in log and "recording stopped" in log, log
        with AnyReader([mnt / "bag"]) as reader:
            n = sum(1 for c, _, _ in reader.messages() if c.topic == "/dp/thrusters/command")
        assert n > 0
    finally:
        if proc is not None:
            proc.stop()
        pub.close()
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_namespaced_recorder_records_its_vessel_and_prefixes_tf_frames(domain, tmp_path):
    bag = tmp_path / "bag"
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("v9_publisher", namespace="/v9", context=ctx)
    other = rclpy.create_node("v8_publisher", namespace="/v8", context=ctx)
    proc = None
    try:
        mine, theirs = TOPICS.odom.publisher(node), TOPICS.odom.publisher(other)
        proc = _start_recorder(
            domain, bag, tmp_path / "recorder.log", ("-r", "__ns:=/v9", "-p", "use_sim_time:=false")
        )
        deadline = time.monotonic() + 20.0
        while mine.get_subscription_count() == 0:
            assert proc.alive and time.monotonic() < deadline, proc.log_text()
            time.sleep(0.05)
        time.sleep(0.5)
        for k in range(10):
            mine.publish(_message(Odometry, k))
            theirs.publish(_message(Odometry, 100 + k))
            time.sleep(0.02)
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)
        assert proc.wait(10.0) == 0, proc.log_text()
    finally:
        if proc is not None:
            proc.stop()
        node.destroy_node()
        other.destroy_node()
        rclpy.try_shutdown(context=ctx)
    ts = get_typestore(Stores.ROS2_JAZZY)
    with AnyReader([bag], default_typestore=ts) as reader:
        topics = {c.topic for c in reader.connections}
        odom_x, frames = [], set()
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/v9/dp/vessel/odom":
                odom_x.append(msg.pose.pose.position.x)
            elif conn.topic in ("/tf", "/tf_static"):
                frames |= {(t.header.frame_id, t.child_frame_id) for t in msg.transforms}
    assert "/v9/dp/vessel/odom" in topics and not any(t.startswith("/v8/") for t in topics)
    assert odom_x == [float(k) for k in range(10)]  # its own vessel only
    assert ("map", "v9/base_link") in frames and ("v9/base_link", "v9/gps_link") in frames
