"""Garbage into every subscribed topic while the graph holds position.

The graph runs thesis experiment 4 (2 kn current 45 deg off broadside, integral
action, a scenario the controller holds to centimetres; one process per node), so
any effect of the garbage shows; from the monitor node
the test publishes, several times a second, messages with NaN/Inf, wrong array
sizes, unknown thruster names, negative thrust and wrong frames on every topic a
node subscribes to.  The vessel must keep holding, no NaN may appear anywhere
downstream (odometry, commands, estimate, demanded force), and every node must
report the dropped inputs on /diagnostics.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import Imu, JointState, NavSatFix

from dp_interfaces import convert
from dp_interfaces.topics import TOPICS
from dp_vessel_sim.graph import run_graph

pytestmark = pytest.mark.graph

SCENARIO = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp4_current_integral.yaml"
DURATION = 400.0
# Calm water but for the current: nothing here depends on the loop's timing margins (the
# storm tests run at rtf 5), so the graph runs as fast as the machine lets it; the plant
# holds sim time for a late command, so the loop stays in step whatever rtf it achieves.
RTF = 25.0
NAN = float("nan")
# Garbage is stamped this far in the future so the bag check can tell it from real traffic.
MARK = 1.0e6


def _garbage(t: float) -> list[tuple[str, type, object]]:
    """(topic, type, message) of every kind of bad input, stamped MARK + t."""
    t = MARK + t
    out: list[tuple[str, type, object]] = []
    cmd = convert.joint_state_msg(("azimuth_aft", "azimuth_fwd"), [0.1, 0.2], [1e5, 1e5], t)
    cmd.effort = [NAN, 1e5]
    out.append(("/dp/thrusters/command", JointState, cmd))
    bad_name = convert.joint_state_msg(("azimuth_aft", "azimuth_fwd"), [0.1, 0.2], [1e5, 1e5], t)
    bad_name.name = ["azimuth_aft", "bow_tunnel"]
    out.append(("/dp/thrusters/command", JointState, bad_name))
    short = convert.joint_state_msg(("azimuth_aft", "azimuth_fwd"), [0.1, 0.2], [1e5, 1e5], t)
    short.position = [0.1]
    out.append(("/dp/thrusters/command", JointState, short))
    negative = convert.joint_state_msg(("azimuth_aft", "azimuth_fwd"), [0.1, 0.2], [-1e5, 1e5], t)
    out.append(("/dp/thrusters/command", JointState, negative))
    for name in ("wind", "waves", "wave_drift", "current"):
        w = convert.wrench_msg([1e6, math.inf, 0.0], t)
        out.append((f"/dp/disturbance/{name}", WrenchStamped, w))
        wrong = convert.wrench_msg([1e6, 0.0, 0.0], t)
        wrong.header.frame_id = "map"
        out.append((f"/dp/disturbance/{name}", WrenchStamped, wrong))
    odom = convert.odometry_msg([NAN, 0.0, 0.0], [0.0, 0.0, 0.0], t)
    out.append(("/dp/vessel/odom", Odometry, odom))
    odom_frame = convert.odometry_msg([100.0, 0.0, 0.0], [0.0, 0.0, 0.0], t, frame_id="odom")
    out.append(("/dp/vessel/odom", Odometry, odom_frame))
    odom_lf = convert.odometry_msg([0.0, NAN, 0.0], [0.0, 0.0, 0.0], t)
    out.append(("/dp/vessel/odom_lf", Odometry, odom_lf))
    odom_lf_frame = convert.odometry_msg([100.0, 0.0, 0.0], [0.0, 0.0, 0.0], t, frame_id="odom")
    out.append(("/dp/vessel/odom_lf", Odometry, odom_lf_frame))
    fix = convert.navsatfix_msg(math.radians(58.0), math.radians(2.0), 0.0, 3.0, 3.0, t)
    fix.latitude = NAN
    out.append(("/dp/sensors/gps/fix", NavSatFix, fix))
    imu = convert.imu_msg(0.3, 0.03, t)
    imu.orientation.w = NAN
    out.append(("/dp/sensors/gyro/imu", Imu, imu))
    air = convert.air_velocity_msg([NAN, 1.0], t)
    out.append(("/dp/environment/wind", Vector3Stamped, air))
    air_frame = convert.air_velocity_msg([5.0, 1.0], t, frame_id="base_link")
    out.append(("/dp/environment/wind", Vector3Stamped, air_frame))
    apparent = convert.apparent_wind_msg(30.0, 0.5, t)
    apparent.vector.y = math.inf
    out.append(("/dp/sensors/anemometer/wind", Vector3Stamped, apparent))
    apparent_frame = convert.apparent_wind_msg(30.0, 0.5, t, frame_id="map")  # not the body axes
    out.append(("/dp/sensors/anemometer/wind", Vector3Stamped, apparent_frame))
    imu_rate = convert.imu_msg(0.3, 0.03, t, rate_ned=0.01, sigma_rate=0.002)
    imu_rate.angular_velocity.z = NAN
    out.append(("/dp/sensors/gyro/imu", Imu, imu_rate))
    imu2 = convert.imu_msg(0.3, 0.03, t)
    imu2.orientation.x, imu2.orientation.w = 3.0, 3.0  # not a unit quaternion
    out.append(("/dp/sensors/gyro/imu", Imu, imu2))
    sp = convert.pose_msg([NAN, 0.0, 0.0], t)
    out.append(("/dp/setpoint", PoseStamped, sp))
    sp_frame = convert.pose_msg([50.0, 50.0, 0.0], t)
    sp_frame.header.frame_id = "base_link"
    out.append(("/dp/setpoint", PoseStamped, sp_frame))
    return out


@pytest.fixture(scope="module")
def garbage_run(tmp_path_factory: pytest.TempPathFactory):
    pubs: dict[str, object] = {}
    sent = {"n": 0}

    def inject(node, t: float) -> None:
        if t < 30.0:  # let the graph start cleanly first
            return
        with np.errstate(invalid="ignore"):  # an infinite force's frame flip: garbage by design
            garbage = _garbage(t)
        for topic, typ, msg in garbage:
            if topic not in pubs:
                pubs[topic] = node.create_publisher(typ, topic, TOPICS[topic].qos)
            pubs[topic].publish(msg)
            sent["n"] += 1

    out = tmp_path_factory.mktemp("graph_garbage")
    run = run_graph(SCENARIO, out, duration=DURATION, rtf=RTF, progress=None, inject=inject)
    assert sent["n"] > 1000
    return run


def test_still_holds(garbage_run) -> None:
    err = np.array([e for e in garbage_run.errors if e[0] >= 300.0])
    assert err.shape[0] > 0
    assert np.all(np.isfinite(err))
    # Batch exp4 holds within 1 mm after 300 s; allow a metre for the graph's timing.
    assert err[:, 1].max() < 1.0
    assert np.degrees(np.abs(err[:, 2])).max() < 1.0


def test_no_nan_downstream(garbage_run) -> None:
    topics = {
        "/dp/vessel/odom",
        "/dp/vessel/odom_lf",
        "/dp/thrusters/state",
        "/dp/thrusters/command",
        "/dp/controller/estimate",
        "/dp/controller/tau",
        "/dp/disturbance/wind",
        "/dp/disturbance/waves",
        "/dp/disturbance/wave_drift",
        "/dp/disturbance/current",
        "/dp/environment/wind",
        "/dp/sensors/anemometer/wind",
    }
    counts = dict.fromkeys(topics, 0)
    with AnyReader([garbage_run.bag]) as reader:
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            if msg.header.stamp.sec >= MARK:
                continue  # the test's own garbage, recorded as it was sent
            if conn.msgtype.endswith("Odometry"):
                p = msg.pose.pose
                vals = [
                    p.position.x,
                    p.position.y,
                    p.orientation.z,
                    p.orientation.w,
                    msg.twist.twist.linear.x,
                ]
            elif conn.msgtype.endswith("JointState"):
                vals = list(msg.position) + list(msg.effort)
                assert list(msg.name) == ["azimuth_aft", "azimuth_fwd"]
                assert min(msg.effort) >= 0.0
            elif conn.msgtype.endswith("Vector3Stamped"):
                vals = [msg.vector.x, msg.vector.y, msg.vector.z]
            else:
                vals = [msg.wrench.force.x, msg.wrench.force.y, msg.wrench.torque.z]
            assert np.all(np.isfinite(vals)), f"{conn.topic}: {vals}"
            counts[conn.topic] += 1
    assert all(n > 100 for n in counts.values()), counts


def test_every_node_reported_drops(garbage_run) -> None:
    diag = garbage_run.diagnostics
    for node in ("vessel_plant", "disturbances", "gps", "gyro", "anemometer", "lqg_controller"):
        status = [v for k, v in diag.items() if k.startswith(node)]
        assert status, f"no /diagnostics from {node}"
        total = sum(int(v.get("dropped total", "0")) for v in status)
        assert total > 0, f"{node} reported no dropped inputs: {status}"
