"""Frame conventions: NED/FRD inside dp_core, ENU/FLU (REP-103/REP-105) on the wire.

Frame ids, stamps and duck-typed message readers/writers built on the frame
maths of :mod:`dp_core.frames`.  No rclpy: also used by the bag analysis
(:mod:`dp_analysis`) on messages deserialized by ``rosbags``.

Inside (Fossen)::

    eta = [north, east, psi]   NED world frame, psi clockwise from north (rad)
    nu  = [u, v, r]            body FRD (forward, starboard, down)
    tau = [X, Y, N]            body FRD

On the wire (``map`` is ENU, ``base_link`` is FLU)::

    x_enu = east, y_enu = north, z_enu = -down
    yaw_enu = pi/2 - psi            (counter-clockwise from east)
    u_flu = u, v_flu = -v, r_flu = -r
    X_flu = X, Y_flu = -Y, N_flu = -N
    thruster angle_flu = -angle_frd (angle of the thrust vector from the bow)

The message helpers at the end are duck-typed: they read and write attributes
(``msg.pose.pose.position.x``), so they work on rclpy messages and on
``rosbags`` dataclasses alike.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from dp_core.frames import (
    angle_from_flu,
    angle_to_flu,
    eta_from_enu,
    eta_to_enu,
    nu_from_flu,
    nu_to_flu,
    quaternion_to_yaw,
    tau_from_flu,
    tau_to_flu,
    yaw_to_quaternion,
)
from dp_core.thrusters import THRUSTER_NAMES

__all__ = [
    "FRAME_ANEMOMETER",
    "FRAME_BASE",
    "FRAME_GPS",
    "FRAME_IMU",
    "FRAME_MAP",
    "THRUSTER_NAMES",
    "UNUSED_VARIANCE",
    "eta_from_pose",
    "eta_nu_from_odometry",
    "fill_joint_state",
    "fill_odometry",
    "fill_pose",
    "fill_wrench",
    "sec_to_stamp",
    "stamp_to_sec",
    "tau_from_wrench",
    "thrusters_from_joint_state",
]

# REP-105 frame ids: world frame ENU, body frame FLU, sensor frames on the body.
FRAME_MAP = "map"
FRAME_BASE = "base_link"
FRAME_GPS = "gps_link"
FRAME_IMU = "imu_link"
FRAME_ANEMOMETER = "anemometer_link"

# Variance written for degrees of freedom a planar (3-DOF) model does not
# estimate or measure (z, roll, pitch; GPS altitude): "very uncertain", the
# usual ROS convention for unused entries of a known covariance (m^2, rad^2).
UNUSED_VARIANCE = 1.0e6


def stamp_to_sec(stamp: Any) -> float:
    """Seconds of a ``builtin_interfaces/Time``-like object (``.sec``, ``.nanosec``)."""
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def sec_to_stamp(t: float) -> tuple[int, int]:
    """Seconds to ``(sec, nanosec)`` with ``0 <= nanosec < 1e9`` (rounded to the nanosecond)."""
    if not math.isfinite(t):
        raise ValueError(f"time must be finite, got {t}")
    total = round(float(t) * 1e9)
    sec, nanosec = divmod(total, 1_000_000_000)
    return int(sec), int(nanosec)


# -- duck-typed message readers and writers -------------------------------------


def _unwrap(msg: Any, attr: str) -> Any:
    """Descend through ``.pose`` / ``.wrench`` wrappers until ``attr`` is present.

    So ``eta_from_pose`` accepts Pose, PoseStamped, PoseWithCovariance(Stamped).
    """
    inner = msg
    for _ in range(3):
        if hasattr(inner, attr):
            return inner
        for wrapper in ("pose", "wrench"):
            if hasattr(inner, wrapper):
                inner = getattr(inner, wrapper)
                break
        else:
            break
    raise ValueError(f"{type(msg).__name__} has no field {attr!r}")


def eta_from_pose(pose: Any) -> np.ndarray:
    """``eta`` (NED) from a Pose-like message in ENU ``map`` (Pose, PoseStamped, ...)."""
    p = _unwrap(pose, "position")
    q = p.orientation
    yaw = quaternion_to_yaw(q.x, q.y, q.z, q.w)
    return eta_from_enu([p.position.x, p.position.y, yaw])


def fill_pose(pose: Any, eta: Sequence[float] | np.ndarray) -> Any:
    """Write ``eta`` (NED) into a Pose-like message as ENU; returns the message."""
    x, y, yaw = eta_to_enu(eta)
    p = _unwrap(pose, "position")
    p.position.x, p.position.y, p.position.z = float(x), float(y), 0.0
    q = p.orientation
    q.x, q.y, q.z, q.w = yaw_to_quaternion(yaw)
    return pose


def eta_nu_from_odometry(odom: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(eta, nu)`` from an Odometry-like message (pose ENU in ``map``, twist FLU in ``base_link``)."""
    eta = eta_from_pose(odom.pose.pose)
    tw = odom.twist.twist
    nu = nu_from_flu([tw.linear.x, tw.linear.y, tw.angular.z])
    return eta, nu


def fill_odometry(odom: Any, eta: Sequence[float] | np.ndarray, nu: Sequence[float] | np.ndarray) -> Any:
    """Write ``eta`` (NED) and ``nu`` (FRD) into an Odometry-like message; returns it."""
    fill_pose(odom.pose.pose, eta)
    u, v, r = nu_to_flu(nu)
    tw = odom.twist.twist
    tw.linear.x, tw.linear.y, tw.linear.z = float(u), float(v), 0.0
    tw.angular.x, tw.angular.y, tw.angular.z = 0.0, 0.0, float(r)
    return odom


def tau_from_wrench(wrench: Any) -> np.ndarray:
    """``tau = [X, Y, N]`` (FRD) from a Wrench-like message in FLU (Wrench or WrenchStamped)."""
    w = _unwrap(wrench, "force")
    return tau_from_flu([w.force.x, w.force.y, w.torque.z])


def fill_wrench(wrench: Any, tau: Sequence[float] | np.ndarray) -> Any:
    """Write ``tau`` (FRD) into a Wrench-like message as FLU; returns the message."""
    fx, fy, mz = tau_to_flu(tau)
    w = _unwrap(wrench, "force")
    w.force.x, w.force.y, w.force.z = float(fx), float(fy), 0.0
    w.torque.x, w.torque.y, w.torque.z = 0.0, 0.0, float(mz)
    return wrench


def thrusters_from_joint_state(
    js: Any, names: Sequence[str] = THRUSTER_NAMES
) -> tuple[np.ndarray, np.ndarray]:
    """Azimuth angles (FRD, rad) and thrusts (N) from a JointState-like message.

    Parameters
    ----------
    js : JointState-like
        ``name``, ``position`` (angle, FLU, rad) and ``effort`` (thrust, N).
    names : sequence of str
        Joint names in the order wanted for the result (dp_core's order).

    Returns
    -------
    angle_frd, thrust_n : numpy.ndarray
        Shape ``(len(names),)`` each, in the order of ``names``.

    Raises
    ------
    ValueError
        If a name is missing or the arrays do not match the names (run
        :func:`dp_interfaces.validate.validate_joint_state` first on input).
    """
    msg_names = list(js.name)
    position = np.asarray(js.position, dtype=float)
    effort = np.asarray(js.effort, dtype=float)
    if position.shape != (len(msg_names),) or effort.shape != (len(msg_names),):
        raise ValueError(
            f"joint state has {len(msg_names)} names, {position.size} positions, {effort.size} efforts"
        )
    try:
        idx = [msg_names.index(n) for n in names]
    except ValueError:
        missing = [n for n in names if n not in msg_names]
        raise ValueError(f"joint state lacks joint(s) {', '.join(missing)}") from None
    return np.asarray(angle_from_flu(position[idx]), dtype=float).reshape(-1), effort[idx]


def fill_joint_state(
    js: Any,
    names: Sequence[str],
    angle_frd: Sequence[float] | np.ndarray,
    thrust_n: Sequence[float] | np.ndarray,
) -> Any:
    """Write azimuth angles (FRD, rad) and thrusts (N) into a JointState-like message; returns it."""
    names = list(names)
    angle = np.asarray(angle_frd, dtype=float).reshape(-1)
    thrust = np.asarray(thrust_n, dtype=float).reshape(-1)
    if angle.shape != (len(names),) or thrust.shape != (len(names),):
        raise ValueError(
            f"need one angle and one thrust per name ({len(names)}), got {angle.shape} and {thrust.shape}"
        )
    js.name = names
    js.position = [float(a) for a in np.atleast_1d(angle_to_flu(angle))]
    js.velocity = []
    js.effort = [float(t) for t in thrust]
    return js
