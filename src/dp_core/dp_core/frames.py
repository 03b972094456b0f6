"""Frame maths: NED/FRD (inside the core) <-> ENU/FLU (REP-103/REP-105, on the wire).

Pure numpy, no messages.  The conventions::

    eta = [north, east, psi]   NED world frame, psi clockwise from north (rad)
    nu  = [u, v, r]            body FRD (forward, starboard, down)
    tau = [X, Y, N]            body FRD

    x_enu = east, y_enu = north, z_enu = -down
    yaw_enu = pi/2 - psi            (counter-clockwise from east)
    u_flu = u, v_flu = -v, r_flu = -r
    X_flu = X, Y_flu = -Y, N_flu = -N
    thruster angle_flu = -angle_frd (angle of the thrust vector from the bow)

:mod:`dp_interfaces.frames` builds the message readers and writers on these
functions; nothing else in the project converts frames.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from dp_core._jit import jit

__all__ = [
    "TWO_PI",
    "air_velocity_from_enu",
    "air_velocity_to_enu",
    "angle_from_flu",
    "angle_to_flu",
    "apparent_wind_from_flu",
    "apparent_wind_to_flu",
    "cov_eta_from_enu",
    "cov_eta_to_enu",
    "cov_nu_from_flu",
    "cov_nu_to_flu",
    "eta_from_enu",
    "eta_to_enu",
    "nu_from_flu",
    "nu_to_flu",
    "quaternion_to_yaw",
    "tau_from_flu",
    "tau_to_flu",
    "wrap_angle",
    "wrap_scalar",
    "yaw_enu_to_ned",
    "yaw_ned_to_enu",
    "yaw_to_quaternion",
]

#: One turn (rad): the one definition the angle-wrapping modules and kernels share.
TWO_PI = 2.0 * math.pi

# Linear maps between the two conventions; each is its own inverse.
# eta (north, east, psi) <-> (x_enu, y_enu, yaw_enu) up to the pi/2 offset of yaw.
_SWAP_NE = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
# body (u, v, r) FRD <-> FLU, and (X, Y, N) likewise.
_FLIP_BODY = np.diag([1.0, -1.0, -1.0])


# -- scalars and vectors --------------------------------------------------------


def wrap_angle(a: float | np.ndarray) -> float | np.ndarray:
    """Wrap an angle (rad) to (-pi, pi]: the project's one angle wrap.

    A scalar takes an exact float path (``math.remainder`` adds no rounding, so an
    in-range angle is returned unchanged and a held angle never drifts); arrays are
    wrapped element-wise.

    Parameters
    ----------
    a : float or array_like
        Angle(s) in radians.

    Returns
    -------
    float or numpy.ndarray
        The same angle(s) in (-pi, pi]; a float for scalar input.
    """
    if type(a) is float or (isinstance(a, float | int) and not isinstance(a, bool)):
        r = math.remainder(a, TWO_PI)
        return math.pi if r == -math.pi else r
    arr = np.asarray(a, dtype=float)
    w = np.pi - np.mod(np.pi - arr, TWO_PI)
    w = np.where(w <= -np.pi, np.pi, w)
    return float(w) if w.ndim == 0 else w


@jit
def wrap_scalar(a: float) -> float:
    """:func:`wrap_angle` of one float, compiled (for the numba kernels).

    The same result to the bit: ``fmod`` is exact, and moving its result from
    (pi, 2 pi) or (-2 pi, -pi) by 2 pi is exact too (Sterbenz), which gives
    ``math.remainder``'s value; a result of -pi becomes pi as there.
    """
    r = float(np.fmod(a, TWO_PI))
    if r > math.pi:
        r -= TWO_PI
    elif r < -math.pi:
        r += TWO_PI
    return math.pi if r == -math.pi else r


def air_velocity_to_enu(v_ned: Sequence[float]) -> tuple[float, float]:
    """Air velocity over ground ``[V_n, V_e]`` (NED, m/s) as ENU ``(x, y)`` = (east, north)."""
    return float(v_ned[1]), float(v_ned[0])


def air_velocity_from_enu(x: float, y: float) -> np.ndarray:
    """``[V_n, V_e]`` (NED, m/s) from an ENU vector ``(x, y)``."""
    return np.array([float(y), float(x)])


def apparent_wind_to_flu(speed: float, angle: float) -> tuple[float, float]:
    """Apparent wind as the FLU velocity ``(x, y)`` (m/s) of the air relative to the vessel.

    ``speed, angle`` are Fossen's ``V_rw, gamma_rw`` (eq. 25: 0 = head wind, +pi/2 from
    port).  A head wind blows aft (``x = -V``), a wind from port to starboard (``y = -V``).
    """
    return -speed * math.cos(angle), -speed * math.sin(angle)


def apparent_wind_from_flu(x: float, y: float) -> tuple[float, float]:
    """``(V_rw (m/s), gamma_rw (rad))`` from the FLU air velocity relative to the vessel."""
    return math.hypot(x, y), -math.atan2(y, -x)


def yaw_ned_to_enu(psi_ned: float | np.ndarray) -> float | np.ndarray:
    """Heading psi (clockwise from north) to REP-103 yaw (counter-clockwise from east)."""
    return wrap_angle(np.pi / 2.0 - np.asarray(psi_ned, dtype=float))


def yaw_enu_to_ned(yaw_enu: float | np.ndarray) -> float | np.ndarray:
    """REP-103 yaw (counter-clockwise from east) to heading psi (clockwise from north)."""
    return wrap_angle(np.pi / 2.0 - np.asarray(yaw_enu, dtype=float))


def _vec(x: Any, name: str, n: int = 3) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    return arr


def _mat3(p: Any, name: str) -> np.ndarray:
    arr = np.asarray(p, dtype=float)
    if arr.shape != (3, 3):
        raise ValueError(f"{name} must have shape (3, 3), got {arr.shape}")
    return arr


def eta_to_enu(eta: Sequence[float] | np.ndarray) -> np.ndarray:
    """Pose ``eta = [north, east, psi]`` (NED) to ``[x, y, yaw]`` in ENU ``map``."""
    n, e, psi = _vec(eta, "eta")
    return np.array([e, n, yaw_ned_to_enu(psi)])


def eta_from_enu(pose_enu: Sequence[float] | np.ndarray) -> np.ndarray:
    """``[x, y, yaw]`` in ENU ``map`` to ``eta = [north, east, psi]`` (NED)."""
    x, y, yaw = _vec(pose_enu, "pose_enu")
    return np.array([y, x, yaw_enu_to_ned(yaw)])


def nu_to_flu(nu: Sequence[float] | np.ndarray) -> np.ndarray:
    """Body velocity ``[u, v, r]`` FRD to FLU ``[u, -v, -r]``."""
    return _FLIP_BODY @ _vec(nu, "nu")


def nu_from_flu(nu_flu: Sequence[float] | np.ndarray) -> np.ndarray:
    """Body velocity in FLU to ``nu = [u, v, r]`` FRD."""
    return _FLIP_BODY @ _vec(nu_flu, "nu_flu")


def tau_to_flu(tau: Sequence[float] | np.ndarray) -> np.ndarray:
    """Generalized force ``[X, Y, N]`` FRD to FLU ``[X, -Y, -N]``."""
    return _FLIP_BODY @ _vec(tau, "tau")


def tau_from_flu(tau_flu: Sequence[float] | np.ndarray) -> np.ndarray:
    """Generalized force in FLU to ``tau = [X, Y, N]`` FRD."""
    return _FLIP_BODY @ _vec(tau_flu, "tau_flu")


def angle_to_flu(angle_frd: float | np.ndarray) -> float | np.ndarray:
    """Azimuth angle from the bow towards starboard (FRD) to the wire's FLU angle (towards port)."""
    return wrap_angle(-np.asarray(angle_frd, dtype=float))


def angle_from_flu(angle_flu: float | np.ndarray) -> float | np.ndarray:
    """Azimuth angle in FLU (towards port) to FRD (from the bow towards starboard)."""
    return wrap_angle(-np.asarray(angle_flu, dtype=float))


def cov_eta_to_enu(p_eta: np.ndarray) -> np.ndarray:
    """Covariance (3, 3) of ``eta`` (north, east, psi) to that of (x, y, yaw) in ENU."""
    return _SWAP_NE @ _mat3(p_eta, "p_eta") @ _SWAP_NE.T


def cov_eta_from_enu(p_enu: np.ndarray) -> np.ndarray:
    """Covariance (3, 3) of (x, y, yaw) in ENU to that of ``eta`` (north, east, psi)."""
    return _SWAP_NE @ _mat3(p_enu, "p_enu") @ _SWAP_NE.T


def cov_nu_to_flu(p_nu: np.ndarray) -> np.ndarray:
    """Covariance (3, 3) of ``nu`` (FRD) to that of the FLU body velocity."""
    return _FLIP_BODY @ _mat3(p_nu, "p_nu") @ _FLIP_BODY.T


def cov_nu_from_flu(p_flu: np.ndarray) -> np.ndarray:
    """Covariance (3, 3) of the FLU body velocity to that of ``nu`` (FRD)."""
    return _FLIP_BODY @ _mat3(p_flu, "p_flu") @ _FLIP_BODY.T


def yaw_to_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """Rotation by ``yaw`` (rad) about z as a unit quaternion ``(x, y, z, w)``."""
    half = 0.5 * float(yaw)
    return (0.0, 0.0, math.sin(half), math.cos(half))


def quaternion_to_yaw(x: float, y: float, z: float, w: float) -> float:
    """Yaw (rad, in (-pi, pi]) of a quaternion; roll and pitch are ignored (z-y-x Euler)."""
    return float(wrap_angle(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))))
