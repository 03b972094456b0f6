"""Bumpless takeover (ObserverController.take_over): a restarted controller continues the thrust."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dp_core.lqg import LQGController
from dp_core.sensors import GpsReading, GyroReading
from dp_core.simulate import Scenario, build

EXP6 = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp6_full_environment_noise.yaml"


def _controller() -> LQGController:
    sc = Scenario.load(EXP6)
    parts = build(sc)
    return parts["controller"]


def test_first_command_after_takeover_is_the_thrust_it_took_over():
    tau = np.array([3e5, -2e5, 4e6])
    cold, warm = _controller(), _controller()
    warm.take_over(tau)
    fix, head = GpsReading(0.0, 0.0, np.nan, np.nan, 3.0), GyroReading(0.0, 0.035)
    out_cold = cold.step(fix, head, np.zeros(3))
    out_warm = warm.step(fix, head, np.zeros(3))
    assert not cold.initialised  # cold: averages its first fixes, no command meanwhile
    assert warm.initialised  # takeover: starts on the first fix
    assert np.allclose(out_cold, 0.0)
    np.testing.assert_allclose(out_warm, tau, rtol=1e-6)
    np.testing.assert_allclose(warm.estimator.bias, -tau, rtol=1e-6)  # environment balances thrust


def test_takeover_in_the_batch_loop_holds_the_vessel():
    from dp_core.simulate import simulate

    sc = Scenario.load(EXP6)
    r = simulate(sc, duration=620.0, restart_at=500.0, takeover=True)
    e = r.error_ned
    after = r.t >= 500.0
    assert np.hypot(e[after, 0], e[after, 1]).max() < 10.0
