"""3-DOF surface-vessel model (thesis chapter 2, eq. 1-21 and 28-29).

About 700 lines on purpose: the parameters with their YAML validation, the nonlinear and
linear models and the compiled RK4 step both use; they change together.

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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dp_core._jit import jit
from dp_core.config import Section, load_yaml
from dp_core.frames import wrap_angle
from dp_core.wave_motion import WaveFrequencyParams

__all__ = [
    "LinearVessel",
    "Vessel",
    "VesselParams",
    "load_vessel",
    "rotation",
]

_TWO_PI = 2.0 * math.pi
_SYM_RTOL = 1e-6  # allowed relative asymmetry of M_RB, M_A (symmetrised below it)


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
# Parameters
# ---------------------------------------------------------------------------
_MATRIX_FIELDS = ("M_RB", "M_A", "D")
_SCALAR_FIELDS = (
    "lpp",
    "loa",
    "beam",
    "draft",
    "mass",
    "rho_water",
    "area_frontal_submerged",
    "area_lateral_submerged",
    "cx_max",
    "cy_max",
    "cn_max",
    "area_frontal_wind",
    "area_lateral_wind",
    "x_g",
)


@dataclass(frozen=True, eq=False)
class VesselParams:
    """Parameters of the 3-DOF vessel model (all SI).

    The dataclass itself only checks types and shapes (``ValueError``); the
    physical validation (positive mass, positive-definite inertia, ...) is done
    when loading a file (:meth:`from_section`, :func:`dp_core.mss.load_mss_vessel`)
    and raises :class:`~dp_core.config.ConfigError`.  This lets tests build
    idealised variants (e.g. ``D = 0``) with :func:`dataclasses.replace`.

    Attributes
    ----------
    name : str
        Vessel name.
    lpp, loa, beam, draft : float
        Length between perpendiculars, length overall, beam, draft (m).
    mass : float
        Rigid-body mass m (kg).
    rho_water : float
        Sea-water density (kg/m^3).
    M_RB : numpy.ndarray
        (3, 3) rigid-body inertia about the body origin (eq. 4/9), rows and
        columns surge, sway, yaw (kg, kg*m, kg*m^2).
    M_A : numpy.ndarray
        (3, 3) added mass, positive-definite convention (``M_A = -[X_udot ...]``).
    D : numpy.ndarray
        (3, 3) linear damping (eq. 17), positive convention (N*s/m, N*s, N*m*s).
    area_frontal_submerged, area_lateral_submerged : float
        Submerged projected areas A_Fc, A_Lc (m^2) of eq. 13.
    cx_max, cy_max, cn_max : float
        Cross-flow drag maxima of the sinusoidal coefficients (eq. 15), >= 0.
    area_frontal_wind, area_lateral_wind : float
        Above-water projected areas A_Fw, A_Lw (m^2) of eq. 23.
    x_g : float
        Longitudinal CG position relative to the body origin (m, forward +).
    wave_frequency : WaveFrequencyParams or None
        Added mass and damping at a wave frequency, for the first-order wave motion
        (:mod:`dp_core.wave_motion`); needed only when a scenario has waves.
    wave_loads : Section or None
        The vessel file's ``wave_loads:`` mapping: the wave-load model (and its file,
        relative to the vessel file) of a scenario whose ``waves:`` names no ``model``
        (:func:`dp_core.environment.wave_load_model_from_section`); None: parametric.
    linear_damping : str
        What the linear damping ``D`` acts on: ``"relative"`` (the thesis's eq. 20,
        ``D nu_r``: a steady current then loads the hull with ``D v_c`` on top of the
        cross-flow drag, 134 kN in surge at 2 kn) or ``"absolute"`` (``D nu``: ``D`` read
        as the low-frequency radiation/wave-drift damping of the vessel's own motion, the
        current loading the hull through the cross-flow drag ``d(nu_r)`` alone, ITTC-sized
        in surge).  See docs/decisions.md, 2026-12-15.
    """

    name: str
    lpp: float
    loa: float
    beam: float
    draft: float
    mass: float
    rho_water: float
    M_RB: np.ndarray
    M_A: np.ndarray
    D: np.ndarray
    area_frontal_submerged: float
    area_lateral_submerged: float
    cx_max: float
    cy_max: float
    cn_max: float
    area_frontal_wind: float
    area_lateral_wind: float
    x_g: float
    wave_frequency: WaveFrequencyParams | None = None
    linear_damping: str = "relative"
    wave_loads: Section | None = None

    def __post_init__(self) -> None:
        if self.linear_damping not in LINEAR_DAMPING:
            raise ValueError(f"linear_damping must be one of {LINEAR_DAMPING}, got {self.linear_damping!r}")
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a string, got {self.name!r}")
        for key in _SCALAR_FIELDS:
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
                raise ValueError(f"{key} must be a number, got {value!r}")
            object.__setattr__(self, key, float(value))
        for key in _MATRIX_FIELDS:
            arr = np.array(getattr(self, key), dtype=float)
            if arr.shape != (3, 3):
                raise ValueError(f"{key} must have shape (3, 3), got {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)
        if self.wave_loads is not None and not isinstance(self.wave_loads, Section):
            raise ValueError(f"wave_loads must be a Section or None, got {self.wave_loads!r}")
        if self.wave_frequency is not None and not isinstance(self.wave_frequency, WaveFrequencyParams):
            raise ValueError(
                f"wave_frequency must be WaveFrequencyParams or None, got {self.wave_frequency!r}"
            )

    @property
    def M(self) -> np.ndarray:
        """Total inertia ``M = M_RB + M_A`` (eq. 9)."""
        return self.M_RB + self.M_A

    @classmethod
    def from_section(cls, sec: Section) -> VesselParams:
        """Build and validate from the ``vessel:`` mapping of a YAML file.

        Raises
        ------
        ConfigError
            Naming the file and the key, for a missing key, a wrong unit, a
            value out of range, or an inertia matrix that is not symmetric
            positive definite.
        """
        sec.reject_unknown(
            ["name", *_SCALAR_FIELDS, *_MATRIX_FIELDS, "wave_frequency", "linear_damping", "wave_loads"]
        )
        length = {k: sec.quantity(k, "length", gt=0.0) for k in ("lpp", "loa", "beam", "draft")}
        if length["loa"] < length["lpp"]:
            raise sec.error("loa", f"must be >= lpp ({length['lpp']:g} m), got {length['loa']:g} m")
        mass = sec.quantity("mass", "mass", gt=0.0)
        x_g = sec.quantity("x_g", "length")
        if abs(x_g) >= 0.5 * length["lpp"]:
            raise sec.error("x_g", f"must lie within +-lpp/2 = {0.5 * length['lpp']:g} m, got {x_g:g} m")
        m_rb, m_a = _validated_inertia(
            mass,
            x_g,
            sec.quantity("M_RB", "si_matrix", shape=(3, 3)),
            sec.quantity("M_A", "si_matrix", shape=(3, 3)),
            sec.error,
        )
        damping = _validated_damping(sec.quantity("D", "si_matrix", shape=(3, 3)), sec.error)
        wave_frequency = (
            WaveFrequencyParams.from_section(sec.section("wave_frequency"), m_rb)
            if "wave_frequency" in sec
            else None
        )
        wave_loads = None
        if "wave_loads" in sec:
            from dp_core.environment import validate_wave_load_choice  # environment needs no vessel

            wave_loads = sec.section("wave_loads")
            wave_loads.reject_unknown(
                ["model", "shipx_file", "hull_file", "first_order_motion", "mean_drift", "source"]
            )
            validate_wave_load_choice(wave_loads, required=True)
        return cls(
            wave_frequency=wave_frequency,
            wave_loads=wave_loads,
            linear_damping=sec.string("linear_damping", "relative", choices=list(LINEAR_DAMPING)),
            name=sec.string("name"),
            mass=mass,
            x_g=x_g,
            rho_water=sec.quantity("rho_water", "density", gt=0.0),
            M_RB=m_rb,
            M_A=m_a,
            D=damping,
            area_frontal_submerged=sec.quantity("area_frontal_submerged", "area", gt=0.0),
            area_lateral_submerged=sec.quantity("area_lateral_submerged", "area", gt=0.0),
            cx_max=sec.number("cx_max", ge=0.0),
            cy_max=sec.number("cy_max", ge=0.0),
            cn_max=sec.number("cn_max", ge=0.0),
            area_frontal_wind=sec.quantity("area_frontal_wind", "area", gt=0.0),
            area_lateral_wind=sec.quantity("area_lateral_wind", "area", gt=0.0),
            **length,
        )


ErrorFactory = Callable[[str, str], Exception]

#: Values of ``VesselParams.linear_damping``.
LINEAR_DAMPING = ("relative", "absolute")


def _validated_inertia(
    mass: float, x_g: float, m_rb: np.ndarray, m_a: np.ndarray, err: ErrorFactory
) -> tuple[np.ndarray, np.ndarray]:
    """Check M_RB and M_A; return them symmetrised.

    Asymmetries up to ``1e-6 * sqrt(M_ii M_jj)`` (M = M_RB + M_A) are treated
    as rounding and removed; larger ones, a rigid-body matrix inconsistent with
    ``mass`` and ``x_g``, or a matrix that is not positive definite raise
    ``err(key, message)``.
    """
    m_rb = np.array(m_rb, dtype=float)
    m_a = np.array(m_a, dtype=float)
    if np.any(np.diag(m_rb) <= 0.0):
        raise err("M_RB", f"diagonal must be > 0, got {np.diag(m_rb).tolist()}")
    if np.any(np.diag(m_a) < 0.0):
        raise err("M_A", f"diagonal must be >= 0, got {np.diag(m_a).tolist()}")
    diag = np.diag(m_rb + m_a)
    tol = _SYM_RTOL * np.sqrt(np.outer(diag, diag))
    out = []
    for key, mat in (("M_RB", m_rb), ("M_A", m_a)):
        asym = np.abs(mat - mat.T)
        if np.any(asym > tol):
            i, j = np.unravel_index(np.argmax(asym / tol), asym.shape)
            raise err(
                key,
                f"must be symmetric (to 1e-6 relative): [{i},{j}] = {mat[i, j]:.6g}, "
                f"[{j},{i}] = {mat[j, i]:.6g}",
            )
        out.append(0.5 * (mat + mat.T))
    m_rb, m_a = out
    # Rigid-body structure for a CG on the centreline at x_g (Fossen eq. 3.44 in 3 DOF):
    # [[m, 0, -m y_g], [0, m, m x_g], [-m y_g, m x_g, I_z]] with y_g = 0.
    expected = {(0, 0): mass, (1, 1): mass, (0, 1): 0.0, (0, 2): 0.0, (1, 2): mass * x_g}
    for (i, j), want in expected.items():
        if abs(m_rb[i, j] - want) > _SYM_RTOL * math.sqrt(diag[i] * diag[j]):
            raise err(
                "M_RB",
                f"[{i},{j}] must equal {want:.10g} (from mass and x_g, CG on the centreline), "
                f"got {m_rb[i, j]:.10g}",
            )
    ev = np.linalg.eigvalsh(m_rb)
    if ev[0] <= 0.0:
        raise err("M_RB", f"must be positive definite (I_z > m x_g^2); smallest eigenvalue {ev[0]:.6g}")
    ev = np.linalg.eigvalsh(m_rb + m_a)
    if ev[0] <= 0.0:
        raise err("M_A", f"M = M_RB + M_A must be positive definite; smallest eigenvalue {ev[0]:.6g}")
    return m_rb, m_a


def _validated_damping(d: np.ndarray, err: ErrorFactory) -> np.ndarray:
    """Check the linear damping matrix: positive diagonal (dissipative in each DOF)."""
    d = np.array(d, dtype=float)
    if np.any(np.diag(d) <= 0.0):
        raise err("D", f"diagonal must be > 0, got {np.diag(d).tolist()}")
    return d


def load_vessel(path: str | Path | None = None) -> VesselParams:
    """Load vessel parameters from a YAML file with a top-level ``vessel:`` mapping.

    Parameters
    ----------
    path : str or Path, optional
        YAML file; default ``vessel/supply.yaml`` of the configuration
        (:func:`dp_core.paths.config_dir`).

    Raises
    ------
    ConfigError
        If the file is missing, malformed or invalid (message names file and key).
    """
    if path is None:
        from dp_core.paths import config_path

        path = config_path("vessel/supply.yaml")
    top = load_yaml(path)
    top.reject_unknown(["vessel"])
    return VesselParams.from_section(top.section("vessel"))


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
