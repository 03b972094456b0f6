"""The fidelity table (tools/fidelity.py): ShipX path within 5 %, wind exact, known misses listed.

Runs from the repository's compact ShipX copy (no .mat needed).  The misses below are the
project's known gaps, measured and written to results/fidelity.md by ``make fidelity``;
the test fails if a row leaves or joins the list, so a fix (or a regression) has to
update it deliberately.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

#: Rows outside their band, with the reason (docs/decisions.md, 2026-12-15).
KNOWN_MISSES = {
    # parametric hull: reflection-only drift has no motion-induced added resistance (ShipX's
    # surge peak near 1.1-1.2 rad/s) and the wrong yaw sign in stern-quartering seas
    "mean drift X, waves from 45 deg, parametric",
    "mean drift X, waves from 90 deg, parametric",
    "mean drift X, waves from 180 deg, parametric",
    "mean drift X, waves from 270 deg, parametric",
    "mean drift X, waves from 315 deg, parametric",
    "mean drift N, waves from 135 deg, parametric",
    "mean drift N, waves from 225 deg, parametric",
    # asymmetric parametric hull (config/vessel/supply_wave_hull.yaml, fitted at Tp 10 s): the
    # bow-quartering surge drift is 0.43 of ShipX (no motion-induced drift along the direction
    # of propagation); the stern-quartering yaw keeps the reflection sign; ShipX's negative
    # following-sea surge drift contradicts Maruo's theorem (docs/decisions.md 2026-12-20)
    "mean drift X, waves from 45 deg, parametric_hull",
    "mean drift X, waves from 315 deg, parametric_hull",
    "mean drift X, waves from 180 deg, parametric_hull",
    "mean drift N, waves from 135 deg, parametric_hull",
    "mean drift N, waves from 225 deg, parametric_hull",
    # wave-frequency motion model (one frequency's added mass and damping, no roll coupling)
    "motion RAO surge (m/m), waves from 180 deg, 0.80 rad/s",
    "motion RAO surge (m/m), waves from 135 deg, 0.80 rad/s",
    "motion RAO surge (m/m), waves from 45 deg, 0.80 rad/s",
    "motion RAO yaw (rad/m), waves from 135 deg, 0.50 rad/s",
    "motion RAO yaw (rad/m), waves from 135 deg, 0.63 rad/s",
    "motion RAO yaw (rad/m), waves from 90 deg, 0.50 rad/s",
    "motion RAO yaw (rad/m), waves from 90 deg, 0.63 rad/s",
    "motion RAO yaw (rad/m), waves from 90 deg, 0.80 rad/s",
    # the thesis's current load: linear damping D nu_r on top of the cross-flow drag
    "current load X, from 0 deg, simulator (eq. 20)",
    "current load X, from 45 deg, simulator (eq. 20)",
    "current load Y, from 45 deg, simulator (eq. 20)",
    "current load Y, from 90 deg, simulator (eq. 20)",
}


@pytest.fixture(scope="module")
def tool():
    spec = importlib.util.spec_from_file_location("fidelity_tool", REPO / "tools" / "fidelity.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def rows(tool):
    vp = tool.load_vessel(tool.VESSEL)
    return tool.drift_rows(vp) + tool.motion_rows(vp) + tool.wind_rows(vp) + tool.current_rows(vp)


def test_shipx_full_spectrum_mean_drift_in_other_sea_states(tool):
    """Tp 8 / 12 s long-crested and Tp 10 s short-crested (s = 2): within 5 % everywhere."""
    sel = tool.shipx_sea_state_rows()
    assert len(sel) == 3 * 3 * 8
    for r in sel:
        assert r["band"] == 0.05 and r["pass"], r


def test_rows_have_the_documented_fields(rows):
    for r in rows:
        assert set(r) == {"quantity", "reference", "project", "ratio", "band", "pass"}
    assert sum("mean drift" in r["quantity"] for r in rows) == 4 * 3 * 8


def test_shipx_path_within_5_percent_over_its_band(rows):
    sel = [r for r in rows if r["quantity"].endswith("shipx, ShipX over the realised band")]
    assert len(sel) == 24
    for r in sel:
        assert r["band"] == 0.05 and r["pass"], r


def test_wind_coefficients_match_blendermann(rows):
    sel = [r for r in rows if r["quantity"].startswith("wind")]
    assert sel and all(r["pass"] for r in sel)


def test_parametric_drift_signs_in_beam_and_bow_quartering_seas(rows):
    by = {r["quantity"]: r for r in rows}
    for d in (45, 90, 270, 315):
        r = by[f"mean drift Y, waves from {d} deg, parametric"]
        assert r["pass"] and r["ratio"] > 0.7, r


def test_misses_are_exactly_the_known_ones(rows):
    failed = {r["quantity"] for r in rows if not r["pass"]}
    assert failed == KNOWN_MISSES, (sorted(failed - KNOWN_MISSES), sorted(KNOWN_MISSES - failed))


def test_asymmetric_hull_gets_beam_sea_surge_drift_the_symmetric_one_cannot(rows):
    """Beam seas: a fore-aft symmetric hull has no surge drift; ShipX has -1.6e4 N."""
    for d in (90, 270):
        sym = next(r for r in rows if r["quantity"] == f"mean drift X, waves from {d} deg, parametric")
        hull = next(r for r in rows if r["quantity"] == f"mean drift X, waves from {d} deg, parametric_hull")
        assert not sym["pass"] and hull["pass"] and hull["project"] < 0.0, (sym, hull)
