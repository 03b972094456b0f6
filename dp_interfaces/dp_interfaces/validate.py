"""Validators for incoming messages: ``None`` if usable, else a short reason.

A node runs the matching validator on every message before converting it;
a message with a reason is dropped, counted under that reason and reported
(:class:`dp_runtime.diagnostics.Diagnostics`).  Validators never raise: a
message of the wrong shape or type yields ``"malformed: ..."``.  They are
duck-typed (attribute access only, no rclpy import), so they also check
messages read from bags with ``rosbags``.

Reasons are short and stable (``"non-finite pose"``, ``"frame 'odom' != 'map'"``,
no measured values in them) because the diagnostics count drops per reason.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from dp_interfaces.frames import FRAME_BASE, FRAME_MAP, THRUSTER_NAMES

__all__ = [
    "check_covariance",
    "check_finite",
    "check_frame",
    "check_quaternion",
    "check_stamp_window",
    "validate_imu",
    "validate_joint_state",
    "validate_navsatfix",
    "validate_odometry",
    "validate_pose",
    "validate_thruster_command",
    "validate_vector3",
    "validate_wrench",
]

# NavSatFix constants (sensor_msgs/NavSatFix, NavSatStatus), repeated here to stay rclpy-free.
_STATUS_NO_FIX = -1
_COVARIANCE_TYPE_UNKNOWN = 0
# A unit quaternion's norm must be 1 within this (rounding in float32 tools is ~1e-7).
_QUAT_TOL = 1e-3

Reason = str | None


def _never_raises(fn: Callable[..., Reason]) -> Callable[..., Reason]:
    """Turn any exception raised while inspecting a message into a ``malformed`` reason."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Reason:
        try:
            return fn(*args, **kwargs)
        except Exception as exc:  # any garbage in, one reason out
            return f"malformed: {type(exc).__name__}: {exc}"[:120]

    return wrapper


def _first(*reasons: Callable[[], Reason]) -> Reason:
    for check in reasons:
        reason = check()
        if reason is not None:
            return reason
    return None


@_never_raises
def check_finite(what: str, values: Iterable[float]) -> Reason:
    """Reason if any of ``values`` is not a finite number."""
    # Plain loop: for the handful of numbers in a message it is several times faster
    # than building an array (validators run on every message of every subscription).
    isfinite = math.isfinite
    for v in values:
        if not isfinite(v):
            return f"non-finite {what}"
    return None


@_never_raises
def check_frame(header: Any, expected: str | None, what: str = "frame") -> Reason:
    """Reason if ``header.frame_id`` is not ``expected`` (``None``: any frame)."""
    if expected is None:
        return None
    frame = header.frame_id
    if frame != expected:
        return f"{what} {frame!r} != {expected!r}"
    return None


@_never_raises
def check_quaternion(q: Any, what: str = "orientation") -> Reason:
    """Reason if the quaternion ``q`` (``.x .y .z .w``) is non-finite or not of unit norm."""
    vals = [q.x, q.y, q.z, q.w]
    reason = check_finite(what, vals)
    if reason is not None:
        return reason
    norm = math.sqrt(sum(v * v for v in vals))
    if abs(norm - 1.0) > _QUAT_TOL:
        return f"{what} not a unit quaternion"
    return None


@_never_raises
def check_covariance(cov: Any, n: int, what: str = "covariance") -> Reason:
    """Reason if ``cov`` is not a finite, symmetric ``n x n`` (row-major) matrix with diagonal >= 0."""
    arr = np.asarray(cov, dtype=float).ravel()
    if arr.shape != (n * n,):
        return f"{what} has {arr.size} entries, expected {n * n}"
    if not np.isfinite(arr).all():
        return f"non-finite {what}"
    mat = arr.reshape(n, n)
    if (mat.diagonal() < 0.0).any():
        return f"{what} has a negative variance"
    if not arr.any():
        return None  # all zeros: "not given", the common case
    scale = max(1.0, float(np.abs(arr).max()))
    if float(np.abs(mat - mat.T).max()) > 1e-9 * scale:
        return f"{what} not symmetric"
    return None


def _check_stamp(header: Any) -> Reason:
    stamp = header.stamp
    if int(stamp.sec) < 0 or not 0 <= int(stamp.nanosec) < 1_000_000_000:
        return "invalid stamp"
    return None


@_never_raises
def check_stamp_window(header: Any, now: float | None, max_lead: float, max_age: float) -> Reason:
    """Reason if ``header.stamp`` is more than ``max_lead`` s ahead of ``now`` or ``max_age`` s behind.

    ``now`` is the receiving node's time (s); None when it has none yet (a sim-time node
    before its first ``/clock``): then nothing is checked, since every stamp would look
    ahead of a clock at 0.  A stamp of 0 at time 0 is in the window.
    """
    if now is None:
        return None
    stamp = header.stamp
    t = int(stamp.sec) + int(stamp.nanosec) * 1e-9
    if t > now + max_lead:
        return "stamp in the future"
    if t < now - max_age:
        return "stamp too old"
    return None


@_never_raises
def validate_odometry(
    msg: Any, frame_id: str | None = FRAME_MAP, child_frame_id: str | None = FRAME_BASE
) -> Reason:
    """Check a ``nav_msgs/Odometry``: frames, finite pose and twist, unit quaternion, covariances."""
    p, tw = msg.pose.pose, msg.twist.twist
    child = msg.child_frame_id
    return _first(
        lambda: check_frame(msg.header, frame_id),
        lambda: (
            None
            if child_frame_id is None or child == child_frame_id
            else f"child frame {child!r} != {child_frame_id!r}"
        ),
        lambda: _check_stamp(msg.header),
        lambda: check_finite("pose", [p.position.x, p.position.y, p.position.z]),
        lambda: check_quaternion(p.orientation),
        lambda: check_finite(
            "twist",
            [tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.x, tw.angular.y, tw.angular.z],
        ),
        lambda: check_covariance(msg.pose.covariance, 6, "pose covariance"),
        lambda: check_covariance(msg.twist.covariance, 6, "twist covariance"),
    )


@_never_raises
def validate_wrench(msg: Any, frame_id: str | None = FRAME_BASE) -> Reason:
    """Check a ``geometry_msgs/WrenchStamped``: frame and finite force and torque."""
    w = msg.wrench
    return _first(
        lambda: check_frame(msg.header, frame_id),
        lambda: _check_stamp(msg.header),
        lambda: check_finite("wrench", [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z]),
    )


@_never_raises
def validate_vector3(msg: Any, frame_id: str | None = None) -> Reason:
    """Check a ``geometry_msgs/Vector3Stamped``: frame and finite components."""
    v = msg.vector
    return _first(
        lambda: check_frame(msg.header, frame_id),
        lambda: _check_stamp(msg.header),
        lambda: check_finite("vector", [v.x, v.y, v.z]),
    )


@_never_raises
def validate_pose(msg: Any, frame_id: str | None = FRAME_MAP) -> Reason:
    """Check a ``geometry_msgs/PoseStamped`` (e.g. the set point): frame, finite position, unit quaternion."""
    p = msg.pose
    return _first(
        lambda: check_frame(msg.header, frame_id),
        lambda: _check_stamp(msg.header),
        lambda: check_finite("pose", [p.position.x, p.position.y, p.position.z]),
        lambda: check_quaternion(p.orientation),
    )


@_never_raises
def validate_navsatfix(msg: Any, frame_id: str | None = None) -> Reason:
    """Check a ``sensor_msgs/NavSatFix``: has a fix, finite lat/lon/alt in range, sane covariance."""

    def fix() -> Reason:
        return "no fix" if int(msg.status.status) <= _STATUS_NO_FIX else None

    def geodetic() -> Reason:
        reason = check_finite("position", [msg.latitude, msg.longitude, msg.altitude])
        if reason is not None:
            return reason
        if not (-90.0 <= msg.latitude <= 90.0 and -180.0 <= msg.longitude <= 180.0):
            return "latitude/longitude out of range"
        return None

    def cov() -> Reason:
        if int(msg.position_covariance_type) == _COVARIANCE_TYPE_UNKNOWN:
            return None
        return check_covariance(msg.position_covariance, 3, "position covariance")

    return _first(
        lambda: check_frame(msg.header, frame_id), lambda: _check_stamp(msg.header), fix, geodetic, cov
    )


@_never_raises
def validate_imu(msg: Any, frame_id: str | None = None) -> Reason:
    """Check a ``sensor_msgs/Imu`` used as a heading: orientation present and unit, sane covariance.

    A rate of turn (angular velocity covariance not unknown) must be finite with a sane covariance.
    """

    def cov() -> Reason:
        c = np.asarray(msg.orientation_covariance, dtype=float).ravel()
        if c.size == 9 and c[0] == -1.0:
            return "orientation unknown (covariance[0] = -1)"
        return check_covariance(c, 3, "orientation covariance")

    def rate() -> Reason:
        c = np.asarray(msg.angular_velocity_covariance, dtype=float).ravel()
        if c.size == 9 and c[0] == -1.0:
            return None  # no rate of turn: allowed
        if not math.isfinite(float(msg.angular_velocity.z)):
            return "angular_velocity.z not finite"
        return check_covariance(c, 3, "angular velocity covariance")

    return _first(
        lambda: check_frame(msg.header, frame_id),
        lambda: _check_stamp(msg.header),
        cov,
        lambda: check_quaternion(msg.orientation),
        rate,
    )


@_never_raises
def validate_joint_state(
    msg: Any,
    names: Sequence[str] = THRUSTER_NAMES,
    require_position: bool = True,
    require_effort: bool = True,
) -> Reason:
    """Check a ``sensor_msgs/JointState`` of the azimuths.

    Every name must be known (in ``names``) and unique, every joint of
    ``names`` present, and ``position`` / ``effort`` (when required; always
    when non-empty) one finite value per name.
    """
    msg_names = list(msg.name)
    unknown = [n for n in msg_names if n not in names]
    if unknown:
        return f"unknown joint {unknown[0]!r}"
    if len(set(msg_names)) != len(msg_names):
        return "duplicate joint name"
    missing = [n for n in names if n not in msg_names]
    if missing:
        return f"missing joint {missing[0]!r}"
    for field, required in (("position", require_position), ("velocity", False), ("effort", require_effort)):
        values = list(getattr(msg, field))
        if not values and not required:
            continue
        if len(values) != len(msg_names):
            return f"{len(values)} {field} values for {len(msg_names)} joints"
        reason = check_finite(field, values)
        if reason is not None:
            return reason
    return None


# Rounding allowed on a thrust command beyond [0, max] (fraction of the unit's maximum).
THRUST_ROUNDING = 1e-6
# Largest azimuth angle command accepted (rad): one turn either way; the controller sends
# (-pi, pi], anything beyond a turn is not an angle a unit is meant to be driven to.
MAX_ANGLE_COMMAND = 2.0 * math.pi


@_never_raises
def validate_thruster_command(
    msg: Any,
    max_thrust: Sequence[float],
    names: Sequence[str] = THRUSTER_NAMES,
    rounding: float = THRUST_ROUNDING,
) -> Reason:
    """Check an azimuth command (``sensor_msgs/JointState``: position = angle, effort = thrust).

    On top of :func:`validate_joint_state`: each thrust must lie in
    ``[-rounding, 1 + rounding] * max_thrust`` of its unit (N) and each angle within one
    turn (``|angle| <= 2 pi`` rad).  A command outside is rejected whole: the receiver
    keeps the previous one (only rounding is clipped, by the receiver).
    """
    reason = validate_joint_state(msg, names)
    if reason is not None:
        return reason
    order = {n: i for i, n in enumerate(msg.name)}
    for unit, name in enumerate(names):
        i = order[name]
        thrust, angle, k = float(msg.effort[i]), float(msg.position[i]), float(max_thrust[unit])
        if thrust < -rounding * k:
            return "negative thrust"
        if thrust > (1.0 + rounding) * k:
            return "thrust above the unit's maximum"
        if abs(angle) > MAX_ANGLE_COMMAND + 1e-9:
            return "angle beyond one turn"
    return None
