"""The ShipX load path: compact .npz copy, scenario option, equality with the MSS .mat."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml
from mss_data import SUPPLY_MAT, needs_mat

from dp_core.config import ConfigError, Section
from dp_core.environment import Environment
from dp_core.environment.shipx import load_shipx
from dp_core.environment.wave_loads import MssWaveLoads, ParametricWaveLoads
from dp_core.mss import load_mss_motion_data, load_mss_wave_data
from dp_core.simulate import Scenario, build
from dp_core.vessel_params import load_vessel

REPO = Path(__file__).resolve().parents[2]
NPZ = REPO / "config" / "vessel" / "supply_shipx.npz"
SCENARIO = REPO / "config" / "scenarios" / "exp5_full_environment_shipx.yaml"


def test_compact_copy_is_small_and_complete():
    assert NPZ.stat().st_size < 2 * 1024 * 1024
    wave, motion = load_shipx(NPZ)
    assert wave.force_amp.shape == wave.drift.shape == motion.motion_amp.shape == (3, 36, 36)
    assert motion.added_mass.shape == (36, 3, 3)
    assert wave.yaw_drift_mirror_fixed


@needs_mat
def test_compact_copy_equals_mat():
    wave, motion = load_shipx(NPZ)
    ref_w, ref_m = load_mss_wave_data(SUPPLY_MAT), load_mss_motion_data(SUPPLY_MAT)
    for key in ("freqs", "headings", "force_amp", "force_phase", "drift"):
        np.testing.assert_array_equal(getattr(wave, key), getattr(ref_w, key), err_msg=key)
    for key in ("motion_amp", "motion_phase", "added_mass", "damping"):
        np.testing.assert_array_equal(getattr(motion, key), getattr(ref_m, key), err_msg=key)
    # A(w_min) and B + Bv at w_min are the shipped vessel's M_A and D
    vp = load_vessel(REPO / "config" / "vessel" / "supply.yaml")
    np.testing.assert_allclose(motion.added_mass[0], vp.M_A, rtol=1e-6, atol=1e-3)
    np.testing.assert_allclose(motion.damping[0], vp.D, rtol=1e-6, atol=1e-3)


def test_scenario_selects_shipx_loads():
    sc = Scenario.load(SCENARIO)
    env_s = build(sc)["environment"]
    model = env_s.waves.load_model
    assert isinstance(model, MssWaveLoads)
    base = Scenario.load(REPO / "config" / "scenarios" / "exp5_full_environment.yaml")
    env_p = build(base)["environment"]
    assert isinstance(env_p.waves.load_model, ParametricWaveLoads)
    # same sea, different tables: mean drift differs, the sea state does not
    w_s, w_p = env_s.waves, env_p.waves
    np.testing.assert_array_equal(w_s.components.amplitude, w_p.components.amplitude)
    assert not np.allclose(w_s.mean_drift(0.0), w_p.mean_drift(0.0), rtol=0.05)


def _env(tmp_path: Path, waves: dict) -> Section:
    (tmp_path / "scenario.yaml").write_text("")
    base = {"hs": {"value": 3.0, "unit": "m"}, "tp": {"value": 9.0, "unit": "s"}}
    return Section({"waves": {**base, **waves}}, str(tmp_path / "scenario.yaml"), "scenario.environment")


@pytest.mark.parametrize(
    ("waves", "match"),
    [
        ({"model": "wamit"}, r"environment\.waves\.model: .*parametric, parametric_hull, shipx"),
        ({"model": "shipx"}, r"environment\.waves\.shipx_file: missing"),
        ({"model": "shipx", "shipx_file": "nope.npz"}, r"shipx_file: file not found: nope.npz"),
        ({"model": "parametric", "shipx_file": "x.npz"}, r"shipx_file: only allowed with model: shipx"),
        ({"shipx_file": "x.npz"}, r"shipx_file: only allowed with a model: key .*vessel\.wave_loads"),
        ({"hull_file": "h.yaml"}, r"hull_file: only allowed with a model: key"),
    ],
)
def test_bad_load_model_is_one_line(tmp_path, waves, match):
    vp = load_vessel(REPO / "config" / "vessel" / "supply.yaml")
    with pytest.raises(ConfigError, match=match) as info:
        Environment.from_section(_env(tmp_path, waves), vp, seed=1)
    assert "\n" not in str(info.value)


def test_supply_vessel_defaults_to_shipx(tmp_path):
    """Without ``model`` the supply vessel file's ``wave_loads`` (ShipX) chooses; a scenario's
    own ``model`` wins; a vessel file without ``wave_loads`` gives the parametric hull."""
    vp = load_vessel(REPO / "config" / "vessel" / "supply.yaml")
    assert isinstance(Environment.from_section(_env(tmp_path, {}), vp, seed=1).waves.load_model, MssWaveLoads)
    own = Environment.from_section(_env(tmp_path, {"model": "parametric"}), vp, seed=1)
    assert isinstance(own.waves.load_model, ParametricWaveLoads)
    bare = dataclasses.replace(vp, wave_loads=None)
    assert isinstance(
        Environment.from_section(_env(tmp_path, {}), bare, seed=1).waves.load_model, ParametricWaveLoads
    )
    # the same tables as a scenario naming the vessel's file itself
    named = {"model": "shipx", "shipx_file": str(REPO / "config" / "vessel" / "supply_shipx.npz")}
    w_default = Environment.from_section(_env(tmp_path, {}), vp, seed=1).waves
    w_named = Environment.from_section(
        _env(tmp_path, {**named, "mean_drift": "full_spectrum"}), vp, seed=1
    ).waves
    np.testing.assert_array_equal(w_default.mean_drift(0.7), w_named.mean_drift(0.7))
    # the vessel's default adds the drift outside the realised band; a scenario's model alone does not
    w_band = Environment.from_section(_env(tmp_path, named), vp, seed=1).waves
    assert w_default.full_spectrum_drift and not w_band.full_spectrum_drift


@pytest.mark.parametrize(
    ("wave_loads", "match"),
    [
        ({}, r"supply.yaml: vessel\.wave_loads\.model: missing"),
        ({"model": "wamit"}, r"vessel\.wave_loads\.model: must be one of"),
        ({"model": "shipx"}, r"vessel\.wave_loads\.shipx_file: missing"),
        ({"model": "shipx", "shipx_file": "nope.npz"}, r"vessel\.wave_loads\.shipx_file: file not found"),
        (
            {"model": "parametric", "hull_file": "h.yaml"},
            r"wave_loads\.hull_file: only allowed with model: parametric_hull",
        ),
        ({"model": "parametric", "colour": "red"}, r"vessel\.wave_loads\.colour: unknown key"),
    ],
)
def test_bad_vessel_wave_loads_fail_at_load(tmp_path, wave_loads, match):
    data = yaml.safe_load((REPO / "config" / "vessel" / "supply.yaml").read_text())
    data["vessel"]["wave_loads"] = wave_loads
    bad = tmp_path / "supply.yaml"
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=match) as info:
        load_vessel(bad)
    assert "\n" not in str(info.value)


def test_bad_npz_names_missing_array(tmp_path):
    bad = tmp_path / "bad.npz"
    np.savez(bad, freqs=np.ones(3))
    with pytest.raises(ConfigError, match=r"bad.npz: headings: missing array"):
        load_shipx(bad)
