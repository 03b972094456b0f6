"""Dead reckoning through a reference outage (dp_core.estimator_params.DeadReckoningParams).

The pieces: the bias re-anchored to the force balance, heading fixes that leave the
surge/sway states alone while the GPS is out (consider update), the integral held on the
axes in outage, the reference filter at rest while a reference is re-acquired, and the
batch regression on a seed the old dead reckoning lost.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.linalg import expm

from dp_core.estimator import KalmanEstimator
from dp_core.estimator_params import DeadReckoningParams
from dp_core.gating import ReferenceGate
from dp_core.kalman_update import fuse, fuse_consider, gain1
from dp_core.lqg import LQGController, load_lqg
from dp_core.reference import ReferenceFilter
from dp_core.simulate import Scenario, build, simulate

ROOT = Path(__file__).resolve().parents[2]
EXP6 = ROOT / "config" / "scenarios" / "exp6_full_environment_noise.yaml"
LQG = load_lqg(ROOT / "config" / "controller" / "lqg.yaml")
VESSEL = build(Scenario.load(EXP6))["plant"].vessel


def _estimator(dr: bool = True) -> KalmanEstimator:
    p = LQG.estimator if dr else dataclasses.replace(LQG.estimator, dead_reckoning=None)
    est = KalmanEstimator(VESSEL.M, VESSEL.D, p, LQG.dt, gate=ReferenceGate())
    for _ in range(p.initial_fixes):
        est.correct((0.0, 0.0), 0.0)
    return est


def test_shipped_settings_and_bad_values():
    dr = LQG.estimator.dead_reckoning
    assert dr is not None and dr.outage_after == 15.0 and dr.balance_time == 180.0
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="outage_after"):
            DeadReckoningParams(outage_after=bad, balance_time=60.0)
        with pytest.raises(ValueError, match="balance_time"):
            DeadReckoningParams(outage_after=3.0, balance_time=bad)
    with pytest.raises(ValueError, match="dead_reckoning"):
        dataclasses.replace(LQG.estimator, dead_reckoning={"outage_after": 3.0})


def _hold_under(est: KalmanEstimator, tau: np.ndarray, seconds: float, rng) -> None:
    """A vessel held at the origin under the applied force ``tau``: noisy fixes at 1 Hz."""
    for k in range(round(seconds / est.dt)):
        est.predict(tau)
        fix = (0.3 * rng.standard_normal(), 0.3 * rng.standard_normal()) if k % 10 == 0 else None
        est.correct(fix, 1e-3 * rng.standard_normal())


def test_bias_is_set_to_the_force_balance_when_the_gps_goes_out():
    """Held against a constant force the model's equilibrium is b = -tau; the random-walk
    bias is still far from it after 2 min, the balance is not.  From the outage on the
    model's net force is zero: the estimate coasts as the free linear model
    (nu_dot = -M^-1 D nu) from the velocity estimate it had, where the bias as it was
    accelerates it away."""
    tau = np.array([1.0e5, -2.0e5, 0.0])
    A = -np.linalg.solve(VESSEL.M, VESSEL.D)
    T = 100.0
    ts = np.linspace(0.0, T, 5001)
    miss = {}
    for dr in (True, False):
        est = _estimator(dr)
        rng = np.random.default_rng(3)
        _hold_under(est, tau, 120.0, rng)
        bias_before = est.bias.copy()
        for _ in range(round(LQG.estimator.dead_reckoning.outage_after / est.dt) + 1):
            est.predict(tau)  # no fixes at all: the outage starts
            est.correct(None, None)
        (eta0, nu0), bias = est.estimate, est.bias.copy()
        for _ in range(round(T / est.dt)):
            est.predict(tau)
            est.correct(None, None)
        # the free model: nu(t) = e^(A t) nu0, turned into NED with the heading it integrates
        nu = np.array([expm(A * t) @ nu0 for t in ts])
        psi = eta0[2] + np.concatenate([[0.0], np.cumsum(0.5 * (nu[1:, 2] + nu[:-1, 2]) * np.diff(ts))])
        vn = np.cos(psi) * nu[:, 0] - np.sin(psi) * nu[:, 1]
        ve = np.sin(psi) * nu[:, 0] + np.cos(psi) * nu[:, 1]
        want = eta0[:2] + np.array([np.trapezoid(vn, ts), np.trapezoid(ve, ts)])
        miss[dr] = float(np.hypot(*(est.estimate[0][:2] - want)))
        if dr:
            assert np.linalg.norm(bias_before[:2] + tau[:2]) > 0.2 * np.linalg.norm(tau[:2])
            np.testing.assert_allclose(est.force_balance[:2], -tau[:2], rtol=1e-9)
            np.testing.assert_allclose(bias[:2], -tau[:2], rtol=1e-6, atol=1e-6 * abs(tau).max())
    print(f"\noff the free coasting after {T:.0f} s: {miss[True]:.3f} m; old bias: {miss[False]:.1f} m")
    assert miss[True] < 0.05
    assert miss[False] > 10.0


def test_outage_flags_and_reacquisition():
    est = _estimator()
    rng = np.random.default_rng(4)
    _hold_under(est, np.zeros(3), 60.0, rng)
    assert est.outage == (False, False) and est.reacquiring == (False, False)
    for _ in range(round(20.0 / est.dt)):
        est.predict(np.zeros(3))
        est.correct(None, 1e-3 * rng.standard_normal())
    assert est.outage == (True, False)
    assert 20.0 <= est.outage_age[0] <= 21.0  # the last fix came within a second of the end
    est.predict(np.zeros(3))
    est.correct((8.0, 0.0), 1e-3 * rng.standard_normal())  # back, 8 m away: a bounded step
    assert est.outage == (False, False) and est.reacquiring == (True, False)
    for k in range(round(60.0 / est.dt)):
        est.predict(np.zeros(3))
        est.correct((8.0, 0.0) if k % 10 == 0 else None, 1e-3 * rng.standard_normal())
    assert est.reacquiring == (False, False)  # a fix fused unbounded ends it
    without = _estimator(dr=False)
    for _ in range(round(20.0 / without.dt)):
        without.predict(np.zeros(3))
    assert without.outage == (False, False)  # no dead reckoning configured: never


def test_heading_leaves_the_surge_sway_states_alone_in_a_gps_outage():
    est = _estimator()
    rng = np.random.default_rng(5)
    _hold_under(est, np.zeros(3), 60.0, rng)
    for _ in range(round(30.0 / est.dt)):
        est.predict(np.array([0.0, 0.0, 2.0e6]))  # a yaw moment: couples into sway
        est.correct(None, None)
    assert est.outage[0]
    eta0, nu0 = est.estimate
    s0 = est._s.copy()
    est.correct(None, 0.05)  # a heading 3 deg off the estimate
    eta1, nu1 = est.estimate
    assert eta1[2] != eta0[2]
    assert eta1[0] == eta0[0] and eta1[1] == eta0[1] and nu1[0] == nu0[0] and nu1[1] == nu0[1]
    surge_sway = est._keep_yaw == 0.0
    np.testing.assert_array_equal(est._s[:-3][surge_sway[3:]], s0[:-3][surge_sway[3:]])
    P = est.covariance
    np.testing.assert_allclose(P, P.T, atol=1e-12 * np.abs(P).max())
    assert np.all(np.linalg.eigvalsh(P) > -1e-9 * np.abs(P).max())


def _covariance_and_heading_row(seed: int, n: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """A random covariance (n, n), positive definite, and a measurement row of state 2."""
    A = np.random.default_rng(seed).standard_normal((n, n))
    H = np.zeros((1, n))
    H[0, 2] = 1.0
    return A @ A.T + n * np.eye(n), H


@pytest.mark.parametrize("alpha", [1.0, 0.4])
def test_consider_update_with_nothing_considered_is_the_kalman_update(alpha):
    P0, H = _covariance_and_heading_row(6)
    n = P0.shape[0]
    out = []
    for f in ("plain", "consider"):
        P, s = P0.copy(), np.arange(n - 3, dtype=float)
        PHt, K, dx = np.zeros((n, 1)), np.zeros(n), np.zeros(n)
        gain1(P, H, 0.5, 0.7, PHt, K, dx)
        if f == "plain":
            d = fuse(P, K, PHt, s, dx, alpha)
        else:
            d = fuse_consider(P, K, PHt, H, np.array([[0.5]]), s, dx, alpha, np.ones(n))
        out.append((P, s, np.array(d)))
    for a, b in zip(out[0], out[1], strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


def test_consider_update_covariance_is_that_of_its_gain():
    """Joseph form: P+ = (I - K~H) P (I - K~H)' + K~ R K~' for the gain with zeroed rows."""
    P, H = _covariance_and_heading_row(7)
    n = P.shape[0]
    keep = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    PHt, K, dx = np.zeros((n, 1)), np.zeros(n), np.zeros(n)
    gain1(P, H, 0.5, 0.7, PHt, K, dx)
    Kt = (K * keep)[:, None]
    IKH = np.eye(n) - Kt @ H
    joseph = IKH @ P @ IKH.T + Kt @ np.array([[0.5]]) @ Kt.T
    Pc = P.copy()
    fuse_consider(Pc, K, PHt, H, np.array([[0.5]]), np.zeros(n - 3), dx, 1.0, keep)
    np.testing.assert_allclose(Pc, joseph, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(Pc[np.ix_(keep == 0, keep == 0)], P[np.ix_(keep == 0, keep == 0)])


def test_integral_held_on_the_axes_in_outage():
    ctl = LQGController(VESSEL.M, VESSEL.D, dataclasses.replace(LQG, wind_feedforward=None))
    rng = np.random.default_rng(8)
    sp = np.zeros(3)
    for k in range(600):  # 60 s at 10 Hz, held 1 m / 1 deg off the set point
        gps = SimpleNamespace(north=1.0 + 0.3 * rng.standard_normal(), east=0.0) if k % 10 == 0 else None
        ctl.step(gps, SimpleNamespace(psi=math.radians(1.0), rate=None), sp)
    z0 = ctl._z.copy()
    for _ in range(round(LQG.estimator.dead_reckoning.outage_after / LQG.dt) + 50):
        ctl.step(None, SimpleNamespace(psi=math.radians(1.0), rate=None), sp)
    z1 = ctl._z.copy()
    for _ in range(100):
        ctl.step(None, SimpleNamespace(psi=math.radians(1.0), rate=None), sp)
    assert ctl.estimator.outage == (True, False)
    np.testing.assert_array_equal(ctl._z[0:2], z1[0:2])  # position integral held
    assert ctl._z[2] != z1[2] and z1[0] != z0[0]  # the heading's integrates on


def test_reference_hold_puts_the_filter_at_rest_at_the_pose():
    ref = ReferenceFilter([0.05, 0.05, 0.08], [1.0, 1.0, 1.0], 0.1)
    ref.hold((5.0, 5.0, 0.0), True, True)  # before the start: nothing
    assert not ref.started
    ref.step((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    for _ in range(50):
        ref.step(None, (10.0, -10.0, 0.5))
    ref.hold((20.0, 3.0, 2 * math.pi + 0.1), True, False)
    st = ref.state
    assert (st[0], st[1]) == (20.0, 3.0) and np.all(st[[3, 4, 6, 7]] == 0.0) and st[5] != 0.0
    ref.hold((0.0, 0.0, 2 * math.pi + 0.1), False, True)
    assert st[2] == pytest.approx(0.1) and st[5] == 0.0 and st[8] == 0.0 and st[0] == 20.0


def _dropout(seed: int, start: float, dr: bool) -> float:
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "case.yaml"
        f.write_text(
            "scenario:\n"
            f"  base: {EXP6}\n"
            f"  seed: {seed}\n"
            f"  duration: {{value: {start + 120.0 + 300.0}, unit: s}}\n"
            "  faults:\n"
            f"    - {{kind: gps_dropout, start: {{value: {start}, unit: s}},"
            " duration: {value: 120.0, unit: s}}\n"
        )
        sc = Scenario.load(f)
    no_dr = dataclasses.replace(LQG.estimator, dead_reckoning=None)
    cp = LQG if dr else dataclasses.replace(LQG, estimator=no_dr)
    r = simulate(sc, controller_params=cp)
    e = r.error_ned[r.t >= start]
    return float(np.hypot(e[:, 0], e[:, 1]).max())


def test_gps_dropout_regression_seed_3012():
    """exp6 seed 3012, 120 s GPS dropout at 350 s (a tuning seed): the bias as it was
    (not settled at 350 s) lost the vessel (> 50 m, issue 11's loss); held now."""
    held, lost = _dropout(3012, 350.0, True), _dropout(3012, 350.0, False)
    print(f"\nseed 3012: {held:.1f} m with dead reckoning, {lost:.1f} m without")
    assert held < 50.0 < lost
