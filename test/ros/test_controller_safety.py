"""Controller node, issue 11 in the graph: stamps, set points, outages, failed azimuth, takeover.

In-process nodes on a private context; messages go through the node's own validating
subscription callbacks (``node.subs``), so every check runs as it does on a real topic.
Sim time is stepped by the test (the messages' stamps, and ``/clock`` where the node's
own clock matters); nothing here depends on how fast the machine is, except the gyro
outage's 0.1 s wall-clock grace, waited for as a condition.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from test_node_params import _fix, _heading, _lqg

from dp_core.gating import freeze_samples_for
from dp_core.thruster_monitor import MonitorParams
from dp_core.thrusters import AzimuthThrusters
from dp_interfaces import convert
from dp_interfaces.frames import THRUSTER_NAMES
from dp_interfaces.topics import TOPICS
from dp_runtime.node import sim_now

pytestmark = pytest.mark.ros

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
DT = 0.1  # control period of the shipped lqg.yaml (s)


class _Sink:
    def __init__(self) -> None:
        self.msgs: list = []

    def publish(self, msg) -> None:
        self.msgs.append(msg)

    @property
    def stamps(self) -> list[float]:
        return [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in self.msgs]


class Feed:
    """The graph's side for one controller node: sensor, thruster-state and set-point messages."""

    def __init__(self, node) -> None:
        self.node = node
        self.cmd, self.tau = _Sink(), _Sink()
        node.pub_cmd, node.pub_tau = self.cmd, self.tau
        node.pub_est = node.pub_setpoint = _Sink()
        self.levels: list[tuple[float, int, str]] = []

    def gps(self, t: float) -> None:
        self.node.subs["gps"].callback(_fix(self.node, t))

    def gyro(self, t: float) -> None:
        self.node.subs["imu"].callback(_heading(t))

    def state(self, t: float, fraction, angle) -> None:
        thrust = np.asarray(fraction, dtype=float) * self.node.max_thrust
        self.node.subs["thruster_state"].callback(convert.joint_state_msg(THRUSTER_NAMES, angle, thrust, t))

    def follow(self, t: float) -> None:
        """Thruster state of instant ``t``: healthy units, exactly what the allocation predicts."""
        f, a = self.node.cycle.allocator.predicted_state
        self.state(t, f, a)

    def status(self, t: float) -> DiagnosticStatus:
        s = self.node.diagnostics.status()
        self.levels.append((t, s.level, s.message))
        return s

    def step(self, t: float, gyro: bool = True, gps: bool = True) -> None:
        """One control period at instant ``t``: state, gyro sample, the 1 Hz fix; the
        wall-clock watch runs too (it used to flap the status against the cycles)."""
        self.follow(t)
        if gyro:
            self.gyro(t)
        if gps and abs(t - round(t)) < 1e-6:
            self.gps(t)
        self.status(t)
        self.node._on_timer()
        self.status(t)


def _values(status: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def _instants(t0: float, t1: float) -> list[float]:
    return [round(t0 + DT * k, 6) for k in range(round((t1 - t0) / DT))]


@pytest.fixture
def node(context):
    n = _lqg(context, [Parameter("sensor_error_s", value=3.0)])
    try:
        yield n
    finally:
        n.destroy_node()


def _set_clock(context, node, t: float) -> None:
    """Publish ``/clock`` = ``t`` until the node's own clock shows it."""
    src = rclpy.create_node("clock_source", context=context)
    pub = TOPICS.clock.publisher(src)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(src)
    executor.add_node(node)
    try:
        end = time.monotonic() + 30.0
        while abs(sim_now(node) - t) > 1e-9:
            assert time.monotonic() < end, "the node never took the test's /clock"
            pub.publish(convert.clock_msg(t))
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.remove_node(node)
        executor.remove_node(src)
        src.destroy_node()


# -- stamps -------------------------------------------------------------------------------


def test_future_and_stale_stamps_are_dropped_and_counted(context, node) -> None:
    feed = Feed(node)
    # Before /clock the node's time is 0: nothing can be judged, stamps pass (0 at 0 is real).
    feed.gps(0.0)
    feed.gyro(0.0)
    assert node.stamp_check.future == node.stamp_check.stale == 0
    _set_clock(context, node, 100.0)
    assert node.stamp_check.max_lead == 2.0 and node.stamp_check.max_age == 2.0
    feed.gps(99.8)  # a fix 0.2 s late, as on a loaded machine at rtf 20: normal traffic
    assert node._gps_time == pytest.approx(99.8)
    feed.gyro(100.2)  # one /clock period ahead of the node's clock: normal
    assert node._gyro_time == pytest.approx(100.2)
    feed.gps(103.0)  # future
    feed.gyro(1.7e9)  # a wall-clock stamp in a sim-time graph
    feed.state(150.0, [0.1, 0.1], [0.0, 0.0])
    feed.gps(97.0)  # 3 s old
    feed.gyro(90.0)
    assert node.stamp_check.future == 3 and node.stamp_check.stale == 2
    assert node._gps_time == pytest.approx(99.8) and node._gyro_time == pytest.approx(100.2)
    assert node._thr_state is None
    dropped = node.diagnostics.dropped
    assert dropped["/dp/sensors/gps/fix: stamp in the future"] == 1
    assert dropped["/dp/sensors/gyro/imu: stamp in the future"] == 1
    assert dropped["/dp/thrusters/state: stamp in the future"] == 1
    assert dropped["/dp/sensors/gps/fix: stamp too old"] == 1
    assert dropped["/dp/sensors/gyro/imu: stamp too old"] == 1
    values = _values(node.diagnostics.status())
    assert values["stamps_future"] == "3" and values["stamps_stale"] == "2"
    # the bounds are run-time parameters with a range
    assert node.set_parameters([Parameter("max_stamp_age_s", value=10.0)])[0].successful
    feed.gps(97.0)
    assert node._gps_time == pytest.approx(97.0) and node.stamp_check.stale == 2
    assert not node.set_parameters([Parameter("max_stamp_lead_s", value=-1.0)])[0].successful


# -- set points ---------------------------------------------------------------------------


def test_nan_and_wrong_frame_setpoints_are_rejected_and_counted(node) -> None:
    sub = node.subs["setpoint"]
    nan = convert.pose_msg([math.nan, 0.0, 0.0], 0.0)
    sub.callback(nan)
    wrong = convert.pose_msg([50.0, 50.0, 0.0], 0.0)
    wrong.header.frame_id = "base_link"
    sub.callback(wrong)
    assert node.setpoint is None and node.setpoints_rejected == 2
    dropped = node.diagnostics.dropped
    assert dropped["/dp/setpoint: non-finite pose"] == 1
    assert dropped["/dp/setpoint: frame 'base_link' != 'map'"] == 1
    assert _values(node.diagnostics.status())["setpoints_rejected"] == "2"
    sub.callback(convert.pose_msg([5.0, -3.0, 0.2], 0.0))  # stamp 0, as ros2 topic pub sends it
    assert np.allclose(node.setpoint, [5.0, -3.0, 0.2]) and node.setpoints_rejected == 2


# -- outages ------------------------------------------------------------------------------


def _wait_for_gyro_outage(feed: Feed, t: float) -> None:
    """Sim time stays at ``t`` (a period past the missing sample) while wall time passes."""
    end = time.monotonic() + 30.0
    while not feed.node._gyro_outage:
        assert time.monotonic() < end, "the node never declared the gyro out"
        feed.node._on_timer()
        feed.status(t)
        time.sleep(0.01)


def _check_outage_levels(levels, start: float, back: float, timeout: float, error: float) -> None:
    """WARN from ``timeout`` s into the outage, ERROR from ``error`` s, no OK in between."""
    during = [(t, lv, m) for t, lv, m in levels if start + timeout + 1e-6 < t < back - 1e-6]
    assert during, "no status during the outage"
    assert all(lv != OK for _, lv, _ in during), [x for x in during if x[1] == OK][:3]
    first_error = next(i for i, (_, lv, _) in enumerate(during) if lv == ERROR)
    assert all(lv == WARN for _, lv, _ in during[:first_error])
    assert all(lv == ERROR for _, lv, _ in during[first_error:]), "ERROR did not stay"


def test_gyro_outage_warns_then_errors_with_its_age_and_cycles_on_sim_time(node) -> None:
    feed = Feed(node)
    for t in _instants(0.0, 3.0):
        feed.step(t)
    assert feed.levels[-1][1] == OK and feed.levels[-1][2] == "holding"
    last_gyro = 2.9
    # The gyro stops: the next instant waits for its sample until sim time is a period past
    # it (the plant holds sim time there for a late command) and 0.1 s of wall time passed.
    feed.step(3.0, gyro=False)
    feed.step(3.1, gyro=False)
    n_before = len(feed.cmd.msgs)
    _wait_for_gyro_outage(feed, 3.1)
    assert feed.cmd.stamps[n_before:] == pytest.approx([3.0, 3.1])  # the overdue ones, once
    # From now on one cycle per period of sim time, at the instant itself, no burst.
    for t in _instants(3.2, 8.0):
        n = len(feed.cmd.msgs)
        feed.step(t, gyro=False)
        assert feed.cmd.stamps[n:] == pytest.approx([t]), f"at {t}: {feed.cmd.stamps[n:]}"
    s = feed.status(7.9)
    assert s.level == ERROR and "gyro" in s.message
    assert float(_values(s)["gyro_outage_s"]) == pytest.approx(7.9 - last_gyro, abs=0.05)
    assert _values(s)["gps_outage_s"] == "0.0"
    for t in _instants(8.0, 9.0):  # the gyro is back: its samples trigger the cycles again
        feed.step(t)
    assert not node._gyro_outage
    s = feed.status(9.0)
    assert s.level == OK and _values(s)["gyro_outage_s"] == "0.0"
    _check_outage_levels(feed.levels, last_gyro, 8.0, 2.0, 3.0)
    stamps = np.array(feed.cmd.stamps)
    assert np.allclose(np.diff(stamps), DT)  # every instant exactly once, in order


def test_gps_outage_warns_then_errors_with_its_age_and_recovers(node) -> None:
    feed = Feed(node)
    for t in _instants(0.0, 3.0):
        feed.step(t)
    assert feed.levels[-1][1] == OK
    last_fix = 2.0
    for t in _instants(3.0, 10.0):
        feed.step(t, gps=False)
    s = feed.status(9.9)
    assert s.level == ERROR and "GPS" in s.message
    assert float(_values(s)["gps_outage_s"]) == pytest.approx(9.9 - last_fix, abs=0.05)
    for t in _instants(10.0, 11.0):
        feed.step(t)
    s = feed.status(11.0)
    assert s.level == OK and _values(s)["gps_outage_s"] == "0.0"
    _check_outage_levels(feed.levels, last_fix, 10.0, 2.0, 3.0)
    values = _values(s)
    for key in ("gps_rejected", "heading_rejected", "gps_frozen", "heading_frozen"):
        assert values[key] == "0", key
    assert 0.0 < float(values["sigma_north_m"]) < 10.0 and 0.0 < float(values["sigma_heading_deg"]) < 10.0


def test_gate_counters_count_a_rejected_fix(node) -> None:
    from dp_core.gating import GateParams

    feed = Feed(node)
    t1 = round(GateParams().settle_time + 5.0)  # past the filter's first minute, fused whatever comes
    for t in _instants(0.0, t1):
        feed.step(t)
    node.subs["gps"].callback(convert.navsatfix_msg(*node.frame.to_geodetic(500.0, 0.0, 0.0), 3.0, 3.0, t1))
    feed.step(t1, gps=False)
    assert _values(node.diagnostics.status())["gps_rejected"] == "1"


def test_frozen_gps_is_rejected_by_default(context) -> None:
    """The node's default (freeze_samples 3, the batch's rule for noisy sensors): the exact
    fixes of this feed repeat, so from the third identical fix on they are rejected."""
    n = _lqg(context, [Parameter("freeze_samples", value=3)])
    try:
        assert n.get_parameter("freeze_samples").value == 3
        feed = Feed(n)
        for t in _instants(0.0, 5.0):
            feed.step(t)
        assert int(_values(n.diagnostics.status())["gps_frozen"]) >= 2
    finally:
        n.destroy_node()


def test_freeze_samples_default_is_the_noisy_rule(context) -> None:
    from test_node_params import _files

    from dp_controller.lqg_controller import LqgControllerNode

    n = LqgControllerNode(context=context, parameter_overrides=_files())
    try:
        assert n.get_parameter("freeze_samples").value == freeze_samples_for(True) == 3
    finally:
        n.destroy_node()


# -- failed azimuth -----------------------------------------------------------------------


def test_failed_azimuth_detected_from_the_thruster_state(node) -> None:
    feed = Feed(node)
    node.subs["setpoint"].callback(convert.pose_msg([30.0, 0.0, 0.0], 0.0))  # the units must push
    detect = MonitorParams().detect_time
    mismatch = None
    detected = None
    for t in _instants(0.0, 20.0):
        f, a = node.cycle.allocator.predicted_state
        if t >= 5.0:  # the aft unit delivers nothing from 5 s on
            if mismatch is None and f[0] > MonitorParams().fraction_tolerance:
                mismatch = t
            f = np.array([0.0, f[1]])
        feed.state(t, f, a)
        feed.gyro(t)
        if abs(t - round(t)) < 1e-6:
            feed.gps(t)
        s = feed.status(t)
        if s.level == ERROR and detected is None:
            detected = t
    assert mismatch is not None and detected is not None
    assert detected - mismatch <= detect + DT + 1e-6, (mismatch, detected)
    s = feed.status(20.0)
    assert s.level == ERROR and "azimuth_aft failed" in s.message
    assert s.message == node.cycle.failure_message
    assert _values(s)["failed_thruster"] == "azimuth_aft"
    node._on_timer()  # the watch and further cycles keep the ERROR (no ok("holding") over it)
    feed.step(20.0)
    assert feed.status(20.0).level == ERROR


def test_healthy_thrusters_raise_nothing(node) -> None:
    feed = Feed(node)
    node.subs["setpoint"].callback(convert.pose_msg([30.0, 0.0, 0.0], 0.0))
    for t in _instants(0.0, 15.0):
        feed.step(t)
    s = feed.status(15.0)
    assert s.level == OK and _values(s)["failed_thruster"] == "none"
    assert max(float(m.effort[0]) for m in feed.cmd.msgs) > 0.1 * node.max_thrust[0]  # it pushed


def test_a_start_up_burst_is_not_a_failed_azimuth(node) -> None:
    """The graph's start: the plant does not wait for a first command, so the controller's
    first cycles may come in a burst while the units, still at rest, are already ahead in
    sim time; their commands reach the plant late. Not a failure: the prediction is
    re-anchored to the units' state until the loop is in lock-step again."""
    feed = Feed(node)
    node.subs["setpoint"].callback(convert.pose_msg([30.0, 0.0, 0.0], 0.0))
    for t in _instants(0.0, 3.0):  # computed while the plant is already at 3 s, units at rest
        feed.state(3.0, [0.0, 0.0], [0.0, 0.0])
        if abs(t - round(t)) < 1e-6:
            feed.gps(t)
        feed.gyro(t)
    assert node.resyncs > 0 and feed.cmd.msgs
    assert max(float(m.effort[0]) for m in feed.cmd.msgs) > 0.05 * node.max_thrust[0]  # it pushed
    for t in _instants(3.0, 10.0):  # lock-step: the units follow from where they are
        feed.step(t)
    s = feed.status(10.0)
    assert s.level == OK and _values(s)["failed_thruster"] == "none"


# -- takeover -----------------------------------------------------------------------------

PUSHING = (np.array([0.4, 0.3]), np.array([0.5, -2.0]))


def _force(node, fraction, angle) -> np.ndarray:
    return AzimuthThrusters(node.cycle.allocator.params).force(fraction, angle)


def _start_on(node, state) -> Feed:
    feed = Feed(node)
    feed.state(0.0, *state)
    feed.gps(0.0)
    feed.gyro(0.0)
    return feed


def test_restart_on_pushing_thrusters_takes_over_bumplessly(node) -> None:
    feed = _start_on(node, PUSHING)
    assert node.takeover is True and _values(node.diagnostics.status())["takeover"] == "yes"
    assert feed.tau.msgs, "no first command"
    tau = convert.parse_wrench(feed.tau.msgs[0])
    np.testing.assert_allclose(tau, _force(node, *PUSHING), rtol=1e-6, atol=1.0)
    cmd = feed.cmd.msgs[0]  # the allocation continues from the units' state
    assert np.max(np.abs(np.asarray(cmd.effort) / node.max_thrust - PUSHING[0])) < 0.2
    for t in _instants(0.1, 5.0):  # and the monitor sees healthy units
        feed.step(t)
    assert feed.status(5.0).level == OK


def test_takeover_can_be_switched_off_and_a_fresh_start_does_not_take_over(context) -> None:
    cold = _lqg(context, [Parameter("takeover", value=False)])
    try:
        feed = _start_on(cold, PUSHING)
        assert cold.takeover is False
        tau = convert.parse_wrench(feed.tau.msgs[0])
        assert np.linalg.norm(tau[:2]) < 0.1 * np.linalg.norm(_force(cold, *PUSHING)[:2])
    finally:
        cold.destroy_node()
    fresh = _lqg(context)
    try:
        _start_on(fresh, (np.zeros(2), np.zeros(2)))
        assert fresh.takeover is False
        assert _values(fresh.diagnostics.status())["takeover"] == "no"
    finally:
        fresh.destroy_node()
