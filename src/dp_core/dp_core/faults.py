"""Faults as scenario data: sensor and thruster faults from a scenario's ``faults:`` list.

A scenario file may carry a list of faults, units as everywhere else::

    faults:
      - {kind: gyro_dropout, start: {value: 600, unit: s}, duration: {value: 60, unit: s}}
      - {kind: gps_jump, start: {value: 600, unit: s}, duration: {value: 30, unit: s},
         north: {value: 50, unit: m}, east: {value: 0, unit: m}}
      - {kind: heading_spike, start: {value: 600, unit: s}, value: {value: 180, unit: deg}}
      - {kind: wrong_frame, topic: /dp/sensors/gyro/imu, start: ..., duration: ...}
      - {kind: thruster_failure, start: ..., thruster: azimuth_aft, mode: zero_thrust}

Kinds (``start`` is required; ``duration`` as noted):

``gps_dropout``, ``gyro_dropout``
    No fixes / no heading (and no rate of turn) for ``duration``.
``gps_freeze``
    The last fix before ``start`` is sent again at every sample for ``duration``.
``gps_jump``
    ``north``/``east`` offsets added to every fix for ``duration``.
``heading_spike``
    ``value`` (an angle) added to the heading sent (wrapped) for ``duration``; without
    a ``duration``, the first sample at or after ``start`` only.
``wrong_frame``
    Messages of ``topic`` (one of :data:`SENSOR_TOPICS`) sent with the frame id
    :data:`WRONG_FRAME_ID` for ``duration``.  The controller's frame check drops them;
    in the batch simulator, which has no messages, the reading is dropped for it.
``thruster_failure``
    ``thruster`` (azimuth_aft | azimuth_fwd) fails in ``mode`` ``zero_thrust`` (thrust
    to zero at once and held there) or ``stuck_angle`` (the azimuth stays at its angle
    of ``start``; thrust still follows the command), for ``duration`` (default: for
    the rest of the run).  Applied in the plant's thrusters
    (:meth:`dp_core.thrusters.AzimuthThrusters.set_failure`).

The batch simulator (``dp_core.simulate``) and the nodes that own each signal (the
sensor nodes, the plant) apply the same :class:`Fault` objects through
:class:`SensorFaults` and :class:`ThrusterFaults`, so one file gives the same faults in
both.  A bad entry fails at load with one line naming the file, the key and what is
allowed (:class:`dp_core.config.ConfigError`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dp_core.config import ConfigError, Section, load_yaml
from dp_core.frames import wrap_angle
from dp_core.thrusters import THRUSTER_NAMES

__all__ = [
    "FAULT_KINDS",
    "SENSOR_TOPICS",
    "THRUSTER_MODES",
    "WRONG_FRAME_ID",
    "Fault",
    "SensorFaults",
    "ThrusterFaults",
    "load_faults",
    "parse_faults",
]

FAULT_KINDS = (
    "gps_dropout",
    "gps_freeze",
    "gps_jump",
    "gyro_dropout",
    "heading_spike",
    "wrong_frame",
    "thruster_failure",
)
#: Sensor topics a ``wrong_frame`` fault may name, and the sensor that publishes each.
SENSOR_TOPICS = {
    "/dp/sensors/gps/fix": "gps",
    "/dp/sensors/gyro/imu": "gyro",
    "/dp/sensors/anemometer/wind": "anemometer",
}
THRUSTER_MODES = ("zero_thrust", "stuck_angle")
#: frame_id of the messages a ``wrong_frame`` fault sends.
WRONG_FRAME_ID = "wrong_frame"

# keys each kind accepts besides kind and start
_KEYS = {
    "gps_dropout": {"duration"},
    "gps_freeze": {"duration"},
    "gps_jump": {"duration", "north", "east"},
    "gyro_dropout": {"duration"},
    "heading_spike": {"duration", "value"},
    "wrong_frame": {"duration", "topic"},
    "thruster_failure": {"duration", "thruster", "mode"},
}
_NEEDS_DURATION = {"gps_dropout", "gps_freeze", "gps_jump", "gyro_dropout", "wrong_frame"}


@dataclass(frozen=True)
class Fault:
    """One fault of a scenario (SI units).

    Attributes
    ----------
    kind : str
        One of :data:`FAULT_KINDS`.
    start : float
        Sim time it starts (s).
    duration : float
        How long it lasts (s); ``math.inf`` for a permanent thruster failure, 0 for a
        one-sample heading spike.
    north, east : float
        ``gps_jump`` offsets (m).
    value : float
        ``heading_spike`` offset (rad).
    topic : str
        ``wrong_frame`` topic.
    thruster : int
        ``thruster_failure`` unit index into :data:`dp_core.thrusters.THRUSTER_NAMES`.
    mode : str
        ``thruster_failure`` mode, one of :data:`THRUSTER_MODES`.
    """

    kind: str
    start: float
    duration: float
    north: float = 0.0
    east: float = 0.0
    value: float = 0.0
    topic: str = ""
    thruster: int = -1
    mode: str = ""

    @property
    def end(self) -> float:
        """End time (s); ``inf`` when permanent."""
        return self.start + self.duration

    def active(self, t: float) -> bool:
        """True at sim time ``t`` (s) within ``[start, start + duration)``."""
        return self.start <= t < self.start + self.duration

    @property
    def label(self) -> str:
        """Short description, e.g. ``gps_dropout 600-720 s``."""
        end = "end" if math.isinf(self.end) else f"{self.end:g}"
        extra = {
            "gps_jump": f" ({self.north:g}, {self.east:g}) m",
            "heading_spike": f" {math.degrees(self.value):g} deg",
            "wrong_frame": f" {self.topic}",
            "thruster_failure": f" {THRUSTER_NAMES[self.thruster]} {self.mode}" if self.thruster >= 0 else "",
        }.get(self.kind, "")
        return f"{self.kind}{extra} {self.start:g}-{end} s"


def _parse_one(sec: Section) -> Fault:
    kind = sec.string("kind", choices=list(FAULT_KINDS))
    sec.reject_unknown({"kind", "start", *_KEYS[kind]})
    start = sec.quantity("start", "time", ge=0.0)
    if kind in _NEEDS_DURATION:
        duration = sec.quantity("duration", "time", gt=0.0)
    elif kind == "heading_spike":
        duration = sec.quantity("duration", "time", 0.0, ge=0.0)
    else:  # thruster_failure
        duration = sec.quantity("duration", "time", math.inf, gt=0.0)
    kw: dict[str, Any] = {}
    if kind == "gps_jump":
        kw["north"] = sec.quantity("north", "length", 0.0)
        kw["east"] = sec.quantity("east", "length", 0.0)
        if kw["north"] == 0.0 and kw["east"] == 0.0:
            raise sec.error("north", "gps_jump needs a non-zero north or east offset")
    elif kind == "heading_spike":
        kw["value"] = sec.quantity("value", "angle")
    elif kind == "wrong_frame":
        kw["topic"] = sec.string("topic", choices=list(SENSOR_TOPICS))
    elif kind == "thruster_failure":
        kw["thruster"] = THRUSTER_NAMES.index(sec.string("thruster", choices=list(THRUSTER_NAMES)))
        kw["mode"] = sec.string("mode", choices=list(THRUSTER_MODES))
    return Fault(kind=kind, start=start, duration=duration, **kw)


def parse_faults(scenario: Section) -> tuple[Fault, ...]:
    """The ``faults:`` list of a ``scenario:`` mapping (empty when absent).

    Raises
    ------
    ConfigError
        One line naming the file, the key (e.g. ``scenario.faults[1].mode``) and what
        is allowed.
    """
    if "faults" not in scenario:
        return ()
    raw = scenario.raw("faults")
    if raw == [] or raw is None:
        return ()
    return tuple(_parse_one(s) for s in scenario.sections("faults"))


def load_faults(path: str | Path) -> tuple[Fault, ...]:
    """The faults of a scenario file (what the nodes read from their ``scenario_file``)."""
    top = load_yaml(path)
    if "scenario" not in top:
        raise ConfigError(f"{path}: scenario: missing required key")
    return parse_faults(top.section("scenario"))


class SensorFaults:
    """The faults of one sensor, applied to its readings in sample order.

    Parameters
    ----------
    faults : sequence of Fault
        All faults of the scenario; those of other sensors are ignored.
    sensor : str
        ``"gps"``, ``"gyro"`` or ``"anemometer"``.

    Notes
    -----
    Stateful (the freeze repeats the last fix before it; a one-sample spike is used
    once): call once per sample, in time order.
    """

    def __init__(self, faults: Any, sensor: str) -> None:
        if sensor not in ("gps", "gyro", "anemometer"):
            raise ValueError(f"sensor must be gps, gyro or anemometer, got {sensor!r}")
        self.sensor = sensor
        mine = {
            "gps": ("gps_dropout", "gps_freeze", "gps_jump"),
            "gyro": ("gyro_dropout", "heading_spike"),
            "anemometer": (),
        }[sensor]
        self._faults = [f for f in faults if f.kind in mine]
        self._frames = [f for f in faults if f.kind == "wrong_frame" and SENSOR_TOPICS[f.topic] == sensor]
        self._last_good: tuple[float, float] | None = None
        self._spikes_used: set[int] = set()
        self.applied = 0  # samples changed or dropped by a fault

    def __bool__(self) -> bool:
        return bool(self._faults or self._frames)

    def wrong_frame(self, t: float) -> bool:
        """True if a sample at ``t`` is sent with a wrong frame id."""
        return any(f.active(t) for f in self._frames)

    def position(self, t: float, north: float, east: float) -> tuple[float, float] | None:
        """A GPS fix at ``t`` as sent: None when dropped, else ``(north, east)`` (m)."""
        out: tuple[float, float] | None = (north, east)
        for f in self._faults:
            if not f.active(t):
                continue
            if f.kind == "gps_dropout":
                out = None
            elif f.kind == "gps_freeze":
                out = self._last_good if self._last_good is not None and out is not None else out
            elif f.kind == "gps_jump" and out is not None:
                out = (out[0] + f.north, out[1] + f.east)
        if out is None or out != (north, east):
            self.applied += 1
        else:
            self._last_good = out
        return out

    def heading(self, t: float, psi: float) -> float | None:
        """A heading sample at ``t`` as sent: None when dropped, else the heading (rad)."""
        out: float | None = psi
        for i, f in enumerate(self._faults):
            if f.kind == "gyro_dropout" and f.active(t):
                out = None
            elif f.kind == "heading_spike" and out is not None and t >= f.start:
                if f.duration > 0.0 and f.active(t):
                    out = wrap_angle(out + f.value)
                elif f.duration == 0.0 and i not in self._spikes_used:
                    self._spikes_used.add(i)
                    out = wrap_angle(out + f.value)
        if out is None or out != psi:
            self.applied += 1
        return out


class ThrusterFaults:
    """Thruster failures of a scenario, applied to the plant's thrusters.

    Parameters
    ----------
    faults : sequence of Fault
        All faults of the scenario; only ``thruster_failure`` ones are used.
    """

    def __init__(self, faults: Any) -> None:
        self._faults = [f for f in faults if f.kind == "thruster_failure"]
        self._state: list[str | None] = [None, None]

    def __bool__(self) -> bool:
        return bool(self._faults)

    def update(self, t: float, thrusters: Any) -> list[tuple[int, str | None]]:
        """Set the failures active at ``t`` on ``thrusters`` (an ``AzimuthThrusters``).

        Returns the ``(unit, mode or None)`` changes made (empty most of the time).
        """
        want: list[str | None] = [None, None]
        for f in self._faults:
            if f.active(t):
                want[f.thruster] = f.mode
        changes = []
        for i in (0, 1):
            if want[i] != self._state[i]:
                thrusters.set_failure(i, want[i])
                self._state[i] = want[i]
                changes.append((i, want[i]))
        return changes
