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

Strategy with one unit left (the usual single-failure strategy of a two-unit vessel):
the failed unit is commanded to zero thrust and the remaining one produces the demanded
horizontal force (X, Y) alone (position first); its lever arm makes the yaw moment
``l_x * Y`` whatever the heading controller asks, so the heading is not controlled: the
controller's heading set point follows the estimated heading (no yaw integral wind-up)
and the vessel weathervanes until the environment's yaw moment balances the unit's
(:meth:`dp_core.allocation.Allocator.set_failed`, :class:`dp_core.control_cycle.ControlCycle`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from dp_core.frames import wrap_angle

__all__ = ["MonitorParams", "ThrusterMonitor"]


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
