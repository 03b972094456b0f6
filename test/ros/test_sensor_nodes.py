"""The gps and gyro nodes as OS processes, driven by a test that owns /clock and the ground truth.

The test publishes sim time on /clock (5x faster than real time) and the
plant's ground truth on /dp/vessel/odom, then checks what the sensors
publish: rate (stamp spacing) on sim time, values against the truth within
the noise, covariances and frames, and the handling of bad input (garbage
odometry dropped, counted on /diagnostics, valid output continuing; no
odometry or stale odometry -> no output and WARN).  Also: invalid start-up
parameters end the process with one line and status 2; invalid run-time
updates are rejected with a reason; a valid rate update takes effect.
"""

from __future__ import annotations

import math
import os
import statistics
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, NavSatFix

from dp_core import frames as core_frames
from dp_core.sensors import load_sensors
from dp_interfaces import convert, frames
from dp_interfaces.topics import TOPICS
from dp_runtime.params import ParamSpec, check_value
from dp_runtime.process import group_members

pytestmark = [pytest.mark.ros, pytest.mark.graph]

REPO = Path(__file__).resolve().parents[2]
SENSORS = load_sensors(REPO / "config" / "sensors" / "pb200.yaml")
TRUTH = np.array([10.0, 20.0, math.pi / 2])  # 10 m north, 20 m east, heading east
DT = 0.05  # sim step (s)
PACE = 0.01  # real seconds per sim step: sim runs 5x real time
GPS_RATE = 2.0  # overridden on the command line (file: 1 Hz)
GYRO_RATE = SENSORS.gyro.rate_hz  # from the sensors file (10 Hz)


@dataclass
class Received:
    gps: list = field(default_factory=list)
    imu: list = field(default_factory=list)
    diag: list = field(default_factory=list)  # (wall time, DiagnosticStatus)

    def diag_of(self, node: str, since: float = 0.0) -> list[DiagnosticStatus]:
        return [s for t, s in self.diag if s.hardware_id == node and t >= since]


class Sim:
    """The test's side of the graph: /clock, ground truth, and the sensor outputs."""

    def __init__(self, harness) -> None:
        self.h = harness
        node = harness.node
        self.t = 0.0
        self.rx = Received()
        self.clock_pub = node.create_publisher(Clock, "/clock", TOPICS["/clock"].qos)
        odom = TOPICS["/dp/vessel/odom"]
        self.odom_pub = node.create_publisher(Odometry, odom.name, odom.qos)
        fix, imu, diag = (TOPICS[n] for n in ("/dp/sensors/gps/fix", "/dp/sensors/gyro/imu", "/diagnostics"))
        self.subs = [
            node.create_subscription(NavSatFix, fix.name, self.rx.gps.append, fix.qos),
            node.create_subscription(Imu, imu.name, self.rx.imu.append, imu.qos),
            node.create_subscription(DiagnosticArray, diag.name, self._on_diag, diag.qos),
        ]

    def _on_diag(self, msg: DiagnosticArray) -> None:
        now = time.monotonic()
        self.rx.diag.extend((now, s) for s in msg.status)

    def step(self, truth: bool = True, garbage: Odometry | None = None) -> None:
        """Advance sim time by DT; publish /clock, then optionally garbage and the truth."""
        self.t = round(self.t + DT, 9)
        self.clock_pub.publish(convert.clock_msg(self.t))
        if garbage is not None:
            garbage.header.stamp = convert.time_msg(self.t)
            self.odom_pub.publish(garbage)
        if truth:
            self.odom_pub.publish(convert.odometry_msg(TRUTH, [0.0, 0.0, 0.0], self.t))
        self.h.spin_for(PACE)

    def run(self, seconds: float, **kw) -> tuple[float, float]:
        t0 = self.t
        for _ in range(round(seconds / DT)):
            self.step(**kw)
        return t0, self.t

    def wait_diag(
        self, node: str, level: int, text: str, since: float, timeout: float = 6.0, **step_kw
    ) -> DiagnosticStatus:
        """Keep the sim going until ``node`` reported ``level`` with ``text`` after wall time ``since``."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for s in self.rx.diag_of(node, since):
                if s.level == level and text in s.message:
                    return s
            self.step(**step_kw)
        seen = [(s.level, s.message) for s in self.rx.diag_of(node, since)]
        pytest.fail(f"{node}: no diagnostic level {level} with {text!r}; saw {seen}")


def stamps(msgs: list, t0: float = -math.inf, t1: float = math.inf) -> np.ndarray:
    t = np.array([frames.stamp_to_sec(m.header.stamp) for m in msgs])
    return t[(t > t0) & (t <= t1)]


def in_window(msgs: list, t0: float, t1: float) -> list:
    return [m for m in msgs if t0 < frames.stamp_to_sec(m.header.stamp) <= t1]


@pytest.fixture(scope="module")
def graph(make_harness, child_env: dict[str, str], install_base: Path, tmp_path_factory) -> Iterator[Sim]:
    """gps and gyro running as processes, plus the test's Sim; everything stopped at the end."""
    from dp_runtime.process import NodeGroup

    share = install_base / "dp_config" / "share" / "dp_config" / "nodes"
    harness = make_harness(f"test_sensor_nodes_{os.getpid()}")
    try:
        with NodeGroup(env=child_env, log_dir=tmp_path_factory.mktemp("sensor_logs")) as nodes:
            gps = nodes.start(
                "dp_sensors", "gps", params_file=share / "gps.yaml", ros_args=["-p", f"rate_hz:={GPS_RATE}"]
            )
            gyro = nodes.start("dp_sensors", "gyro", params_file=share / "gyro.yaml")
            sim = Sim(harness)
            sim.procs = {"gps": gps, "gyro": gyro}

            def ready() -> bool:
                for name, p in sim.procs.items():
                    if not p.alive:
                        pytest.fail(f"{name} exited with {p.returncode}:\n{p.log_text()[-2000:]}")
                return (
                    sim.odom_pub.get_subscription_count() >= 2
                    and sim.clock_pub.get_subscription_count() >= 2
                    and all(s.get_publisher_count() >= 1 for s in sim.subs[:2])
                    and sim.subs[2].get_publisher_count() >= 2
                )

            harness.wait_for(ready, 30.0, "gps and gyro to connect")
            yield sim
            for name, p in sim.procs.items():
                assert p.stop(timeout=5.0) == 0, f"{name}:\n{p.log_text()[-2000:]}"
                assert group_members(p.pid) == []
                assert "Traceback" not in p.log_text()
    finally:
        harness.close()


def test_sensors_sample_truth_drop_garbage_and_report(graph: Sim) -> None:
    sim = graph
    ok, warn = DiagnosticStatus.OK, DiagnosticStatus.WARN

    # -- no odometry yet: sim time runs, nothing is published, WARN --------------------
    for node in ("gps", "gyro"):
        sim.wait_diag(node, warn, "no odometry yet", since=0.0, truth=False)
    assert sim.rx.gps == [] and sim.rx.imu == []

    # -- valid ground truth: rate on sim time, values, covariances, frames ------------
    w0 = time.monotonic()
    t0, t1 = sim.run(10.0)
    sim.h.spin_for(0.3)
    gps, imu = in_window(sim.rx.gps, t0, t1), in_window(sim.rx.imu, t0, t1)
    assert len(gps) >= 0.8 * GPS_RATE * 10.0
    assert len(imu) >= 0.8 * GYRO_RATE * 10.0
    assert statistics.median(np.diff(stamps(gps))) == pytest.approx(1.0 / GPS_RATE, abs=DT + 1e-6)
    assert statistics.median(np.diff(stamps(imu))) == pytest.approx(1.0 / GYRO_RATE, abs=DT + 1e-6)

    frame = SENSORS.gps.frame()
    ned = np.array(
        [frame.to_ned(math.radians(m.latitude), math.radians(m.longitude), m.altitude)[:2] for m in gps]
    )
    sigma = SENSORS.gps.sigma_horizontal
    np.testing.assert_allclose(ned.mean(axis=0), TRUTH[:2], atol=4 * sigma / math.sqrt(len(gps)))
    assert 0.5 * sigma < ned.std(axis=0).mean() < 1.5 * sigma
    for m in gps:
        assert m.header.frame_id == "gps_link" and m.status.status == 0
        assert m.position_covariance_type == NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
        np.testing.assert_allclose(
            m.position_covariance, np.diag([sigma**2, sigma**2, frames.UNUSED_VARIANCE]).ravel()
        )

    s_psi = SENSORS.gyro.sigma
    err = np.array([core_frames.wrap_angle(convert.parse_imu(m)[0] - TRUTH[2]) for m in imu])
    assert abs(err.mean()) < 4 * s_psi / math.sqrt(len(imu))
    assert 0.7 * s_psi < err.std() < 1.3 * s_psi
    for m in imu:
        assert m.header.frame_id == "imu_link"
        np.testing.assert_allclose(m.orientation_covariance[8], s_psi**2)
        assert m.orientation_covariance[0] == m.orientation_covariance[4] == frames.UNUSED_VARIANCE
        assert m.linear_acceleration_covariance[0] == -1.0
        # rate of turn (pb200.yaml gives its sigma): FLU z, variance of that sigma
        assert m.angular_velocity_covariance[0] == m.angular_velocity_covariance[4] == frames.UNUSED_VARIANCE
        np.testing.assert_allclose(m.angular_velocity_covariance[8], SENSORS.gyro.rate_sigma**2)
    s_rate = SENSORS.gyro.rate_sigma
    rates = np.array([convert.parse_imu_rate(m) for m in imu])  # truth at rest: r = 0
    assert abs(rates.mean()) < 4 * s_rate / math.sqrt(len(imu))
    assert 0.7 * s_rate < rates.std() < 1.3 * s_rate
    for node in ("gps", "gyro"):
        sim.wait_diag(node, ok, "sampling at", since=w0)

    # -- garbage interleaved with valid truth: dropped, counted, output continues -----
    def nan_pose() -> Odometry:
        m = convert.odometry_msg(TRUTH, [0.0, 0.0, 0.0], 0.0)
        m.pose.pose.position.x = math.nan
        return m

    def wrong_frame() -> Odometry:
        return convert.odometry_msg(TRUTH, [0.0, 0.0, 0.0], 0.0, frame_id="odom")

    def zero_quaternion() -> Odometry:
        m = convert.odometry_msg(TRUTH, [0.0, 0.0, 0.0], 0.0)
        m.pose.pose.orientation.w = 0.0
        m.pose.pose.orientation.z = 0.0
        return m

    makers = [nan_pose, wrong_frame, zero_quaternion]
    n_bad = 60
    g0, w0 = sim.t, time.monotonic()
    for i in range(n_bad):
        sim.step(garbage=makers[i % 3]())
    g1 = sim.t
    reasons = ("non-finite pose", "frame 'odom' != 'map'", "orientation not a unit quaternion")
    for node in ("gps", "gyro"):
        status = sim.wait_diag(node, warn, "dropped", since=w0)
        end = time.monotonic() + 5.0
        while True:  # counts are cumulative: wait for the newest report to include them all
            values = {kv.key: kv.value for kv in sim.rx.diag_of(node)[-1].values}
            if int(values["dropped total"]) >= 0.8 * n_bad or time.monotonic() > end:
                break
            sim.step()
        assert 0.8 * n_bad <= int(values["dropped total"]) <= n_bad, values
        for r in reasons:
            assert int(values[f"dropped /dp/vessel/odom: {r}"]) >= 0.8 * n_bad / 3, values
        assert status.name == f"{node}: sensor"
    assert len(in_window(sim.rx.gps, g0, g1)) >= 0.8 * GPS_RATE * (g1 - g0)
    assert len(in_window(sim.rx.imu, g0, g1)) >= 0.8 * GYRO_RATE * (g1 - g0)
    assert all(math.isfinite(m.latitude) and math.isfinite(m.longitude) for m in sim.rx.gps)
    assert all(math.isfinite(convert.parse_imu(m)[0]) for m in sim.rx.imu)

    # -- valid only again: still publishing, back to OK -------------------------------
    w0 = time.monotonic()
    v0, v1 = sim.run(3.0)
    sim.h.spin_for(0.3)
    assert len(in_window(sim.rx.gps, v0, v1)) >= 0.8 * GPS_RATE * 3.0
    assert len(in_window(sim.rx.imu, v0, v1)) >= 0.8 * GYRO_RATE * 3.0
    for node in ("gps", "gyro"):
        sim.wait_diag(node, ok, "sampling at", since=w0)

    # -- truth stops, clock runs on: no output after the timeout, WARN stale ----------
    last_truth, w0 = sim.t, time.monotonic()
    for node in ("gps", "gyro"):
        sim.wait_diag(node, warn, "odometry stale", since=w0, truth=False)
    sim.h.spin_for(0.3)
    # gps odom_timeout_s 1.0, gyro 0.5 (config/nodes/*.yaml); one step of slack
    assert stamps(sim.rx.gps, last_truth + 1.0 + DT).size == 0
    assert stamps(sim.rx.imu, last_truth + 0.5 + DT).size == 0
    # it did publish up to the end: the last instant of its sampling grid before the truth stopped
    assert stamps(sim.rx.imu, last_truth - 1.0 / GYRO_RATE - 1e-6).size >= 1


def _set_params(sim: Sim, node: str, params: list[Parameter]):
    client = sim.h.node.create_client(SetParameters, f"/{node}/set_parameters")
    try:
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(SetParameters.Request(parameters=[p.to_parameter_msg() for p in params]))
        sim.h.wait_for(future.done, 10.0, f"{node}/set_parameters")
        return future.result().results
    finally:
        sim.h.node.destroy_client(client)


def test_parameter_updates_checked_and_applied(graph: Sim) -> None:
    sim = graph
    (bad_rate,) = _set_params(sim, "gps", [Parameter("rate_hz", value=500.0)])
    assert not bad_rate.successful
    # rclpy checks the descriptor's range before our callback; either way, a reason naming it
    assert "rate_hz" in bad_rate.reason and "50.0" in bad_rate.reason
    (seed,) = _set_params(sim, "gps", [Parameter("seed", value=3)])
    assert not seed.successful and "read-only" in seed.reason.lower()
    (sigma,) = _set_params(sim, "gyro", [Parameter("sigma_deg", value=-1.0)])
    assert not sigma.successful and "sigma_deg" in sigma.reason

    (rate,) = _set_params(sim, "gyro", [Parameter("rate_hz", value=4.0)])
    assert rate.successful, rate.reason
    sim.run(0.5)
    t0, t1 = sim.run(4.0)
    sim.h.spin_for(0.3)
    got = stamps(sim.rx.imu, t0, t1)
    assert got.size >= 0.8 * 4.0 * 4.0
    assert statistics.median(np.diff(got)) == pytest.approx(0.25, abs=DT + 1e-6)


def test_invalid_startup_parameters_exit_with_one_line(
    node_group, install_base: Path, tmp_path: Path
) -> None:
    bad_file = tmp_path / "bad_sensors.yaml"
    bad_file.write_text("sensors:\n  gyro:\n    rate: {value: 0.0, unit: Hz, source: test}\n")
    cases = {
        "gps": (
            ["-p", "sigma_m:=-1.0"],
            "gps: parameter 'sigma_m': must be a float in [0.0, 100.0], got -1.0",
        ),
        "gyro": (
            ["-p", "rate_hz:=5"],
            "gyro: parameter 'rate_hz': must be a float in [0.01, 100.0] (write 5.0)",
        ),
    }
    procs = {
        exe: node_group.start("dp_sensors", exe, ros_args=args, log_path=tmp_path / f"{exe}.log")
        for exe, (args, _) in cases.items()
    }
    procs["file"] = node_group.start(
        "dp_sensors", "gyro", ros_args=["-p", f"sensors_file:={bad_file}"], log_path=tmp_path / "file.log"
    )
    procs["missing"] = node_group.start(
        "dp_sensors",
        "gps",
        ros_args=["-p", "sensors_file:=/nonexistent.yaml"],
        log_path=tmp_path / "missing.log",
    )
    expected = {exe: text for exe, (_, text) in cases.items()}
    expected["file"] = f"gyro: {bad_file}: sensors.gyro.rate: must be > 0 Hz"
    expected["missing"] = "gps: parameter 'sensors_file': no readable file '/nonexistent.yaml'"
    for key, proc in procs.items():
        assert proc.wait(30.0) == 2, proc.log_text()
        lines = [line for line in proc.log_text().splitlines() if line.strip()]
        assert len(lines) == 1, lines
        assert lines[0].startswith("error: " + expected[key]), lines[0]


def test_param_spec_rules() -> None:
    spec = ParamSpec("rate_hz", 1.0, "rate", range=(0.1, 10.0))
    assert check_value(spec, 5.0) is None
    assert check_value(spec, 20.0) == "must be a float in [0.1, 10.0], got 20.0"
    assert "(write 5.0)" in check_value(spec, 5)
    assert "got nan" in check_value(spec, math.nan)
    d = spec.descriptor()
    assert d.floating_point_range[0].from_value == 0.1 and d.floating_point_range[0].to_value == 10.0
    seed = ParamSpec("seed", 3, "seed", range=(0, 100), read_only=True)
    assert seed.descriptor().integer_range[0].to_value == 100 and seed.descriptor().read_only
    mode = ParamSpec("mode", "a", "mode", choices=("a", "b"))
    assert check_value(mode, "c") == "must be a string one of a, b, got 'c'"
    with pytest.raises(ValueError, match="invalid default"):
        ParamSpec("x", 50.0, "x", range=(0.0, 10.0))
    with pytest.raises(ValueError, match="numeric default"):
        ParamSpec("x", "a", "x", range=(0.0, 10.0))


def test_update_checks_reject_with_reason_and_apply(ros) -> None:
    """Rules rclpy's descriptor cannot express (a ``check``) are enforced by our callback."""
    from rclpy.node import Node

    from dp_runtime.params import declare_parameters, register_update_checks

    node = Node("update_checks", context=ros.context)
    try:
        spec = ParamSpec(
            "path", "a.yaml", "path", check=lambda v: None if v.endswith(".yaml") else "must end in .yaml"
        )
        assert declare_parameters(node, [spec]) == {"path": "a.yaml"}
        applied: list[dict] = []
        register_update_checks(node, [spec], applied.append)
        (bad,) = node.set_parameters([Parameter("path", value="b.txt")])
        assert not bad.successful and bad.reason == "path: must end in .yaml"
        assert node.get_parameter("path").value == "a.yaml" and applied == []
        (good,) = node.set_parameters([Parameter("path", value="c.yaml")])
        assert good.successful and applied == [{"path": "c.yaml"}]
    finally:
        node.destroy_node()


def test_run_node_turns_startup_error_into_status_2(capsys, ros_domain: int) -> None:
    from dp_runtime.node import run_node
    from dp_runtime.params import StartupError

    def factory():
        raise StartupError("demo: parameter 'x': must be a float in [0.0, 1.0], got 2.0")

    assert run_node(factory, args=["demo"]) == 2
    err = capsys.readouterr().err
    assert err == "error: demo: parameter 'x': must be a float in [0.0, 1.0], got 2.0\n"


def test_list_parameters_round_trip(ros) -> None:
    """rclpy returns numeric arrays as array.array; list specs accept them."""
    from rclpy.node import Node

    from dp_runtime.params import declare_parameters

    node = Node("list_params", context=ros.context)
    try:
        specs = [ParamSpec("gains", [1.0, 2.0], "gains"), ParamSpec("topics", ["/a"], "topics")]
        values = declare_parameters(node, specs)
        assert list(values["gains"]) == [1.0, 2.0] and values["topics"] == ["/a"]
        assert check_value(specs[0], [1.0, "x"]) is not None
        assert check_value(specs[1], "/a") is not None
    finally:
        node.destroy_node()
