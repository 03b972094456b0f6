"""Position- and heading-reference handling of the estimator: innovation gating, freeze
detection, accepting a persistent offset, and bounded re-acquisition.

The Kalman estimator (:class:`dp_core.estimator.KalmanEstimator`) asks its
:class:`ReferenceGate` about every GPS fix and heading before fusing it:

* **Innovation (Mahalanobis) gating.**  A measurement whose normalised innovation
  ``d2 = nu' S^-1 nu`` (``S = H P H' + R``) exceeds the threshold is rejected and
  counted: ``gps_threshold`` (2 degrees of freedom) and ``heading_threshold`` (1).
  With the defaults (25 for both: 5 sigma for the heading; for the GPS a chance of
  4e-6 per fix of a good fix being rejected if the filter's covariance were exact) a
  50 m GPS jump (3 m fixes) or a 180 deg heading spike (2 deg sensor) is many times
  over the threshold, while the 3 m / 2 deg noise of good readings is not.
* **Persistent offset.**  A reference may really have moved (a datum change, a real
  heading offset after a repair).  Rule: when every reading of a sensor has been
  rejected for ``accept_after`` seconds of filter time (default 60 s) the offset is
  taken as real: gating of that sensor is suspended until its innovations are back
  under the threshold, and the estimate walks to it at the bounded step below.
  A fault shorter than ``accept_after`` is therefore bridged by dead reckoning and
  never reaches the estimate; a longer one is accepted.
* **Settling after the start.**  A filter that has just started (on the means of its
  first fixes, velocity and bias zero) has no prediction to test readings against: for
  a vessel already drifting in the weather when DP is engaged (a GPS that comes up
  minutes after the gyro), its innovations grow with the drift it does not yet know,
  and a gate would reject every fix and leave it dead-reckoning on a wrong bias.  For
  ``settle_time`` seconds of filter time after the start (default 60 s) every reading
  is fused (bounded steps still apply); a spoofed reading in that minute is fused too.
* **Freeze.**  A real receiver's fixes carry noise, so ``freeze_samples``
  consecutive readings identical to the bit mean a frozen output: they are rejected
  (counted) until the reading changes.  Off by default (0): a sensor without noise
  (the noise-free thesis experiments, unit tests feeding exact readings) repeats a
  reading legitimately; :func:`freeze_samples_for` is the rule both the batch
  simulator (``dp_core.simulate.build``) and the node graph (the controllers'
  ``freeze_samples`` parameter) apply: 3 when the scenario's sensors are noisy, else off.
* **Bounded re-acquisition.**  After an outage the covariance has grown, and the first
  fix would move the estimate by the whole drift in one step.  The corrections of
  one control cycle (GPS, heading and rate of turn, each of which moves the position
  through the covariance) are scaled down so that together they move the position
  estimate by at most ``max_position_step`` (default 2 m) and the heading by at
  most ``max_heading_step`` (default 2 deg) per cycle, on top of the prediction;
  the defaults are above what normal corrections do (exp6, 3 m / 2 deg sensors: the
  largest single correction of a 600 s run moved the position 1.35 m), so only a
  re-acquisition is slowed, to at most 2 m per GPS fix;
  the covariance update is scaled consistently (gain ``alpha K`` gives
  ``P - alpha (2 - alpha) K S K'``), so the remaining innovation is fused over the
  next fixes.

Counters (``gps_rejected``, ``heading_rejected``, ``gps_frozen``, ``heading_frozen``,
``offsets_accepted``, ``steps_limited``) are for ``/diagnostics``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["FREEZE_SAMPLES_NOISY", "GateParams", "ReferenceGate", "freeze_samples_for"]

#: Identical consecutive readings taken as a frozen output when the sensors are noisy.
FREEZE_SAMPLES_NOISY = 3


def freeze_samples_for(sensor_noise: bool) -> int:
    """``freeze_samples`` for a loop whose sensors are noisy (FREEZE_SAMPLES_NOISY) or not (0).

    A noisy sensor never repeats a reading to the bit; a noise-free one (the thesis's
    noise-free experiments) does so legitimately, so the detector is off there.
    """
    if not isinstance(sensor_noise, bool):
        raise ValueError(f"sensor_noise must be a bool, got {sensor_noise!r}")
    return FREEZE_SAMPLES_NOISY if sensor_noise else 0


@dataclass(frozen=True)
class GateParams:
    """Settings of :class:`ReferenceGate` (see the module docstring).

    Attributes
    ----------
    gps_threshold, heading_threshold : float
        Largest accepted normalised innovation squared (> 0; inf = no gating).
    accept_after : float
        Seconds of continuous rejection after which an offset is accepted (> 0).
    settle_time : float
        Seconds after the estimator's start during which every reading is fused
        (>= 0; 0 = gate from the first reading).
    freeze_samples : int
        Identical consecutive readings that mean a frozen sensor (>= 2; 0 = off).
    max_position_step : float
        Largest position-estimate step per fix (m, > 0; inf = unbounded).
    max_heading_step : float
        Largest heading-estimate step per heading (rad, > 0; inf = unbounded).
    """

    gps_threshold: float = 25.0
    heading_threshold: float = 25.0
    accept_after: float = 60.0
    settle_time: float = 60.0
    freeze_samples: int = 0
    max_position_step: float = 2.0
    max_heading_step: float = math.radians(2.0)

    def __post_init__(self) -> None:
        for name in ("gps_threshold", "heading_threshold", "accept_after", "max_position_step",
                     "max_heading_step"):  # fmt: skip
            v = float(getattr(self, name))
            if not v > 0.0:  # also NaN
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
            object.__setattr__(self, name, v)
        v = float(self.settle_time)
        if not v >= 0.0 or math.isinf(v):  # also NaN
            raise ValueError(f"settle_time must be finite and >= 0, got {self.settle_time!r}")
        object.__setattr__(self, "settle_time", v)
        n = self.freeze_samples
        if isinstance(n, bool) or not isinstance(n, int) or (n != 0 and n < 2):
            raise ValueError(f"freeze_samples must be 0 or an integer >= 2, got {n!r}")


class _Channel:
    """Gate state of one sensor."""

    def __init__(self, threshold: float) -> None:
        self.threshold = threshold
        self.rejected = 0
        self.frozen = 0
        self.reject_since: float | None = None  # filter time of the first of a run of rejections
        self.open = False  # offset accepted: gating suspended until innovations are back in
        self.last: tuple[float, ...] | None = None
        self.repeats = 0


class ReferenceGate:
    """Innovation gate, freeze detector and step limit for GPS and heading.

    Parameters
    ----------
    params : GateParams, optional
    """

    def __init__(self, params: GateParams | None = None) -> None:
        self.params = params or GateParams()
        self._gps = _Channel(self.params.gps_threshold)
        self._heading = _Channel(self.params.heading_threshold)
        self.offsets_accepted = 0
        self.steps_limited = 0
        self._settled_at = -math.inf  # filter time from which readings are gated
        self.new_cycle()

    # -- counters --------------------------------------------------------------
    @property
    def gps_rejected(self) -> int:
        """GPS fixes rejected by the innovation gate."""
        return self._gps.rejected

    @property
    def heading_rejected(self) -> int:
        """Headings rejected by the innovation gate."""
        return self._heading.rejected

    @property
    def gps_frozen(self) -> int:
        """GPS fixes rejected as a frozen output."""
        return self._gps.frozen

    @property
    def heading_frozen(self) -> int:
        """Headings rejected as a frozen output."""
        return self._heading.frozen

    def counters(self) -> dict[str, int]:
        """All counters, for diagnostics."""
        return {
            "gps_rejected": self.gps_rejected,
            "heading_rejected": self.heading_rejected,
            "gps_frozen": self.gps_frozen,
            "heading_frozen": self.heading_frozen,
            "offsets_accepted": self.offsets_accepted,
            "steps_limited": self.steps_limited,
        }

    # -- decisions ---------------------------------------------------------------
    def frozen(self, sensor: str, reading: tuple[float, ...]) -> bool:
        """True (and counted) if ``reading`` repeats the sensor's last ones to the bit."""
        ch = self._channel(sensor)
        n = self.params.freeze_samples
        if reading == ch.last:
            ch.repeats += 1
        else:
            ch.repeats = 1
            ch.last = reading
        if n and ch.repeats >= n:
            ch.frozen += 1
            return True
        return False

    def started(self, t: float) -> None:
        """The estimator started at filter time ``t`` (s): fuse everything for ``settle_time``."""
        self._settled_at = float(t) + self.params.settle_time
        for ch in (self._gps, self._heading):
            ch.reject_since = None
            ch.open = False

    def accept(self, sensor: str, d2: float, t: float) -> bool:
        """Whether to fuse a reading with normalised innovation ``d2`` at filter time ``t`` (s)."""
        ch = self._channel(sensor)
        if d2 <= ch.threshold or t < self._settled_at:
            ch.reject_since = None
            ch.open = False
            return True
        if ch.open:
            return True
        if ch.reject_since is None:
            ch.reject_since = t
        elif t - ch.reject_since >= self.params.accept_after:
            ch.open = True  # persistent: taken as real, fused at the bounded step
            ch.reject_since = None
            self.offsets_accepted += 1
            return True
        ch.rejected += 1
        return False

    def new_cycle(self) -> None:
        """Start a control cycle: the step budgets are per cycle (all corrections in it)."""
        self._budget = [self.params.max_position_step, self.params.max_heading_step]

    def step_scale(self, sensor: str, step: float) -> float:
        """Factor in [0, 1] on a correction that would move the estimate by ``step``
        (m for ``gps`` — any correction's position part —, rad for ``heading``), within
        what is left of this cycle's budget (:meth:`new_cycle`)."""
        i = 0 if sensor == "gps" else 1
        left = self._budget[i]
        if step <= left:
            self._budget[i] = left - step
            return 1.0
        self.steps_limited += 1
        self._budget[i] = 0.0
        return left / step

    def _channel(self, sensor: str) -> _Channel:
        if sensor == "gps":
            return self._gps
        if sensor == "heading":
            return self._heading
        raise ValueError(f"sensor must be 'gps' or 'heading', got {sensor!r}")
