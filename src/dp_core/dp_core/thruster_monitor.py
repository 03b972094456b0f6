"""Thruster failure detection and the single-unit strategy (issue 11).

:class:`ThrusterMonitor` compares each azimuth's actual state (batch: the plant's
thrusters; graph: ``/dp/thrusters/state``) with the state the allocation predicts from
its own commands (:attr:`dp_core.allocation.Allocator.predicted_state`, the plant's rate
and slew limits applied to the commands).  A unit whose actual thrust is more than
``fraction_tolerance`` below the prediction, or whose angle is more than
``angle_tolerance`` away from it, for ``detect_time`` seconds without a break is declared
failed (latched): detection within ``detect_time`` plus one control period of the
mismatch's start.  A healthy unit tracks its prediction exactly (same limits), so the
tolerances only absorb rounding and the plant's thrust interaction (which changes the
force, not the fraction).

Strategy with one unit left (priority: hold position; the heading weathervanes): the
failed unit is commanded to zero thrust and the remaining one produces the demanded
horizontal force (X, Y) alone, scaled into its thrust circle (position first).  Its lever
arm makes the yaw moment ``l_x * Y``, so the heading is not held: the controller's heading
set point follows the estimated heading (:meth:`dp_core.observer.ObserverController.release_heading`:
yaw integral frozen, position integral kept fixed in NED as the vessel turns) and the
vessel weathervanes to the remaining unit's stable heading, bow to the weather with the
forward unit, stern to the weather with the aft unit (a stern thruster balancing the
environment's side force turns the bow downwind).  :class:`SingleUnitStrategy` adds a yaw
moment from the thrust left in the circle (:meth:`dp_core.allocation.Allocator.set_failed`)
that steers that turn at a bounded rate towards the weathervane heading and damps it
there; without it the unbraked turn and the yaw swings after it took the vessel 56-62 m
off station (docs/decisions.md, 2026-12-20).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from dp_core.frames import wrap_angle

__all__ = ["MonitorParams", "SingleUnitParams", "SingleUnitStrategy", "ThrusterMonitor"]


@dataclass(frozen=True)
class MonitorParams:
    """Detection settings of :class:`ThrusterMonitor`.

    Attributes
    ----------
    detect_time : float
        Seconds a mismatch must last (> 0).
    fraction_tolerance : float
        Thrust shortfall (fraction of maximum) that counts as a mismatch, in (0, 1].
    angle_tolerance : float
        Angle difference (rad) that counts as a mismatch, in (0, pi].
    """

    detect_time: float = 2.0
    fraction_tolerance: float = 0.05
    angle_tolerance: float = math.radians(10.0)

    def __post_init__(self) -> None:
        if not self.detect_time > 0.0:
            raise ValueError(f"detect_time must be > 0 s, got {self.detect_time!r}")
        if not 0.0 < self.fraction_tolerance <= 1.0:
            raise ValueError(f"fraction_tolerance must be in (0, 1], got {self.fraction_tolerance!r}")
        if not 0.0 < self.angle_tolerance <= math.pi:
            raise ValueError(f"angle_tolerance must be in (0, pi], got {self.angle_tolerance!r}")


class ThrusterMonitor:
    """Failed-azimuth detector; see the module docstring.

    Parameters
    ----------
    params : MonitorParams, optional
    """

    def __init__(self, params: MonitorParams | None = None) -> None:
        self.params = params or MonitorParams()
        self.failed = [False, False]
        self.reason: list[str] = ["", ""]
        self._since: list[float | None] = [None, None]
        self.time = 0.0

    def update(self, dt: float, predicted: Any, actual: Any) -> list[int]:
        """Compare one control instant; returns the units declared failed at it.

        Parameters
        ----------
        dt : float
            Time since the previous call (s).
        predicted, actual : (fraction (2,), angle (2,))
            The allocation's predicted state and the units' actual state.
        """
        self.time += dt
        (pf, pa), (af, aa) = predicted, actual
        p = self.params
        new = []
        for i in (0, 1):
            if self.failed[i]:
                continue
            short = float(pf[i]) - float(af[i]) > p.fraction_tolerance
            # the angle matters only while the unit pushes
            off = float(pf[i]) > p.fraction_tolerance and abs(wrap_angle(float(aa[i]) - float(pa[i]))) > (
                p.angle_tolerance
            )
            if not (short or off):
                self._since[i] = None
                continue
            if self._since[i] is None:
                self._since[i] = self.time
            if self.time - self._since[i] >= p.detect_time - 1e-9:
                self.failed[i] = True
                self.reason[i] = "no thrust" if short else "azimuth not following its command"
                new.append(i)
        return new


@dataclass(frozen=True)
class SingleUnitParams:
    """Yaw moment of the remaining unit (:class:`SingleUnitStrategy`).

    The defaults were chosen on the exp6 forward-unit failure, seeds 2-6 (docs/decisions.md,
    2026-12-20).

    Attributes
    ----------
    yaw_damping : float
        ``D_r`` (N*m*s/rad, >= 0) of the moment ``-D_r (r - r_ref)``.
    heading_gain : float
        ``k_psi`` (1/s, >= 0): the rate reference ``r_ref = -k_psi (psi - psi_w)``.
    max_turn_rate : float
        Bound (rad/s, > 0) on ``|r_ref|``: the turn towards the weathervane heading.
    weather_time : float
        Time constant (s, > 0) of the low-pass on the measured wind direction.
    """

    yaw_damping: float = 2.0e8
    heading_gain: float = 0.05
    max_turn_rate: float = 0.035
    weather_time: float = 60.0

    def __post_init__(self) -> None:
        for name in ("yaw_damping", "heading_gain"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
        for name in ("max_turn_rate", "weather_time"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"{name} must be finite and > 0, got {v!r}")


class SingleUnitStrategy:
    """The yaw moment asked of the one azimuth left (see the module docstring).

    The remaining unit's side force holds the position; the moment returned by
    :meth:`yaw_moment` is added to that side force's own moment by the allocation, from
    the thrust left in the unit's circle (:meth:`dp_core.allocation.Allocator.set_failed`).
    It turns the vessel towards the
    unit's passive weathervane heading ``psi_w`` at a bounded rate,
    ``-D_r (r - r_ref)`` with ``r_ref = -k_psi (psi - psi_w)`` clipped to the maximum
    turn rate: bow to the weather with the forward unit left, stern to the weather with
    the aft unit (the weather taken from the low-passed anemometer direction).  Without
    wind readings there is no target and the moment damps the yaw rate alone.

    Parameters
    ----------
    params : SingleUnitParams, optional
    """

    def __init__(self, params: SingleUnitParams | None = None) -> None:
        self.params = params or SingleUnitParams()
        self._weather: tuple[float, float] | None = None  # low-passed (cos, sin) of the wind's from-direction

    @property
    def weather_from(self) -> float | None:
        """Low-passed direction the wind comes from (rad, NED), or None before a reading."""
        if self._weather is None:
            return None
        return math.atan2(self._weather[1], self._weather[0])

    def update(self, dt: float, psi_hat: float, wind_angle: float | None) -> None:
        """One control period: ``wind_angle`` the newest apparent-wind angle gamma_rw (rad,
        dp_core.sensors.WindReading) or None, ``psi_hat`` the heading estimate (rad)."""
        if wind_angle is None:
            return
        d = psi_hat - wind_angle  # from-direction in NED (the vessel is on station)
        c, s = math.cos(d), math.sin(d)
        if self._weather is None:
            self._weather = (c, s)
            return
        a = -math.expm1(-dt / self.params.weather_time)
        wc, ws = self._weather
        self._weather = (wc + a * (c - wc), ws + a * (s - ws))

    def target(self, remaining: int) -> float | None:
        """Weathervane heading (rad) of unit ``remaining`` (0 aft, 1 forward), None without wind."""
        w = self.weather_from
        if w is None:
            return None
        return w if remaining == 1 else wrap_angle(w + math.pi)

    def yaw_moment(self, psi_hat: float, r_hat: float, remaining: int) -> float:
        """Moment (N*m) asked of unit ``remaining`` (0 aft, 1 forward) at heading ``psi_hat``
        (rad) and yaw rate ``r_hat`` (rad/s)."""
        p = self.params
        target = self.target(remaining)
        r_ref = 0.0
        if target is not None:
            r_max = p.max_turn_rate
            r_ref = max(-r_max, min(r_max, -p.heading_gain * wrap_angle(psi_hat - target)))
        return -p.yaw_damping * (r_hat - r_ref)
