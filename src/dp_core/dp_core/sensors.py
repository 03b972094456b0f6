"""GPS, gyrocompass and anemometer models and the local NED frame (thesis section 2.2.4).

The thesis disturbs position and heading with white noise sized from the Airmar
PB200 WeatherStation specification: 3 m GPS accuracy and 2 deg heading
accuracy.  Here those figures are the standard deviations of independent white
Gaussian noise, per horizontal axis for the GPS.  Each sensor samples at its own
rate, may carry a constant bias, and may drop samples at random (fault tests).

The PB200 is a weather station: it also measures the apparent (relative) wind,
which the controller's wind feed-forward uses (:mod:`dp_core.feedforward`; the
thesis names a wind feed-forward as its first item of further work).
:class:`Anemometer` adds white noise to the relative wind speed (a fraction of
the reading) and to its angle.

The vessel's ``eta = [north, east, psi]`` lives in a local tangent NED frame
whose origin (datum) is a geodetic point; :class:`LocalFrame` converts between
that frame and WGS-84 latitude/longitude/height with pymap3d.  The GPS antenna
is taken at the body origin (no lever arm).

Noise comes from numpy ``Generator`` streams derived from ``seed``: the same
seed and the same sequence of ``measure`` calls give the same readings.  Each
sensor kind has its own stream key, so a GPS and a gyro built with the same
seed are still independent, and the dropout draws use a separate stream from
the noise draws (switching dropouts on does not change the noise realisation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pymap3d

from dp_core.config import Section, load_yaml
from dp_core.frames import wrap_angle

__all__ = [
    "Anemometer",
    "AnemometerParams",
    "Gps",
    "GpsParams",
    "GpsReading",
    "Gyro",
    "GyroParams",
    "GyroReading",
    "LocalFrame",
    "SensorParams",
    "WindReading",
    "load_sensors",
    "sensor_seed",
]

# SeedSequence spawn keys per sensor kind: (kind, stream), stream 0 = noise, 1 = dropouts.
_GPS_KEY = 1
_GYRO_KEY = 2
_ANEMOMETER_KEY = 3


#: Offsets of :func:`sensor_seed` per sensor (they define the realisations: never change them).
_SENSOR_SEED_OFFSET = {"gps": 11, "gyro": 12, "anemometer": 13}


def sensor_seed(scenario_seed: int, sensor: str) -> int:
    """Seed of a sensor's noise streams for a scenario seed (batch simulator and graph alike).

    Parameters
    ----------
    scenario_seed : int
        The scenario's seed (>= 0).
    sensor : {"gps", "gyro", "anemometer"}
        Which sensor.

    Returns
    -------
    int
        ``scenario_seed * 1000 + offset`` (offsets 11, 12, 13): distinct per sensor and
        per scenario seed below 1000 apart.
    """
    if sensor not in _SENSOR_SEED_OFFSET:
        raise ValueError(f"sensor must be one of {sorted(_SENSOR_SEED_OFFSET)}, got {sensor!r}")
    if (
        isinstance(scenario_seed, bool)
        or not isinstance(scenario_seed, int | np.integer)
        or scenario_seed < 0
    ):
        raise ValueError(f"scenario_seed must be a non-negative integer, got {scenario_seed!r}")
    return int(scenario_seed) * 1000 + _SENSOR_SEED_OFFSET[sensor]


def _finite(value: Any, what: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{what} must be finite, got {x}")
    return x


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise ValueError(message)


def _stream(seed: int, kind: int, k: int) -> np.random.Generator:
    """Random stream ``k`` of sensor ``kind`` (0 noise, 1 dropouts, 2 and up extra noises)."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(kind, k)))


def _streams(seed: int, kind: int) -> tuple[np.random.Generator, np.random.Generator]:
    return _stream(seed, kind, 0), _stream(seed, kind, 1)


# -- local frame ---------------------------------------------------------------
class LocalFrame:
    """Local tangent NED frame at a geodetic datum (WGS-84).

    Parameters
    ----------
    lat0, lon0 : float
        Datum latitude in [-pi/2, pi/2] and longitude in [-pi, pi] (rad).
    h0 : float
        Datum ellipsoidal height (m).
    """

    def __init__(self, lat0: float, lon0: float, h0: float = 0.0) -> None:
        self.lat0 = _finite(lat0, "lat0")
        self.lon0 = _finite(lon0, "lon0")
        self.h0 = _finite(h0, "h0")
        _check(abs(self.lat0) <= math.pi / 2, f"lat0 must be in [-pi/2, pi/2] rad, got {self.lat0}")
        _check(abs(self.lon0) <= math.pi, f"lon0 must be in [-pi, pi] rad, got {self.lon0}")

    def __repr__(self) -> str:
        return f"LocalFrame(lat0={self.lat0!r}, lon0={self.lon0!r}, h0={self.h0!r})"

    def to_geodetic(self, north: float, east: float, down: float = 0.0) -> tuple[float, float, float]:
        """Geodetic ``(lat, lon, h)`` (rad, rad, m) of a point given in the local NED frame (m)."""
        n, e, d = (_finite(v, k) for v, k in ((north, "north"), (east, "east"), (down, "down")))
        lat, lon, h = pymap3d.ned2geodetic(n, e, d, self.lat0, self.lon0, self.h0, deg=False)
        return float(lat), float(lon), float(h)

    def to_ned(self, lat: float, lon: float, h: float) -> tuple[float, float, float]:
        """Local ``(north, east, down)`` (m) of a geodetic point (rad, rad, m)."""
        la, lo, hh = (_finite(v, k) for v, k in ((lat, "lat"), (lon, "lon"), (h, "h")))
        n, e, d = pymap3d.geodetic2ned(la, lo, hh, self.lat0, self.lon0, self.h0, deg=False)
        return float(n), float(e), float(d)


# -- parameters ------------------------------------------------------------------
# Airmar PB200 (thesis 2.2.4, ref. [15]): GPS 3 m, heading 2 deg.
_PB200_GPS_SIGMA = 3.0
_PB200_HEADING_SIGMA = math.radians(2.0)
_PB200_RATE_SIGMA = math.radians(0.1)  # estimate, see config/sensors/pb200.yaml
# Default datum: open sea in the central North Sea.
_DEFAULT_LAT0 = math.radians(58.0)
_DEFAULT_LON0 = math.radians(2.0)


def _check_common(rate_hz: float, dropout_probability: float, sigma: float, sigma_name: str) -> None:
    _check(math.isfinite(sigma) and sigma >= 0.0, f"{sigma_name} must be finite and >= 0, got {sigma}")
    _check(math.isfinite(rate_hz) and rate_hz > 0.0, f"rate_hz must be finite and > 0, got {rate_hz}")
    _check(
        0.0 <= dropout_probability < 1.0,
        f"dropout_probability must be in [0, 1), got {dropout_probability}",
    )


@dataclass(frozen=True)
class GpsParams:
    """GPS noise model and datum.

    Parameters
    ----------
    sigma_horizontal : float
        Standard deviation (m) of the white position noise, per axis (north, east).
    rate_hz : float
        Sample rate (Hz).
    lat0, lon0, h0 : float
        Datum of the local NED frame (rad, rad, m).
    dropout_probability : float
        Probability in [0, 1) that a sample is lost.
    bias_north, bias_east : float
        Constant position bias (m).
    enabled_noise : bool
        False turns the random noise off (biases and dropouts still apply).
    """

    sigma_horizontal: float = _PB200_GPS_SIGMA
    rate_hz: float = 1.0
    lat0: float = _DEFAULT_LAT0
    lon0: float = _DEFAULT_LON0
    h0: float = 0.0
    dropout_probability: float = 0.0
    bias_north: float = 0.0
    bias_east: float = 0.0
    enabled_noise: bool = True

    def __post_init__(self) -> None:
        _check_common(self.rate_hz, self.dropout_probability, self.sigma_horizontal, "sigma_horizontal")
        for name in ("bias_north", "bias_east", "h0"):
            _finite(getattr(self, name), name)
        LocalFrame(self.lat0, self.lon0, self.h0)  # validates the datum

    @classmethod
    def from_section(cls, sec: Section) -> GpsParams:
        """Build from a ``gps:`` mapping (m, Hz, deg; every key optional)."""
        sec.reject_unknown(
            {"sigma_horizontal", "rate", "datum", "dropout_probability", "bias_north", "bias_east", "noise"}
        )
        datum = sec.section("datum", optional=True)
        datum.reject_unknown({"lat0", "lon0", "h0"})
        d = cls()
        return cls(
            sigma_horizontal=sec.quantity("sigma_horizontal", "length", d.sigma_horizontal, ge=0.0),
            rate_hz=sec.quantity("rate", "frequency", d.rate_hz, gt=0.0),
            lat0=datum.quantity("lat0", "angle", d.lat0, ge=-math.pi / 2, le=math.pi / 2),
            lon0=datum.quantity("lon0", "angle", d.lon0, ge=-math.pi, le=math.pi),
            h0=datum.quantity("h0", "length", d.h0),
            dropout_probability=sec.number("dropout_probability", d.dropout_probability, ge=0.0, lt=1.0),
            bias_north=sec.quantity("bias_north", "length", d.bias_north),
            bias_east=sec.quantity("bias_east", "length", d.bias_east),
            enabled_noise=sec.boolean("noise", d.enabled_noise),
        )

    def frame(self) -> LocalFrame:
        """The local NED frame at this datum."""
        return LocalFrame(self.lat0, self.lon0, self.h0)


@dataclass(frozen=True)
class GyroParams:
    """Gyrocompass noise model.

    Parameters
    ----------
    sigma : float
        Standard deviation (rad) of the white heading noise.
    rate_hz : float
        Sample rate (Hz).
    bias : float
        Constant heading bias (rad).
    dropout_probability : float
        Probability in [0, 1) that a sample is lost.
    enabled_noise : bool
        False turns the random noise off (bias and dropouts still apply).
    rate_sigma : float or None
        Standard deviation (rad/s) of the white noise on the rate of turn sent with
        each heading (default 0.1 deg/s, an estimate for the PB200); None = the
        sensor gives no rate of turn.
    """

    sigma: float = _PB200_HEADING_SIGMA
    rate_hz: float = 10.0
    bias: float = 0.0
    dropout_probability: float = 0.0
    enabled_noise: bool = True
    rate_sigma: float | None = _PB200_RATE_SIGMA

    def __post_init__(self) -> None:
        _check_common(self.rate_hz, self.dropout_probability, self.sigma, "sigma")
        _finite(self.bias, "bias")
        if self.rate_sigma is not None:
            _check(
                _finite(self.rate_sigma, "rate_sigma") >= 0.0,
                f"rate_sigma must be >= 0, got {self.rate_sigma}",
            )

    @classmethod
    def from_section(cls, sec: Section) -> GyroParams:
        """Build from a ``gyro:`` mapping (deg, Hz; every key optional)."""
        sec.reject_unknown({"sigma", "rate", "bias", "dropout_probability", "noise", "rate_of_turn_sigma"})
        d = cls()
        return cls(
            rate_sigma=sec.quantity("rate_of_turn_sigma", "angular_rate", d.rate_sigma, ge=0.0),
            sigma=sec.quantity("sigma", "angle", d.sigma, ge=0.0),
            rate_hz=sec.quantity("rate", "frequency", d.rate_hz, gt=0.0),
            bias=sec.quantity("bias", "angle", d.bias),
            dropout_probability=sec.number("dropout_probability", d.dropout_probability, ge=0.0, lt=1.0),
            enabled_noise=sec.boolean("noise", d.enabled_noise),
        )


@dataclass(frozen=True)
class AnemometerParams:
    """Anemometer (apparent-wind) noise model.

    Parameters
    ----------
    sigma_speed_fraction : float
        Standard deviation of the white speed noise as a fraction of the reading (-), in [0, 1).
    sigma_direction : float
        Standard deviation (rad) of the white noise on the relative wind angle.
    rate_hz : float
        Sample rate (Hz).
    dropout_probability : float
        Probability in [0, 1) that a sample is lost.
    enabled_noise : bool
        False turns the random noise off (dropouts still apply).
    """

    sigma_speed_fraction: float = 0.05
    sigma_direction: float = math.radians(3.0)
    rate_hz: float = 2.0
    dropout_probability: float = 0.0
    enabled_noise: bool = True

    def __post_init__(self) -> None:
        _check_common(self.rate_hz, self.dropout_probability, self.sigma_direction, "sigma_direction")
        f = self.sigma_speed_fraction
        _check(math.isfinite(f) and 0.0 <= f < 1.0, f"sigma_speed_fraction must be in [0, 1), got {f}")

    @classmethod
    def from_section(cls, sec: Section) -> AnemometerParams:
        """Build from an ``anemometer:`` mapping (fraction, deg, Hz; every key optional)."""
        sec.reject_unknown(
            {"sigma_speed_fraction", "sigma_direction", "rate", "dropout_probability", "noise"}
        )
        d = cls()
        return cls(
            sigma_speed_fraction=sec.number("sigma_speed_fraction", d.sigma_speed_fraction, ge=0.0, lt=1.0),
            sigma_direction=sec.quantity("sigma_direction", "angle", d.sigma_direction, ge=0.0),
            rate_hz=sec.quantity("rate", "frequency", d.rate_hz, gt=0.0),
            dropout_probability=sec.number("dropout_probability", d.dropout_probability, ge=0.0, lt=1.0),
            enabled_noise=sec.boolean("noise", d.enabled_noise),
        )


@dataclass(frozen=True)
class SensorParams:
    """The GPS, gyrocompass and anemometer parameters together."""

    gps: GpsParams = field(default_factory=GpsParams)
    gyro: GyroParams = field(default_factory=GyroParams)
    anemometer: AnemometerParams = field(default_factory=AnemometerParams)

    @classmethod
    def from_section(cls, sec: Section) -> SensorParams:
        """Build from a ``sensors:`` mapping with optional ``gps``, ``gyro``, ``anemometer``."""
        sec.reject_unknown({"gps", "gyro", "anemometer"})
        return cls(
            gps=GpsParams.from_section(sec.section("gps", optional=True)),
            gyro=GyroParams.from_section(sec.section("gyro", optional=True)),
            anemometer=AnemometerParams.from_section(sec.section("anemometer", optional=True)),
        )

    def without_noise(self) -> SensorParams:
        """A copy with the random noise of every sensor off (biases and dropouts kept).

        For the noise-free thesis experiments (1-5); faults stay as configured.
        """
        return SensorParams(
            gps=replace(self.gps, enabled_noise=False),
            gyro=replace(self.gyro, enabled_noise=False),
            anemometer=replace(self.anemometer, enabled_noise=False),
        )


def load_sensors(path: str | Path) -> SensorParams:
    """Load :class:`SensorParams` from the ``sensors:`` key of a YAML file.

    The default file is ``config/sensors/pb200.yaml``.
    """
    return SensorParams.from_section(load_yaml(path).section("sensors"))


# -- sensors ---------------------------------------------------------------------
class GpsReading(NamedTuple):
    """One GPS fix: measured local position (m), its geodetic form (rad) and sigma (m).

    ``sigma`` is the per-axis standard deviation of the noise in this reading
    (0 when noise is off).  ``lat``/``lon`` are those of the measured
    ``(north, east)`` at zero depth in the sensor's :class:`LocalFrame`.
    """

    north: float
    east: float
    lat: float
    lon: float
    sigma: float


class GyroReading(NamedTuple):
    """One heading measurement (rad, wrapped to (-pi, pi]) and its sigma (rad).

    ``rate`` is the rate of turn (rad/s, NED: positive to starboard) with its sigma
    ``rate_sigma`` (rad/s), both None from a sensor without one.
    """

    psi: float
    sigma: float
    rate: float | None = None
    rate_sigma: float | None = None


class WindReading(NamedTuple):
    """One apparent-wind measurement, Fossen's relative-wind convention (thesis eq. 25).

    ``speed`` is V_rw (m/s, >= 0); ``angle`` is gamma_rw (rad, wrapped): 0 for a
    head wind, +pi/2 for a wind from port, -pi/2 from starboard.
    """

    speed: float
    angle: float


def _eta_position(eta: Any) -> tuple[float, float]:
    if isinstance(eta, np.ndarray):
        if eta.shape != (3,):
            raise ValueError(f"eta must have shape (3,), got {eta.shape}")
        values = eta.tolist()
    else:
        values = list(eta)
        if len(values) != 3:
            raise ValueError(f"eta must have 3 elements, got {len(values)}")
    north, east = _finite(values[0], "eta[0]"), _finite(values[1], "eta[1]")
    _finite(values[2], "eta[2]")
    return north, east


class _Sensor:
    """What every sensor model shares: its parameters, sample period and random streams."""

    def __init__(self, params: Any, seed: int, kind: int) -> None:
        self.params = params
        self.period = 1.0 / params.rate_hz
        self._noise, self._drop = _streams(seed, kind)


class Gps(_Sensor):
    """GPS receiver: noisy, biased, possibly dropped position fixes.

    Parameters
    ----------
    params : GpsParams
    seed : int
        Seed of the noise and dropout streams (>= 0).

    Attributes
    ----------
    period : float
        Sample period (s), ``1 / rate_hz``.
    frame : LocalFrame
        The local NED frame at the datum.
    """

    def __init__(self, params: GpsParams, seed: int) -> None:
        super().__init__(params, seed, _GPS_KEY)
        self.frame = params.frame()
        self._sigma = params.sigma_horizontal if params.enabled_noise else 0.0

    def measure(self, t: float, eta: Any, geodetic: bool = True) -> GpsReading | None:
        """Sample the position of ``eta`` (3,) at time ``t`` (s); None if the sample drops out.

        Call once per sample period; each call draws the next noise sample.
        ``geodetic=False`` skips the latitude/longitude (NaN in the reading): the
        batch simulator uses only the local position, and the conversion is most
        of the cost of a fix.
        """
        _finite(t, "t")
        north, east = _eta_position(eta)
        # Always draw both, so the noise sequence does not depend on the dropout setting.
        n_north, n_east = self._noise.standard_normal(2).tolist()
        dropped = self._drop.random() < self.params.dropout_probability
        if dropped:
            return None
        p = self.params
        north += p.bias_north + self._sigma * n_north
        east += p.bias_east + self._sigma * n_east
        if not geodetic:
            return GpsReading(north, east, math.nan, math.nan, self._sigma)
        lat, lon, _ = self.frame.to_geodetic(north, east, 0.0)
        return GpsReading(north, east, lat, lon, self._sigma)


class Gyro(_Sensor):
    """Gyrocompass: noisy, biased, possibly dropped heading.

    Parameters
    ----------
    params : GyroParams
    seed : int
        Seed of the noise and dropout streams (>= 0).

    Attributes
    ----------
    period : float
        Sample period (s), ``1 / rate_hz``.
    """

    def __init__(self, params: GyroParams, seed: int) -> None:
        super().__init__(params, seed, _GYRO_KEY)
        self._sigma = params.sigma if params.enabled_noise else 0.0
        self._rate_sigma = None
        if params.rate_sigma is not None:
            self._rate_sigma = params.rate_sigma if params.enabled_noise else 0.0
            # own stream: switching the rate on leaves the heading noise as it was
            self._rate_noise = _stream(seed, _GYRO_KEY, 2)

    def measure(self, t: float, psi: float, r: float | None = None) -> GyroReading | None:
        """Sample heading ``psi`` (rad) and yaw rate ``r`` (rad/s) at time ``t`` (s).

        Returns None if the sample drops out.  The rate of turn is measured when the
        sensor has one (``params.rate_sigma``) and ``r`` is given.  Call once per sample
        period; each call draws the next noise sample.
        """
        _finite(t, "t")
        psi = _finite(psi, "psi")
        noise = float(self._noise.standard_normal())
        rate = None
        if self._rate_sigma is not None:
            rate_noise = float(self._rate_noise.standard_normal())
            if r is not None:
                rate = _finite(r, "r") + self._rate_sigma * rate_noise
        if self._drop.random() < self.params.dropout_probability:
            return None
        heading = wrap_angle(psi + self.params.bias + self._sigma * noise)
        if rate is None:
            return GyroReading(heading, self._sigma)
        return GyroReading(heading, self._sigma, rate, self._rate_sigma)


class Anemometer(_Sensor):
    """Anemometer on the mast: noisy, possibly dropped apparent wind.

    Parameters
    ----------
    params : AnemometerParams
    seed : int
        Seed of the noise and dropout streams (>= 0).

    Attributes
    ----------
    period : float
        Sample period (s), ``1 / rate_hz``.
    """

    def __init__(self, params: AnemometerParams, seed: int) -> None:
        super().__init__(params, seed, _ANEMOMETER_KEY)
        on = params.enabled_noise
        self._sigma_fraction = params.sigma_speed_fraction if on else 0.0
        self._sigma_angle = params.sigma_direction if on else 0.0

    def measure(self, t: float, speed: float, angle: float) -> WindReading | None:
        """Sample the true relative wind ``speed`` (m/s) and ``angle`` (rad) at ``t`` (s).

        None if the sample drops out.  Call once per sample period.
        """
        _finite(t, "t")
        speed = _finite(speed, "speed")
        angle = _finite(angle, "angle")
        _check(speed >= 0.0, f"speed must be >= 0 m/s, got {speed}")
        n_speed, n_angle = self._noise.standard_normal(2).tolist()
        if self._drop.random() < self.params.dropout_probability:
            return None
        return WindReading(
            max(0.0, speed * (1.0 + self._sigma_fraction * n_speed)),
            wrap_angle(angle + self._sigma_angle * n_angle),
        )
