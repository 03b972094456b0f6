"""Wind feed-forward from the measured apparent wind.

The thesis names a feed-forward wind component as its first item of further work
(its closing recommendations).  Gusts at 60 kn change the wind load by tens of
percent within seconds
(the wind yaw moment of the exp5 storm goes from -2.5 to -6 MN*m within 20 s); a
feedback loop that must not answer the 2 deg gyro noise and the wave-frequency
motion is too slow for that, while the anemometer sees the gust as it arrives.
Wind feed-forward is standard in DP systems (Sorensen 2011, "A survey of dynamic
positioning control systems", Annual Reviews in Control 35): the controller
computes the wind load from the measured relative wind with its own wind-load
model and lets the thrusters oppose it::

    tau_wind_hat = 1/2 rho_air V_rw^2 [C_X A_Fw, C_Y A_Lw, C_N A_Lw L_oa](gamma_rw)
    tau_ff       = -gain * LP(tau_wind_hat),         LP = 1 / (T s + 1)

The low-pass ``LP`` keeps the anemometer noise out of the thrust.  The observer
treats ``gain * LP(tau_wind_hat)`` as a known force (its input is the thrust plus
that), so its bias states are left with the rest of the environment (current,
wave drift and the feed-forward's error), and the integral action with them.

The wind-load model is Blendermann's (:mod:`dp_core.environment.wind`) with the
vessel's windage areas; with the row and centroid of the simulated environment
(the defaults) the model is exact and the feed-forward's errors are the
anemometer's noise and the filter's lag.  A real system's model error can be
represented by another row, centroid or ``gain``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dp_core.config import Section
from dp_core.environment.wind import BLENDERMANN, DEFAULT_CENTROID_RATIO

__all__ = ["WindFeedForward", "WindFeedForwardParams", "make_wind_feedforward", "wind_feedforward_section"]


@dataclass(frozen=True)
class WindFeedForwardParams:
    """Settings of the wind feed-forward.

    Attributes
    ----------
    gain : float
        Fraction of the estimated wind load the thrusters oppose, in (0, 1].
    filter_time : float
        Time constant T (s) of the first-order low-pass on the estimated load, >= 0.
    vessel_type : str
        Row of :data:`dp_core.environment.wind.BLENDERMANN` of the controller's model.
    centroid_ratio : float
        ``s_L / L_oa`` of the controller's model, in (-0.5, 0.5).
    rho_air : float
        Air density (kg/m^3) of the controller's model.
    """

    gain: float = 1.0
    filter_time: float = 2.0
    vessel_type: str = "offshore_supply"
    centroid_ratio: float = DEFAULT_CENTROID_RATIO
    rho_air: float = 1.226

    def __post_init__(self) -> None:
        for key in ("gain", "filter_time", "centroid_ratio", "rho_air"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ValueError(f"wind feed-forward {key} must be a finite number, got {v!r}")
        if not 0.0 < self.gain <= 1.0:
            raise ValueError(f"wind feed-forward gain must be in (0, 1], got {self.gain}")
        if self.filter_time < 0.0:
            raise ValueError(f"wind feed-forward filter_time must be >= 0 s, got {self.filter_time}")
        if self.vessel_type not in BLENDERMANN:
            raise ValueError(f"unknown vessel_type {self.vessel_type!r}; known: {', '.join(BLENDERMANN)}")
        if not -0.5 < self.centroid_ratio < 0.5:
            raise ValueError(f"centroid_ratio must be in (-0.5, 0.5), got {self.centroid_ratio}")
        if not self.rho_air > 0.0:
            raise ValueError(f"rho_air must be > 0 kg/m^3, got {self.rho_air}")

    @classmethod
    def from_section(cls, sec: Section) -> WindFeedForwardParams:
        """Read a ``wind_feedforward:`` mapping (``enabled`` is handled by the caller)."""
        sec.reject_unknown({"enabled", "gain", "filter_time", "vessel_type", "centroid_ratio", "rho_air"})
        d = cls()
        return cls(
            gain=sec.number("gain", d.gain, gt=0.0, le=1.0),
            filter_time=sec.quantity("filter_time", "time", d.filter_time, ge=0.0, le=60.0),
            vessel_type=sec.string("vessel_type", d.vessel_type, choices=list(BLENDERMANN)),
            centroid_ratio=sec.number("centroid_ratio", d.centroid_ratio, gt=-0.5, lt=0.5),
            rho_air=sec.quantity("rho_air", "density", d.rho_air, gt=0.0),
        )


class WindFeedForward:
    """Wind load estimated from the apparent wind, low-passed, once per control period.

    Parameters
    ----------
    params : WindFeedForwardParams
    vessel_params : object
        Anything with ``area_frontal_wind``, ``area_lateral_wind`` (m^2) and ``loa`` (m).
    dt : float
        Control period (s).
    """

    def __init__(self, params: WindFeedForwardParams, vessel_params: Any, dt: float) -> None:
        if not isinstance(params, WindFeedForwardParams):
            raise ValueError(f"params must be WindFeedForwardParams, got {type(params).__name__}")
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be finite and > 0 s, got {dt}")
        self.area_frontal = float(vessel_params.area_frontal_wind)
        self.area_lateral = float(vessel_params.area_lateral_wind)
        self.loa = float(vessel_params.loa)
        if not (self.area_frontal > 0.0 and self.area_lateral > 0.0 and self.loa > 0.0):
            raise ValueError("vessel windage areas and loa must be > 0")
        self.params = params
        self.dt = float(dt)
        self._coef = BLENDERMANN[params.vessel_type]
        self._alpha = 1.0 if params.filter_time == 0.0 else -math.expm1(-self.dt / params.filter_time)
        self._measured: np.ndarray | None = None  # newest wind-load estimate (unfiltered)
        self._lp = np.zeros(3)
        self._started = False

    def load(self, speed: float, angle: float) -> np.ndarray:
        """Model wind load ``[X, Y, N]`` (N, N, N*m) for relative wind ``speed`` (m/s), ``angle`` (rad)."""
        if not (math.isfinite(speed) and math.isfinite(angle) and speed >= 0.0):
            raise ValueError(f"relative wind must be finite with speed >= 0, got {speed}, {angle}")
        cx, cy, cn = self._coef.coefficients(
            angle, self.area_frontal, self.area_lateral, self.params.centroid_ratio
        )
        q = 0.5 * self.params.rho_air * speed * speed
        return np.array(
            [q * cx * self.area_frontal, q * cy * self.area_lateral, q * cn * self.area_lateral * self.loa]
        )

    def measure(self, speed: float, angle: float) -> None:
        """Take a new apparent-wind reading (held until the next one)."""
        self._measured = self.load(speed, angle)

    def step(self) -> np.ndarray:
        """Advance the low-pass one period; returns ``gain * LP(tau_wind_hat)`` (3,).

        Zero until the first reading; the filter starts at the first reading (no
        start-up ramp from zero).
        """
        if self._measured is None:
            return np.zeros(3)
        if not self._started:
            self._lp[:] = self._measured
            self._started = True
        else:
            self._lp += self._alpha * (self._measured - self._lp)
        return self.params.gain * self._lp

    def reset(self) -> None:
        """Forget the readings and the filter state."""
        self._measured = None
        self._lp[:] = 0.0
        self._started = False


def wind_feedforward_section(sec: Section) -> WindFeedForwardParams | None:
    """The optional ``wind_feedforward:`` mapping of a controller file.

    None when it is absent or has ``enabled: false``.
    """
    if "wind_feedforward" not in sec:
        return None
    wsec = sec.section("wind_feedforward")
    if not wsec.boolean("enabled", True):
        return None
    return WindFeedForwardParams.from_section(wsec)


def make_wind_feedforward(
    params: WindFeedForwardParams | None, windage: Any, dt: float
) -> WindFeedForward | None:
    """A :class:`WindFeedForward` for ``params`` (None when off); ``windage`` is required when on."""
    if params is None:
        return None
    if windage is None:
        raise ValueError("wind feed-forward needs the vessel's windage (windage=VesselParams)")
    return WindFeedForward(params, windage, dt)
