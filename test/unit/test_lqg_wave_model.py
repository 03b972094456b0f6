"""Wave-frequency (WF) states of the Kalman estimator (dp_core.estimator_params.WaveModelParams)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from controller_files import controller_text
from scipy.integrate import quad
from scipy.linalg import solve_continuous_lyapunov

from dp_core.config import ConfigError
from dp_core.estimator import KalmanEstimator
from dp_core.estimator_params import EstimatorParams, WaveModelParams
from dp_core.lqg import load_lqg

REPO = Path(__file__).resolve().parents[2]
LQG_YAML = REPO / "config" / "controller" / "lqg.yaml"
M = np.array([[7.2085e6, 0.0, 0.0], [0.0, 9.1791e6, -4.0591e7], [0.0, -4.0591e7, 4.0672e9]])
D = np.diag([1.2984e5, 8.2665e4, 1.8314e8])
WM = WaveModelParams(peak_frequency=0.63, damping=0.1, motion_std=np.array([0.4, 0.7, math.radians(1.0)]))


def test_transfer_function_is_the_linear_wave_model() -> None:
    # K_w s / (s^2 + 2 zeta w0 s + w0^2): zero at DC, peak K_w / (2 zeta w0) at w0, -90 deg above.
    w0, z, kw = WM.peak_frequency, WM.damping, WM.gain
    h = WM.transfer(np.array([0.0, w0, 100.0 * w0]))
    assert h.shape == (3, 3)
    np.testing.assert_allclose(h[:, 0], 0.0, atol=1e-15)
    np.testing.assert_allclose(h[:, 1], kw / (2.0 * z * w0), rtol=1e-12)
    np.testing.assert_allclose(np.angle(h[:, 2]), -math.pi / 2, atol=0.02)
    # the state space gives the same response
    A, B, C = WM.matrices()
    s = 1j * 0.8
    hs = C @ np.linalg.solve(s * np.eye(6) - A, B)
    np.testing.assert_allclose(np.diag(hs), WM.transfer(0.8), rtol=1e-12)


def test_stationary_std_equals_motion_std() -> None:
    # unit-intensity white noise: var = (1/pi) int_0^inf |H|^2 dw = K_w^2 / (4 zeta w0)
    for i in range(3):
        var = quad(lambda w, i=i: abs(WM.transfer(w)[i]) ** 2, 0.0, np.inf, limit=400)[0] / math.pi
        assert math.sqrt(var) == pytest.approx(WM.motion_std[i], rel=1e-6)
    A, B, C = WM.matrices()
    P = solve_continuous_lyapunov(A, -B @ B.T)
    np.testing.assert_allclose(np.sqrt(np.diag(C @ P @ C.T)), WM.motion_std, rtol=1e-9)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"peak_frequency": 0.0}, "peak_frequency"),
        ({"damping": 0.0}, "damping"),
        ({"damping": 1.5}, "damping"),
        ({"motion_std": np.array([1.0, -1.0, 1.0])}, "motion_std"),
        ({"motion_std": np.ones(2)}, "motion_std"),
    ],
)
def test_bad_wave_model_rejected(kw: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        dataclasses.replace(WM, **kw)


def test_shipped_yaml_has_wave_model_and_bad_values_fail_at_load(tmp_path: Path) -> None:
    p = load_lqg(LQG_YAML)
    assert isinstance(p.estimator.wave_model, WaveModelParams)
    text = controller_text("lqg.yaml")
    bad = text.replace("value: 0.63\n      unit: rad/s", "value: 0.63\n      unit: m")
    assert bad != text
    f = tmp_path / "lqg.yaml"
    f.write_text(bad)
    with pytest.raises(ConfigError, match="peak_frequency"):
        load_lqg(f)


def _estimator(wave: WaveModelParams | None) -> KalmanEstimator:
    ep = EstimatorParams(
        process_noise=np.array([2e5, 2e5, 1e6]),
        bias_change=np.array([3e4, 3e4, 1e6]),
        bias_time=600.0,
        sigma=np.array([3.0, 3.0, math.radians(2.0)]),
        wave_model=wave,
    )
    return KalmanEstimator(M, D, ep, 0.1)


def test_wave_states_dimension_and_redesign_guard() -> None:
    assert _estimator(None).n_states == 9
    est = _estimator(WM)
    assert est.n_states == 15
    assert est.covariance.shape == (15, 15)
    assert est.L_steady.shape == (15, 3)
    with pytest.raises(ValueError, match="wave model"):
        est.redesign(dataclasses.replace(est.params, wave_model=None))


def test_wave_filtering_removes_first_order_motion_from_the_estimate() -> None:
    # Vessel at rest plus a 0.5 m sway / 1 deg yaw oscillation at the wave peak frequency,
    # measured without noise: with WF states the low-frequency estimate moves much less.
    w0 = WM.peak_frequency
    spread = {}
    for wave in (None, WM):
        est = _estimator(wave)
        lf = []
        for k in range(6000):
            t = 0.1 * k
            if k:
                est.predict(np.zeros(3))
            xy = (0.0, 0.5 * math.sin(w0 * t)) if k % 10 == 0 else None
            est.correct(xy, math.radians(1.0) * math.sin(w0 * t))
            if t > 300.0:
                eta, _ = est.estimate
                lf.append(eta)
        spread[wave is not None] = np.std(np.array(lf), axis=0)
    assert spread[True][1] < 0.5 * spread[False][1]
    assert spread[True][2] < 0.5 * spread[False][2]
