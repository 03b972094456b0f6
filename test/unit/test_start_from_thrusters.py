"""ControlCycle.start_from_thrusters: a restarted controller starts from the units' actual state."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dp_core.sensors import GpsReading, GyroReading
from dp_core.simulate import Scenario, build
from dp_core.thrusters import AzimuthThrusters

EXP6 = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp6_full_environment_noise.yaml"
FIX, HEAD = GpsReading(0.0, 0.0, np.nan, np.nan, 3.0), GyroReading(0.0, 0.035)


def _parts() -> dict:
    return build(Scenario.load(EXP6))


def test_takes_over_the_force_of_the_state_and_sets_the_allocation_state():
    parts = _parts()
    cycle = parts["cycle"]
    fraction, angle = np.array([0.4, 0.3]), np.array([0.5, -2.0])
    cycle.start_from_thrusters(fraction, angle)
    f, a = cycle.allocator.predicted_state
    np.testing.assert_array_equal(f, fraction)
    np.testing.assert_array_equal(a, angle)
    tau = AzimuthThrusters(cycle.allocator.params).force(fraction, angle)
    out = cycle.run(FIX, HEAD)
    assert out is not None  # started on the first fix
    np.testing.assert_allclose(out.tau_demand, tau, rtol=1e-6)


def test_given_force_wins_and_cold_start_keeps_averaging():
    cycle = _parts()["cycle"]
    tau = np.array([1e5, 2e4, -3e5])
    cycle.start_from_thrusters([0.2, 0.2], [0.0, 0.0], tau)
    np.testing.assert_allclose(cycle.run(FIX, HEAD).tau_demand, tau, rtol=1e-6)
    cold = _parts()["cycle"]
    cold.start_from_thrusters([0.2, 0.2], [1.0, 1.0], take_over=False)
    np.testing.assert_array_equal(cold.allocator.predicted_state[1], [1.0, 1.0])
    assert cold.run(FIX, HEAD) is None  # no takeover: the estimate still averages its fixes


def test_refused_once_started_or_with_a_bad_state():
    cycle = _parts()["cycle"]
    with pytest.raises(ValueError):
        cycle.start_from_thrusters([np.nan, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError):
        cycle.start_from_thrusters([0.1], [0.0, 0.0])
    cycle.start_from_thrusters([0.1, 0.1], [0.0, 0.0])
    cycle.run(FIX, HEAD)
    with pytest.raises(ValueError, match="already started"):
        cycle.start_from_thrusters([0.1, 0.1], [0.0, 0.0])
