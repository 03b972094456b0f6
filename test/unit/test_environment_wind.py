"""Wind field and wind loads, thesis eq. 23-25 (dp_core.environment.wind)."""

import itertools
import math
import types

import numpy as np
import pytest
from scipy.signal import welch

from dp_core.config import ConfigError, Section
from dp_core.environment.spectra import GUST_SPECTRA
from dp_core.environment.wind import BLENDERMANN, Wind, WindParams

RHO_AIR = 1.226
A_F, A_L, LOA = 300.0, 850.0, 88.0


@pytest.fixture
def vessel():
    """Stand-in for dp_core.vessel_params.VesselParams with the fields the wind model reads."""
    return types.SimpleNamespace(area_frontal_wind=A_F, area_lateral_wind=A_L, loa=LOA)


def steady(speed, direction_from, **kw):
    return WindParams(mean_speed=speed, direction_from=direction_from, gusts=False, **kw)


def test_head_wind_pushes_vessel_astern(vessel):
    """Wind from the north on a north-facing vessel: X = -1/2 rho V^2 CD_lAF(0) A_F, Y = N = 0."""
    V = 20.0
    wind = Wind(steady(V, 0.0), vessel)
    X, Y, N = wind.force(0.0, np.zeros(3), np.zeros(3))
    assert X == pytest.approx(-0.5 * RHO_AIR * V**2 * 0.55 * A_F, rel=1e-12)
    assert abs(Y) < 1e-9 and abs(N) < 1e-9
    np.testing.assert_allclose(wind.velocity_ned(5.0), [-V, 0.0], atol=1e-12)
    assert wind.relative_wind(0.0, np.zeros(3), np.zeros(3)) == pytest.approx((V, 0.0))


def test_following_wind_uses_stern_coefficient(vessel):
    V = 15.0
    X, _, _ = Wind(steady(V, math.pi), vessel).force(0.0, np.zeros(3), np.zeros(3))
    assert X == pytest.approx(0.5 * RHO_AIR * V**2 * 0.80 * A_F, rel=1e-12)


def test_beam_wind_from_starboard_pushes_to_port(vessel):
    """Wind from the east on a north-facing vessel: gamma_rw = -pi/2, C_Y = -CD_t, C_N = s_L/L * C_Y."""
    V = 25.0
    wind = Wind(steady(V, math.pi / 2, centroid_ratio=0.1), vessel)
    X, Y, N = wind.force(0.0, np.zeros(3), np.zeros(3))
    q = 0.5 * RHO_AIR * V**2
    assert wind.relative_wind(0.0, np.zeros(3), np.zeros(3))[1] == pytest.approx(-math.pi / 2)
    assert abs(X) < 1e-6 * q * A_F
    assert Y == pytest.approx(-q * 0.90 * A_L, rel=1e-12)
    assert N == pytest.approx(-q * 0.10 * 0.90 * A_L * LOA, rel=1e-12)  # bow pushed to port


def test_oblique_wind_matches_eq_23_by_hand(vessel):
    """Wind 45 deg on the starboard bow of a vessel heading 100 deg (Blendermann type 11 by hand)."""
    V, psi = 30.0, math.radians(100.0)
    wind = Wind(steady(V, psi + math.pi / 4, centroid_ratio=0.1), vessel)
    eta = np.array([10.0, -5.0, psi])
    X, Y, N = wind.force(0.0, eta, np.zeros(3))
    # gamma_rw = -45 deg; CD_l = 0.55 * 300/850; den = 1 - 0.55/2 * (1 - CD_l/0.90) * sin^2(-90 deg)
    cd_l = 0.55 * A_F / A_L
    den = 1 - 0.275 * (1 - cd_l / 0.90)
    cx = -0.55 * math.cos(math.pi / 4) / den
    cy = -0.90 * math.sin(math.pi / 4) / den
    cn = (0.1 - 0.18 * (math.pi / 4 - math.pi / 2)) * cy
    q = 0.5 * RHO_AIR * V**2
    np.testing.assert_allclose([X, Y, N], [q * cx * A_F, q * cy * A_L, q * cn * A_L * LOA], rtol=1e-12)
    assert X < 0 and Y < 0 and N < 0


def test_relative_wind_includes_vessel_velocity(vessel):
    """Calm air, vessel moving ahead at 2 m/s: a 2 m/s head wind."""
    wind = Wind(WindParams(mean_speed=0.0, gusts=True), vessel)
    X, Y, N = wind.force(0.0, np.array([0.0, 0.0, 1.0]), np.array([2.0, 0.0, 0.0]))
    assert X == pytest.approx(-0.5 * RHO_AIR * 4.0 * 0.55 * A_F, rel=1e-12)
    assert abs(Y) < 1e-9 and abs(N) < 1e-9
    # vessel drifting to starboard at the wind's speed in a beam wind from port: no load
    wind = Wind(steady(3.0, -math.pi / 2), vessel)  # from the west on a north-facing vessel
    assert np.allclose(wind.force(0.0, np.zeros(3), np.array([0.0, 3.0, 0.0])), 0.0, atol=1e-9)


def test_wind_from_north_on_east_facing_vessel_comes_from_port(vessel):
    wind = Wind(steady(10.0, 0.0), vessel)
    eta = np.array([0.0, 0.0, math.pi / 2])
    assert wind.relative_wind(0.0, eta, np.zeros(3))[1] == pytest.approx(math.pi / 2)
    X, Y, _ = wind.force(0.0, eta, np.zeros(3))
    assert Y > 0 and abs(X) < 1e-6 * abs(Y)  # pushed to starboard = south


def test_coefficients_are_odd_in_sway_and_yaw():
    c = BLENDERMANN["offshore_supply"]
    for g in np.linspace(0.05, 3.1, 12):
        cx_p, cy_p, cn_p = c.coefficients(g, A_F, A_L, 0.1)
        cx_m, cy_m, cn_m = c.coefficients(-g, A_F, A_L, 0.1)
        assert cx_p == pytest.approx(cx_m) and cy_p == pytest.approx(-cy_m) and cn_p == pytest.approx(-cn_m)


@pytest.mark.parametrize("name", sorted(GUST_SPECTRA))
def test_gust_psd_matches_target_spectrum(vessel, name):
    """Welch PSD of a 6-h gust record, integrated in 1/3-decade bands, within 20 % of the target."""
    u10 = 20.0
    p = WindParams(mean_speed=u10, spectrum=name, n_components=120, gust_omega_min=0.005, gust_omega_max=2.0)
    wind = Wind(p, vessel, seed=7)
    fs = 2.0
    t = np.arange(0.0, 6 * 3600.0, 1 / fs)
    u = wind.gust(t)
    f, pxx = welch(u, fs=fs, nperseg=8192)
    w, s_est = 2 * math.pi * f, pxx / (2 * math.pi)  # per rad/s
    target = GUST_SPECTRA[name]
    edges = np.geomspace(0.01, 1.5, 8)  # energetic band, 1/3-decade-ish bands
    rows = []
    for lo, hi in itertools.pairwise(edges):
        m = (w >= lo) & (w < hi)
        est = np.trapezoid(s_est[m], w[m])
        ww = np.linspace(w[m][0], w[m][-1], 400)
        ref = np.trapezoid(target(ww, u10), ww)
        rows.append((lo, hi, est, ref))
    print(f"\n{name}: band (rad/s)  estimated  target (m/s)^2")
    for lo, hi, est, ref in rows:
        print(f"  {lo:6.3f}-{hi:6.3f}  {est:9.4f}  {ref:9.4f}")
    for lo, hi, est, ref in rows:
        assert est == pytest.approx(ref, rel=0.20), (lo, hi)
    # total variance of the realisation = band variance of the spectrum
    ww = np.geomspace(0.005, 2.0, 20001)
    assert np.var(u) == pytest.approx(np.trapezoid(target(ww, u10), ww), rel=0.10)


def test_speed_and_direction_vary_slowly_and_deterministically(vessel):
    p = WindParams(mean_speed=15.0, direction_from=1.0, speed_std=1.0, direction_std=0.1)
    a, b, c = Wind(p, vessel, seed=1), Wind(p, vessel, seed=1), Wind(p, vessel, seed=2)
    times = [0.0, 17.3, 600.0, 3600.0]
    sa = [a.speed_direction(t) for t in times]
    assert sa == [b.speed_direction(t) for t in reversed(times)][::-1]  # order of calls does not matter
    assert sa != [c.speed_direction(t) for t in times]
    t = np.arange(0.0, 4 * 3600.0, 5.0)
    sd = np.array([a.speed_direction(x) for x in t])
    assert np.all(sd[:, 0] >= 0.0)
    assert abs(np.mean(sd[:, 1]) - 1.0) < 0.15
    assert 0.01 < np.std(sd[:, 1]) < 0.2
    # the slow direction has the configured Gauss-Markov variance (99 % of it realised)
    assert a.slow_direction.variance == pytest.approx(0.01 * 0.987, rel=0.01)


def test_gust_switch_does_not_change_slow_variation(vessel):
    on = Wind(WindParams(mean_speed=10.0, direction_std=0.1, gusts=True), vessel, seed=4)
    off = Wind(WindParams(mean_speed=10.0, direction_std=0.1, gusts=False), vessel, seed=4)
    assert on.speed_direction(123.0)[1] == off.speed_direction(123.0)[1]
    assert on.speed_direction(123.0)[0] != off.speed_direction(123.0)[0]


def test_shape_checks(vessel):
    wind = Wind(steady(5.0, 0.0), vessel)
    with pytest.raises(ValueError):
        wind.force(0.0, np.zeros(2), np.zeros(3))


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"mean_speed": -1.0}, "mean_speed"),
        ({"mean_speed": 5.0, "spectrum": "davenport"}, "spectrum"),
        ({"mean_speed": 5.0, "vessel_type": "yacht"}, "vessel_type"),
        ({"mean_speed": 5.0, "n_components": 0}, "n_components"),
    ],
)
def test_params_reject_bad_values(kw, match):
    with pytest.raises(ValueError, match=match):
        WindParams(**kw)


def test_from_section_reads_units_and_rejects_bad_input():
    sec = Section(
        {
            "mean_speed": {"value": 60, "unit": "kn", "source": "thesis"},
            "direction_from": {"value": 90, "unit": "deg"},
            "spectrum": "norsok",
            "direction_std": {"value": 5, "unit": "deg"},
        },
        "scen.yaml",
        "environment.wind",
    )
    p = WindParams.from_section(sec)
    assert p.mean_speed == pytest.approx(60 * 1852 / 3600)
    assert p.direction_from == pytest.approx(math.pi / 2)
    assert p.direction_std == pytest.approx(math.radians(5))
    assert p.spectrum == "norsok"
    bad = [
        ({"mean_speed": {"value": 10, "unit": "m/s"}, "spectrum": "kaimal"}, "environment.wind.spectrum"),
        ({"mean_speed": {"value": 10, "unit": "m"}}, "environment.wind.mean_speed"),
        ({"mean_speed": {"value": -3, "unit": "m/s"}}, "environment.wind.mean_speed"),
        ({"mean_speed": {"value": 10, "unit": "m/s"}, "speed": 3}, "environment.wind.speed"),
        (
            {
                "mean_speed": {"value": 10, "unit": "m/s"},
                "gust_omega_min": {"value": 1.0, "unit": "rad/s"},
                "gust_omega_max": {"value": 0.5, "unit": "rad/s"},
            },
            "environment.wind.gust_omega_max",
        ),
    ]
    for data, key in bad:
        with pytest.raises(ConfigError, match=f"^scen.yaml: {key}: "):
            WindParams.from_section(Section(data, "scen.yaml", "environment.wind"))
