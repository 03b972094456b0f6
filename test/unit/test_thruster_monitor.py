"""Failed-azimuth detection (dp_core.thruster_monitor) and the single-unit allocation."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dp_core.allocation import Allocator
from dp_core.thruster_monitor import MonitorParams, SingleUnitParams, SingleUnitStrategy, ThrusterMonitor
from dp_core.thrusters import AzimuthThrusters, load_thrusters

TP = load_thrusters(Path(__file__).resolve().parents[2] / "config" / "thrusters" / "azimuths.yaml")


@pytest.mark.parametrize("mode", ["zero_thrust", "stuck_angle"])
def test_failure_detected_within_detect_time_and_healthy_units_never(mode):
    alloc, th, mon = Allocator(TP), AzimuthThrusters(TP), ThrusterMonitor(MonitorParams(detect_time=2.0))
    dt, t_fail, detected = 0.1, 30.0, None
    for k in range(600):
        t = k * dt
        if abs(t - t_fail) < 1e-9:
            th.set_failure(1, mode)
        new = mon.update(dt, alloc.predicted_state, (th.fraction, th.angle))
        if new:
            assert new == [1] and detected is None
            detected = t
        # a demand that keeps both units pushing and turning
        tau = [2e5 * math.cos(0.05 * t), 3e5 * math.sin(0.3 * t), 4e6 * math.sin(0.2 * t)]
        a = alloc.allocate(tau, period=dt)
        th.step(a.fraction, a.angle, dt)
    assert detected is not None and t_fail < detected <= t_fail + 2.0 + 5.0
    assert mon.failed == [False, True]


def test_single_unit_allocation_gives_the_horizontal_force_to_the_remaining_unit():
    alloc = Allocator(TP)
    alloc.set_failed(0)
    a = alloc.allocate([1e5, 2e5, 0.0])
    assert a.fraction[0] == 0.0
    np.testing.assert_allclose(a.tau[:2], [1e5, 2e5], rtol=1e-9)
    assert a.tau[2] == pytest.approx(TP.l_x[1] * 2e5)  # the lever arm's moment
    # a demanded N is added to the side force's own moment
    b = alloc.allocate([1e5, 2e5, 3e6])
    assert b.tau[2] == pytest.approx(TP.l_x[1] * 2e5 + 3e6)
    assert b.tau[1] == pytest.approx(2e5 + 3e6 / TP.l_x[1])
    big = alloc.allocate([5e6, 0.0, 0.0])
    assert big.saturated and big.fraction[1] == pytest.approx(1.0)
    with pytest.raises(ValueError):
        alloc.set_failed(2)


def test_single_unit_position_keeps_its_priority_and_the_yaw_moment_gets_what_is_left():
    alloc = Allocator(TP)
    alloc.set_failed(1)  # the aft unit is left
    k, lx = float(TP.max_thrust[0]), float(TP.l_x[0])
    full = alloc.allocate([5e6, 0.0, 0.5 * k * lx])  # (X, Y) alone beyond the circle
    assert full.saturated and full.fraction[0] == pytest.approx(1.0)
    assert full.tau[0] == pytest.approx(k) and abs(full.tau[2]) < 1e-6 * k * abs(lx)  # no room left
    part = alloc.allocate([0.6 * k, 0.0, 0.5 * k * lx])  # room 0.8 k of side force: all of it
    assert not part.saturated
    assert part.tau[0] == pytest.approx(0.6 * k) and part.tau[2] == pytest.approx(0.5 * k * lx)
    cut = alloc.allocate([0.6 * k, 0.0, 1.0 * k * lx])  # more than the room: clipped to it
    assert cut.fraction[0] == pytest.approx(1.0)
    assert cut.tau[0] == pytest.approx(0.6 * k) and cut.tau[2] == pytest.approx(0.8 * k * lx)


def test_single_unit_strategy_turns_towards_the_passive_weathervane_heading_at_a_bounded_rate():
    p = SingleUnitParams(yaw_damping=2e8, heading_gain=0.05, max_turn_rate=0.035, weather_time=60.0)
    st = SingleUnitStrategy(p)
    assert st.target(0) is None
    assert st.yaw_moment(0.3, 0.0, 0) == 0.0  # no wind reading yet: no target
    assert st.yaw_moment(0.0, 0.02, 0) == pytest.approx(-2e8 * 0.02)  # damping opposes the rate
    # heading 0, apparent wind from 45 deg on the starboard bow: the wind comes from 045
    for _ in range(10):
        st.update(0.1, 0.0, math.radians(-45.0))
    assert math.degrees(st.weather_from) == pytest.approx(45.0)
    # forward unit left: bow to the weather (045); aft unit left: stern to it (225 = -135)
    assert math.degrees(st.target(1)) == pytest.approx(45.0)
    assert math.degrees(st.target(0)) == pytest.approx(-135.0)
    # 45 deg to go: rate reference 0.05 * 0.785 = 0.039 rad/s, bounded to 0.035
    assert st.yaw_moment(0.0, 0.0, 1) == pytest.approx(2e8 * 0.035)
    assert st.yaw_moment(0.0, 0.035, 1) == pytest.approx(0.0)  # turning at the bound: no moment
    assert st.yaw_moment(0.0, 0.0, 0) == pytest.approx(-2e8 * 0.035)  # aft unit: to port
    near = math.radians(45.0) - 0.1  # inside the bound: proportional
    assert st.yaw_moment(near, 0.0, 1) == pytest.approx(2e8 * 0.05 * 0.1)
    for bad in ({"yaw_damping": -1.0}, {"heading_gain": -0.1}, {"max_turn_rate": 0.0}, {"weather_time": 0.0}):
        with pytest.raises(ValueError):
            SingleUnitParams(**bad)
