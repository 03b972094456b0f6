"""Thrust loss in the other azimuth's jet (dp_core.thruster_interaction) and the rated file."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from dp_core.thruster_interaction import tandem_ratio
from dp_core.thrusters import AzimuthThrusters, load_thrusters

REPO = Path(__file__).resolve().parents[2]
RATED = REPO / "config" / "thrusters" / "supply_rated.yaml"


def test_tandem_ratio_limits():
    assert tandem_ratio(65.0, 2.8) == pytest.approx(1.0 - 0.8 ** ((65.0 / 2.8) ** (2.0 / 3.0)))
    assert tandem_ratio(1e-3, 2.8) < 0.01  # touching: the downstream unit gives almost nothing
    assert tandem_ratio(1e4, 2.8) > 0.999  # far apart: no loss
    ratios = [tandem_ratio(65.0, 2.8, p) for p in (0.0, 5.0, 10.0, 30.0, 90.0)]
    assert all(a < b for a, b in itertools.pairwise(ratios)) and ratios[-1] > 0.999


def test_rated_file_ratings():
    p = load_thrusters(RATED)
    np.testing.assert_allclose(p.max_thrust, [363e3, 206e3])
    np.testing.assert_allclose(p.power, [2200e3, 1200e3])
    assert 0.14 < p.max_thrust[0] / p.power[0] < 0.18  # kN/kW of a ducted azimuth
    assert load_thrusters(REPO / "config" / "thrusters" / "azimuths.yaml").interaction is None


def test_jet_on_the_other_unit_costs_thrust():
    p = load_thrusters(RATED)
    thr = AzimuthThrusters(p)
    # aft unit ahead, forward unit to starboard: neither jet on the other
    thr.reset((1.0, 1.0), (0.0, math.pi / 2))
    clear = thr.step((1.0, 1.0), (0.0, math.pi / 2), 0.05)
    np.testing.assert_allclose(clear[:2], [363e3, 206e3], rtol=1e-4)  # 90 deg off: ratio 0.99997
    thr.reset((1.0, 1.0), (0.0, 0.0))  # forward unit ahead: its jet runs aft onto the aft unit
    tandem = thr.step((1.0, 1.0), (0.0, 0.0), 0.05)
    t0 = tandem_ratio(65.0, 2.2)
    # (the forward unit is in no jet: the aft one points away, ratio 0.99999)
    assert tandem[0] == pytest.approx(363e3 * t0 + 206e3, rel=1e-5)
    thr.reset((1.0, 1.0), (math.pi, math.pi))  # aft unit astern: jet forward onto the forward unit
    astern = thr.step((1.0, 1.0), (math.pi, math.pi), 0.05)
    assert astern[0] == pytest.approx(-(363e3 + 206e3 * tandem_ratio(65.0, 2.8)), rel=1e-5)
