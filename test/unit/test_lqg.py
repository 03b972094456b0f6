"""Tests of dp_core.lqg: linear model, thesis Table 1, discrete LQG with integral action."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import control
import numpy as np
import pytest
from controller_files import controller_text
from scipy.linalg import expm

from dp_core.config import ConfigError
from dp_core.estimator import KalmanEstimator, linear_model
from dp_core.estimator_params import EstimatorParams
from dp_core.lqg import LQGController, LQGParams, bryson, load_lqg, table1_eigenvalues
from dp_core.observer import conditional_integration
from dp_core.vessel import Vessel
from dp_core.vessel_params import load_vessel

REPO = Path(__file__).resolve().parents[2]
LQG_YAML = REPO / "config" / "controller" / "lqg.yaml"
VESSEL_YAML = REPO / "config" / "vessel" / "supply.yaml"

# MSS supply vessel, origin at Lpp/2, SI (brief numbers; close to config/vessel/supply.yaml)
M = np.array([[7.2085e6, 0.0, 0.0], [0.0, 9.1791e6, -4.0591e7], [0.0, -4.0591e7, 4.0672e9]])
D = np.diag([1.2984e5, 8.2665e4, 1.8314e8])
DEG = math.pi / 180.0


def gps(n: float, e: float) -> SimpleNamespace:
    return SimpleNamespace(north=n, east=e)


def gyro(psi: float) -> SimpleNamespace:
    return SimpleNamespace(psi=psi)


def rotation(psi: float) -> np.ndarray:
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def one_fix(p: LQGParams) -> LQGParams:
    """``p`` with the estimate starting at the first fix (the shipped file averages 10)."""
    return dataclasses.replace(p, estimator=dataclasses.replace(p.estimator, initial_fixes=1))


def load_feedback() -> LQGParams:
    """The shipped settings without the wind feed-forward (tested in test_feedforward.py),
    without the set-point reference filter (tested below): the regulator acts on the set
    point, and with the estimate starting at the first fix (averaging tested below)."""
    p = load_lqg(LQG_YAML)
    return one_fix(dataclasses.replace(p, wind_feedforward=None, reference_omega=None, reference_zeta=None))


@pytest.fixture(scope="module")
def shipped() -> LQGParams:
    return load_feedback()


class LinearPlant:
    """Eq. 29 held exactly over each step (ZOH via expm), kinematics rotated by R(psi)."""

    def __init__(self, eta0, dt: float) -> None:
        A, B, _ = linear_model(M, D)
        # augmented-matrix exponential: [[A, B], [0, 0]] -> [[Ad, Bd], [0, I]]
        big = np.zeros((9, 9))
        big[:6, :6], big[:6, 6:] = A, B
        E = expm(big * dt)
        self.Ad, self.Bd = E[:6, :6], E[:6, 6:]
        self.eta = np.array(eta0, dtype=float)
        self.nu = np.zeros(3)

    def step(self, tau, d_body=(0.0, 0.0, 0.0)) -> None:
        x = np.concatenate([np.zeros(3), self.nu])  # displacement in the body-aligned frame
        x = self.Ad @ x + self.Bd @ (np.asarray(tau) + np.asarray(d_body))
        self.eta = self.eta + rotation(self.eta[2]) @ x[:3]
        self.nu = x[3:]


def assert_close_columns(actual, desired, rtol):
    """Elementwise |a - d| <= rtol (|d| + max |column of d|): zero columns must be exact."""
    scale = np.abs(desired) + np.abs(desired).max(axis=0)
    bad = np.abs(actual - desired) > rtol * scale
    assert not np.any(bad), f"mismatch at {np.argwhere(bad).tolist()}:\n{actual}\n{desired}"


def run_closed_loop(params, eta0, setpoint, seconds, d_body=(0.0, 0.0, 0.0), gps_every=10):
    """Linear plant + controller, noise-free GPS at 1 Hz and gyro at 10 Hz."""
    ctl = LQGController(M, D, params)
    plant = LinearPlant(eta0, params.dt)
    n = round(seconds / params.dt)
    eta = np.empty((n, 3))
    taus = np.empty((n, 3))
    for k in range(n):
        fix = gps(*plant.eta[:2]) if k % gps_every == 0 else None
        tau = ctl.step(fix, gyro(plant.eta[2]), setpoint)
        plant.step(tau, d_body)
        eta[k], taus[k] = plant.eta, tau
    return ctl, eta, taus


# ---------------------------------------------------------------------------
# linear model (eq. 28-29)
# ---------------------------------------------------------------------------
def test_linear_model_is_jacobian_of_nonlinear_vessel_at_rest():
    """A, B = finite-difference Jacobian of Vessel.nu_dot and R(psi) nu at nu = 0, psi = 0."""
    vessel = Vessel(load_vessel(VESSEL_YAML))
    A, B, C = linear_model(vessel.M, vessel.D)

    def f(x, tau):
        eta, nu = x[:3], x[3:]
        return np.concatenate([rotation(eta[2]) @ nu, vessel.nu_dot(eta, nu, tau)])

    x0, tau0 = np.zeros(6), np.zeros(3)
    hx = np.array([1e-3, 1e-3, 1e-5, 1e-7, 1e-7, 1e-9])  # m, m, rad, m/s, m/s, rad/s
    J = np.column_stack(
        [(f(x0 + h * e, tau0) - f(x0 - h * e, tau0)) / (2 * h) for h, e in zip(hx, np.eye(6))]
    )
    Ju = np.column_stack([(f(x0, 1e3 * e) - f(x0, -1e3 * e)) / 2e3 for e in np.eye(3)])
    # elementwise, relative to the largest entry of each column (all-zero columns must be 0)
    assert_close_columns(J, A, rtol=1e-6)
    assert_close_columns(Ju, B, rtol=1e-6)
    np.testing.assert_array_equal(C, np.hstack([np.eye(3), np.zeros((3, 3))]))


def test_linear_model_blocks_and_shape_checks():
    A, B, _ = linear_model(M, D)
    np.testing.assert_allclose(A[3:, 3:], -np.linalg.solve(M, D))
    np.testing.assert_allclose(B[3:] @ M, np.eye(3), atol=1e-12)
    np.testing.assert_array_equal(A[:3, 3:], np.eye(3))
    with pytest.raises(ValueError, match="M must have shape"):
        linear_model(np.eye(2), D)
    with pytest.raises(ValueError, match="D must have shape"):
        linear_model(M, np.eye(4))
    with pytest.raises(ValueError, match="symmetric"):
        linear_model(M + np.triu(np.ones((3, 3)), 1), D)
    with pytest.raises(ValueError, match="positive definite"):
        linear_model(-M, D)
    with pytest.raises(ValueError, match="finite"):
        linear_model(np.full((3, 3), np.nan), D)


def test_controllable_and_observable():
    A, B, C = linear_model(M, D)
    assert np.linalg.matrix_rank(control.ctrb(A, B)) == 6
    assert np.linalg.matrix_rank(control.obsv(A, C)) == 6


def test_table1_untuned_closed_loops_keep_plant_eigenvalues():
    """Thesis Table 1: with Q = R = Qn = Rn = I, eig(A-BK) = eig(A-LC) = eig(A)."""
    eig = table1_eigenvalues(M, D)
    # the plant: three free integrators and three damping poles -D_i/M_i-ish, all real
    assert np.sum(np.abs(eig["plant"]) < 1e-12) == 3
    np.testing.assert_allclose(
        np.sort(eig["plant"].real)[:3], np.sort(np.linalg.eigvals(-np.linalg.solve(M, D)).real)
    )
    for key in ("regulator", "estimator"):
        assert eig[key].shape == (6,)
        np.testing.assert_allclose(eig[key], eig["plant"], atol=1e-3)
        assert np.all(eig[key].real < 0.0)  # stable: the integrators move (slightly) left


# ---------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------
def test_shipped_yaml_follows_brysons_rule(shipped):
    """The loader turns the file's Bryson limits into weights (whatever the tuning is)."""
    import yaml

    reg = yaml.safe_load(LQG_YAML.read_text())["regulator"]
    units = {"m": 1.0, "deg": DEG, "kN": 1e3, "kN*m": 1e3, "s": 1.0}

    def limits(key):
        return np.array([reg[key][d]["value"] * units[reg[key][d]["unit"]] for d in ("surge", "sway", "yaw")])

    err, force, t_int = limits("max_error"), limits("max_force"), limits("integral_time")
    np.testing.assert_allclose(shipped.Q[:3], 1.0 / err**2)
    np.testing.assert_allclose(shipped.R, 1.0 / force**2)
    np.testing.assert_allclose(shipped.Qi, 1.0 / (err * t_int) ** 2)
    np.testing.assert_allclose(bryson([2.0, 0.5]), [0.25, 4.0])


def _write_variant(tmp_path, old: str, new: str) -> Path:
    text = controller_text("lqg.yaml")
    assert old in text, old
    path = tmp_path / "lqg.yaml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("value: 2.5\n      unit: m\n", "value: -2.5\n      unit: m\n", "regulator.max_error.surge"),
        ("initial_fixes: 10", "initial_fixes: 0", "estimator.initial_fixes"),
        ("initial_fixes: 10", "initial_fixes: 2.5", "estimator.initial_fixes"),
        ("value: 0.1\n  unit: s", "value: 0.0\n  unit: s", "dt"),
        ("integral: true", "integral: yes please", "integral"),
        (
            "    yaw:\n      value: 7000.0\n      unit: kN*m",
            "    yaw:\n      value: 7000.0\n      unit: kN",
            "yaw",
        ),
        ("  bias_time:", "  bias_tme:", "estimator.bias_tme"),
        ("    heading: {value: 2.0, unit: deg", "    heading: {value: .nan, unit: deg", "heading"),
        ("    outage_after:\n      value: 15.0", "    outage_after:\n      value: -15.0", "outage_after"),
        (
            "    balance_time:\n      value: 180.0\n      unit: s",
            "    balance_time:\n      value: 180.0\n      unit: m",
            "balance_time",
        ),
        ("    outage_after:", "    outage_afterr:", "dead_reckoning.outage_afterr"),
        ("anti_windup: true", "anti_windupp: true", "anti_windupp"),
        ("wind_feedforward:", "wind_feed_forward:", "wind_feed_forward"),
    ],
)
def test_bad_yaml_raises_config_error_naming_file_and_key(tmp_path, old, new, key):
    path = _write_variant(tmp_path, old, new)
    with pytest.raises(ConfigError) as info:
        load_lqg(path)
    msg = str(info.value)
    assert str(path) in msg and key in msg and "\n" not in msg


def test_params_validation():
    good = load_lqg(LQG_YAML)
    with pytest.raises(ValueError, match="Q must"):
        dataclasses.replace(good, Q=np.array([1.0, 1, 1, 1, 1, 0]))
    with pytest.raises(ValueError, match="R must have shape"):
        dataclasses.replace(good, R=np.ones(2))
    with pytest.raises(ValueError, match="dt"):
        dataclasses.replace(good, dt=-0.1)
    with pytest.raises(ValueError, match="integral"):
        dataclasses.replace(good, integral=1)
    with pytest.raises(ValueError, match="wind_feedforward must be WindFeedForwardParams"):
        dataclasses.replace(good, wind_feedforward={"gain": 1.0})
    with pytest.raises(ValueError, match="bias_time"):
        dataclasses.replace(good.estimator, bias_time=0.0)


# ---------------------------------------------------------------------------
# discrete design
# ---------------------------------------------------------------------------
def test_discrete_closed_loops_stable_with_shipped_weights(shipped):
    ctl = LQGController(M, D, shipped)
    g = ctl.gains
    K_aug = np.hstack([g.K_x, g.K_e])
    eig_reg = np.linalg.eigvals(g.Ad_aug - g.Bd_aug @ K_aug)
    assert np.max(np.abs(eig_reg)) < 1.0
    assert np.max(np.abs(np.linalg.eigvals(g.Ad - g.Bd @ g.K))) < 1.0
    est = ctl.estimator
    H = est.C  # y = p (+ eta_w with the WF states of the shipped wave model)
    assert H.shape == (3, est.n_states)
    assert np.max(np.abs(np.linalg.eigvals(est.Phi - g.L @ H))) < 1.0
    # the ZOH plant is exact: compare with the matrix exponential
    np.testing.assert_allclose(g.Ad, expm(linear_model(M, D)[0] * shipped.dt), rtol=1e-10, atol=1e-14)
    # the regulator is much slower than the control rate (a fixed 10 Hz loop is enough)
    s = np.log(eig_reg.astype(complex)) / shipped.dt
    assert np.max(np.abs(s)) < 0.1 * math.pi / shipped.dt


def test_returns_from_offset_to_setpoint(shipped):
    """Thesis fig. 15: linear model, offset start, no disturbances."""
    ctl, eta, _ = run_closed_loop(shipped, [10.0, 10.0, 10 * DEG], np.zeros(3), 600.0)
    assert np.all(np.abs(eta[-1, :2]) < 0.05) and abs(eta[-1, 2]) < 0.05 * DEG
    # overshoot below the thesis' 5 m / 5 deg (fig. 16 criterion)
    assert np.min(eta[:, :2]) > -5.0 and np.min(eta[:, 2]) > -5 * DEG
    eta_hat, _ = ctl.estimate
    np.testing.assert_allclose(eta_hat, eta[-1], atol=0.05)


def test_vessel_parallel_force_direction_at_heading_90():
    """Heading east, set point 10 m north: the demand, rotated to NED, points north."""
    params = load_feedback()
    ctl = LQGController(M, D, params)
    tau = ctl.step(gps(0.0, 0.0), gyro(math.pi / 2), [10.0, 0.0, math.pi / 2])
    f_ned = rotation(math.pi / 2) @ tau
    assert f_ned[0] > 1e4  # north, N
    assert abs(f_ned[1]) < 1e-9 * abs(f_ned[0])  # surge is decoupled: no east force
    assert abs(tau[0]) < 1e-9 * abs(tau[1])  # heading east: pure (negative) sway force
    assert tau[1] < 0.0


def test_returns_to_setpoint_at_heading_90(shipped):
    sp = np.array([0.0, 0.0, math.pi / 2])
    _, eta, _ = run_closed_loop(shipped, [10.0, -8.0, math.pi / 2 + 10 * DEG], sp, 600.0)
    assert np.all(np.abs(eta[-1, :2]) < 0.05) and abs(eta[-1, 2] - math.pi / 2) < 0.05 * DEG
    assert np.max(np.hypot(eta[:, 0], eta[:, 1])) < 13.0  # no excursion away from the set point


def test_setpoint_across_heading_wrap(shipped):
    """Set point heading 179 deg, vessel at -179 deg: turn 2 deg, not 358."""
    sp = np.array([0.0, 0.0, 179 * DEG])
    _, eta, taus = run_closed_loop(shipped, [0.0, 0.0, -179 * DEG], sp, 300.0)
    assert taus[0, 2] < 0.0  # turn to port: psi decreases from -179 through -180 = 180 to 179
    err = (eta[:, 2] - sp[2] + math.pi) % (2 * math.pi) - math.pi
    assert np.max(np.abs(err)) < 2.5 * DEG
    assert abs(err[-1]) < 0.05 * DEG


def test_integral_removes_constant_disturbance(shipped):
    d = np.array([8e4, -6e4, 1.5e6])
    ctl, eta, taus = run_closed_loop(shipped, np.zeros(3), np.zeros(3), 1200.0, d_body=d)
    assert np.all(np.abs(eta[-1, :2]) < 0.05) and abs(eta[-1, 2]) < 0.05 * DEG
    np.testing.assert_allclose(taus[-1] / d, -1.0, atol=1e-3)
    # the bias states of the estimator took up the load, so the estimate is unbiased
    np.testing.assert_allclose(ctl.estimator.bias, d, rtol=0.02)


def test_without_integral_offset_matches_lqr_stiffness(shipped):
    """Thesis fig. 17: no integral, constant load -> offset e = K_pos^-1 d."""
    params = dataclasses.replace(shipped, integral=False)
    d = np.array([8e4, -6e4, 1.5e6])
    ctl, eta, _ = run_closed_loop(params, np.zeros(3), np.zeros(3), 3000.0, d_body=d)
    e_b = np.linalg.solve(ctl.gains.K[:, :3], d)  # tau = -K_pos e_b = -d at rest
    expected = rotation(e_b[2]) @ e_b  # e_b is in the body frame of the (offset) heading
    assert np.linalg.norm(expected[:2]) > 1.0  # a real offset
    np.testing.assert_allclose(eta[-1], expected, rtol=1e-3, atol=1e-4)
    np.testing.assert_array_equal(ctl.integral_state, np.zeros(3))


# ---------------------------------------------------------------------------
# anti-windup and estimator input
# ---------------------------------------------------------------------------
def test_conditional_integration_rule():
    WG = np.eye(3)
    dz = conditional_integration(np.array([1.0, -1.0, 1.0]), WG, np.array([2.0, 0.0, 0.0]))
    np.testing.assert_array_equal(dz, [0.0, -1.0, 1.0])  # only the winding component stops
    dz = conditional_integration(np.array([-1.0, -1.0, 1.0]), WG, np.array([2.0, 0.0, 0.0]))
    np.testing.assert_array_equal(dz, [-1.0, -1.0, 1.0])  # unwinding continues
    coupled = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # z_1 drives N only
    dz = conditional_integration(np.ones(3), coupled, np.array([0.0, 0.0, 1.0]))
    np.testing.assert_array_equal(dz, [1.0, 0.0, 1.0])  # z_1 pushes the saturated N further
    dz = conditional_integration(np.ones(3), coupled, np.array([0.0, 0.0, -1.0]))
    np.testing.assert_array_equal(dz, [1.0, 1.0, 1.0])  # ... or back: keep integrating


def _saturating_run(saturated: bool, steps: int = 200) -> LQGController:
    ctl = LQGController(M, D, load_feedback())
    for k in range(steps):
        tau = ctl.step(gps(-20.0, 15.0) if k % 10 == 0 else None, gyro(0.0), np.zeros(3))
        ctl.report_applied(0.1 * tau, saturated)  # the thrusters deliver a tenth
    return ctl


def test_anti_windup_stops_integral_while_saturated():
    free = _saturating_run(False)
    held = _saturating_run(True)
    assert np.linalg.norm(free.integral_state[:2]) > 50.0  # m*s: it winds up without anti-windup
    np.testing.assert_allclose(held.integral_state[:2], 0.0, atol=1e-9)
    # switched off: the saturated run winds up like the free one
    off = LQGController(M, D, dataclasses.replace(load_feedback(), anti_windup=False))
    for k in range(200):
        tau = off.step(gps(-20.0, 15.0) if k % 10 == 0 else None, gyro(0.0), np.zeros(3))
        off.report_applied(0.1 * tau, True)
    np.testing.assert_allclose(off.integral_state, free.integral_state, rtol=1e-9)


def test_estimator_uses_achieved_force():
    a = LQGController(M, D, load_feedback())
    b = LQGController(M, D, load_feedback())
    for ctl in (a, b):
        tau = ctl.step(gps(30.0, 0.0), gyro(0.0), np.zeros(3))
        assert abs(tau[0]) > 5e4  # first step of the 3 s command low-pass
    a.report_applied(np.zeros(3), True)  # nothing delivered
    a.step(None, None, np.zeros(3))
    b.step(None, None, np.zeros(3))  # no report: assumes the demand was delivered
    np.testing.assert_array_equal(a.estimate[1], np.zeros(3))
    Gam = b.estimator.Gamma[3:6]
    np.testing.assert_allclose(b.estimate[1], Gam @ tau, rtol=1e-12)


# ---------------------------------------------------------------------------
# start-up, multi-rate fusion, input validation, redesign
# ---------------------------------------------------------------------------
def test_zero_force_until_first_gps_and_gyro_fix(shipped):
    ctl = LQGController(M, D, shipped)
    assert not ctl.initialised
    np.testing.assert_array_equal(ctl.step(None, None, [5.0, 0.0, 0.0]), np.zeros(3))
    np.testing.assert_array_equal(ctl.step(gps(1000.0, -200.0), None, [5.0, 0.0, 0.0]), np.zeros(3))
    assert not ctl.initialised
    tau = ctl.step(None, gyro(0.3), [1000.0, -200.0, 0.3])
    assert ctl.initialised
    eta_hat, nu_hat = ctl.estimate
    np.testing.assert_allclose(eta_hat, [1000.0, -200.0, 0.3], rtol=0.0, atol=1e-12)
    np.testing.assert_array_equal(nu_hat, np.zeros(3))
    np.testing.assert_allclose(tau, 0.0, atol=1e-6)  # estimate on the set point: no transient


def test_multirate_fusion_tracks_a_moving_vessel(shipped):
    """GPS 1 Hz with 3 m noise, gyro 10 Hz with 2 deg noise; vessel drifting and turning."""
    rng = np.random.default_rng(7)
    est = KalmanEstimator(M, D, shipped.estimator, shipped.dt)
    plant = LinearPlant([0.0, 0.0, 120 * DEG], shipped.dt)
    tau = np.array([2e4, 1e4, 1e6])  # ~0.15 m/s ahead, turning at ~0.3 deg/s
    errs, var_n = [], []
    for k in range(3000):
        est.predict(tau)
        xy = tuple(plant.eta[:2] + 3.0 * rng.standard_normal(2)) if k % 10 == 0 else None
        est.correct(xy, plant.eta[2] + 2 * DEG * rng.standard_normal())
        plant.step(tau)
        if k > 1000:
            eta_hat, nu_hat = est.estimate
            e = eta_hat - plant.eta
            errs.append([*e[:2], (e[2] + math.pi) % (2 * math.pi) - math.pi, *(nu_hat - plant.nu)])
        var_n.append(est.covariance[0, 0])
    errs = np.array(errs)
    rms = np.sqrt(np.mean(errs**2, axis=0))
    assert np.all(rms[:2] < 1.5)  # m, from 3 m GPS noise
    assert rms[2] < 1.0 * DEG  # from 2 deg gyro noise
    # m/s; 0.055-0.065 with the shipped process noise 3e5 N (raised from 1e5 N with the
    # WF states and the band-limited drift, to follow drift loads faster: config/controller/lqg.yaml)
    assert np.all(rms[3:5] < 0.08)
    # the vessel turned through +-180 deg on the way without a jump in the estimate
    assert plant.eta[2] > math.pi
    # periodic (not steady-state) covariance: smallest at a GPS fix, growing until the next
    var_n = np.array(var_n[-20:]).reshape(2, 10)  # two GPS periods, each starting at a fix
    np.testing.assert_allclose(var_n[0], var_n[1], rtol=1e-3)
    assert np.all(np.diff(var_n[0]) > 0.0) and var_n[0, -1] > 1.05 * var_n[0, 0]
    P = est.covariance
    np.testing.assert_allclose(P, P.T, atol=1e-12 * np.abs(P).max())
    assert np.min(np.linalg.eigvalsh(P)) > 0.0


def test_rate_of_turn_sharpens_the_yaw_estimate(shipped):
    """Heading 2 deg at 10 Hz alone vs. with a 0.1 deg/s rate of turn, on a vessel turned
    by an unknown, varying yaw moment: the yaw-rate and heading estimates get better."""
    assert shipped.estimator.rate_sigma == pytest.approx(0.1 * DEG)
    out = {}
    for use_rate in (False, True):
        rng = np.random.default_rng(3)
        est = KalmanEstimator(M, D, shipped.estimator, shipped.dt)
        plant = LinearPlant([0.0, 0.0, 0.0], shipped.dt)
        errs = []
        for k in range(3000):
            d = (0.0, 0.0, 3e6 * math.sin(2 * math.pi * k * shipped.dt / 60.0))  # unknown to the filter
            est.predict(np.zeros(3))
            xy = tuple(plant.eta[:2] + 3.0 * rng.standard_normal(2)) if k % 10 == 0 else None
            psi = plant.eta[2] + 2 * DEG * rng.standard_normal()
            rate = plant.nu[2] + 0.1 * DEG * rng.standard_normal()
            est.correct(xy, psi, rate if use_rate else None)
            plant.step(np.zeros(3), d)
            if k > 1000:
                eta_hat, nu_hat = est.estimate
                e_psi = (eta_hat[2] - plant.eta[2] + math.pi) % (2 * math.pi) - math.pi
                errs.append([e_psi, nu_hat[2] - plant.nu[2]])
        out[use_rate] = np.sqrt(np.mean(np.array(errs) ** 2, axis=0))
    g, r = np.degrees(out[False]), np.degrees(out[True])
    print(f"\nyaw estimate RMS (heading deg, rate deg/s): gyro only {g}, with rate {r}")
    assert out[True][1] < 0.85 * out[False][1]
    assert out[True][0] < 0.7 * out[False][0]
    no_rate = dataclasses.replace(shipped.estimator, rate_sigma=None)
    est = KalmanEstimator(M, D, no_rate, shipped.dt)
    est.correct((0.0, 0.0), 0.0)
    est.correct(None, None, 0.5)  # a rate without a rate_sigma is not used
    np.testing.assert_array_equal(est.estimate[1], np.zeros(3))


def test_gps_dropout_grows_position_uncertainty(shipped):
    ctl = LQGController(M, D, shipped)
    for k in range(600):
        ctl.step(gps(0.0, 0.0) if k % 10 == 0 else None, gyro(0.0), np.zeros(3))
    before = ctl.estimator.covariance[0, 0]
    for _ in range(600):  # 60 s of gyro only
        ctl.step(None, gyro(0.0), np.zeros(3))
    during = ctl.estimator.covariance[0, 0]
    ctl.step(gps(0.0, 0.0), gyro(0.0), np.zeros(3))
    after = ctl.estimator.covariance[0, 0]
    assert during > 5 * before and after < 0.5 * during


def test_heading_innovation_is_wrapped(shipped):
    est = KalmanEstimator(M, D, shipped.estimator, shipped.dt)
    est.correct((0.0, 0.0), 179 * DEG)
    for _ in range(50):
        est.predict(np.zeros(3))
        est.correct(None, -179 * DEG)
    psi = est.estimate[0][2]
    assert abs(abs(psi) - math.pi) < 1.5 * DEG  # near +-180, not pulled through 0


@pytest.mark.parametrize(
    ("fix_gps", "fix_gyro", "sp"),
    [
        (gps(float("nan"), 0.0), gyro(0.0), np.zeros(3)),
        (gps(0.0, float("inf")), gyro(0.0), np.zeros(3)),
        (gps(0.0, 0.0), gyro(float("nan")), np.zeros(3)),
        (gps(0.0, 0.0), gyro(0.0), [0.0, float("nan"), 0.0]),
        (gps(0.0, 0.0), gyro(0.0), [0.0, 0.0]),
        (gps("a", 0.0), gyro(0.0), np.zeros(3)),
    ],
)
def test_non_finite_or_malformed_inputs_raise(shipped, fix_gps, fix_gyro, sp):
    ctl = LQGController(M, D, shipped)
    with pytest.raises(ValueError):
        ctl.step(fix_gps, fix_gyro, sp)
    assert not ctl.initialised  # nothing was taken in


def test_report_applied_validation(shipped):
    ctl = LQGController(M, D, shipped)
    with pytest.raises(ValueError, match="tau_achieved"):
        ctl.report_applied([0.0, np.inf, 0.0], False)
    with pytest.raises(ValueError, match="saturated"):
        ctl.report_applied(np.zeros(3), "yes")


def test_redesign_keeps_estimate_and_integral(shipped):
    ctl = LQGController(M, D, shipped)
    for k in range(300):
        ctl.step(gps(-4.0, 3.0) if k % 10 == 0 else None, gyro(0.1), np.zeros(3))
    eta_hat, nu_hat = ctl.estimate
    z = ctl.integral_state
    assert np.linalg.norm(z) > 0.0
    K_old = ctl.gains.K_x.copy()
    stiffer = dataclasses.replace(shipped, R=shipped.R / 4.0)
    ctl.redesign(stiffer)
    np.testing.assert_array_equal(ctl.estimate[0], eta_hat)
    np.testing.assert_array_equal(ctl.estimate[1], nu_hat)
    np.testing.assert_array_equal(ctl.integral_state, z)
    assert ctl.params is stiffer
    assert np.all(np.abs(ctl.gains.K_x[:, :3].diagonal()) > 1.5 * np.abs(K_old[:, :3].diagonal()))
    with pytest.raises(ValueError, match="LQGParams"):
        ctl.redesign(shipped.estimator)


def test_nonlinear_vessel_offset_start(shipped):
    """Thesis fig. 16 on dp_core.vessel's nonlinear model (no thrust limits): back on station."""
    vessel = Vessel(load_vessel(VESSEL_YAML))
    ctl = LQGController(vessel.M, vessel.D, shipped)
    eta, nu = np.array([10.0, 10.0, 10 * DEG]), np.zeros(3)
    track = []
    for k in range(6000):
        fix = gps(*eta[:2]) if k % 10 == 0 else None
        tau = ctl.step(fix, gyro(eta[2]), np.zeros(3))
        eta, nu = vessel.step(eta, nu, tau, shipped.dt)
        track.append(eta)
    track = np.array(track)
    assert np.min(track[:, :2]) > -5.0 and np.min(track[:, 2]) > -5 * DEG
    assert np.all(np.abs(track[-1, :2]) < 0.1) and abs(track[-1, 2]) < 0.1 * DEG


def test_estimator_params_type_checked(shipped):
    with pytest.raises(ValueError, match="EstimatorParams"):
        KalmanEstimator(M, D, shipped, 0.1)
    with pytest.raises(ValueError, match="process_noise"):
        EstimatorParams(np.array([1.0, -1.0, 1.0]), np.ones(3), 1.0, np.ones(3))


# -- set-point reference filter ------------------------------------------------------
def test_reference_filter_smooths_a_setpoint_step():
    """With the shipped reference filter a 20 m / 10 deg step starts at zero demand, the
    reference moves monotonically (no overshoot) and reaches the set point; a re-design
    keeps it where it is."""
    params = one_fix(dataclasses.replace(load_lqg(LQG_YAML), wind_feedforward=None))
    assert params.reference_omega is not None
    ctl = LQGController(M, D, params)
    sp = np.array([20.0, 0.0, 10 * DEG])
    tau0 = ctl.step(gps(0.0, 0.0), gyro(0.0), sp)
    np.testing.assert_allclose(tau0, 0.0, atol=1e-9)  # the reference starts at the vessel
    refs = []
    for k in range(6000):  # 600 s, vessel held at the start (no plant): only the reference moves
        ctl.step(None, None, sp)
        refs.append(ctl.reference[0].copy())
        if k == 100:
            ctl.redesign(params)
    refs = np.array(refs)
    assert np.all(np.diff(refs[:, 0]) >= -1e-9) and np.all(np.diff(refs[:, 2]) >= -1e-12)
    assert refs[:, 0].max() <= 20.0 + 1e-6 and refs[:, 2].max() <= 10 * DEG + 1e-9
    np.testing.assert_allclose(refs[-1], sp, atol=1e-3)
    # half-way after about 1.7 / omega (third-order, critically damped)
    t_half = 0.1 * (np.argmax(refs[:, 0] > 10.0) + 1)
    assert 1.0 / params.reference_omega[0] < t_half < 3.0 / params.reference_omega[0]


def test_estimate_starts_at_the_mean_of_the_first_fixes():
    """The shipped file averages 10 GPS fixes (and the headings meanwhile) before starting:
    zero force until then, then the means, and the reference filter starts there."""
    params = dataclasses.replace(load_lqg(LQG_YAML), wind_feedforward=None)
    assert params.estimator.initial_fixes == 10
    ctl = LQGController(M, D, params)
    rng = np.random.default_rng(5)
    xs, psis = [], []
    for k in range(91):  # GPS at 1 Hz (k = 0, 10, ..., 90: ten fixes), gyro at 10 Hz
        fix = None
        if k % 10 == 0:
            xs.append(3.0 * rng.standard_normal(2))
            fix = gps(*xs[-1])
        psis.append(math.pi + 2 * DEG * rng.standard_normal())  # around +-180 deg: circular mean
        tau = ctl.step(fix, gyro(psis[-1]), [0.0, 0.0, math.pi])
        if k < 90:
            np.testing.assert_array_equal(tau, np.zeros(3))
            assert not ctl.initialised
    assert ctl.initialised
    eta_hat, _ = ctl.estimate
    np.testing.assert_allclose(eta_hat[:2], np.mean(xs, axis=0), atol=1e-9)
    circ = math.atan2(np.mean(np.sin(psis)), np.mean(np.cos(psis)))
    assert abs(math.remainder(eta_hat[2] - circ, 2 * math.pi)) < 1e-9
    np.testing.assert_allclose(ctl.reference[0][:2], eta_hat[:2], atol=1e-9)


def test_a_late_gps_starts_the_estimate_on_the_headings_of_its_fixes():
    """The GPS comes up 120 s after the gyro, the vessel having turned to -60 deg: the
    start heading is the mean of the headings beside its first fixes, not of the 120 s
    before them (about -30 deg)."""
    params = dataclasses.replace(load_lqg(LQG_YAML), wind_feedforward=None)
    est = LQGController(M, D, params).estimator
    n = params.estimator.initial_fixes
    for k in range(1200):  # 120 s at 10 Hz, the heading ramping 0 -> -60 deg
        est.correct(None, -60.0 * DEG * k / 1200)
    assert not est.initialised
    rng = np.random.default_rng(3)
    xs, psis = [], []
    for k in range(10 * (n - 1) + 1):  # then both: the vessel at (-120, -240) m, -60 deg
        fix = None
        if k % 10 == 0:
            xs.append((-120.0, -240.0) + 3.0 * rng.standard_normal(2))
            fix = tuple(xs[-1])
        psis.append(-60.0 * DEG + 2.0 * DEG * rng.standard_normal())
        est.correct(fix, psis[-1])
    assert est.initialised
    np.testing.assert_allclose([est._n, est._e], np.mean(xs, axis=0), atol=1e-9)
    assert abs(est._psi / DEG + 60.0) < 1.0


def test_a_late_gyro_starts_the_estimate_at_once_on_the_last_fixes():
    """The gyro comes up 120 s after the GPS, the vessel drifting at (-1, -2) m/s: the
    estimate starts with the first heading, at the mean of the last ``initial_fixes``
    fixes (not of the 120 s of drift, half-way back) and at that heading."""
    params = dataclasses.replace(load_lqg(LQG_YAML), wind_feedforward=None)
    est = LQGController(M, D, params).estimator
    n = params.estimator.initial_fixes
    xs = []
    for k in range(1200):  # 120 s at 10 Hz, fixes at 1 Hz
        if k % 10 == 0:
            xs.append((-0.1 * k, -0.2 * k))
            est.correct(xs[-1], None)
        else:
            est.correct(None, None)
    assert not est.initialised
    est.correct(None, -60.0 * DEG)
    assert est.initialised
    np.testing.assert_allclose([est._n, est._e], np.mean(xs[-n:], axis=0), atol=1e-9)
    assert est._psi == pytest.approx(-60.0 * DEG, abs=1e-12)


def test_reference_filter_closed_loop_has_no_overshoot():
    params = one_fix(dataclasses.replace(load_lqg(LQG_YAML), wind_feedforward=None))
    _, eta, _ = run_closed_loop(params, [10.0, 10.0, 10 * DEG], np.zeros(3), 400.0)
    assert np.all(eta[:, 0] > -0.5) and np.all(eta[:, 1] > -0.5) and np.all(eta[:, 2] > -0.5 * DEG)
    assert np.hypot(eta[-1, 0], eta[-1, 1]) < 0.5 and abs(eta[-1, 2]) < 0.5 * DEG


def test_reference_filter_yaml_errors(tmp_path):
    text = LQG_YAML.read_text()
    bad = tmp_path / "lqg.yaml"
    bad.write_text(text.replace("reference_filter:\n  omega:", "reference_filter:\n  omegas:", 1))
    with pytest.raises(ConfigError, match="reference_filter"):
        load_lqg(bad)
    with pytest.raises(ValueError, match="both"):
        dataclasses.replace(load_lqg(LQG_YAML), reference_zeta=None)
