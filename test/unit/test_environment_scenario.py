"""Environment bundle and the scenario ``environment:`` mapping (dp_core.environment)."""

import math
import textwrap
import types

import numpy as np
import pytest

from dp_core.config import ConfigError, load_yaml
from dp_core.environment import EnvForces, Environment, ParametricWaveLoads, sub_seed

SCENARIO = """\
environment:
  current:
    speed: {value: 2.0, unit: kn, source: "thesis fig. 21"}
    direction_to: {value: 45, unit: deg, source: "test"}
  wind:
    mean_speed: {value: 60, unit: kn, source: "thesis fig. 21"}
    direction_from: {value: 30, unit: deg, source: "test"}
    spectrum: norsok
    direction_std: {value: 5, unit: deg, source: "test"}
  waves:
    hs: {value: 13, unit: ft, source: "thesis fig. 21"}
    tp: {value: 9, unit: s, source: "test"}
    direction_from: {value: 30, unit: deg, source: "test"}
    spreading: 2
    n_frequencies: 40
    n_directions: 5
"""


@pytest.fixture(scope="module")
def vessel():
    """Stand-in for dp_core.vessel_params.VesselParams (supply-vessel-like numbers)."""
    return types.SimpleNamespace(
        lpp=82.8,
        loa=88.0,
        beam=19.2,
        draft=6.0,
        mass=6.362e6,
        rho_water=1025.0,
        area_frontal_wind=300.0,
        area_lateral_wind=850.0,
    )


def _env_section(tmp_path, text, name="scen.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return load_yaml(path).section("environment", optional=True), str(path)


def test_full_environment_from_yaml(tmp_path, vessel):
    sec, _ = _env_section(tmp_path, SCENARIO)
    env = Environment.from_section(sec, vessel, seed=42)
    assert env.current is not None and env.wind is not None and env.waves is not None
    assert env.current.params.speed == pytest.approx(2 * 1852 / 3600)
    assert env.wind.params.mean_speed == pytest.approx(60 * 1852 / 3600)
    assert env.waves.params.hs == pytest.approx(13 * 0.3048)
    assert isinstance(env.waves.load_model, ParametricWaveLoads)
    out = env.forces(10.0, np.array([1.0, -2.0, 0.5]), np.zeros(3))
    assert isinstance(out, EnvForces)
    assert [a.shape for a in out] == [(3,), (3,), (3,), (3,), (2,)]
    np.testing.assert_allclose(out.waves, out.waves_first + out.waves_second)
    # the waves can be evaluated at another (the mean) pose; the wind stays at eta
    eta, mean = np.array([1.0, -2.0, 0.5]), np.array([40.0, 30.0, 0.8])
    moved = env.forces(10.0, eta, np.zeros(3), wave_eta=mean)
    at_mean = env.forces(10.0, mean, np.zeros(3))
    np.testing.assert_array_equal(moved.waves_first, at_mean.waves_first)
    np.testing.assert_array_equal(moved.waves_second, at_mean.waves_second)
    np.testing.assert_array_equal(moved.wind, out.wind)
    assert not np.allclose(moved.waves_first, out.waves_first)
    np.testing.assert_allclose(out.current_ned, 2 * 1852 / 3600 * np.array([1, 1]) / math.sqrt(2))
    # 60 kn from 30 deg on a vessel heading 0.5 rad (1.4 deg off the bow): pushed astern by
    # about the head-wind load 1/2 rho V^2 CD_lAF(0) A_F (gusts and the slow direction change it)
    head = 0.5 * 1.226 * (60 * 1852 / 3600) ** 2 * 0.55 * 300.0
    assert -2.0 * head < out.wind[0] < -0.4 * head
    assert abs(out.wind[1]) < 0.5 * head * 850 / 300


def test_parts_absent_or_disabled_are_off(tmp_path, vessel):
    text = SCENARIO.replace("  wind:\n", "  wind:\n    enabled: false\n")
    sec, _ = _env_section(tmp_path, text)
    env = Environment.from_section(sec, vessel, seed=1)
    assert env.wind is None and env.waves is not None
    out = env.forces(0.0, np.zeros(3), np.zeros(3))
    np.testing.assert_array_equal(out.wind, np.zeros(3))
    empty, _ = _env_section(tmp_path, "name: calm\n", "calm.yaml")
    calm = Environment.from_section(empty, vessel, seed=1)
    assert calm.current is None and calm.wind is None and calm.waves is None
    out = calm.forces(3.0, np.zeros(3), np.zeros(3))
    assert all(np.all(a == 0.0) for a in out)


def test_seeding_is_deterministic_and_separate_per_part(tmp_path, vessel):
    sec, _ = _env_section(tmp_path, SCENARIO)
    eta, nu = np.array([0.0, 0.0, 0.2]), np.zeros(3)
    a = Environment.from_section(sec, vessel, seed=7).forces(50.0, eta, nu)
    b = Environment.from_section(sec, vessel, seed=7).forces(50.0, eta, nu)
    c = Environment.from_section(sec, vessel, seed=8).forces(50.0, eta, nu)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert not np.allclose(a.waves, c.waves) and not np.allclose(a.wind, c.wind)
    # switching the wind off does not change the sea
    no_wind, _ = _env_section(
        tmp_path, SCENARIO.replace("  wind:\n", "  wind:\n    enabled: false\n"), "nw.yaml"
    )
    d = Environment.from_section(no_wind, vessel, seed=7).forces(50.0, eta, nu)
    np.testing.assert_array_equal(a.waves, d.waves)
    assert len({sub_seed(7, p) for p in ("current", "wind", "waves")}) == 3
    with pytest.raises(ValueError):
        sub_seed(-1, "wind")


def test_custom_wave_load_model_is_used(tmp_path, vessel):
    sec, _ = _env_section(tmp_path, SCENARIO)
    model = ParametricWaveLoads(82.8, 19.2, 6.0, 0.65)
    env = Environment.from_section(sec, vessel, seed=3, wave_load_model=model)
    assert env.waves.load_model is model


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("hs: {value: 13, unit: ft", "hs: {value: 0, unit: ft", "environment.waves.hs"),
        ("hs: {value: 13, unit: ft", "hs: {value: -2, unit: m", "environment.waves.hs"),
        ("tp: {value: 9, unit: s", "tp: {value: 0, unit: s", "environment.waves.tp"),
        ("tp: {value: 9, unit: s", "tp: {value: 9, unit: m", "environment.waves.tp"),
        ("spectrum: norsok", "spectrum: kaimal", "environment.wind.spectrum"),
        ("speed: {value: 2.0, unit: kn", "speed: {value: 2.0, unit: knots", "environment.current.speed"),
        ("n_directions: 5", "n_directions: 1", "environment.waves.n_directions"),
        ("  current:\n", "  currents: {}\n  current:\n", "environment.currents"),
    ],
)
def test_bad_parameters_name_file_and_key(tmp_path, vessel, old, new, key):
    assert old in SCENARIO
    sec, path = _env_section(tmp_path, SCENARIO.replace(old, new))
    with pytest.raises(ConfigError) as err:
        Environment.from_section(sec, vessel, seed=0)
    msg = str(err.value)
    assert msg.startswith(f"{path}: {key}: ")
    assert "\n" not in msg


def test_wave_params_without_building_the_environment(tmp_path, vessel):
    sec, _ = _env_section(tmp_path, SCENARIO)
    params = Environment.wave_params(sec)
    assert params is not None and params == Environment.from_section(sec, vessel, seed=1).waves.params
    off, _ = _env_section(
        tmp_path, SCENARIO.replace("  waves:\n", "  waves:\n    enabled: false\n"), "nw.yaml"
    )
    assert Environment.wave_params(off) is None
    calm, _ = _env_section(tmp_path, "scenario: {}\n", "calm.yaml")
    assert Environment.wave_params(calm) is None
