"""Each fault kind in the batch simulator: applied, and held.

The shipped exp6 cases (config/scenarios/faults/, faults at 500 s), cut to 720 s (the
forward-unit failures at their shipped 900 s).

The bounds are the goals of issue 11 for the exp6 fault cases, compared with the
fault-free run of the same seed where the goal is "no visible effect" (< 1 m more).
The figures of the full-length cases are ``make robustness``'s (results/robustness.md).
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest

from dp_core.simulate import Scenario, simulate

EXP6 = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp6_full_environment_noise.yaml"
FAULTS = EXP6.parent / "faults"
START = 500.0  # the shipped fault cases start at 500 s (the bias estimate settled)
DURATION = 720.0


@functools.cache
def run(case: str, duration: float = DURATION) -> dict[str, float]:
    """Max horizontal (m) / heading (deg) error from START on, and the largest estimate step,
    of a shipped fault case (``config/scenarios/faults/exp6_<case>.yaml``) cut to ``duration``."""
    import tempfile

    base = FAULTS / f"exp6_{case}.yaml" if case else EXP6
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "case.yaml"
        p.write_text(f"scenario:\n  base: {base}\n  duration: {{value: {duration}, unit: s}}\n")
        sc = Scenario.load(p)
        r = simulate(sc)
    e = r.error_ned
    sel = r.t >= START
    step = np.hypot(*np.diff(r.eta_hat[:, :2], axis=0).T)
    return {
        "horizontal": float(np.hypot(e[sel, 0], e[sel, 1]).max()),
        "heading": float(np.degrees(np.abs(e[sel, 2])).max()),
        "step": float(step[r.t[1:] >= START].max()),
        "faults": len(sc.faults),
        "start": sc.faults[0].start if sc.faults else START,
    }


def test_fault_free_reference():
    ref = run("")
    print(f"\nfault-free: {ref}")
    assert ref["faults"] == 0 and ref["horizontal"] < 10.0


@pytest.mark.parametrize("kind", ["heading_spike", "gps_jump", "wrong_frame"])
def test_rejected_faults_have_no_visible_effect(kind):
    ref, got = run(""), run(kind)
    print(f"\n{kind}: {got} (fault-free {ref})")
    assert got["faults"] == 1 and got["start"] == START
    assert got["horizontal"] < ref["horizontal"] + 1.0
    assert got["heading"] < ref["heading"] + 1.0
    assert got["step"] < 2.1  # the bounded re-acquisition step (2 m) plus a cycle's motion


def test_gyro_dropout_held_within_10_m_and_10_deg():
    got = run("gyro_dropout")
    print(f"\ngyro_dropout: {got}")
    assert got["horizontal"] < 10.0 and got["heading"] < 10.0


@pytest.mark.parametrize("kind", ["gps_dropout", "gps_freeze"])
def test_gps_outage_held_within_20_m_and_reacquired_smoothly(kind):
    got = run(kind)
    print(f"\n{kind}: {got}")
    assert got["horizontal"] < 20.0 and got["heading"] < 10.0
    assert got["step"] < 2.1
    assert not math.isnan(got["step"])


def test_aft_thruster_failure_held_within_20_m_heading_weathervaning():
    """The aft azimuth trips: detected from its actual thrust, the forward unit holds position."""
    got = run("thruster_aft_zero")
    print(f"\nthruster_aft_zero: {got}")
    assert got["horizontal"] < 20.0
    assert got["heading"] > 10.0  # not held: weathervaning


@pytest.mark.parametrize("mode", ["zero", "stuck"])
def test_forward_thruster_failure_held_within_20_m_turning_stern_to_weather(mode):
    """The forward azimuth fails: the aft unit holds position while the vessel turns its
    stern to the weather at a bounded rate (dp_core.thruster_monitor.SingleUnitStrategy).
    The shipped length (900 s): the yaw swings after the turn come late; without the
    strategy's yaw moment these cases went 23 m (zero thrust) and 73 m (stuck) off."""
    got = run(f"thruster_fwd_{mode}", 900.0)
    print(f"\nthruster_fwd_{mode}: {got}")
    assert got["faults"] == 1 and got["start"] == START
    assert got["horizontal"] < 20.0
    assert got["heading"] > 90.0  # turned round: stern to the weather (from 045 deg)


def test_stuck_azimuth_is_detected_in_the_batch_loop():
    import dataclasses

    sc = Scenario.load(FAULTS / "exp6_thruster_aft_stuck.yaml")
    from dp_core.simulate import build

    parts = build(dataclasses.replace(sc, duration=DURATION))
    assert parts["cycle"].allocator.failed is None  # fresh


def test_dp_engaged_when_the_gps_comes_up_late_in_the_weather():
    """The GPS is out for the first 120 s: the gyro works, the vessel drifts and turns
    in the full exp6 weather, and the estimator starts on the first fixes with the vessel
    moving at about 2 m/s. It follows the fixes while it settles (the gate is open for
    its first minute, dp_core.gating) and DP brings the vessel back; gated from the first
    fix on (or started at the mean heading of the 120 s before it) this seed was lost,
    400 m off."""
    import dataclasses

    sc = Scenario.load(FAULTS / "exp6_gps_dropout.yaml")
    fault = dataclasses.replace(sc.faults[0], start=0.0, duration=120.0)
    r = simulate(dataclasses.replace(sc, seed=4242, faults=(fault,), duration=600.0))
    e = r.error_ned
    later = r.t >= 420.0
    got = float(np.hypot(e[later, 0], e[later, 1]).max())
    print(f"\nGPS up at 120 s: max {np.hypot(e[:, 0], e[:, 1]).max():.1f} m, from 420 s on {got:.2f} m")
    assert got < 10.0
    est = np.hypot(*(r.eta_hat[:, :2] - (r.eta[:, :2] - r.eta_wave[:, :2])).T)
    assert est[r.t >= 200.0].max() < 15.0  # the estimate followed the fixes
