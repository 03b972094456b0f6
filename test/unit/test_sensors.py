"""GPS and gyrocompass models (thesis 2.2.4) and the local geodetic frame."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from dp_core.config import ConfigError
from dp_core.sensors import (
    Gps,
    GpsParams,
    GpsReading,
    Gyro,
    GyroParams,
    GyroReading,
    LocalFrame,
    SensorParams,
    load_sensors,
)

REPO = Path(__file__).resolve().parents[2]
DEFAULT = REPO / "config" / "sensors" / "pb200.yaml"
N_SAMPLES = 20_000

# WGS-84
A_WGS84 = 6378137.0
E2_WGS84 = 6.69437999014e-3


def gps_noise(gps: Gps, n: int, eta=(100.0, -50.0, 0.3)) -> np.ndarray:
    out = np.empty((n, 2))
    for i in range(n):
        r = gps.measure(i * gps.period, eta)
        out[i] = r.north - eta[0], r.east - eta[1]
    return out


# -- parameters ------------------------------------------------------------------
def test_default_file_is_pb200():
    p = load_sensors(DEFAULT)
    assert p.gps.sigma_horizontal == pytest.approx(3.0)
    assert p.gyro.sigma == pytest.approx(math.radians(2.0))
    assert p.gps.rate_hz == pytest.approx(1.0) and p.gyro.rate_hz == pytest.approx(10.0)
    assert math.degrees(p.gps.lat0) == pytest.approx(58.0)
    assert math.degrees(p.gps.lon0) == pytest.approx(2.0)
    assert p.gps.enabled_noise and p.gyro.enabled_noise
    assert p == SensorParams()  # the file states the documented defaults


def _write(tmp_path: Path, mutate) -> Path:
    data = yaml.safe_load(DEFAULT.read_text())
    mutate(data["sensors"])
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    ("mutate", "key"),
    [
        (lambda s: s["gps"]["sigma_horizontal"].update(value=-1.0), "sensors.gps.sigma_horizontal"),
        (lambda s: s["gps"]["sigma_horizontal"].update(unit="deg"), "sensors.gps.sigma_horizontal"),
        (lambda s: s["gps"]["rate"].update(value=0.0), "sensors.gps.rate"),
        (lambda s: s["gyro"]["rate"].update(value=-10.0), "sensors.gyro.rate"),
        (lambda s: s["gyro"]["sigma"].update(value=-2.0), "sensors.gyro.sigma"),
        (lambda s: s["gyro"]["sigma"].update(unit="m"), "sensors.gyro.sigma"),
        (lambda s: s["gyro"].update(dropout_probability=1.0), "sensors.gyro.dropout_probability"),
        (lambda s: s["gps"]["datum"]["lat0"].update(value=95.0), "sensors.gps.datum.lat0"),
        (lambda s: s["gps"].update(noise="yes"), "sensors.gps.noise"),
        (lambda s: s["gps"].update(sigma=3.0), "sensors.gps.sigma"),
    ],
)
def test_bad_yaml_names_file_and_key(tmp_path, mutate, key):
    path = _write(tmp_path, mutate)
    with pytest.raises(ConfigError) as err:
        load_sensors(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: {key}:"), msg
    assert "\n" not in msg


@pytest.mark.parametrize(
    ("cls", "kwargs"),
    [
        (GpsParams, {"sigma_horizontal": -1.0}),
        (GpsParams, {"rate_hz": 0.0}),
        (GpsParams, {"lat0": 2.0}),
        (GpsParams, {"bias_east": math.nan}),
        (GyroParams, {"rate_hz": -1.0}),
        (GyroParams, {"dropout_probability": 1.0}),
    ],
)
def test_params_reject_bad_values(cls, kwargs):
    with pytest.raises(ValueError):
        cls(**kwargs)


def test_periods():
    assert Gps(GpsParams(rate_hz=2.0), seed=0).period == pytest.approx(0.5)
    assert Gyro(GyroParams(rate_hz=10.0), seed=0).period == pytest.approx(0.1)


# -- noise statistics ----------------------------------------------------------------
def test_gps_noise_standard_deviation_and_mean():
    sigma = 3.0
    noise = gps_noise(Gps(GpsParams(sigma_horizontal=sigma), seed=1), N_SAMPLES)
    std = noise.std(axis=0, ddof=1)
    np.testing.assert_allclose(std, [sigma, sigma], rtol=0.05)
    assert np.all(np.abs(noise.mean(axis=0)) < 4 * sigma / math.sqrt(N_SAMPLES))
    assert abs(np.corrcoef(noise.T)[0, 1]) < 0.05  # axes independent


def test_gyro_noise_standard_deviation_and_mean():
    sigma = math.radians(2.0)
    gyro = Gyro(GyroParams(sigma=sigma), seed=2)
    psi = np.array([gyro.measure(0.1 * i, 0.0).psi for i in range(N_SAMPLES)])
    assert psi.std(ddof=1) == pytest.approx(sigma, rel=0.05)
    assert abs(psi.mean()) < 4 * sigma / math.sqrt(N_SAMPLES)


def test_gyro_reading_is_wrapped_and_unbiased_across_pi():
    sigma = math.radians(2.0)
    gyro = Gyro(GyroParams(sigma=sigma), seed=3)
    psi = np.array([gyro.measure(0.0, math.pi).psi for _ in range(5000)])
    assert np.all((psi > -math.pi) & (psi <= math.pi))
    assert np.any(psi < 0.0) and np.any(psi > 0.0)  # straddles the cut
    err = np.angle(np.exp(1j * (psi - math.pi)))
    assert err.std() == pytest.approx(sigma, rel=0.05)


def test_reading_types_and_sigma():
    gps, gyro = Gps(GpsParams(), seed=0), Gyro(GyroParams(), seed=0)
    r = gps.measure(0.0, np.array([1.0, 2.0, 0.0]))
    assert isinstance(r, GpsReading) and r.sigma == 3.0
    g = gyro.measure(0.0, 0.5)
    assert isinstance(g, GyroReading) and g.sigma == pytest.approx(math.radians(2.0))


def test_noise_off_bias_on_is_exact():
    gps = Gps(GpsParams(enabled_noise=False, bias_north=1.5, bias_east=-2.0), seed=5)
    r = gps.measure(0.0, [10.0, 20.0, 1.0])
    assert (r.north, r.east, r.sigma) == (11.5, 18.0, 0.0)
    gyro = Gyro(GyroParams(enabled_noise=False, bias=math.radians(3.0)), seed=5)
    g = gyro.measure(0.0, math.pi - math.radians(1.0))
    assert g.psi == pytest.approx(-math.pi + math.radians(2.0), abs=1e-12)
    assert g.sigma == 0.0


# -- reproducibility and dropouts -------------------------------------------------------
def test_same_seed_same_noise_other_seed_other_noise():
    a = gps_noise(Gps(GpsParams(), seed=42), 50)
    b = gps_noise(Gps(GpsParams(), seed=42), 50)
    c = gps_noise(Gps(GpsParams(), seed=43), 50)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    g1 = [Gyro(GyroParams(), seed=42).measure(0.0, 0.0).psi for _ in range(3)]
    gy = Gyro(GyroParams(), seed=42)
    g2 = [gy.measure(0.1 * i, 0.0).psi for i in range(50)]
    gy = Gyro(GyroParams(), seed=42)
    g3 = [gy.measure(0.1 * i, 0.0).psi for i in range(50)]
    assert g1 == [g2[0]] * 3 and g2 == g3


def test_gps_and_gyro_with_the_same_seed_are_independent():
    gps = gps_noise(Gps(GpsParams(sigma_horizontal=1.0), seed=7), 5000)[:, 0]
    gy = Gyro(GyroParams(sigma=1.0), seed=7)
    gyro = np.array([gy.measure(0.0, 0.0).psi for _ in range(5000)])
    assert abs(np.corrcoef(gps, gyro)[0, 1]) < 0.05


def test_dropouts_rate_and_unchanged_noise():
    p = 0.3
    clean = Gyro(GyroParams(), seed=9)
    faulty = Gyro(GyroParams(dropout_probability=p), seed=9)
    n, lost = 20_000, 0
    for i in range(n):
        ref = clean.measure(0.1 * i, 0.2)
        r = faulty.measure(0.1 * i, 0.2)
        if r is None:
            lost += 1
        else:
            assert r == ref  # dropping samples does not shift the noise sequence
    assert lost / n == pytest.approx(p, abs=4 * math.sqrt(p * (1 - p) / n))
    gps = Gps(GpsParams(dropout_probability=p), seed=9)
    lost = sum(gps.measure(float(i), [0.0, 0.0, 0.0]) is None for i in range(5000))
    assert lost / 5000 == pytest.approx(p, abs=4 * math.sqrt(p * (1 - p) / 5000))


@pytest.mark.parametrize(
    ("t", "eta"),
    [(math.nan, [0.0, 0.0, 0.0]), (0.0, [0.0, math.inf, 0.0]), (0.0, [0.0, 0.0]), (0.0, np.zeros((3, 1)))],
)
def test_gps_rejects_bad_input(t, eta):
    with pytest.raises(ValueError):
        Gps(GpsParams(), seed=0).measure(t, eta)


def test_gyro_rejects_bad_input():
    gyro = Gyro(GyroParams(), seed=0)
    with pytest.raises(ValueError):
        gyro.measure(0.0, math.nan)
    with pytest.raises(ValueError):
        gyro.measure(math.inf, 0.0)
    with pytest.raises(ValueError):
        Gyro(GyroParams(), seed=-1)


# -- geodetic frame ----------------------------------------------------------------------
POINTS = [(0.0, 0.0, 0.0), (1.0, -1.0, 0.0), (3000.0, 0.0, 0.0), (0.0, -4000.0, 0.0),
          (-2500.0, 3500.0, -20.0), (1234.5, 2345.6, 5.0)]  # fmt: skip


@pytest.mark.parametrize("datum_deg", [(58.0, 2.0, 0.0), (-33.9, 151.2, 40.0), (0.0, 179.99, 0.0)])
def test_geodetic_round_trip_below_a_millimetre(datum_deg):
    lat0, lon0, h0 = datum_deg
    frame = LocalFrame(math.radians(lat0), math.radians(lon0), h0)
    for ned in POINTS:
        back = frame.to_ned(*frame.to_geodetic(*ned))
        assert np.linalg.norm(np.subtract(back, ned)) < 1e-3


def test_small_offsets_match_the_ellipsoid_radii():
    lat0 = math.radians(58.0)
    frame = LocalFrame(lat0, math.radians(2.0), 0.0)
    w = 1.0 - E2_WGS84 * math.sin(lat0) ** 2
    meridian = A_WGS84 * (1.0 - E2_WGS84) / w**1.5
    prime_vertical = A_WGS84 / math.sqrt(w)
    lat, lon, h = frame.to_geodetic(100.0, 0.0)
    assert (lat - lat0) * meridian == pytest.approx(100.0, rel=1e-4)
    assert lon == pytest.approx(frame.lon0, abs=1e-12)
    lat, lon, h = frame.to_geodetic(0.0, 100.0, down=-2.0)
    assert (lon - frame.lon0) * prime_vertical * math.cos(lat0) == pytest.approx(100.0, rel=1e-4)
    assert h == pytest.approx(2.0, abs=1e-2)


def test_gps_geodetic_fields_are_the_measured_position():
    gps = Gps(GpsParams(), seed=4)
    r = gps.measure(0.0, [300.0, -200.0, 0.0])
    lat, lon, _ = gps.frame.to_geodetic(r.north, r.east)
    assert (r.lat, r.lon) == (lat, lon)
    n, e, _ = gps.frame.to_ned(r.lat, r.lon, 0.0)
    assert n == pytest.approx(r.north, abs=1e-3) and e == pytest.approx(r.east, abs=1e-3)


def test_local_frame_rejects_bad_datum():
    with pytest.raises(ValueError):
        LocalFrame(math.radians(91.0), 0.0, 0.0)
    with pytest.raises(ValueError):
        LocalFrame(0.0, math.nan, 0.0)


def test_without_noise_turns_off_noise_only():
    p = SensorParams(gps=GpsParams(bias_north=2.0, dropout_probability=0.1), gyro=GyroParams(bias=0.01))
    q = p.without_noise()
    assert not q.gps.enabled_noise and not q.gyro.enabled_noise
    assert p.gps.enabled_noise  # original unchanged
    assert (q.gps.bias_north, q.gps.dropout_probability, q.gyro.bias) == (2.0, 0.1, 0.01)
    assert q.gps.sigma_horizontal == p.gps.sigma_horizontal  # the stated accuracy is kept
    r = Gyro(q.gyro, seed=1).measure(0.0, 0.5)
    assert r.psi == pytest.approx(0.51, abs=1e-12) and r.sigma == 0.0


def test_gyro_rate_of_turn_noise_and_own_stream():
    base = load_sensors(DEFAULT).gyro
    assert base.rate_sigma == pytest.approx(math.radians(0.1))
    with_rate = Gyro(base, 5)
    without = Gyro(dataclasses.replace(base, rate_sigma=None), 5)
    r_true = 0.01
    rates, same = [], True
    for k in range(20000):
        a = with_rate.measure(0.1 * k, 0.2, r_true)
        b = without.measure(0.1 * k, 0.2, r_true)
        rates.append(a.rate - r_true)
        same &= a.psi == b.psi and b.rate is None and a.rate_sigma == base.rate_sigma
    assert same  # switching the rate on leaves the heading noise as it was
    assert np.std(rates) == pytest.approx(base.rate_sigma, rel=0.05)
    assert with_rate.measure(0.0, 0.2).rate is None  # no true rate given: none measured
    with pytest.raises(ValueError, match="r"):
        with_rate.measure(0.0, 0.2, math.nan)


def test_gyro_rate_of_turn_sigma_bad_yaml(tmp_path):
    def neg(s):
        s["gyro"]["rate_of_turn_sigma"] = {"value": -0.1, "unit": "deg/s"}

    with pytest.raises(ConfigError, match=r"gyro\.rate_of_turn_sigma"):
        load_sensors(_write(tmp_path, neg))
