"""Wind feed-forward (dp_core.feedforward), the anemometer model and their use in the LQG loop."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from controller_files import controller_text

from dp_core.config import ConfigError, Section
from dp_core.environment import Environment
from dp_core.environment.wind import Wind, WindParams
from dp_core.feedforward import WindFeedForward, WindFeedForwardParams
from dp_core.lqg import LQGController, load_lqg
from dp_core.metrics import evaluate
from dp_core.sensors import Anemometer, AnemometerParams, WindReading, load_sensors
from dp_core.simulate import Scenario, simulate
from dp_core.vessel import Vessel
from dp_core.vessel_params import load_vessel

REPO = Path(__file__).resolve().parents[2]
VP = load_vessel(REPO / "config" / "vessel" / "supply.yaml")
DEG = math.pi / 180.0


def _steady_wind(direction_from: float, speed: float = 30.0) -> Wind:
    return Wind(WindParams(mean_speed=speed, direction_from=direction_from, gusts=False), VP)


@pytest.mark.parametrize("direction_deg", [0.0, 45.0, 100.0, 180.0, 260.0])
def test_model_load_equals_the_environment_wind_load(direction_deg):
    wind = _steady_wind(math.radians(direction_deg))
    ff = WindFeedForward(WindFeedForwardParams(), VP, 0.1)
    eta, nu = np.array([0.0, 0.0, 0.3]), np.array([0.2, -0.1, 0.0])
    speed, angle = wind.relative_wind(0.0, eta, nu)
    np.testing.assert_allclose(ff.load(speed, angle), wind.force(0.0, eta, nu), rtol=1e-12)
    # the anemometer's view from the air velocity over ground gives the same relative wind
    np.testing.assert_allclose(
        Wind.relative_wind_from_air(wind.velocity_ned(0.0), eta[2], nu), (speed, angle), rtol=1e-12
    )


def test_filter_is_a_first_order_lag_from_the_first_reading():
    ff = WindFeedForward(WindFeedForwardParams(filter_time=2.0, gain=0.5), VP, 0.1)
    np.testing.assert_array_equal(ff.step(), np.zeros(3))  # nothing measured yet
    ff.measure(20.0, 0.5)
    first = ff.load(20.0, 0.5)
    np.testing.assert_allclose(ff.step(), 0.5 * first)  # starts at the reading
    ff.measure(25.0, 0.5)
    target = ff.load(25.0, 0.5)
    out = [ff.step() for _ in range(20)]  # 2 s = one time constant
    np.testing.assert_allclose(out[-1], 0.5 * (target + (first - target) * math.exp(-1.0)), rtol=1e-9)
    ff.reset()
    np.testing.assert_array_equal(ff.step(), np.zeros(3))


def test_bad_settings():
    for kw in (
        {"gain": 0.0},
        {"gain": 1.5},
        {"filter_time": -1.0},
        {"vessel_type": "yacht"},
        {"rho_air": 0.0},
    ):
        with pytest.raises(ValueError):
            WindFeedForwardParams(**kw)
    with pytest.raises(ValueError, match="dt"):
        WindFeedForward(WindFeedForwardParams(), VP, 0.0)
    with pytest.raises(ValueError, match="windage"):
        WindFeedForward(
            WindFeedForwardParams(),
            SimpleNamespace(area_frontal_wind=0.0, area_lateral_wind=1.0, loa=1.0),
            0.1,
        )
    ff = WindFeedForward(WindFeedForwardParams(), VP, 0.1)
    with pytest.raises(ValueError, match="relative wind"):
        ff.measure(math.nan, 0.0)
    with pytest.raises(ValueError, match="relative wind"):
        ff.measure(-1.0, 0.0)


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("gain: 0.0", "gain"),
        ("gain: 2.0", "gain"),
        ("filter_time: {value: 2.0, unit: m}", "filter_time"),
        ("filter_time: {value: -2.0, unit: s}", "filter_time"),
        ("vessel_type: yacht", "vessel_type"),
        ("centroid_ratio: 0.7", "centroid_ratio"),
        ("gains: 1.0", "gains"),
    ],
)
def test_bad_yaml_names_the_key(text, key):
    sec = Section(yaml.safe_load(text), "lqg.yaml", "wind_feedforward")
    with pytest.raises(ConfigError, match=rf"^lqg.yaml: wind_feedforward.{key}: "):
        WindFeedForwardParams.from_section(sec)


def test_shipped_controller_file_has_the_feedforward_and_enabled_false_turns_it_off(tmp_path):
    p = load_lqg(REPO / "config" / "controller" / "lqg.yaml")
    assert p.wind_feedforward is not None and p.wind_feedforward.gain == 1.0
    text = controller_text("lqg.yaml").replace("  enabled: true", "  enabled: false")
    (tmp_path / "lqg.yaml").write_text(text)
    assert load_lqg(tmp_path / "lqg.yaml").wind_feedforward is None
    with pytest.raises(ValueError, match="windage"):
        LQGController(np.eye(3) * 1e7, np.eye(3) * 1e5, p)


def test_anemometer_noise_statistics_and_dropouts():
    a = Anemometer(AnemometerParams(sigma_speed_fraction=0.05, sigma_direction=3 * DEG), seed=4)
    r = [a.measure(0.1 * k, 20.0, 0.4) for k in range(4000)]
    speed = np.array([x.speed for x in r])
    angle = np.array([x.angle for x in r])
    assert speed.mean() == pytest.approx(20.0, rel=0.005)
    assert speed.std() == pytest.approx(1.0, rel=0.05)
    assert angle.mean() == pytest.approx(0.4, abs=0.005)
    assert angle.std() == pytest.approx(3 * DEG, rel=0.05)
    quiet = Anemometer(AnemometerParams(enabled_noise=False), seed=4)
    assert quiet.measure(0.0, 20.0, 3.2) == WindReading(20.0, pytest.approx(3.2 - 2 * math.pi))
    lossy = Anemometer(AnemometerParams(dropout_probability=0.5), seed=4)
    lost = sum(lossy.measure(0.0, 5.0, 0.0) is None for _ in range(2000))
    assert 900 < lost < 1100
    with pytest.raises(ValueError, match="speed"):
        a.measure(0.0, -1.0, 0.0)
    with pytest.raises(ValueError):
        AnemometerParams(sigma_speed_fraction=1.0)
    with pytest.raises(ValueError):
        AnemometerParams(rate_hz=0.0)


def test_shipped_sensor_file_has_the_anemometer():
    sp = load_sensors(REPO / "config" / "sensors" / "pb200.yaml")
    assert sp.anemometer.rate_hz == 2.0 and sp.anemometer.sigma_direction == pytest.approx(3 * DEG)
    assert not sp.without_noise().anemometer.enabled_noise


def test_environment_apparent_wind_ramps_like_the_load():
    sec = Section(
        {
            "ramp": {"value": 100.0, "unit": "s"},
            "wind": {"mean_speed": {"value": 40.0, "unit": "kn"}, "gusts": False},
        },
        "scen.yaml",
        "environment",
    )
    env = Environment.from_section(sec, VP, seed=1)
    eta, nu = np.zeros(3), np.zeros(3)
    ff = WindFeedForward(WindFeedForwardParams(), VP, 0.1)
    for t in (0.0, 30.0, 50.0, 150.0):
        speed, angle = env.apparent_wind(t, eta, nu)
        np.testing.assert_allclose(ff.load(speed, angle), env.forces(t, eta, nu).wind, rtol=1e-9, atol=1e-9)
    calm = Environment.from_section(Section({}, "scen.yaml", "environment"), VP, seed=1)
    assert calm.apparent_wind(10.0, eta, nu) is None
    np.testing.assert_array_equal(calm.air_velocity_ned(10.0), np.zeros(2))


def test_controller_opposes_the_estimated_wind_and_tells_the_observer():
    vessel = Vessel(VP)
    base = load_lqg(REPO / "config" / "controller" / "lqg.yaml")
    base = dataclasses.replace(base, estimator=dataclasses.replace(base.estimator, initial_fixes=1))
    with_ff = LQGController(vessel.M, vessel.D, base, windage=VP)
    without = LQGController(vessel.M, vessel.D, dataclasses.replace(base, wind_feedforward=None))
    gps, gyro = SimpleNamespace(north=0.0, east=0.0), SimpleNamespace(psi=0.0)
    wind = WindReading(30.0, math.radians(40.0))
    expected = with_ff.wind_feedforward.load(wind.speed, wind.angle)
    a = with_ff.step(gps, gyro, np.zeros(3), wind)
    b = without.step(gps, gyro, np.zeros(3), wind)  # no feed-forward: the reading is unused
    np.testing.assert_allclose(a, b - expected, rtol=1e-9, atol=1e-3)
    with_ff.report_applied(a, False)
    # the observer's input is the thrust plus the feed-forward estimate, i.e. the feedback part
    np.testing.assert_allclose(with_ff._tau_applied, b, rtol=1e-9, atol=1e-3)
    with pytest.raises(ValueError, match=r"wind\.speed"):
        with_ff.step(gps, gyro, np.zeros(3), WindReading(math.inf, 0.0))


def test_feedforward_cuts_the_gust_driven_heading_error(tmp_path):
    """exp5 (storm, no sensor noise) with and without the feed-forward, batch, 900 s."""
    sc = Scenario.load(REPO / "config" / "scenarios" / "exp5_full_environment.yaml")
    on = evaluate(simulate(sc, duration=900.0), warmup=300.0)
    text = controller_text("lqg.yaml").replace("  enabled: true", "  enabled: false")
    (tmp_path / "lqg.yaml").write_text(text)
    no_ff = dataclasses.replace(sc, files={**sc.files, "controller": tmp_path / "lqg.yaml"})
    off = evaluate(simulate(no_ff, duration=900.0), warmup=300.0)
    print(
        f"\nexp5 0-900 s heading RMS: feed-forward {on['heading_rms_deg']:.2f} deg, "
        f"without {off['heading_rms_deg']:.2f} deg"
    )
    assert on["heading_rms_deg"] < 0.8 * off["heading_rms_deg"]
