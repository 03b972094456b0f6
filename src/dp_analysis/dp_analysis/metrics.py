"""Station-keeping metrics from a bag: position and heading error, thruster use.

All errors are taken in NED against the set point in force at each sample
(the latest ``/dp/setpoint`` stamped at or before it; samples before the
first set point use the first one):

* horizontal error ``e_h = sqrt((n - n_sp)^2 + (e - e_sp)^2)`` (m), heading
  error ``wrap(psi - psi_sp)`` (reported in degrees);
* "without sensor noise": the ground truth ``/dp/vessel/odom``;
* "with sensor noise": the GPS fix converted to the local NED frame of the
  GPS datum (:class:`dp_core.sensors.LocalFrame`), and the gyro heading.

Thruster use is the thrust fraction ``|thrust| / max thrust`` (0..1) of each
azimuth when the maximum thrust is known, otherwise thrust in newtons.  The
command rate of change is the RMS of the finite-difference rate between
consecutive commands; the time saturated is the time (zero-order hold between
commands) during which any command fraction is at least
:data:`SATURATION_FRACTION`.  Everything is taken after the warm-up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dp_analysis.bag import BagData, Series
from dp_core.frames import wrap_angle
from dp_core.metrics import SATURATION_FRACTION, hold_metrics, rms_rate, saturation_time, stats
from dp_core.sensors import LocalFrame
from dp_core.thrusters import THRUSTER_NAMES

__all__ = [
    "SATURATION_FRACTION",
    "ErrorSeries",
    "bag_hold_metrics",
    "compute_metrics",
    "gps_error",
    "gyro_error",
    "position_error",
    "setpoint_at",
    "stats",
    "thrust_values",
]


@dataclass(frozen=True)
class ErrorSeries:
    """Error against the set point at the samples of one topic.

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Time (s).
    north, east : numpy.ndarray or None, shape (n,)
        Position error components (m); None for a heading-only error.
    horizontal : numpy.ndarray or None, shape (n,)
        Horizontal distance from the set point (m).
    heading : numpy.ndarray or None, shape (n,)
        Heading error wrapped to (-pi, pi] (rad).
    """

    t: np.ndarray
    north: np.ndarray | None
    east: np.ndarray | None
    horizontal: np.ndarray | None
    heading: np.ndarray | None


def setpoint_at(data: BagData, t: np.ndarray) -> np.ndarray:
    """Set point ``[north, east, psi]`` in force at each time ``t`` (s), shape (n, 3).

    Uses the latest set point stamped at or before each time; before the
    first one, the first.  Without a ``/dp/setpoint`` topic the first
    ground-truth pose is the set point.

    Raises
    ------
    ValueError
        If the bag has neither a set point nor a ground truth.
    """
    t = np.asarray(t, dtype=float)
    sp = data.get("setpoint")
    if sp is None:
        odom = data.get("odom")
        if odom is None:
            raise ValueError("no set point and no ground truth in the bag")
        return np.broadcast_to(odom.cols("north", "east", "psi")[0], (t.size, 3)).copy()
    idx = np.clip(np.searchsorted(sp.t, t, side="right") - 1, 0, len(sp) - 1)
    return sp.cols("north", "east", "psi")[idx]


def _has_reference(data: BagData) -> bool:
    """A set point exists, given or taken from the first ground-truth pose."""
    return data.get("setpoint") is not None or data.get("odom") is not None


def position_error(data: BagData) -> ErrorSeries | None:
    """Ground-truth error (without sensor noise) at the odometry samples; None without odometry."""
    odom = data.get("odom")
    if odom is None:
        return None
    sp = setpoint_at(data, odom.t)
    dn = odom.col("north") - sp[:, 0]
    de = odom.col("east") - sp[:, 1]
    return ErrorSeries(odom.t, dn, de, np.hypot(dn, de), wrap_angle(odom.col("psi") - sp[:, 2]))


def gps_error(data: BagData, frame: LocalFrame | None) -> ErrorSeries | None:
    """GPS-measured position error (with sensor noise); None without GPS fixes, datum or set point.

    Fixes whose ``status.status`` is negative (no fix) are left out.
    """
    gps = data.get("gps")
    if gps is None or frame is None or not _has_reference(data):
        return None
    ok = gps.col("status") >= 0
    if not np.any(ok):
        return None
    t = gps.t[ok]
    ned = np.array(
        [
            frame.to_ned(math.radians(lat), math.radians(lon), h)
            for lat, lon, h in gps.cols("lat_deg", "lon_deg", "alt")[ok]
        ]
    )
    sp = setpoint_at(data, t)
    dn, de = ned[:, 0] - sp[:, 0], ned[:, 1] - sp[:, 1]
    return ErrorSeries(t, dn, de, np.hypot(dn, de), None)


def gyro_error(data: BagData) -> ErrorSeries | None:
    """Gyro-measured heading error (with sensor noise); None without gyro samples or set point."""
    gyro = data.get("gyro")
    if gyro is None or not _has_reference(data):
        return None
    sp = setpoint_at(data, gyro.t)
    return ErrorSeries(gyro.t, None, None, None, wrap_angle(gyro.col("psi") - sp[:, 2]))


def thrust_values(series: Series, max_thrust: np.ndarray | None) -> np.ndarray:
    """Thrust of each azimuth, shape (n, 2): ``|thrust| / max_thrust`` or, without it, N."""
    thrust = np.abs(series.cols(*(f"thrust_{n}" for n in THRUSTER_NAMES)))
    return thrust if max_thrust is None else thrust / np.asarray(max_thrust, dtype=float)


def _angles(series: Series) -> np.ndarray:
    return series.cols(*(f"angle_{n}" for n in THRUSTER_NAMES))


def _after(t: np.ndarray, warmup_s: float) -> np.ndarray:
    return t >= warmup_s


def _error_stats(err: ErrorSeries | None, attr: str, warmup_s: float, scale: float = 1.0) -> dict | None:
    if err is None or getattr(err, attr) is None:
        return None
    keep = _after(err.t, warmup_s)
    if not np.any(keep):
        return None
    out = stats(getattr(err, attr)[keep] * scale)
    return out


def _thruster_metrics(data: BagData, warmup_s: float, max_thrust: np.ndarray | None) -> dict:
    unit = "fraction" if max_thrust is not None else "N"
    out: dict = {
        "unit": unit,
        "max_thrust_N": (
            {n: float(v) for n, v in zip(THRUSTER_NAMES, max_thrust)} if max_thrust is not None else None
        ),
    }
    per = {n: {} for n in THRUSTER_NAMES}
    for key in ("command", "state"):
        s = data.get(key)
        if s is None:
            continue
        keep = _after(s.t, warmup_s)
        if not np.any(keep):
            continue
        thrust = thrust_values(s, max_thrust)[keep]
        angle = _angles(s)[keep]
        t = s.t[keep]
        for i, n in enumerate(THRUSTER_NAMES):
            per[n][f"{key}_mean"] = float(np.mean(thrust[:, i]))
            per[n][f"{key}_peak"] = float(np.max(thrust[:, i]))
            if key == "command":
                per[n][f"command_rate_rms_{unit}_per_s"] = rms_rate(t, thrust[:, i])
                rate = rms_rate(t, angle[:, i], wrap=True)
                per[n]["command_angle_rate_rms_deg_per_s"] = None if rate is None else math.degrees(rate)
        if key == "command":
            sat = saturation_time(t, thrust) if max_thrust is not None else None
            out["time_saturated_s"] = None if sat is None else sat[0]
            out["time_saturated_fraction"] = None if sat is None else sat[1]
    out.update(per)
    return out


def compute_metrics(
    data: BagData,
    warmup_s: float = 0.0,
    *,
    max_thrust: np.ndarray | None = None,
    frame: LocalFrame | None = None,
) -> dict:
    """Station-keeping metrics of a bag (a JSON-ready dict).

    Parameters
    ----------
    data : BagData
        From :func:`dp_analysis.load_bag`.
    warmup_s : float
        Samples earlier than this (s from the start of the ground truth) are
        left out of every statistic.
    max_thrust : numpy.ndarray, shape (2,), optional
        Maximum thrust (N) of ``azimuth_aft``, ``azimuth_fwd``; without it
        thrust is reported in N and the time saturated is None.
    frame : dp_core.sensors.LocalFrame, optional
        GPS datum; without it the error with sensor noise is None.

    Returns
    -------
    dict
        ``position_error_m`` and ``heading_error_deg`` (truth), their
        ``*_gps_m`` / ``*_gyro_deg`` counterparts with sensor noise, each
        ``{rms, p95, max, samples}`` or None; ``thrusters`` (per azimuth
        command/state mean and peak, command rate RMS, time saturated);
        ``topics`` (type, count, rate_hz); ``missing_topics``, ``warnings`` (what makes the
        numbers doubtful, e.g. no set point) and ``notes``.

    Raises
    ------
    ValueError
        If ``warmup_s`` is negative or not finite, ``max_thrust`` is not two
        positive numbers, or the warm-up leaves no ground-truth sample.
    """
    if not (math.isfinite(warmup_s) and warmup_s >= 0.0):
        raise ValueError(f"warm-up must be a finite number of seconds >= 0, got {warmup_s}")
    if max_thrust is not None:
        max_thrust = np.asarray(max_thrust, dtype=float)
        if max_thrust.shape != (2,) or not np.all(max_thrust > 0):
            raise ValueError(f"max_thrust must be two positive numbers (N), got {max_thrust}")
    truth = position_error(data)
    if truth is not None and not np.any(_after(truth.t, warmup_s)):
        raise ValueError(
            f"warm-up {warmup_s:g} s leaves no ground-truth sample (the bag covers {truth.t[-1]:.1f} s)"
        )
    notes = list(data.notes)
    warnings = []
    if data.get("setpoint") is None and truth is not None:
        warnings.append(
            "no set point in the bag (neither /dp/controller/setpoint nor /dp/setpoint): the errors "
            "below are measured from the first ground-truth pose, not from where the vessel was told to be"
        )
        notes.append("no set point: the first ground-truth pose is used as the set point")
    if not _has_reference(data):
        notes.append("no set point and no ground truth: no error can be computed")
    if data.get("gps") is not None and frame is None:
        notes.append("no GPS datum: the position error with sensor noise is not computed")
    if max_thrust is None:
        notes.append("maximum thrust unknown: thrust is reported in N, time saturated not computed")
    deg = math.degrees(1.0)
    return {
        "bag": str(data.path),
        "duration_s": data.duration,
        "warmup_s": float(warmup_s),
        "position_error_m": _error_stats(truth, "horizontal", warmup_s),
        "heading_error_deg": _error_stats(truth, "heading", warmup_s, deg),
        "position_error_gps_m": _error_stats(gps_error(data, frame), "horizontal", warmup_s),
        "heading_error_gyro_deg": _error_stats(gyro_error(data), "heading", warmup_s, deg),
        "thrusters": _thruster_metrics(data, warmup_s, max_thrust),
        "topics": {
            name: {"type": info.type, "count": info.count, "rate_hz": info.rate_hz}
            for name, info in data.topics.items()
        },
        "missing_topics": list(data.missing),
        "warnings": warnings,
        "notes": notes,
    }


def bag_hold_metrics(data: BagData, warmup_s: float, max_thrust: np.ndarray) -> dict[str, float]:
    """:func:`dp_core.metrics.hold_metrics` of a recorded run, the batch simulator's figures.

    The ground truth and the actual thrust are resampled (linear; heading unwrapped) on
    the command stamps, which are the control instants; times are from the start of
    the bag.

    Raises
    ------
    ValueError
        Without ground truth or thruster commands in the bag.
    """
    odom, cmd, state = data.get("odom"), data.get("command"), data.get("state")
    if odom is None or cmd is None:
        raise ValueError(f"{data.path}: no ground truth or no thruster commands in the bag")
    t = cmd.t
    pose = odom.cols("north", "east", "psi").copy()
    pose[:, 2] = np.unwrap(pose[:, 2])
    eta = np.column_stack([np.interp(t, odom.t, pose[:, i]) for i in range(3)])
    eta[:, 2] = wrap_angle(eta[:, 2])
    max_thrust = np.asarray(max_thrust, dtype=float)
    cmd_fraction = thrust_values(cmd, max_thrust)
    fraction = None
    if state is not None:
        actual = thrust_values(state, max_thrust)
        fraction = np.column_stack([np.interp(t, state.t, actual[:, i]) for i in range(2)])
    return hold_metrics(
        t,
        eta,
        setpoint_at(data, t),
        cmd_fraction,
        _angles(cmd),
        warmup=warmup_s,
        fraction=fraction,
    )
