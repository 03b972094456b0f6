"""Bag analysis (dp_analysis): bags are built here with rosbags, answers are analytic.

The synthetic run (sim time from 1000 s, 120 s long):

* ground truth at 10 Hz on a circle of radius R = 3 m around the set point
  (radius 8 m during the first 10 s, so a 10 s warm-up matters), heading
  ``psi_sp + A sin(w t)`` with A = 4 deg, w = 2 pi / 20 s; the set point is
  latched before the start at heading 350 deg (the error wraps through north)
  and moves 20 m north at t = 60 s;
* GPS fixes at 1 Hz at the set point + (3 m north, 4 m east): error 5 m;
* gyro at 10 Hz at the set point heading + 2 deg;
* thruster commands at 10 Hz: aft fraction 0.5 + 0.25 sin(w t) at angle
  30 + 10 sin(w t) deg, forward fraction 1.0 for 30 <= t < 60 s, else 0.4.

Expected (after the 10 s warm-up): horizontal error RMS = max = p95 = 3 m;
heading error RMS A / sqrt(2), max A, p95 A sin(0.95 pi / 2); GPS error 5 m,
gyro 2 deg; aft command mean 0.5 and peak 0.75, rate RMS 0.25 w / sqrt(2)
(1/s), angle rate RMS 10 w / sqrt(2) deg/s; forward saturated 30 s of 110 s.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from dp_analysis import BagError, compute_metrics, load_bag, main, make_figures, write_report
from dp_core.sensors import LocalFrame

REPO = Path(__file__).resolve().parents[2]
TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types

T0 = 1000.0  # sim-time stamp (s) of the first ground-truth sample
DURATION = 120.0
W = 2.0 * math.pi / 22.0  # five periods after the warm-up
A_HEAD = math.radians(4.0)
R_CIRCLE, R_START, WARMUP = 3.0, 8.0, 10.0
SP0 = (100.0, -50.0, math.radians(350.0))  # north, east, psi
SP1_T, SP1_DN = 60.0, 20.0
GPS_OFFSET = (3.0, 4.0)  # north, east (m)
GYRO_OFFSET = math.radians(2.0)
MAX_THRUST = np.array([4.5e5, 4.5e5])
FRAME = LocalFrame(math.radians(58.0), math.radians(2.0), 0.0)
DATUM_ARG = "58.0,2.0,0.0"

# -- message builders (ENU map / FLU body written out here, independently of dp_interfaces) --


def _header(t: float, frame: str = "map"):
    sec = math.floor(T0 + t)
    return T["std_msgs/msg/Header"](
        stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=round((T0 + t - sec) * 1e9)),
        frame_id=frame,
    )


def _vec3(x=0.0, y=0.0, z=0.0):
    return T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))


def _pose(north: float, east: float, psi: float):
    yaw = math.pi / 2 - psi  # ENU yaw from NED heading
    return T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=east, y=north, z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)),
    )


def odometry(t, north, east, psi):
    return T["nav_msgs/msg/Odometry"](
        header=_header(t),
        child_frame_id="base_link",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=_pose(north, east, psi), covariance=np.zeros(36)),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=_vec3(), angular=_vec3()), covariance=np.zeros(36)
        ),
    )


def pose_stamped(t, north, east, psi):
    return T["geometry_msgs/msg/PoseStamped"](header=_header(t), pose=_pose(north, east, psi))


def navsatfix(t, north, east):
    lat, lon, h = FRAME.to_geodetic(north, east)
    return T["sensor_msgs/msg/NavSatFix"](
        header=_header(t, "gps_link"),
        status=T["sensor_msgs/msg/NavSatStatus"](status=0, service=1),
        latitude=math.degrees(lat),
        longitude=math.degrees(lon),
        altitude=h,
        position_covariance=np.diag([9.0, 9.0, 1e6]).ravel(),
        position_covariance_type=2,
    )


def imu(t, psi):
    yaw = math.pi / 2 - psi
    return T["sensor_msgs/msg/Imu"](
        header=_header(t, "imu_link"),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)),
        orientation_covariance=np.zeros(9),
        angular_velocity=_vec3(),
        angular_velocity_covariance=np.full(9, -1.0),
        linear_acceleration=_vec3(),
        linear_acceleration_covariance=np.full(9, -1.0),
    )


def joint_state(t, angles_frd, thrusts):
    # dp_core order is aft, forward; write them reversed to check the reader uses the names.
    return T["sensor_msgs/msg/JointState"](
        header=_header(t, "base_link"),
        name=["azimuth_fwd", "azimuth_aft"],
        position=np.array([-angles_frd[1], -angles_frd[0]]),  # FLU angle = -FRD angle
        velocity=np.array([], dtype=float),
        effort=np.array([thrusts[1], thrusts[0]]),
    )


def wrench(t, X, Y, N):
    return T["geometry_msgs/msg/WrenchStamped"](
        header=_header(t, "base_link"),
        wrench=T["geometry_msgs/msg/Wrench"](force=_vec3(X, -Y), torque=_vec3(0.0, 0.0, -N)),  # FLU
    )


# -- the synthetic run --------------------------------------------------------------


def setpoint_at(t):
    n, e, psi = SP0
    return (n + SP1_DN, e, psi) if t >= SP1_T else (n, e, psi)


def truth_at(t):
    n, e, psi = setpoint_at(t)
    r = R_START if t < WARMUP else R_CIRCLE
    return n + r * math.cos(0.3 * t), e + r * math.sin(0.3 * t), psi + A_HEAD * math.sin(W * t)


def command_at(t):
    frac = (0.5 + 0.25 * math.sin(W * t), 1.0 if 30.0 <= t < 60.0 else 0.4)
    angle = (math.radians(30.0 + 10.0 * math.sin(W * t)), math.radians(-90.0))
    return angle, frac


def _times(rate_hz: float) -> np.ndarray:
    return np.arange(round(DURATION * rate_hz) + 1) / rate_hz


def run_messages(topics: set[str] | None = None) -> list[tuple[str, str, float, object]]:
    """(topic, type, t, message) of the synthetic run, optionally only some topics."""
    out = [("/dp/setpoint", "geometry_msgs/msg/PoseStamped", -1.0, pose_stamped(-1.0, *SP0))]
    out.append(
        ("/dp/setpoint", "geometry_msgs/msg/PoseStamped", SP1_T, pose_stamped(SP1_T, *setpoint_at(SP1_T)))
    )
    for t in _times(10.0):
        out.append(("/dp/vessel/odom", "nav_msgs/msg/Odometry", t, odometry(t, *truth_at(t))))
        n, e, psi = setpoint_at(t)
        out.append(("/dp/sensors/gyro/imu", "sensor_msgs/msg/Imu", t, imu(t, psi + GYRO_OFFSET)))
        angle, frac = command_at(t)
        thrust = [f * m for f, m in zip(frac, MAX_THRUST)]
        out.append(("/dp/thrusters/command", "sensor_msgs/msg/JointState", t, joint_state(t, angle, thrust)))
        out.append(("/dp/thrusters/state", "sensor_msgs/msg/JointState", t, joint_state(t, angle, thrust)))
        out.append(("/dp/disturbance/wind", "geometry_msgs/msg/WrenchStamped", t, wrench(t, -2e5, 1e5, 3e6)))
        waves = 5e4 * math.sin(0.8 * t)
        out.append(
            ("/dp/disturbance/waves", "geometry_msgs/msg/WrenchStamped", t, wrench(t, waves, waves, 1e5))
        )
        out.append(
            ("/dp/disturbance/wave_drift", "geometry_msgs/msg/WrenchStamped", t, wrench(t, -2e4, -5e4, 2e5))
        )
        out.append(
            ("/dp/disturbance/current", "geometry_msgs/msg/WrenchStamped", t, wrench(t, 3e4, 6e4, -4e5))
        )
        out.append(("/dp/controller/estimate", "nav_msgs/msg/Odometry", t, odometry(t, *truth_at(t - 0.5))))
    for t in _times(1.0):
        n, e, _ = setpoint_at(t)
        fix = navsatfix(t, n + GPS_OFFSET[0], e + GPS_OFFSET[1])
        out.append(("/dp/sensors/gps/fix", "sensor_msgs/msg/NavSatFix", t, fix))
    return [m for m in out if topics is None or m[0] in topics]


def write_bag(path: Path, messages) -> Path:
    """A rosbag2 MCAP bag (v9) of ``messages``; receive times are wall-clock-like and jittered."""
    rng = np.random.default_rng(1)
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {}
        for topic, typ, t, msg in messages:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, typ, typestore=TS)
            received = int(1.7e18 + (t + 5.0 + rng.uniform(0, 0.3)) * 1e9)
            w.write(conns[topic], received, TS.serialize_cdr(msg, typ))
    return path


@pytest.fixture(scope="module")
def full_bag(tmp_path_factory) -> Path:
    return write_bag(tmp_path_factory.mktemp("bags") / "full", run_messages())


@pytest.fixture(scope="module")
def full_data(full_bag):
    return load_bag(full_bag)


# -- reading -------------------------------------------------------------------------


def test_load_uses_header_stamps_and_ned(full_data):
    odom = full_data.get("odom")
    assert full_data.t0_ns == round(T0 * 1e9)
    assert odom.t[0] == pytest.approx(0.0) and odom.t[-1] == pytest.approx(DURATION)
    assert np.allclose(np.diff(odom.t), 0.1, atol=1e-6)  # header stamps, not the jittered receive times
    i = 500
    n, e, psi = truth_at(odom.t[i])
    assert odom.col("north")[i] == pytest.approx(n) and odom.col("east")[i] == pytest.approx(e)
    assert math.remainder(odom.col("psi")[i] - psi, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
    sp = full_data.get("setpoint")
    assert sp.t.tolist() == pytest.approx([-1.0, SP1_T])
    wind = full_data.get("wind")
    assert wind.values[0] == pytest.approx([-2e5, 1e5, 3e6])  # FLU -> FRD: Y and N flip back
    cmd = full_data.get("command")
    angle, frac = command_at(cmd.t[7])
    assert cmd.col("angle_azimuth_aft")[7] == pytest.approx(angle[0])
    assert cmd.col("thrust_azimuth_fwd")[7] == pytest.approx(frac[1] * MAX_THRUST[1])
    assert full_data.missing == []
    assert full_data.topics["/dp/vessel/odom"].count == 1201
    assert full_data.topics["/dp/vessel/odom"].rate_hz == pytest.approx(10.0)
    assert full_data.topics["/dp/sensors/gps/fix"].rate_hz == pytest.approx(1.0)


def test_metrics_match_the_analytic_answer(full_data):
    m = compute_metrics(full_data, WARMUP, max_thrust=MAX_THRUST, frame=FRAME)
    pos, head = m["position_error_m"], m["heading_error_deg"]
    assert pos["rms"] == pytest.approx(R_CIRCLE, rel=1e-9)
    assert pos["max"] == pytest.approx(R_CIRCLE, rel=1e-9)
    assert pos["p95"] == pytest.approx(R_CIRCLE, rel=1e-9)
    a = math.degrees(A_HEAD)
    assert head["rms"] == pytest.approx(a / math.sqrt(2), rel=2e-3)
    assert head["max"] == pytest.approx(a, rel=1e-3)
    assert head["p95"] == pytest.approx(a * math.sin(0.95 * math.pi / 2), rel=2e-3)
    assert m["position_error_gps_m"]["rms"] == pytest.approx(math.hypot(*GPS_OFFSET), abs=1e-4)
    assert m["heading_error_gyro_deg"]["max"] == pytest.approx(2.0, rel=1e-9)
    thr = m["thrusters"]
    aft, fwd = thr["azimuth_aft"], thr["azimuth_fwd"]
    assert aft["command_mean"] == pytest.approx(0.5, abs=3e-3)
    assert aft["command_peak"] == pytest.approx(0.75, rel=1e-6)
    assert aft["command_rate_rms_fraction_per_s"] == pytest.approx(0.25 * W / math.sqrt(2), rel=3e-3)
    assert aft["command_angle_rate_rms_deg_per_s"] == pytest.approx(10.0 * W / math.sqrt(2), rel=3e-3)
    assert fwd["command_peak"] == pytest.approx(1.0) and fwd["state_peak"] == pytest.approx(1.0)
    assert thr["time_saturated_s"] == pytest.approx(30.0, abs=1e-6)
    assert thr["time_saturated_fraction"] == pytest.approx(30.0 / (DURATION - WARMUP), abs=1e-6)
    assert m["topics"]["/dp/thrusters/command"]["count"] == 1201


def test_warmup_matters_and_is_checked(full_data):
    m = compute_metrics(full_data, 0.0, max_thrust=MAX_THRUST, frame=FRAME)
    assert m["position_error_m"]["max"] == pytest.approx(R_START)
    rms = math.sqrt((100 * R_START**2 + 1101 * R_CIRCLE**2) / 1201)
    assert m["position_error_m"]["rms"] == pytest.approx(rms)
    with pytest.raises(ValueError, match="leaves no ground-truth sample"):
        compute_metrics(full_data, 500.0)
    with pytest.raises(ValueError, match="warm-up"):
        compute_metrics(full_data, -1.0)


def test_without_max_thrust_thrust_is_in_newtons(full_data):
    m = compute_metrics(full_data, WARMUP, frame=FRAME)
    thr = m["thrusters"]
    assert thr["unit"] == "N" and thr["time_saturated_s"] is None
    assert thr["azimuth_fwd"]["command_peak"] == pytest.approx(MAX_THRUST[1])
    assert any("maximum thrust unknown" in n for n in m["notes"])


def test_figures_and_report(full_data, tmp_path):
    m = compute_metrics(full_data, WARMUP, max_thrust=MAX_THRUST, frame=FRAME)
    figs = make_figures(full_data, tmp_path, warmup_s=WARMUP, max_thrust=MAX_THRUST, frame=FRAME)
    assert [p.name for p in figs] == [
        "pose.png",
        "error.png",
        "thrusters.png",
        "environment.png",
        "track.png",
    ]
    for p in figs:
        head = p.read_bytes()[:8]
        assert head == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 20_000
    report = write_report(m, figs, tmp_path).read_text()
    assert "| horizontal position error, ground truth (no noise) | 3 | 3 | 3 | m | 1101 |" in report
    for p in figs:
        assert f"]({p.name})" in report


# -- the command line -----------------------------------------------------------------------


def _cli(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_writes_everything(full_bag, tmp_path, capsys):
    thr = REPO / "config/thrusters/azimuths.yaml"
    code, out, err = _cli(
        capsys, full_bag, "--out", tmp_path, "--warmup", WARMUP, "--thrusters", thr, "--datum", DATUM_ARG
    )
    assert code == 0, err
    assert "missing topic" not in err
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["position_error_m"]["rms"] == pytest.approx(R_CIRCLE)
    assert metrics["position_error_gps_m"]["rms"] == pytest.approx(5.0, abs=1e-4)
    assert metrics["thrusters"]["unit"] == "fraction"
    assert sorted(metrics["figures"]) == sorted(p.name for p in tmp_path.glob("*.png"))
    assert (tmp_path / "report.md").exists()
    assert str(tmp_path / "report.md") in out.split()


def test_cli_default_thruster_file_absent_gives_newtons(full_bag, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no config/ here
    code, _, err = _cli(capsys, full_bag, "--out", tmp_path / "out")
    assert code == 0, err
    assert "thruster file config/thrusters/azimuths.yaml not found" in err
    assert "no GPS datum" in err
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert metrics["thrusters"]["unit"] == "N" and metrics["position_error_gps_m"] is None


def test_missing_topics_give_what_they_can(tmp_path, capsys):
    bag = write_bag(tmp_path / "partial", run_messages({"/dp/vessel/odom", "/dp/thrusters/command"}))
    code, _, err = _cli(capsys, bag, "--out", tmp_path / "out", "--datum", DATUM_ARG)
    assert code == 0, err
    missing = [line for line in err.splitlines() if "missing topic" in line]
    expected = [
        "/dp/controller/setpoint",
        "/dp/controller/estimate",
        "/dp/sensors/gps/fix",
        "/dp/sensors/gyro/imu",
        "/dp/thrusters/state",
        "/dp/disturbance/wind",
        "/dp/disturbance/waves",
        "/dp/disturbance/wave_drift",
        "/dp/disturbance/current",
    ]
    assert len(missing) == len(expected)
    for topic, line in zip(expected, missing):
        assert f"missing topic {topic} " in line
    written = sorted(p.name for p in (tmp_path / "out").glob("*.png"))
    assert written == ["error.png", "pose.png", "thrusters.png", "track.png"]
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    # No set point: the first pose (8 m from the circle centre) is the set point.
    assert metrics["position_error_m"]["max"] > R_START
    assert metrics["position_error_gps_m"] is None and metrics["heading_error_gyro_deg"] is None
    assert any("first ground-truth pose" in n for n in metrics["notes"])
    assert "Traceback" not in err


def test_sensor_only_bag_has_no_reference_but_does_not_fail(tmp_path, capsys):
    bag = write_bag(tmp_path / "sensors", run_messages({"/dp/sensors/gps/fix", "/dp/sensors/gyro/imu"}))
    code, _, err = _cli(capsys, bag, "--out", tmp_path / "out", "--datum", DATUM_ARG)
    assert code == 0, err
    assert len([line for line in err.splitlines() if "missing topic" in line]) == 9
    assert "no error can be computed" in err
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert metrics["position_error_gps_m"] is None and metrics["heading_error_gyro_deg"] is None
    assert metrics["topics"]["/dp/sensors/gps/fix"]["count"] == 121


def test_bag_without_standard_topics_is_an_error(tmp_path, capsys):
    bag = tmp_path / "other"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        c = w.add_connection("/chatter", "std_msgs/msg/String", typestore=TS)
        w.write(c, 1, TS.serialize_cdr(T["std_msgs/msg/String"](data="hi"), "std_msgs/msg/String"))
    with pytest.raises(BagError, match="no usable standard topic"):
        load_bag(bag)
    code, out, err = _cli(capsys, bag)
    assert code == 2 and len(err.strip().splitlines()) == 1 and out == ""


def test_single_mcap_file_without_metadata_reads(full_bag, tmp_path):
    lone = tmp_path / "lone.mcap"
    shutil.copy(full_bag / "full.mcap", lone)
    data = load_bag(lone)
    assert len(data.get("odom")) == 1201


def _damaged(full_bag: Path, tmp_path: Path, name: str, mutate) -> Path:
    bag = tmp_path / name
    shutil.copytree(full_bag, bag)
    mcap = bag / "full.mcap"
    mcap.write_bytes(mutate(mcap.read_bytes()))
    return bag


@pytest.mark.parametrize(
    "name, mutate",
    [
        ("truncated", lambda b: b[: len(b) // 2]),
        ("random", lambda b: np.random.default_rng(3).bytes(len(b))),
        ("empty", lambda b: b""),
    ],
)
def test_damaged_bags_give_one_line_errors(full_bag, tmp_path, capsys, name, mutate):
    bag = _damaged(full_bag, tmp_path, name, mutate)
    with pytest.raises(BagError) as info:
        load_bag(bag)
    assert "\n" not in str(info.value) and str(bag) in str(info.value)
    code, out, err = _cli(capsys, bag, "--out", tmp_path / "out")
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("dp-analyze: error:")
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_bad_paths_give_one_line_errors(tmp_path, capsys):
    noise = tmp_path / "noise.bin"
    noise.write_bytes(np.random.default_rng(4).bytes(1000))
    not_bag = tmp_path / "dir"
    not_bag.mkdir()
    cases = {
        tmp_path / "nope": "no such file",
        noise: "not a rosbag2 bag",
        not_bag: "no metadata.yaml",
    }
    for path, reason in cases.items():
        code, _, err = _cli(capsys, path)
        assert code == 2 and reason in err and len(err.strip().splitlines()) == 1, err


def test_cli_bad_options_exit_2(full_bag, tmp_path, capsys):
    code, _, err = _cli(capsys, full_bag, "--out", tmp_path, "--thrusters", tmp_path / "none.yaml")
    assert code == 2 and "cannot read file" in err and len(err.strip().splitlines()) == 1
    code, _, err = _cli(capsys, full_bag, "--out", tmp_path, "--datum", "north")
    assert code == 2 and "--datum" in err
    code, _, err = _cli(capsys, full_bag, "--out", tmp_path, "--warmup", "1e4")
    assert code == 2 and "warm-up" in err
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    code, _, err = _cli(capsys, full_bag, "--out", blocker / "out")
    assert (
        code == 2
        and err.strip()
        == f"dp-analyze: error: --out {blocker / 'out'}: cannot create the folder (Not a directory)"
    )


def test_analysis_imports_no_rclpy():
    paths = [REPO / "src" / "dp_core", REPO / "src" / "dp_analysis", REPO / "dp_interfaces"]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(str(p) for p in paths))
    code = "import sys, dp_analysis, dp_analysis.cli; sys.exit('rclpy' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], env=env, timeout=60).returncode == 0


def test_bag_hold_metrics_are_the_batch_figures(tmp_path):
    """A graph run's bag gives the batch simulator's figures (dp_core.metrics.hold_metrics)."""
    from dp_analysis.metrics import bag_hold_metrics

    data = load_bag(write_bag(tmp_path / "run", run_messages()))
    m = bag_hold_metrics(data, 0.0, MAX_THRUST)
    full = compute_metrics(data, 0.0, max_thrust=MAX_THRUST, frame=FRAME)
    peak = max(v["command_peak"] for k, v in full["thrusters"].items() if k in ("azimuth_aft", "azimuth_fwd"))
    assert m["peak_fraction"] == pytest.approx(peak)
    # on the command grid the error cannot exceed the largest error at the odometry samples
    assert 0.0 < m["horizontal_max_m"] <= full["position_error_m"]["max"] + 1e-9
    assert math.isfinite(m["horizontal_rms_m"]) and math.isfinite(m["mean_fraction"])
