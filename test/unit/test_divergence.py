"""Regression: exp6 seed 64, lost in two minutes by a rate-blind allocation (issue 11).

With the allocation ignoring the azimuths' 12 deg/s slew, the forward unit's demand
passed near zero thrust at about 70 s, its angle command swung 140 deg, and it pushed
up to 0.8 of full thrust the wrong way for the ten seconds of the slew while the
controller was told the ideal force had been achieved; by 131 s the vessel was 50 m
off and it ended kilometres away.  The same seed holds with instant slewing, and with
the rate-aware allocation (dp_core.allocation, step 5) and the bias floor (step 2).
That was seed 30 before the one-loop refactoring (thrusters now start from rest at the
first command); on the present loop seed 30 only makes a 20 m excursion with the old
allocation, and seed 64 is lost (50 m at 108 s): the first 200 s cover the event.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from dp_core.allocation import _K_FLOOR, Allocator
from dp_core.lqg import load_lqg
from dp_core.simulate import Scenario, simulate

EXP6 = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp6_full_environment_noise.yaml"
SEED = 64
DURATION = 200.0


def _run(controller_params=None) -> tuple[float, float]:
    sc = dataclasses.replace(Scenario.load(EXP6), seed=SEED)
    r = simulate(sc, duration=DURATION, controller_params=controller_params)
    e = r.error_ned
    return float(np.hypot(e[:, 0], e[:, 1]).max()), float(np.degrees(np.abs(e[:, 2])).max())


def test_exp6_seed64_holds_with_rate_aware_allocation() -> None:
    horiz, head = _run()
    print(f"\nexp6 seed {SEED}, first {DURATION:g} s: max {horiz:.2f} m, {head:.2f} deg")
    assert horiz < 15.0
    assert head < 10.0


def test_exp6_seed64_is_lost_with_a_rate_blind_allocation(monkeypatch: pytest.MonkeyPatch) -> None:
    """The seed still exercises the mechanism: drop the rate awareness, add the bias on
    top of the minimum-norm split as before (not as a floor) and lift the heading-error
    and yaw-moment limits (which also bound the yaw demand: with the heading-error limit
    this run peaks at 34 m), and it is lost."""
    blind = Allocator.allocate

    def rate_blind(self, tau_d, current_angle=None, current_fraction=None, period=None):
        return blind(self, tau_d, current_angle)

    monkeypatch.setattr(Allocator, "allocate", rate_blind)
    init = Allocator.__init__

    def bias_as_offset(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self._k[_K_FLOOR] = 0.0  # the bias step t_b on top of the minimum-norm split

    monkeypatch.setattr(Allocator, "__init__", bias_as_offset)
    cp = dataclasses.replace(
        load_lqg(EXP6.parents[1] / "controller" / "lqg.yaml"), heading_error_limit=None, yaw_moment_limit=None
    )
    horiz, _ = _run(cp)
    assert horiz > 50.0
