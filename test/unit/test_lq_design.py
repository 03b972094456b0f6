"""dp_core.lq_design: analytic answers, and bit-for-bit python-control / scipy.signal."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import control
import numpy as np
import pytest
from scipy.signal import cont2discrete

from dp_core.estimator import linear_model
from dp_core.lq_design import dlqe, dlqr, lqe, lqr, zoh
from dp_core.vessel_params import load_vessel

REPO = Path(__file__).resolve().parents[2]


def test_scalar_lqr_and_zoh_analytic():
    a, b, q, r = -0.3, 2.0, 5.0, 0.7
    K, X, E = lqr([[a]], [[b]], [[q]], [[r]])
    x = r * (a + math.sqrt(a * a + q * b * b / r)) / b**2  # root of 2aX - X^2 b^2/r + q = 0
    assert X[0, 0] == pytest.approx(x, rel=1e-12)
    assert K[0, 0] == pytest.approx(b * x / r, rel=1e-12)
    assert E[0] == pytest.approx(a - b * K[0, 0], rel=1e-12)
    dt = 0.1
    Ad, Bd = zoh([[a]], [[b]], dt)
    assert Ad[0, 0] == pytest.approx(math.exp(a * dt), rel=1e-14)
    assert Bd[0, 0] == pytest.approx((math.exp(a * dt) - 1.0) / a * b, rel=1e-12)


def test_scalar_dlqr_and_dlqe_satisfy_their_riccati_equations():
    a, b, q, r = 1.05, 0.4, 2.0, 0.5
    K, X, E = dlqr([[a]], [[b]], [[q]], [[r]])
    x = X[0, 0]
    assert a * a * x - (a * x * b) ** 2 / (r + b * b * x) + q == pytest.approx(x, rel=1e-12)
    assert K[0, 0] == pytest.approx(b * x * a / (r + b * b * x), rel=1e-12)
    assert abs(E[0]) < 1.0
    c, w, v = 1.0, 0.3, 0.2
    L, P, _ = dlqe([[a]], [[1.0]], [[c]], [[w]], [[v]])
    p = P[0, 0]
    assert a * a * p - (a * p * c) ** 2 / (v + c * c * p) + w == pytest.approx(p, rel=1e-12)
    assert L[0, 0] == pytest.approx(a * p * c / (c * c * p + v), rel=1e-12)


def _supply_model():
    vp = load_vessel(REPO / "config" / "vessel" / "supply.yaml")
    return linear_model(vp.M_RB + vp.M_A, vp.D)


def test_same_bits_as_python_control_and_scipy_signal():
    """The designs of the project's vessel, as python-control 0.10 and scipy.signal give them."""
    A, B, C = _supply_model()
    dt = 0.1
    ref_Ad, ref_Bd, *_ = cont2discrete((A, B, C, np.zeros((3, 3))), dt, method="zoh")
    Ad, Bd = zoh(A, B, dt)
    np.testing.assert_array_equal(Ad, ref_Ad)
    np.testing.assert_array_equal(Bd, ref_Bd)
    Q, R = (
        np.diag([1 / 2.5**2, 1 / 2.5**2, 1 / 0.026**2, 4, 4, 1 / 0.0087**2]),
        np.diag([2.5e-11, 2.5e-11, 2e-14]),
    )
    for ours, ref in (
        (dlqr(Ad, Bd, Q, R), control.dlqr(Ad, Bd, Q, R)),
        (lqr(A, B, Q, R), control.lqr(A, B, Q, R)),
    ):
        for x, y in zip(ours, ref, strict=True):
            np.testing.assert_array_equal(x, y)
    G = np.hstack([Bd, np.eye(6)[:, :3]])
    Qn, Rn = np.diag([1e10, 1e10, 1e14, 1e-4, 1e-4, 1e-8]), np.diag([9.0, 9.0, 1.2e-3])
    for ours, ref in (
        (dlqe(Ad, G, C, Qn, Rn), control.dlqe(Ad, G, C, Qn, Rn)),
        (lqe(A, G, C, Qn, Rn), control.lqe(A, G, C, Qn, Rn)),
    ):
        for x, y in zip(ours, ref, strict=True):
            np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: lqr(np.eye(2), np.ones((3, 1)), np.eye(2), np.eye(1)), r"B must have shape \(2, m\)"),
        (lambda: dlqr(np.eye(2), np.ones((2, 1)), np.eye(3), np.eye(1)), r"Q must have shape \(2, 2\)"),
        (lambda: dlqr(np.eye(2), np.ones((2, 1)), [[1, 2], [0, 1]], np.eye(1)), "Q must be symmetric"),
        (
            lambda: dlqe(np.eye(2), np.eye(2), np.ones((1, 3)), np.eye(2), np.eye(1)),
            r"C must have shape \(n, 2\)",
        ),
        (lambda: zoh(np.eye(2), np.ones((2, 1)), 0.0), "dt must be finite and > 0"),
        (lambda: zoh([[np.nan]], [[1.0]], 0.1), "A must be finite"),
    ],
)
def test_bad_shapes_and_values_are_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_a_run_imports_neither_python_control_nor_scipy_signal():
    """Building and stepping a run needs neither (about 2 s of imports per process)."""
    scenario = REPO / "config" / "scenarios" / "exp6_full_environment_noise.yaml"
    code = (
        "import sys\n"
        "from dp_core.simulate import Scenario, simulate\n"
        f"simulate(Scenario.load({str(scenario)!r}), duration=1.0)\n"
        "print(sorted(m for m in ('control', 'scipy.signal') if m in sys.modules))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(REPO / "src" / "dp_core")}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300, env=env
    )
    assert out.stdout.strip() == "[]"
