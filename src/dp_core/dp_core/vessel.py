"""3-DOF surface-vessel model (thesis chapter 2, eq. 1-21 and 28-29).

The nonlinear and linear models and the compiled RK4 step both use; they change
together.  The parameters with their YAML validation (:class:`~dp_core.vessel_params.VesselParams`,
:func:`~dp_core.vessel_params.load_vessel`) are in :mod:`dp_core.vessel_params`.

State and inputs (Fossen notation):

* ``eta = [x, y, psi]``: north (m), east (m), heading (rad, clockwise from
  north), NED.
* ``nu = [u, v, r]``: surge (m/s), sway (m/s, to starboard), yaw rate (rad/s),
  body frame FRD with its origin at the body reference point of the data set
  (for the MSS supply vessel: midships, Lpp/2; the CG is ``x_g`` ahead of it,
  negative = aft).
* ``tau = [X, Y, N]``: generalized force (N, N, N*m) in the body frame.
* ``current_ned = (V_n, V_e)``: water velocity over ground in NED (m/s).

Equations of motion (eq. 18/20 with the relative velocity of eq. 21)::

    M nu_dot + C(nu) nu + D nu_r + d(nu_r) = tau
    eta_dot = R(psi) nu
    nu_r = nu - [R(psi)^T [V_n, V_e], 0]

with ``M = M_RB + M_A`` (eq. 9), ``C = C_RB + C_A`` (eq. 12, here for a body
origin that is not the CG), linear damping ``D`` (eq. 16-17) and the
cross-flow drag ``d`` (eq. 13-15).  Environment forces (wind, waves) enter
through ``tau``.

Two implementations of the same right-hand side exist: a readable numpy one
(:meth:`Vessel.nu_dot`, :meth:`Vessel.step_reference`) that follows the
equations term by term, and a fast one (:meth:`Vessel.step`) written with
plain floats on precomputed matrix entries and compiled by numba
(:mod:`dp_core._jit`), because numpy's per-call overhead dominates for 3x3
problems.  The tests require the two to agree to
1e-10.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from dp_core._jit import jit
from dp_core.frames import wrap_angle
from dp_core.vessel_params import VesselParams

__all__ = [
    "LinearVessel",
    "Vessel",
    "rotation",
]


# ---------------------------------------------------------------------------
# Kinematics
# ---------------------------------------------------------------------------
def rotation(psi: float) -> np.ndarray:
    """Body-to-NED rotation ``R(psi)`` for 3 DOF (thesis eq. 2).

    ``eta_dot = R(psi) nu``; ``R(psi)^T`` maps NED vectors into the body frame.

    Parameters
    ----------
    psi : float
        Heading (rad).

    Returns
    -------
    numpy.ndarray
        (3, 3) rotation matrix.
    """
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------
def _vec(a: Any, n: int, name: str) -> tuple[float, ...]:
    """``a`` as a tuple (or list) of ``n`` Python floats, or a clear ValueError."""
    if type(a) is np.ndarray and a.shape == (n,) and a.dtype == np.float64:
        return a.tolist()  # the common case on the hot path: already n floats
    try:
        seq = a.tolist() if isinstance(a, np.ndarray) else a
        if len(seq) != n:
            raise ValueError
        return tuple(map(float, seq))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must have shape ({n},), got shape {np.shape(a)}") from None


def _coriolis_from_inertia(m: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Skew-symmetric 3-DOF Coriolis-centripetal matrix of a symmetric inertia ``m``.

    With ``a = m @ nu``::

        C(nu) = [[0, 0, -a_2], [0, 0, a_1], [a_2, -a_1, 0]]

    For ``m = M_RB`` (origin not at the CG) this is Fossen's C_RB with the
    ``m x_g r`` terms; for ``m = M_A`` it is C_A of eq. 12 (signs there are for
    ``X_udot = -A_11`` etc.).  Skew-symmetry gives ``nu^T C(nu) nu = 0``.
    """
    a1 = m[0] @ nu
    a2 = m[1] @ nu
    return np.array([[0.0, 0.0, -a2], [0.0, 0.0, a1], [a2, -a1, 0.0]])


def _make_fast_step(
    m_c: np.ndarray,
    minv: np.ndarray,
    d: np.ndarray,
    kx: float,
    ky: float,
    kn: float,
    absolute_damping: bool = False,
) -> Callable[..., tuple[float, float, float, float, float, float]]:
    """Build the float-only RK4 step (:func:`_rk4_step`) on the matrix entries.

    ``m_c`` is the inertia that generates C(nu) (M for :class:`Vessel`, zeros
    for :class:`LinearVessel`); ``kx, ky, kn`` the drag factors of
    :meth:`Vessel.crossflow_drag` (zero for the linear model).
    """
    coef = np.ascontiguousarray(
        np.concatenate(
            [np.ravel(m_c[:2]), np.ravel(minv), np.ravel(d), [kx, ky, 2.0 * kn, float(absolute_damping)]]
        ),
        dtype=float,
    )
    coef.setflags(write=False)

    def step(x, y, psi, u, v, r, tx, ty, tn, dt, vn, ve):
        return _rk4_step(x, y, psi, u, v, r, tx, ty, tn, dt, vn, ve, coef)

    step.coef = coef
    return step


@jit
def _resistance(ul, vl, r, ur, vr, k):
    """``D [ul, vl, r] + d(ur, vr)`` on floats (eq. 13-17; ``k`` as in :func:`_deriv`).

    ``d = [kx ur|ur|, ky vr|vr|, 2 kn ur vr]``: :meth:`Vessel.crossflow_drag` with
    ``V_r^2 cos(g)|cos(g)| = ur|ur|`` and ``V_r^2 sin(2 g) = 2 ur vr``.
    """
    return (
        (k[15] * ul + k[16] * vl + k[17] * r) + k[24] * ur * abs(ur),
        (k[18] * ul + k[19] * vl + k[20] * r) + k[25] * vr * abs(vr),
        (k[21] * ul + k[22] * vl + k[23] * r) + k[26] * ur * vr,
    )


@jit
def _current_load(psi, u, v, r, vn, ve, k):
    """:meth:`Vessel.current_load` on floats: resistance at ``nu`` minus that at ``nu_r``."""
    c = math.cos(psi)
    s = math.sin(psi)
    ur = u - (c * vn + s * ve)
    vr = v - (c * ve - s * vn)
    ul, vl = (u, v) if k[27] != 0.0 else (ur, vr)
    x0, y0, n0 = _resistance(u, v, r, u, v, k)
    x1, y1, n1 = _resistance(ul, vl, r, ur, vr, k)
    return x0 - x1, y0 - y1, n0 - n1


@jit
def _deriv(psi, u, v, r, tx, ty, tn, vn, ve, k):
    """Right-hand side of eq. 18/20 on floats.

    ``k`` = C-inertia rows 1-2, M^-1, D, kx, ky, 2 kn, and 1.0 when D acts on the velocity
    over ground (``linear_damping: absolute``), 0.0 when on the relative velocity.
    """
    c = math.cos(psi)
    s = math.sin(psi)
    ur = u - (c * vn + s * ve)  # nu_r = nu - R(psi)^T v_c   (eq. 21)
    vr = v - (c * ve - s * vn)
    if k[27] != 0.0:  # what D acts on (VesselParams.linear_damping)
        ul, vl = u, v
    else:
        ul, vl = ur, vr
    a1 = k[0] * u + k[1] * v + k[2] * r  # C(nu) nu = [-a2 r, a1 r, a2 u - a1 v]   (eq. 12)
    a2 = k[3] * u + k[4] * v + k[5] * r
    rx, ry, rn = _resistance(ul, vl, r, ur, vr, k)
    fx = tx + a2 * r - rx
    fy = ty - a1 * r - ry
    fn = tn - (a2 * u - a1 * v) - rn
    return (
        c * u - s * v,  # eta_dot = R(psi) nu   (eq. 2)
        s * u + c * v,
        k[6] * fx + k[7] * fy + k[8] * fn,  # nu_dot = M^-1 (...)   (eq. 18/20)
        k[9] * fx + k[10] * fy + k[11] * fn,
        k[12] * fx + k[13] * fy + k[14] * fn,
    )


@jit
def _rk4_step(x, y, psi, u, v, r, tx, ty, tn, dt, vn, ve, k):
    """One RK4 step of :func:`_deriv` with tau and the current held (compiled when numba is there)."""
    h = 0.5 * dt
    # psi_dot = r at each stage: p1..p4 below are the stage yaw rates.
    x1, y1, u1, v1, r1 = _deriv(psi, u, v, r, tx, ty, tn, vn, ve, k)
    p2 = r + h * r1
    x2, y2, u2, v2, r2 = _deriv(psi + h * r, u + h * u1, v + h * v1, p2, tx, ty, tn, vn, ve, k)
    p3 = r + h * r2
    x3, y3, u3, v3, r3 = _deriv(psi + h * p2, u + h * u2, v + h * v2, p3, tx, ty, tn, vn, ve, k)
    p4 = r + dt * r3
    x4, y4, u4, v4, r4 = _deriv(psi + dt * p3, u + dt * u3, v + dt * v3, p4, tx, ty, tn, vn, ve, k)
    w = dt / 6.0
    return (
        x + w * (x1 + 2.0 * (x2 + x3) + x4),
        y + w * (y1 + 2.0 * (y2 + y3) + y4),
        psi + w * (r + 2.0 * (p2 + p3) + p4),
        u + w * (u1 + 2.0 * (u2 + u3) + u4),
        v + w * (v1 + 2.0 * (v2 + v3) + v4),
        r + w * (r1 + 2.0 * (r2 + r3) + r4),
    )


# ---------------------------------------------------------------------------
# Nonlinear model
# ---------------------------------------------------------------------------
class Vessel:
    """Nonlinear 3-DOF vessel: ``M nu_dot + C(nu) nu + D nu_r + d(nu_r) = tau`` (eq. 18/20).

    Parameters
    ----------
    params : VesselParams
        Vessel parameters.

    Attributes
    ----------
    M, Minv, D : numpy.ndarray
        Total inertia (eq. 9), its inverse, linear damping (eq. 17); read-only.

    Notes
    -----
    ``C`` acts on the velocity over ground ``nu`` and ``D``, ``d`` on the
    velocity through the water ``nu_r`` (eq. 18, 20, 21), as in the thesis.
    The current's loads on a vessel at rest (the DP case) therefore come only
    from ``D nu_r + d(nu_r)``, whose yaw part ``cn_max`` stands for the
    measured current yaw moment (which includes the Munk moment).  A
    consequence of ``C_A(nu)`` rather than ``C_A(nu_r)``: a vessel drifting
    freely with an oblique current still feels ``(A_22 - A_11) u v`` in yaw
    and turns broadside to the current before it settles.
    """

    #: True for the nonlinear model (C and cross-flow drag active).
    nonlinear = True

    def __init__(self, params: VesselParams) -> None:
        self.params = params
        self.M = _readonly(params.M_RB + params.M_A)
        self.Minv = _readonly(np.linalg.inv(self.M))
        self.D = _readonly(params.D)
        half_rho = 0.5 * params.rho_water
        # d(nu_r) = [kx u_r|u_r|, ky v_r|v_r|, kn sin(2 gamma) V_r^2]   (eq. 13-15)
        self._kx = half_rho * params.area_frontal_submerged * params.cx_max if self.nonlinear else 0.0
        self._ky = half_rho * params.area_lateral_submerged * params.cy_max if self.nonlinear else 0.0
        self._kn = (
            half_rho * params.area_lateral_submerged * params.lpp * params.cn_max if self.nonlinear else 0.0
        )
        m_c = self.M if self.nonlinear else np.zeros((3, 3))
        self._absolute_damping = params.linear_damping == "absolute"
        self._fast_step = _make_fast_step(
            m_c, self.Minv, self.D, self._kx, self._ky, self._kn, self._absolute_damping
        )

    # -- force terms (readable reference) -------------------------------------
    def coriolis(self, nu: np.ndarray) -> np.ndarray:
        """Coriolis-centripetal matrix ``C(nu) = C_RB(nu) + C_A(nu)`` (eq. 12), (3, 3).

        Generalised to a body origin away from the CG: C_RB carries the
        ``m x_g r`` terms of M_RB.  Both parts are skew-symmetric.
        """
        nu = _array(nu, 3, "nu")
        return _coriolis_from_inertia(self.params.M_RB, nu) + _coriolis_from_inertia(self.params.M_A, nu)

    def crossflow_drag(self, nu_r: np.ndarray) -> np.ndarray:
        """Cross-flow drag ``d(nu_r)`` (eq. 13-15), on the left-hand side, (3,).

        Sign convention: ``gamma = atan2(v_r, u_r)`` is the direction of the
        vessel's motion through the water in the body frame (0 = moving ahead,
        +pi/2 = moving to starboard), which is also the direction the relative
        flow comes from.  ``V_r = |(u_r, v_r)|``.  With this angle::

            d = 1/2 rho V_r^2 [A_Fc cx_max cos(g)|cos(g)|,
                               A_Lc cy_max sin(g)|sin(g)|,
                               A_Lc L_pp cn_max sin(2 g)]

        Being on the left-hand side, the surge and sway drag oppose the
        relative motion (``-d`` is the force on the hull).  The eq. 15 signs
        are for the thesis' current angle of attack (current coming from
        gamma_rc, force positive along it); ours is the same physics written for
        the resistance.

        Yaw: the moment on the hull is ``-d_3``, i.e. for a vessel moving ahead
        and to starboard (0 < gamma < pi/2) it turns the bow to port, away from
        the relative flow, towards broadside.  This is the sign of the Munk
        moment ``-(A_22 - A_11) u_r v_r`` and of measured current yaw-moment
        coefficients of ships, whose lateral centre of pressure lies forward of
        midships for bow-quarter flow; it is also Fossen's
        ``C_N = c_n sin(2 gamma_F)`` with ``gamma_F = -gamma``.  Yaw uses L_pp
        as in eq. 13 (the submerged length); the yaw rate does not enter.
        """
        u_r, v_r, _ = _array(nu_r, 3, "nu_r")
        p = self.params
        speed_sq = u_r * u_r + v_r * v_r
        if not self.nonlinear or speed_sq == 0.0:
            return np.zeros(3)
        gamma = math.atan2(v_r, u_r)
        c_x = p.cx_max * math.cos(gamma) * abs(math.cos(gamma))  # eq. 15
        c_y = p.cy_max * math.sin(gamma) * abs(math.sin(gamma))
        c_n = p.cn_max * math.sin(2.0 * gamma)
        q = 0.5 * p.rho_water * speed_sq
        return q * np.array(
            [
                p.area_frontal_submerged * c_x,
                p.area_lateral_submerged * c_y,
                p.area_lateral_submerged * p.lpp * c_n,
            ]
        )

    def relative_velocity(self, eta: np.ndarray, nu: np.ndarray, current_ned: Sequence[float]) -> np.ndarray:
        """Velocity through the water ``nu_r = nu - [R(psi)^T v_c, 0]`` (eq. 21), (3,)."""
        eta = _array(eta, 3, "eta")
        nu = _array(nu, 3, "nu")
        v_c = np.array([*_vec(current_ned, 2, "current_ned"), 0.0])
        return nu - rotation(eta[2]).T @ v_c

    def _coriolis_force(self, nu: np.ndarray) -> np.ndarray:
        return self.coriolis(nu) @ nu

    def _resistance(self, nu_r: np.ndarray, nu: np.ndarray | None = None) -> np.ndarray:
        """``D nu_r + d(nu_r)`` (``D nu + d(nu_r)`` with ``linear_damping: absolute``)."""
        lin = nu if (self._absolute_damping and nu is not None) else nu_r
        return self.D @ lin + self.crossflow_drag(nu_r)

    # -- dynamics --------------------------------------------------------------
    def nu_dot(
        self, eta: np.ndarray, nu: np.ndarray, tau: np.ndarray, current_ned: Sequence[float] = (0.0, 0.0)
    ) -> np.ndarray:
        """Acceleration ``M^-1 (tau - C(nu) nu - D nu_r - d(nu_r))`` (eq. 18/20), (3,).

        Readable numpy reference; :meth:`step` uses a faster equivalent.
        """
        nu = _array(nu, 3, "nu")
        tau = _array(tau, 3, "tau")
        nu_r = self.relative_velocity(eta, nu, current_ned)
        return self.Minv @ (tau - self._coriolis_force(nu) - self._resistance(nu_r, nu))

    def eta_dot(self, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
        """Kinematics ``eta_dot = R(psi) nu`` (eq. 2), (3,)."""
        eta = _array(eta, 3, "eta")
        return rotation(eta[2]) @ _array(nu, 3, "nu")

    def current_load(self, eta: np.ndarray, nu: np.ndarray, current_ned: Sequence[float]) -> np.ndarray:
        """Extra generalized force the current causes, (3,) body frame.

        ``[D nu + d(nu)] - [D nu_r + d(nu_r)]``: moving the water-relative terms
        to the right-hand side, so that the plant with no current and this
        wrench added to ``tau`` has the same ``nu_dot`` as the plant in the
        current (at the same state).
        """
        _, _, psi = _vec(eta, 3, "eta")
        u, v, r = _vec(nu, 3, "nu")
        vn, ve = _vec(current_ned, 2, "current_ned")
        return np.array(_current_load(psi, u, v, r, vn, ve, self._fast_step.coef))

    def current_load_reference(
        self, eta: np.ndarray, nu: np.ndarray, current_ned: Sequence[float]
    ) -> np.ndarray:
        """Readable numpy :meth:`current_load` (the reference it is tested against)."""
        nu = _array(nu, 3, "nu")
        nu_r = self.relative_velocity(eta, nu, current_ned)
        return self._resistance(nu, nu) - self._resistance(nu_r, nu)

    def kinetic_energy(self, nu: np.ndarray) -> float:
        """Kinetic energy ``1/2 nu^T M nu`` (J) including the added mass."""
        nu = _array(nu, 3, "nu")
        return 0.5 * float(nu @ self.M @ nu)

    def step_reference(
        self,
        eta: np.ndarray,
        nu: np.ndarray,
        tau: np.ndarray,
        dt: float,
        current_ned: Sequence[float] = (0.0, 0.0),
    ) -> tuple[np.ndarray, np.ndarray]:
        """Readable numpy RK4 step (the reference :meth:`step` is tested against)."""
        _check_dt(dt)
        eta = _array(eta, 3, "eta")
        nu = _array(nu, 3, "nu")

        def f(state: np.ndarray) -> np.ndarray:
            e, n = state[:3], state[3:]
            return np.concatenate([self.eta_dot(e, n), self.nu_dot(e, n, tau, current_ned)])

        x = np.concatenate([eta, nu])
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        x[2] = wrap_angle(float(x[2]))
        return x[:3], x[3:]

    def step(
        self,
        eta: np.ndarray,
        nu: np.ndarray,
        tau: np.ndarray,
        dt: float,
        current_ned: Sequence[float] = (0.0, 0.0),
    ) -> tuple[np.ndarray, np.ndarray]:
        """Advance one fixed RK4 step with ``tau`` and the current held over it.

        Parameters
        ----------
        eta, nu, tau : array_like
            (3,) state and generalized force (see module docstring).
        dt : float
            Step (s), > 0.
        current_ned : (2,) array_like
            Current velocity (north, east) over ground (m/s).

        Returns
        -------
        (eta, nu) : tuple of numpy.ndarray
            New state; heading wrapped to (-pi, pi].
        """
        if not 0.0 < dt < math.inf:
            _check_dt(dt)
        x, y, psi = _vec(eta, 3, "eta")
        u, v, r = _vec(nu, 3, "nu")
        tx, ty, tn = _vec(tau, 3, "tau")
        vn, ve = _vec(current_ned, 2, "current_ned")
        x, y, psi, u, v, r = self._fast_step(x, y, psi, u, v, r, tx, ty, tn, float(dt), vn, ve)
        if not -math.pi < psi <= math.pi:
            psi = wrap_angle(psi)
        return np.array((x, y, psi)), np.array((u, v, r))


class LinearVessel(Vessel):
    """Linear model at ``nu = 0`` (eq. 28-29): no C(nu), no cross-flow drag.

    ``nu_dot = M^-1 (tau - D nu_r)`` and ``eta_dot = R(psi) nu``; at
    ``psi = 0`` the kinematics reduce to eq. 29's ``eta_dot = nu``.  The
    interface is that of :class:`Vessel`.
    """

    nonlinear = False

    def coriolis(self, nu: np.ndarray) -> np.ndarray:
        """Zero: the linear model has no Coriolis-centripetal terms, (3, 3)."""
        _array(nu, 3, "nu")
        return np.zeros((3, 3))


# ---------------------------------------------------------------------------
def _array(a: Any, n: int, name: str) -> np.ndarray:
    arr = np.asarray(a, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    return arr


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _check_dt(dt: float) -> None:
    if not (isinstance(dt, int | float) and math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt must be a finite number > 0 s, got {dt!r}")
