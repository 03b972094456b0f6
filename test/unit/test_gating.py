"""Reference handling (dp_core.gating): Mahalanobis gate, persistent offset, freeze, step bound."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dp_core.estimator import KalmanEstimator
from dp_core.gating import GateParams, ReferenceGate
from dp_core.lqg import load_lqg
from dp_core.simulate import Scenario, build

EXP6 = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp6_full_environment_noise.yaml"


def test_gate_rejects_outliers_and_accepts_a_persistent_offset_after_its_time():
    g = ReferenceGate(GateParams(accept_after=10.0))
    assert g.accept("gps", 3.0, 0.0)
    assert not g.accept("gps", 1e4, 1.0)
    assert not g.accept("gps", 1e4, 10.9)  # rejected for 9.9 s
    assert g.gps_rejected == 2
    assert g.accept("gps", 1e4, 11.0)  # 10 s of continuous rejection: taken as real
    assert g.offsets_accepted == 1
    assert g.accept("gps", 900.0, 12.0)  # still converging: gate open
    assert g.accept("gps", 2.0, 13.0)  # back inside: gate closed again
    assert not g.accept("gps", 1e4, 14.0)
    assert g.accept("heading", 1.0, 14.0) and g.heading_rejected == 0


def test_everything_is_fused_while_the_filter_settles_after_its_start():
    g = ReferenceGate(GateParams(settle_time=60.0))
    assert not g.accept("gps", 1e4, 1.0)  # not started: gated
    g.started(100.0)
    assert g.accept("gps", 1e4, 100.0) and g.accept("heading", 1e4, 159.9)
    assert g.gps_rejected == 1 and g.heading_rejected == 0 and g.offsets_accepted == 0
    assert not g.accept("gps", 1e4, 160.0)  # settled: gated again
    assert not g.accept("gps", 1e4, 219.9)  # and the persistent-offset clock starts afresh
    assert g.accept("gps", 1e4, 220.0) and g.offsets_accepted == 1


def test_freeze_after_identical_readings():
    g = ReferenceGate(GateParams(freeze_samples=3))
    assert not g.frozen("gps", (1.0, 2.0))
    assert not g.frozen("gps", (1.0, 2.0))
    assert g.frozen("gps", (1.0, 2.0)) and g.gps_frozen == 1
    assert not g.frozen("gps", (1.0, 2.000001))


def test_step_budget_is_per_cycle():
    g = ReferenceGate(GateParams(max_position_step=0.5))
    assert g.step_scale("gps", 0.3) == 1.0
    assert g.step_scale("gps", 0.4) == pytest.approx(0.2 / 0.4)
    assert g.step_scale("gps", 0.1) == 0.0
    g.new_cycle()
    assert g.step_scale("gps", 0.5) == 1.0
    assert g.steps_limited == 2


@pytest.mark.parametrize(
    "kw",
    [
        {"gps_threshold": 0.0},
        {"accept_after": -1.0},
        {"freeze_samples": 1},
        {"max_heading_step": math.nan},
        {"settle_time": -1.0},
        {"settle_time": math.inf},
        {"settle_time": math.nan},
    ],
)
def test_bad_gate_params(kw):
    with pytest.raises(ValueError):
        GateParams(**kw)


def _estimator(gate):
    sc = Scenario.load(EXP6)
    vessel = build(sc)["plant"].vessel
    p = load_lqg(sc.files["controller"])
    est = KalmanEstimator(vessel.M, vessel.D, p.estimator, p.dt, gate=gate)
    for _ in range(p.estimator.initial_fixes):
        est.correct((0.0, 0.0), 0.0)
    assert est.initialised
    return est


@pytest.mark.parametrize("gated", [True, False])
def test_estimator_gates_a_50_m_jump_and_a_180_deg_spike(gated):
    est = _estimator(ReferenceGate() if gated else None)
    rng = np.random.default_rng(2)
    for k in range(650):  # 65 s, past the settle time, on good (noisy: not frozen) fixes
        est.predict(np.zeros(3))
        est.correct((0.0, 0.0) if k % 10 == 0 else None, 1e-3 * rng.standard_normal())
    est.predict(np.zeros(3))
    est.correct((50.0, 0.0), math.pi)
    eta, _ = est.estimate
    if gated:
        assert math.hypot(eta[0], eta[1]) < 0.01 and abs(eta[2]) < 0.01
        assert est.gate.gps_rejected == 1 and est.gate.heading_rejected == 1
    else:
        assert math.hypot(eta[0], eta[1]) > 1.0  # fused: the estimate jumps


def test_reacquisition_after_an_outage_is_bounded_per_cycle():
    est = _estimator(ReferenceGate(GateParams(max_position_step=0.5)))
    rng = np.random.default_rng(1)
    for _ in range(1200):  # 120 s of dead reckoning: covariance grows
        est.predict(np.zeros(3))
        est.correct(None, 0.03 * rng.standard_normal())
    steps, north = [], []
    for k in range(600):
        est.predict(np.zeros(3))
        before = est.estimate[0][:2].copy()  # the corrections of the cycle, not its prediction
        fix = (20.0 + 3.0 * rng.standard_normal(), 3.0 * rng.standard_normal())  # really 20 m off
        est.correct(fix if k % 10 == 0 else None, 0.03 * rng.standard_normal())
        steps.append(float(np.hypot(*(est.estimate[0][:2] - before))))
        north.append(float(est.estimate[0][0]))
    assert max(steps) <= 0.5 + 1e-9
    # it gets there: the last 20 s (20 fixes of 3 m noise) average within 1 m of it
    assert np.mean(north[-200:]) == pytest.approx(20.0, abs=1.0)
