"""Failed-azimuth detection (dp_core.thruster_monitor) and the single-unit allocation."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dp_core.allocation import Allocator
from dp_core.thruster_monitor import MonitorParams, ThrusterMonitor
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
    a = alloc.allocate([1e5, 2e5, 5e6])
    assert a.fraction[0] == 0.0
    np.testing.assert_allclose(a.tau[:2], [1e5, 2e5], rtol=1e-9)
    assert a.tau[2] == pytest.approx(TP.l_x[1] * 2e5)  # the lever arm's moment, not the demand's
    big = alloc.allocate([5e6, 0.0, 0.0])
    assert big.saturated and big.fraction[1] == pytest.approx(1.0)
    with pytest.raises(ValueError):
        alloc.set_failed(2)
