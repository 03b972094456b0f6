"""Build ROS messages from dp_core quantities and parse them back.

dp_core speaks NED/FRD, SI, radians; the wire speaks REP-103/REP-105 (ENU
``map``, FLU ``base_link``) and, for NavSatFix, degrees.  All conversions go
through :mod:`dp_interfaces.frames`; this module adds the rclpy message
types, headers and covariances.

Stamps (``stamp`` arguments) may be a float in seconds, an
``rclpy.time.Time`` or a ``builtin_interfaces/Time`` message.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time as TimeMsg
from geometry_msgs.msg import PoseStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState, NavSatFix, NavSatStatus
from std_msgs.msg import Header

from dp_core import frames as core_frames
from dp_interfaces import frames
from dp_interfaces.frames import (
    FRAME_ANEMOMETER,
    FRAME_BASE,
    FRAME_GPS,
    FRAME_IMU,
    FRAME_MAP,
    THRUSTER_NAMES,
    UNUSED_VARIANCE,
)

__all__ = [
    "air_velocity_msg",
    "apparent_wind_msg",
    "clock_msg",
    "header",
    "imu_msg",
    "joint_state_msg",
    "navsatfix_msg",
    "odometry_msg",
    "parse_air_velocity",
    "parse_apparent_wind",
    "parse_imu",
    "parse_imu_rate",
    "parse_joint_state",
    "parse_navsatfix",
    "parse_odometry",
    "parse_pose",
    "parse_wrench",
    "pose_msg",
    "time_msg",
    "wrench_msg",
]

Stamp = float | Time | TimeMsg


def time_msg(stamp: Stamp) -> TimeMsg:
    """A ``builtin_interfaces/Time`` from seconds, an rclpy ``Time`` or a ``Time`` message."""
    if isinstance(stamp, TimeMsg):
        return stamp
    if isinstance(stamp, Time):
        return stamp.to_msg()
    if isinstance(stamp, bool) or not isinstance(stamp, int | float):
        raise TypeError(f"stamp must be seconds, rclpy Time or builtin_interfaces/Time, got {stamp!r}")
    sec, nanosec = frames.sec_to_stamp(float(stamp))
    return TimeMsg(sec=sec, nanosec=nanosec)


def header(stamp: Stamp, frame_id: str) -> Header:
    """A ``std_msgs/Header``."""
    return Header(stamp=time_msg(stamp), frame_id=frame_id)


def clock_msg(t: Stamp) -> Clock:
    """A ``rosgraph_msgs/Clock`` for sim time ``t``."""
    return Clock(clock=time_msg(t))


def _cov6(p3: np.ndarray | None, dofs: tuple[int, int, int]) -> np.ndarray:
    """6x6 row-major covariance with the planar (3, 3) block ``p3`` at ``dofs``.

    The other three degrees of freedom get :data:`~dp_interfaces.frames.UNUSED_VARIANCE`.
    ``None`` gives all zeros (ROS: covariance unknown).
    """
    cov = np.zeros((6, 6))
    if p3 is None:
        return cov.ravel()
    for i in range(6):
        if i not in dofs:
            cov[i, i] = UNUSED_VARIANCE
    cov[np.ix_(dofs, dofs)] = p3
    return cov.ravel()


def odometry_msg(
    eta: Sequence[float] | np.ndarray,
    nu: Sequence[float] | np.ndarray,
    stamp: Stamp,
    frame_id: str = FRAME_MAP,
    child_frame_id: str = FRAME_BASE,
    pose_cov: np.ndarray | None = None,
    twist_cov: np.ndarray | None = None,
) -> Odometry:
    """``nav_msgs/Odometry`` for pose ``eta`` (NED) and body velocity ``nu`` (FRD).

    Parameters
    ----------
    eta, nu : array_like, shape (3,)
        ``[north, east, psi]`` (m, m, rad) and ``[u, v, r]`` (m/s, m/s, rad/s).
    stamp : float, rclpy Time or builtin_interfaces/Time
        Time of the state.
    frame_id, child_frame_id : str
        World frame (ENU) and body frame (FLU) ids.
    pose_cov : numpy.ndarray, shape (3, 3), optional
        Covariance of ``eta`` (NED order); written to the x, y, yaw block in
        ENU, z/roll/pitch get ``UNUSED_VARIANCE``.  ``None``: all zeros.
    twist_cov : numpy.ndarray, shape (3, 3), optional
        Covariance of ``nu`` (FRD); written to the vx, vy, wz block in FLU.
    """
    msg = Odometry(header=header(stamp, frame_id), child_frame_id=child_frame_id)
    frames.fill_odometry(msg, eta, nu)
    p_enu = None if pose_cov is None else core_frames.cov_eta_to_enu(pose_cov)
    p_flu = None if twist_cov is None else core_frames.cov_nu_to_flu(twist_cov)
    msg.pose.covariance = _cov6(p_enu, (0, 1, 5))
    msg.twist.covariance = _cov6(p_flu, (0, 1, 5))
    return msg


def parse_odometry(msg: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(eta, nu)`` (NED, FRD) from an Odometry-like message."""
    return frames.eta_nu_from_odometry(msg)


def wrench_msg(tau: Sequence[float] | np.ndarray, stamp: Stamp, frame_id: str = FRAME_BASE) -> WrenchStamped:
    """``geometry_msgs/WrenchStamped`` in the body frame (FLU) for ``tau = [X, Y, N]`` (FRD)."""
    msg = WrenchStamped(header=header(stamp, frame_id))
    frames.fill_wrench(msg.wrench, tau)
    return msg


def parse_wrench(msg: Any) -> np.ndarray:
    """``tau = [X, Y, N]`` (FRD) from a Wrench(Stamped)-like message."""
    return frames.tau_from_wrench(msg)


def air_velocity_msg(v_ned: Sequence[float], stamp: Stamp, frame_id: str = FRAME_MAP) -> Vector3Stamped:
    """``geometry_msgs/Vector3Stamped`` (ENU, m/s) for the air velocity over ground ``[V_n, V_e]``."""
    msg = Vector3Stamped(header=header(stamp, frame_id))
    msg.vector.x, msg.vector.y = core_frames.air_velocity_to_enu(v_ned)
    return msg


def parse_air_velocity(msg: Any) -> np.ndarray:
    """``[V_n, V_e]`` (m/s) from an air-velocity Vector3Stamped in ENU."""
    return core_frames.air_velocity_from_enu(msg.vector.x, msg.vector.y)


def apparent_wind_msg(
    speed: float, angle: float, stamp: Stamp, frame_id: str = FRAME_ANEMOMETER
) -> Vector3Stamped:
    """``geometry_msgs/Vector3Stamped`` (FLU, m/s): the air's velocity relative to the vessel.

    ``speed, angle`` = ``V_rw, gamma_rw`` (eq. 25); see :func:`core_frames.apparent_wind_to_flu`.
    """
    msg = Vector3Stamped(header=header(stamp, frame_id))
    msg.vector.x, msg.vector.y = core_frames.apparent_wind_to_flu(speed, angle)
    return msg


def parse_apparent_wind(msg: Any) -> tuple[float, float]:
    """``(V_rw (m/s), gamma_rw (rad))`` from an apparent-wind Vector3Stamped (FLU)."""
    return core_frames.apparent_wind_from_flu(msg.vector.x, msg.vector.y)


def pose_msg(eta: Sequence[float] | np.ndarray, stamp: Stamp, frame_id: str = FRAME_MAP) -> PoseStamped:
    """``geometry_msgs/PoseStamped`` in ENU for ``eta`` (NED); used for the set point."""
    msg = PoseStamped(header=header(stamp, frame_id))
    frames.fill_pose(msg.pose, eta)
    return msg


def parse_pose(msg: Any) -> np.ndarray:
    """``eta`` (NED) from a Pose(Stamped)-like message in ENU."""
    return frames.eta_from_pose(msg)


def navsatfix_msg(
    lat: float,
    lon: float,
    alt: float,
    sigma_north: float,
    sigma_east: float,
    stamp: Stamp,
    frame_id: str = FRAME_GPS,
    sigma_up: float | None = None,
) -> NavSatFix:
    """``sensor_msgs/NavSatFix`` for a fix at geodetic ``lat, lon`` (rad) and ``alt`` (m).

    Latitude and longitude are converted to degrees here (the message's unit).
    ``position_covariance`` is the ENU diagonal ``[sigma_east^2, sigma_north^2,
    sigma_up^2]`` with ``COVARIANCE_TYPE_DIAGONAL_KNOWN``; an unmeasured altitude
    (``sigma_up=None``) gets ``UNUSED_VARIANCE``.  Status: ``STATUS_FIX``, GPS.
    """
    for name, s in (("sigma_north", sigma_north), ("sigma_east", sigma_east)):
        if not (math.isfinite(s) and s >= 0.0):
            raise ValueError(f"{name} must be finite and >= 0, got {s}")
    var_up = UNUSED_VARIANCE if sigma_up is None else float(sigma_up) ** 2
    msg = NavSatFix(header=header(stamp, frame_id))
    msg.status = NavSatStatus(status=NavSatStatus.STATUS_FIX, service=NavSatStatus.SERVICE_GPS)
    msg.latitude = math.degrees(float(lat))
    msg.longitude = math.degrees(float(lon))
    msg.altitude = float(alt)
    cov = np.zeros((3, 3))
    cov[0, 0], cov[1, 1], cov[2, 2] = float(sigma_east) ** 2, float(sigma_north) ** 2, var_up
    msg.position_covariance = cov.ravel()
    msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
    return msg


def parse_navsatfix(msg: Any) -> tuple[float, float, float, float | None, float | None]:
    """``(lat, lon, alt, sigma_north, sigma_east)`` from a NavSatFix-like message.

    ``lat``, ``lon`` in radians, ``alt`` in m; the sigmas (m) are ``None``
    when the message's covariance type is ``COVARIANCE_TYPE_UNKNOWN``.
    """
    lat, lon = math.radians(msg.latitude), math.radians(msg.longitude)
    if int(msg.position_covariance_type) == NavSatFix.COVARIANCE_TYPE_UNKNOWN:
        return lat, lon, float(msg.altitude), None, None
    cov = np.asarray(msg.position_covariance, dtype=float).reshape(3, 3)
    return lat, lon, float(msg.altitude), math.sqrt(cov[1, 1]), math.sqrt(cov[0, 0])


def imu_msg(
    psi_ned: float,
    sigma_psi: float,
    stamp: Stamp,
    frame_id: str = FRAME_IMU,
    rate_ned: float | None = None,
    sigma_rate: float | None = None,
) -> Imu:
    """``sensor_msgs/Imu`` carrying a gyrocompass heading ``psi_ned`` (rad, clockwise from north).

    Orientation is the ENU yaw quaternion; ``orientation_covariance`` has the
    yaw variance ``sigma_psi^2`` and ``UNUSED_VARIANCE`` for roll and pitch.  With
    ``rate_ned`` (rad/s, the NED yaw rate, positive to starboard) the rate of turn is
    ``angular_velocity.z`` (FLU: ``-rate_ned``) with the variance ``sigma_rate^2`` and
    ``UNUSED_VARIANCE`` for roll and pitch rate; without it the angular velocity is
    unknown.  Linear acceleration is not measured.  Unknown: ``*_covariance[0] = -1``
    (REP-145).
    """
    if not (math.isfinite(sigma_psi) and sigma_psi >= 0.0):
        raise ValueError(f"sigma_psi must be finite and >= 0, got {sigma_psi}")
    msg = Imu(header=header(stamp, frame_id))
    q = msg.orientation
    q.x, q.y, q.z, q.w = core_frames.yaw_to_quaternion(core_frames.yaw_ned_to_enu(float(psi_ned)))
    msg.orientation_covariance = np.diag([UNUSED_VARIANCE, UNUSED_VARIANCE, float(sigma_psi) ** 2]).ravel()
    unknown = np.zeros(9)
    unknown[0] = -1.0
    if rate_ned is None:
        msg.angular_velocity_covariance = unknown
    else:
        if not math.isfinite(rate_ned):
            raise ValueError(f"rate_ned must be finite, got {rate_ned}")
        if sigma_rate is None or not (math.isfinite(sigma_rate) and sigma_rate >= 0.0):
            raise ValueError(f"sigma_rate must be finite and >= 0 with a rate, got {sigma_rate}")
        msg.angular_velocity.z = -float(rate_ned)
        msg.angular_velocity_covariance = np.diag(
            [UNUSED_VARIANCE, UNUSED_VARIANCE, float(sigma_rate) ** 2]
        ).ravel()
    msg.linear_acceleration_covariance = unknown.copy()
    return msg


def parse_imu(msg: Any) -> tuple[float, float | None]:
    """``(psi_ned, sigma_psi)`` from an Imu-like message; ``sigma_psi`` is ``None`` if unknown."""
    q = msg.orientation
    psi = float(core_frames.yaw_enu_to_ned(core_frames.quaternion_to_yaw(q.x, q.y, q.z, q.w)))
    cov = np.asarray(msg.orientation_covariance, dtype=float)
    if cov[0] == -1.0 or cov[8] == 0.0:
        return psi, None
    return psi, math.sqrt(cov[8])


def parse_imu_rate(msg: Any) -> float | None:
    """The NED yaw rate (rad/s) of an Imu-like message, or None when its angular velocity is unknown."""
    if float(msg.angular_velocity_covariance[0]) == -1.0:
        return None
    return -float(msg.angular_velocity.z)


def joint_state_msg(
    names: Sequence[str],
    angle_frd: Sequence[float] | np.ndarray,
    thrust_n: Sequence[float] | np.ndarray,
    stamp: Stamp,
) -> JointState:
    """``sensor_msgs/JointState`` for the azimuths: position = angle (FLU, rad), effort = thrust (N)."""
    msg = JointState(header=header(stamp, FRAME_BASE))
    return frames.fill_joint_state(msg, names, angle_frd, thrust_n)


def parse_joint_state(msg: Any, names: Sequence[str] = THRUSTER_NAMES) -> tuple[np.ndarray, np.ndarray]:
    """``(angle_frd, thrust_n)`` in the order of ``names`` from a JointState-like message."""
    return frames.thrusters_from_joint_state(msg, names)
