"""The heading-error limit of the control law (``heading_error_limit``, both controllers).

A gyro outage lets the heading estimate drift by dead reckoning; at re-acquisition an
unbounded heading error asks for a saturating yaw moment and the slewing azimuths then
sustain a growing yaw oscillation. The regression case is exp6 seed 6 with a 60 s gyro
dropout at 300 s: it lost the vessel (268 m) before the limit. The limit's value was chosen
on seeds 6, 1001 and 1002; it was checked on seeds 2001-2008 (docs/decisions.md).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest

from dp_core.lqg import LQGParams, load_lqg
from dp_core.pid import PIDParams, load_pid
from dp_core.simulate import Scenario, simulate

ROOT = Path(__file__).resolve().parents[2]
EXP6 = ROOT / "config" / "scenarios" / "exp6_full_environment_noise.yaml"


@pytest.mark.parametrize("load,name", [(load_lqg, "lqg.yaml"), (load_pid, "pid.yaml")])
def test_shipped_files_set_five_degrees(load, name):
    p = load(ROOT / "config" / "controller" / name)
    assert p.heading_error_limit == pytest.approx(math.radians(5.0))


@pytest.mark.parametrize("bad", [0.0, -0.1, 4.0, float("nan"), float("inf")])
@pytest.mark.parametrize("cls,name", [(LQGParams, "lqg.yaml"), (PIDParams, "pid.yaml")])
def test_bad_limits_are_refused(cls, name, bad):
    load = load_lqg if cls is LQGParams else load_pid
    p = load(ROOT / "config" / "controller" / name)
    with pytest.raises(ValueError, match="heading_error_limit"):
        dataclasses.replace(p, heading_error_limit=bad)


def _run(limit: float | None, dead_reckoning: bool = True, moment_limit: bool = True) -> tuple[float, float]:
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "case.yaml"
        f.write_text(
            "scenario:\n"
            f"  base: {EXP6}\n"
            "  duration: {value: 540.0, unit: s}\n"
            "  faults:\n"
            "    - {kind: gyro_dropout, start: {value: 300.0, unit: s},"
            " duration: {value: 60.0, unit: s}}\n"
        )
        sc = Scenario.load(f)
    cp = load_lqg(ROOT / "config" / "controller" / "lqg.yaml")
    est = cp.estimator if dead_reckoning else dataclasses.replace(cp.estimator, dead_reckoning=None)
    cp = dataclasses.replace(cp, heading_error_limit=limit, estimator=est)
    if not moment_limit:
        cp = dataclasses.replace(cp, yaw_moment_limit=None)
    r = simulate(sc, controller_params=cp)
    e = r.error_ned
    return float(np.hypot(e[:, 0], e[:, 1]).max()), float(np.degrees(np.abs(e[:, 2])).max())


@pytest.mark.parametrize(
    "limit,dead_reckoning,moment_limit",
    [(5.0, True, False), (5.0, False, False), (None, True, False), (None, False, True), (5.0, True, True)],
)
def test_gyro_outage_regression_seed_6(limit, dead_reckoning, moment_limit):
    """The regression case is held with the shipped limit, with the estimator's dead
    reckoning (dp_core.estimator_params.DeadReckoningParams: the yaw bias set to the moment
    balance, the yaw integral held), with the yaw-moment limit of the feedback
    (test_yaw_moment_limit.py) and with all three; with none of them it is lost.

    The heading goal (< 10 deg) is not asserted: the dead-reckoned heading drifts past it
    during the outage itself on this seed, a miss reported by ``make robustness``.
    """
    held_m, held_deg = _run(None if limit is None else math.radians(limit), dead_reckoning, moment_limit)
    lost_m, _ = _lost()
    print(
        f"\nlimits {limit} / {moment_limit}, dead reckoning {dead_reckoning}: {held_m:.1f} m, {held_deg:.1f}"
    )
    print(f"none: {lost_m:.1f} m")
    assert held_m < 10.0
    assert lost_m > 50.0


@functools.cache
def _lost() -> tuple[float, float]:
    return _run(None, dead_reckoning=False, moment_limit=False)
