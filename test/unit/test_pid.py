"""Tests of dp_core.pid: Fossen's nonlinear MIMO PID with reference filter."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from controller_files import controller_text
from scipy.linalg import expm

from dp_core.config import ConfigError
from dp_core.estimator import KalmanEstimator, linear_model
from dp_core.pid import (
    PIDController,
    PIDParams,
    load_pid,
    natural_frequency,
    pid_gains,
    reference_filter,
)

REPO = Path(__file__).resolve().parents[2]
PID_YAML = REPO / "config" / "controller" / "pid.yaml"

M = np.array([[7.2085e6, 0.0, 0.0], [0.0, 9.1791e6, -4.0591e7], [0.0, -4.0591e7, 4.0672e9]])
D = np.diag([1.2984e5, 8.2665e4, 1.8314e8])
DEG = math.pi / 180.0


def rotation(psi: float) -> np.ndarray:
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def shipped() -> PIDParams:
    """The shipped tuning without the wind feed-forward (tested in test_feedforward.py)."""
    return dataclasses.replace(load_pid(PID_YAML), wind_feedforward=None)


def test_shipped_pid_has_the_lqg_wind_feedforward():
    from dp_core.lqg import load_lqg

    ff = load_pid(PID_YAML).wind_feedforward
    assert ff is not None and ff == load_lqg(PID_YAML.with_name("lqg.yaml")).wind_feedforward


def test_shipped_pid_runs_the_lqg_estimator_and_command_filter():
    """The comparison is one of control laws: same estimator, same command low-pass."""
    from dp_core.lqg import load_lqg

    pid, lqg = load_pid(PID_YAML), load_lqg(PID_YAML.with_name("lqg.yaml"))
    a, b = pid.estimator, lqg.estimator
    for name in ("process_noise", "bias_change", "sigma"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert (a.bias_time, a.rate_sigma, a.initial_fixes) == (b.bias_time, b.rate_sigma, b.initial_fixes)
    assert a.wave_model is not None and b.wave_model is not None
    np.testing.assert_array_equal(a.wave_model.motion_std, b.wave_model.motion_std)
    assert a.wave_model.peak_frequency == b.wave_model.peak_frequency
    np.testing.assert_array_equal(pid.command_filter_time, lqg.command_filter_time)
    assert np.all(pid.command_filter_time > 0.0)


def run_closed_loop(params, eta0, setpoint, seconds, d_body=(0.0, 0.0, 0.0)):
    """Eq. 29 held over each step (ZOH via expm), kinematics rotated by R(psi); GPS 1 Hz, gyro 10 Hz."""
    A, B, _ = linear_model(M, D)
    big = np.zeros((9, 9))
    big[:6, :6], big[:6, 6:] = A, B
    E = expm(big * params.dt)
    Ad, Bd = E[:6, :6], E[:6, 6:]
    ctl = PIDController(M, D, params)
    eta, nu = np.array(eta0, dtype=float), np.zeros(3)
    n = round(seconds / params.dt)
    track, taus = np.empty((n, 3)), np.empty((n, 3))
    for k in range(n):
        fix = SimpleNamespace(north=eta[0], east=eta[1]) if k % 10 == 0 else None
        tau = ctl.step(fix, SimpleNamespace(psi=eta[2]), setpoint)
        x = Ad @ np.concatenate([np.zeros(3), nu]) + Bd @ (tau + np.asarray(d_body))
        eta, nu = eta + rotation(eta[2]) @ x[:3], x[3:]
        track[k], taus[k] = eta, tau
    return ctl, track, taus


@pytest.mark.parametrize("zeta", [0.5, 0.7, 0.8, 1.0, 1.2])
def test_natural_frequency_gives_the_bandwidth(zeta):
    """|omega_n^2 / (s^2 + 2 zeta omega_n s + omega_n^2)| = 1/sqrt(2) at s = j omega_b."""
    wb = 0.08
    wn = float(natural_frequency(wb, zeta))
    s = 1j * wb
    assert abs(wn**2 / (s**2 + 2 * zeta * wn * s + wn**2)) == pytest.approx(1 / math.sqrt(2), rel=1e-12)
    with pytest.raises(ValueError):
        natural_frequency(-1.0, zeta)


def test_gains_place_the_poles(shipped):
    """Linear model + PD: each DOF s^2 + 2 zeta wn s + wn^2; + I: s^3 + 2 zeta wn s^2 + wn^2 s + wn^2/T_i."""
    wn, z, ti = shipped.omega_n, shipped.zeta, shipped.integral_time
    Kp, Kd, Ki = pid_gains(M, D, wn, z, ti)
    np.testing.assert_allclose(Kp, M @ np.diag(wn**2))
    np.testing.assert_allclose(Kd, 2 * M @ np.diag(z * wn) - D)
    Minv = np.linalg.inv(M)
    Z3, I3 = np.zeros((3, 3)), np.eye(3)
    pd = np.block([[Z3, I3], [-Minv @ Kp, -Minv @ (D + Kd)]])
    expected = np.polymul(
        np.polymul(*[[1, 2 * z[i] * wn[i], wn[i] ** 2] for i in range(2)]), [1, 2 * z[2] * wn[2], wn[2] ** 2]
    )
    np.testing.assert_allclose(np.poly(pd), expected, rtol=1e-8)
    pid = np.block([[Z3, I3, Z3], [-Minv @ Kp, -Minv @ (D + Kd), -Minv @ Ki], [I3, Z3, Z3]])
    expected = [1.0]
    for i in range(3):
        expected = np.polymul(expected, [1, 2 * z[i] * wn[i], wn[i] ** 2, wn[i] ** 2 / ti[i]])
    np.testing.assert_allclose(np.poly(pid), expected, rtol=1e-7)
    assert np.all(np.linalg.eigvals(pid).real < 0.0)


def test_shipped_tuning_follows_fossens_integral_rule(shipped):
    np.testing.assert_allclose(shipped.omega_n, [0.0919, 0.0919, 0.1722], atol=5e-4)
    np.testing.assert_allclose(1.0 / shipped.integral_time, shipped.omega_n / 10.0, rtol=0.01)
    assert np.all(shipped.ref_omega < shipped.omega_n)


def test_reference_filter_unit_dc_gain_and_no_overshoot():
    Ad, Bd = reference_filter(0.05, 1.0, 0.1)
    x_ss = np.linalg.solve(np.eye(3) - Ad, Bd[:, 0])  # fixed point for r = 1
    np.testing.assert_allclose(x_ss, [1.0, 0.0, 0.0], atol=1e-10)
    x = np.zeros(3)
    out = []
    for _ in range(6000):
        x = Ad @ x + Bd[:, 0]
        out.append(x[0])
    out = np.array(out)
    assert out[-1] == pytest.approx(1.0, abs=1e-6)
    assert out.max() <= 1.0 + 1e-9  # critically damped cascade: no overshoot
    # eq.: third-order with poles -omega (x3 for zeta = 1)
    poles = np.log(np.linalg.eigvals(Ad).astype(complex)) / 0.1
    np.testing.assert_allclose(poles.real, -0.05, atol=2e-4)
    with pytest.raises(ValueError):
        reference_filter(0.0, 1.0, 0.1)


def test_returns_from_offset_to_setpoint(shipped):
    ctl, eta, taus = run_closed_loop(shipped, [10.0, 10.0, 10 * DEG], np.zeros(3), 600.0)
    assert np.all(np.abs(eta[-1, :2]) < 0.05) and abs(eta[-1, 2]) < 0.05 * DEG
    assert np.min(eta[:, :2]) > -1.0 and np.min(eta[:, 2]) > -1 * DEG  # the reference filter: no overshoot
    # the reference starts at the vessel: no force kick at start-up
    assert np.all(np.abs(taus[0]) < 1e-6 * np.abs(taus).max(axis=0))
    eta_d, _, _ = ctl.reference
    np.testing.assert_allclose(eta_d, 0.0, atol=1e-3)


def test_rejects_constant_force_at_heading_90(shipped):
    sp = np.array([0.0, 0.0, math.pi / 2])
    d = np.array([8e4, -6e4, 1.5e6])
    _, eta, taus = run_closed_loop(shipped, sp, sp, 1500.0, d_body=d)
    assert np.all(np.abs(eta[-1, :2]) < 0.05) and abs(eta[-1, 2] - sp[2]) < 0.05 * DEG
    np.testing.assert_allclose(taus[-1] / d, -1.0, atol=2e-3)
    # without integral: a steady offset
    no_i = dataclasses.replace(shipped, integral=False)
    _, eta, _ = run_closed_loop(no_i, sp, sp, 1500.0, d_body=d)
    assert np.hypot(eta[-1, 0], eta[-1, 1]) > 0.5


def test_zero_force_before_fixes_and_anti_windup(shipped):
    ctl = PIDController(M, D, shipped)
    assert not ctl.initialised
    np.testing.assert_array_equal(ctl.step(None, SimpleNamespace(psi=0.0), np.zeros(3)), np.zeros(3))
    runs = {}
    for saturated in (False, True):
        ctl = PIDController(M, D, shipped)
        for k in range(300):
            fix = SimpleNamespace(north=-20.0, east=15.0) if k % 10 == 0 else None
            tau = ctl.step(fix, SimpleNamespace(psi=0.3), np.zeros(3))
            ctl.report_applied(0.1 * tau, saturated)
        runs[saturated] = ctl.integral_state
    assert np.linalg.norm(runs[False][:2]) > 10.0  # m*s; it winds up without anti-windup
    np.testing.assert_allclose(runs[True][:2], 0.0, atol=1e-9)


def test_shares_the_lqg_estimator_and_validates_input(shipped):
    ctl = PIDController(M, D, shipped)
    assert isinstance(ctl.estimator, KalmanEstimator)
    with pytest.raises(ValueError):
        ctl.step(SimpleNamespace(north=math.nan, east=0.0), None, np.zeros(3))
    with pytest.raises(ValueError, match="PIDParams"):
        PIDController(M, D, shipped.estimator)
    with pytest.raises(ValueError, match="wind_feedforward must be WindFeedForwardParams"):
        dataclasses.replace(shipped, wind_feedforward={"gain": 1.0})
    stiffer = dataclasses.replace(shipped, bandwidth=shipped.bandwidth * 2)
    ctl.redesign(stiffer)
    np.testing.assert_allclose(ctl.gains.omega_n, 2 * shipped.omega_n)


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("      value: 0.08\n      unit: rad/s", "      value: 0.08\n      unit: m/s", "pid.bandwidth.surge"),
        ("    sway: {value: 0.8,", "    sway: {value: -0.8,", "pid.zeta.sway"),
        ("reference_filter:", "reference_filtre:", "reference_filtre"),
        ("anti_windup: true", "anti_windup: 3", "anti_windup"),
        ("command_filter:", "command_filtre:", "command_filtre"),
    ],
)
def test_bad_yaml_raises_config_error(tmp_path, old, new, key):
    text = controller_text("pid.yaml")
    assert old in text
    path = tmp_path / "pid.yaml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(ConfigError) as info:
        load_pid(path)
    assert str(path) in str(info.value) and key in str(info.value)
