"""Parameters of the 3-DOF surface-vessel model (thesis chapter 2, eq. 1-21 and 28-29).

The parameters with their YAML validation: :class:`VesselParams` and
:func:`load_vessel` (the dynamics that use them are in :mod:`dp_core.vessel`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dp_core.config import Section, load_yaml
from dp_core.wave_motion import WaveFrequencyParams

__all__ = [
    "VesselParams",
    "load_vessel",
]

_SYM_RTOL = 1e-6  # allowed relative asymmetry of M_RB, M_A (symmetrised below it)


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
