"""Read Marine Systems Simulator (MSS) vessel ``.mat`` files.

MSS (T. I. Fossen and T. Perez, github.com/cybergalactic/MSS) stores a
vessel computed by ShipX/Veres or WAMIT as a MATLAB struct ``vessel``.  This
module turns one into the project's 3-DOF objects:

* :func:`load_mss_vessel` -> :class:`dp_core.vessel_params.VesselParams` (M_RB, M_A,
  D and main dimensions from the file; windage and drag from a companion).
* :func:`load_mss_wave_data` -> :class:`MssWaveData` (first-order force RAOs
  and mean wave-drift coefficients on the file's frequency/heading grid).

Layout of the fields used (checked on the MSS supply vessel ``supply.mat``,
loaded with ``scipy.io.loadmat(path, squeeze_me=True,
struct_as_record=False)['vessel']``)::

    main.Lpp, .B, .T (m), .m (kg), .rho (kg/m^3), .CG (3,) (m, origin at Lpp/2)
    MRB (6, 6)                 rigid-body inertia about the origin
    A, B, Bv (6, 6, nf)        added mass, potential and viscous damping per frequency
                               (A and B may carry a 4th speed axis; Bv may be (6, 6))
    freqs (nf,)                rad/s, ascending (0.105 .. 3.14, nf = 36)
    headings (nh,)             rad (older files) or deg (newer MSS), 0 = following sea,
                               pi = head sea, 0 .. 350 deg in 10 deg steps (nh = 36)
    forceRAO.amp{k}, .phase{k} (nf, nh, nvel) for k = 1..6 (surge, sway, heave, roll,
                               pitch, yaw); forceRAO.w (nf,) = freqs
    driftfrc.amp{k}            (nf, nh, nvel); k = 1, 2, 3 = surge, sway, YAW (MSS's
                               Veres and WAMIT readers put the yaw drift moment in cell 3;
                               cells 4-6 are zero); driftfrc.w (nf,)

The project ships its own parameter YAML and must run without any .mat; this
is the optional path for MSS users who have such files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.config import ConfigError
from dp_core.vessel_params import VesselParams, _validated_damping, _validated_inertia
from dp_core.wave_motion import WaveFrequencyParams

__all__ = [
    "DEFAULT_WAVE_FREQUENCY",
    "MSS_DEFAULTS",
    "MssMotionData",
    "MssWaveData",
    "load_mss_motion_data",
    "load_mss_vessel",
    "load_mss_wave_data",
]

#: MSS 6-DOF indices of surge, sway and yaw (MSS DOFs 1, 2, 6).
DOF3 = (0, 1, 5)

#: Non-hydrodynamic parameters used by :func:`load_mss_vessel` when no
#: companion :class:`VesselParams` is given.  Ratios and coefficients are the
#: estimates documented in ``config/vessel/supply.yaml`` (an ~88 m offshore
#: supply vessel), scaled by the file's main dimensions:
#: ``loa = loa_over_lpp * Lpp``; submerged areas ``B * T`` and ``Lpp * T``;
#: windage ``A_Fw = frontal_wind_over_b2 * B^2``, ``A_Lw = lateral_wind_over_loa2 * Loa^2``;
#: drag maxima cx (ITTC-1957 friction estimate), cy (Hoerner 2-D cross-flow drag at
#: B/2T = 1.6), cn (Munk-moment estimate).
#: Frequency (rad/s) of the wave-frequency added mass and damping: the spectral peak
#: 2 pi / Tp of the design sea state (Tp = 10 s) of the shipped scenarios.
DEFAULT_WAVE_FREQUENCY = 2.0 * math.pi / 10.0

MSS_DEFAULTS: dict[str, float] = {
    "loa_over_lpp": 1.063,
    "frontal_wind_over_b2": 0.84,
    "lateral_wind_over_loa2": 0.076,
    "cx_max": 0.044,
    "cy_max": 0.70,
    "cn_max": 0.047,
}


def _read_vessel_struct(path: str | Path) -> Any:
    """The ``vessel`` struct of an MSS .mat file (ConfigError if unreadable)."""
    from scipy.io import loadmat  # scipy import is slow: only when a .mat is read

    path = Path(path)
    try:
        data = loadmat(str(path), squeeze_me=True, struct_as_record=False)
    except (OSError, ValueError, TypeError, NotImplementedError) as exc:
        raise ConfigError(f"{path}: cannot read MSS .mat file: {exc}") from None
    if "vessel" not in data:
        raise ConfigError(f"{path}: vessel: missing (not an MSS vessel .mat file)")
    return data["vessel"]


def _field(path: Path, obj: Any, dotted: str) -> Any:
    """Nested struct field ``a.b.c`` or a ConfigError naming it."""
    cur = obj
    for part in dotted.split("."):
        if not hasattr(cur, part):
            raise ConfigError(f"{path}: vessel.{dotted}: missing field")
        cur = getattr(cur, part)
    return cur


def _array(path: Path, obj: Any, dotted: str, ndims: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(_field(path, obj, dotted), dtype=float)
    if arr.ndim not in ndims:
        raise ConfigError(f"{path}: vessel.{dotted}: expected {ndims} dimensions, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{path}: vessel.{dotted}: must be finite")
    return arr


def _scalar(path: Path, obj: Any, dotted: str) -> float:
    arr = np.asarray(_field(path, obj, dotted), dtype=float)
    if arr.shape != () or not np.isfinite(arr) or arr <= 0.0:
        raise ConfigError(f"{path}: vessel.{dotted}: must be a finite number > 0, got {arr!r}")
    return float(arr)


def _at_frequency(path: Path, obj: Any, dotted: str, nf: int, index: int = 0) -> np.ndarray:
    """3-DOF block of a (6, 6), (6, 6, nf) or (6, 6, nf, nspeed) field at freqs[index], speed 0."""
    arr = _array(path, obj, dotted, (2, 3, 4))
    if arr.shape[:2] != (6, 6) or (arr.ndim >= 3 and arr.shape[2] != nf):
        raise ConfigError(
            f"{path}: vessel.{dotted}: expected shape (6, 6[, {nf}[, nspeed]]), got {arr.shape}"
        )
    if arr.ndim == 4:
        arr = arr[..., 0]
    if arr.ndim == 3:
        arr = arr[:, :, index]
    return arr[np.ix_(DOF3, DOF3)]


def load_mss_vessel(
    path: str | Path,
    companion: VesselParams | None = None,
    wave_frequency: float = DEFAULT_WAVE_FREQUENCY,
) -> VesselParams:
    """3-DOF vessel parameters from an MSS vessel .mat file.

    ``M_RB = MRB[1,2,6]``, ``M_A = A(w_min)`` and ``D = B(w_min) + Bv(w_min)``
    (rows/columns surge, sway, yaw; w_min = first entry of ``freqs``; first
    speed), mass, CG, Lpp, B, T and rho from ``main``; the same data and the
    same validation as ``config/vessel/supply.yaml``.  The wave-frequency
    coefficients (:class:`dp_core.wave_motion.WaveFrequencyParams`) are ``A`` and
    ``B + Bv`` at the tabulated frequency nearest to ``wave_frequency``.

    Parameters
    ----------
    path : str or Path
        The .mat file.
    companion : VesselParams, optional
        Supplies the parameters the .mat does not hold: ``name``, ``loa``,
        submerged areas, drag maxima and windage areas.  Without it these are
        derived from the main dimensions with :data:`MSS_DEFAULTS`, the name
        is the file stem.
    wave_frequency : float
        Frequency (rad/s) at which to take the wave-frequency added mass and damping.

    Returns
    -------
    VesselParams

    Raises
    ------
    ConfigError
        If the file is unreadable, a field is missing or malformed, or the
        matrices fail validation (the message names the .mat field).
    """
    path = Path(path)
    ves = _read_vessel_struct(path)
    lpp = _scalar(path, ves, "main.Lpp")
    beam = _scalar(path, ves, "main.B")
    draft = _scalar(path, ves, "main.T")
    mass = _scalar(path, ves, "main.m")
    rho = _scalar(path, ves, "main.rho")
    cg = _array(path, ves, "main.CG", (1,))
    if cg.shape != (3,):
        raise ConfigError(f"{path}: vessel.main.CG: expected shape (3,), got {cg.shape}")
    freqs = _array(path, ves, "freqs", (1,))
    nf = freqs.size
    m_rb = _array(path, ves, "MRB", (2,))
    if m_rb.shape != (6, 6):
        raise ConfigError(f"{path}: vessel.MRB: expected shape (6, 6), got {m_rb.shape}")
    m_rb = m_rb[np.ix_(DOF3, DOF3)]
    m_a = _at_frequency(path, ves, "A", nf)
    damping = _at_frequency(path, ves, "B", nf) + _at_frequency(path, ves, "Bv", nf)
    if not (math.isfinite(wave_frequency) and wave_frequency > 0.0):
        raise ValueError(f"wave_frequency must be finite and > 0 rad/s, got {wave_frequency}")
    iw = int(np.argmin(np.abs(freqs - wave_frequency)))
    m_a_w = _at_frequency(path, ves, "A", nf, iw)
    d_w = _at_frequency(path, ves, "B", nf, iw) + _at_frequency(path, ves, "Bv", nf, iw)

    field_of = {"M_RB": "MRB", "M_A": "A", "D": "B + vessel.Bv"}

    def err(key: str, msg: str) -> ConfigError:
        return ConfigError(f"{path}: vessel.{field_of[key]}: {msg}")

    x_g = float(cg[0])
    m_rb, m_a = _validated_inertia(mass, x_g, m_rb, m_a, err)
    damping = _validated_damping(damping, err)

    if companion is not None:
        extra = {
            "name": companion.name,
            "loa": companion.loa,
            "area_frontal_submerged": companion.area_frontal_submerged,
            "area_lateral_submerged": companion.area_lateral_submerged,
            "cx_max": companion.cx_max,
            "cy_max": companion.cy_max,
            "cn_max": companion.cn_max,
            "area_frontal_wind": companion.area_frontal_wind,
            "area_lateral_wind": companion.area_lateral_wind,
        }
    else:
        loa = MSS_DEFAULTS["loa_over_lpp"] * lpp
        extra = {
            "name": path.stem,
            "loa": loa,
            "area_frontal_submerged": beam * draft,
            "area_lateral_submerged": lpp * draft,
            "cx_max": MSS_DEFAULTS["cx_max"],
            "cy_max": MSS_DEFAULTS["cy_max"],
            "cn_max": MSS_DEFAULTS["cn_max"],
            "area_frontal_wind": MSS_DEFAULTS["frontal_wind_over_b2"] * beam**2,
            "area_lateral_wind": MSS_DEFAULTS["lateral_wind_over_loa2"] * loa**2,
        }
    try:
        wf = WaveFrequencyParams(
            frequency=float(freqs[iw]), M_A=0.5 * (m_a_w + m_a_w.T), D=0.5 * (d_w + d_w.T)
        )
    except ValueError as exc:
        raise ConfigError(f"{path}: vessel.A/B at freqs({iw + 1}): {exc}") from None
    return VesselParams(
        wave_frequency=wf,
        lpp=lpp,
        beam=beam,
        draft=draft,
        mass=mass,
        rho_water=rho,
        M_RB=m_rb,
        M_A=m_a,
        D=damping,
        x_g=x_g,
        **extra,
    )


@dataclass(frozen=True, eq=False)
class MssWaveData:
    """Wave-load tables of an MSS vessel, 3 DOF, zero speed.

    Attributes
    ----------
    freqs : numpy.ndarray
        (nf,) wave frequencies omega (rad/s), ascending.
    headings : numpy.ndarray
        (nh,) wave directions beta (rad) relative to the vessel, MSS
        convention: the direction the waves travel towards, measured from the
        bow clockwise (towards starboard); 0 = following sea (waves travelling
        forward along x), pi/2 = waves travelling to starboard (coming from
        port), pi = head sea.  In MSS terms ``beta = beta_wave - psi``.
        Ascending in [0, 2 pi).
    force_amp : numpy.ndarray
        (3, nf, nh) first-order force RAO amplitudes per unit wave amplitude:
        rows surge, sway (N/m) and yaw (N*m/m), = forceRAO.amp{1, 2, 6}(:, :, 1).
    force_phase : numpy.ndarray
        (3, nf, nh) RAO phases (rad, not wrapped), = forceRAO.phase{1, 2, 6}.
        MSS convention (waveForceRAO.m): a wave component
        ``zeta = a cos(omega_e t + eps)`` at the body origin gives
        ``tau_k = force_amp[k] a cos(omega_e t + force_phase[k] + eps)``.
    drift : numpy.ndarray
        (3, nf, nh) mean wave-drift coefficients: the mean force in a regular
        wave of amplitude a is ``drift[k] * a^2``; rows surge, sway (N/m^2),
        yaw (N*m/m^2) = driftfrc.amp{1, 2, 3}(:, :, 1) (cell 3 holds yaw in
        MSS's readers).  Sign: positive along body x, y and clockwise yaw
        (e.g. negative surge drift in head seas).
    yaw_drift_mirror_fixed : bool
        True if the 180-360 deg half of the yaw drift was rebuilt (see
        :func:`load_mss_wave_data`).
    """

    freqs: np.ndarray
    headings: np.ndarray
    force_amp: np.ndarray
    force_phase: np.ndarray
    drift: np.ndarray
    yaw_drift_mirror_fixed: bool = False

    def __post_init__(self) -> None:
        freqs = _frozen(self.freqs)
        headings = _frozen(self.headings)
        if freqs.ndim != 1 or headings.ndim != 1:
            raise ValueError(f"freqs and headings must be 1-D, got {freqs.shape}, {headings.shape}")
        shape = (3, freqs.size, headings.size)
        for key in ("force_amp", "force_phase", "drift"):
            arr = _frozen(getattr(self, key))
            if arr.shape != shape:
                raise ValueError(f"{key} must have shape {shape}, got {arr.shape}")
            object.__setattr__(self, key, arr)
        object.__setattr__(self, "freqs", freqs)
        object.__setattr__(self, "headings", headings)


def _frozen(a: Any) -> np.ndarray:
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


def _cell_table(path: Path, ves: Any, dotted: str, cell: int, nf: int, nh: int) -> np.ndarray:
    """``dotted{cell}`` (0-based cell index) at the first speed as an (nf, nh) array."""
    cells = _field(path, ves, dotted)
    name = f"{dotted}{{{cell + 1}}}"
    try:
        arr = np.asarray(cells[cell], dtype=float)
    except (IndexError, TypeError, ValueError):
        raise ConfigError(f"{path}: vessel.{name}: missing or not numeric") from None
    if arr.ndim == 3:
        arr = arr[:, :, 0]
    if arr.shape != (nf, nh):
        raise ConfigError(f"{path}: vessel.{name}: expected shape ({nf}, {nh}[, nvel]), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{path}: vessel.{name}: must be finite")
    return arr


def _mirror_pairs(headings: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Index pairs (i, j) with heading_j = 2 pi - heading_i, 0 < heading_i < pi; None if absent."""
    lower = np.flatnonzero((headings > 1e-9) & (headings < np.pi - 1e-9))
    upper = []
    for i in lower:
        j = np.flatnonzero(np.abs(headings - (2.0 * np.pi - headings[i])) < 1e-6)
        if j.size != 1:
            return None
        upper.append(j[0])
    return lower, np.array(upper, dtype=int)


def load_mss_wave_data(path: str | Path, *, fix_yaw_drift_mirror: bool = True) -> MssWaveData:
    """Wave-load tables (3 DOF, first speed) of an MSS vessel .mat file.

    Parameters
    ----------
    path : str or Path
        The .mat file.
    fix_yaw_drift_mirror : bool
        MSS's readers fill the headings 190-350 deg by mirroring 10-170 deg
        and give the yaw drift moment the mirror sign of a symmetric quantity
        (``N(2 pi - beta) = +N(beta)``), whereas port-starboard symmetry of
        the hull requires ``N(2 pi - beta) = -N(beta)`` (as for the sway drift
        and for the first-order yaw RAO in the same files).  If True and the
        file's yaw drift is exactly such an even mirror, the upper half is
        rebuilt as the odd mirror of the lower half; data that are not an
        exact even mirror are left unchanged.

    Returns
    -------
    MssWaveData

    Raises
    ------
    ConfigError
        If a field is missing or has an unexpected layout.
    """
    path = Path(path)
    ves = _read_vessel_struct(path)
    freqs = _array(path, ves, "forceRAO.w", (1,))
    headings = _array(path, ves, "headings", (1,))
    if headings.max() > 2.0 * np.pi + 1e-6:  # newer MSS files store degrees
        headings = np.deg2rad(headings)
    nf, nh = freqs.size, headings.size
    if np.any(np.diff(freqs) <= 0.0) or freqs[0] <= 0.0:
        raise ConfigError(f"{path}: vessel.forceRAO.w: must be positive and ascending")
    if np.any(np.diff(headings) <= 0.0) or headings[0] < 0.0 or headings[-1] >= 2.0 * np.pi:
        raise ConfigError(f"{path}: vessel.headings: must be ascending in [0, 360) deg")
    drift_w = _array(path, ves, "driftfrc.w", (1,))
    if drift_w.shape != freqs.shape or np.max(np.abs(drift_w - freqs)) > 1e-4:
        raise ConfigError(f"{path}: vessel.driftfrc.w: must equal forceRAO.w (to 1e-4 rad/s)")

    rao_cells = (0, 1, 5)  # surge, sway, yaw
    drift_cells = (0, 1, 2)  # surge, sway, yaw in MSS's drift tables
    amp = np.stack([_cell_table(path, ves, "forceRAO.amp", k, nf, nh) for k in rao_cells])
    phase = np.stack([_cell_table(path, ves, "forceRAO.phase", k, nf, nh) for k in rao_cells])
    drift = np.stack([_cell_table(path, ves, "driftfrc.amp", k, nf, nh) for k in drift_cells])

    fixed = False
    pairs = _mirror_pairs(headings)
    if fix_yaw_drift_mirror and pairs is not None:
        lo, hi = pairs
        yaw = drift[2]
        if np.any(yaw[:, lo] != 0.0) and np.array_equal(yaw[:, hi], yaw[:, lo]):
            yaw[:, hi] = -yaw[:, lo]
            fixed = True
    return MssWaveData(
        freqs=freqs,
        headings=headings,
        force_amp=amp,
        force_phase=phase,
        drift=drift,
        yaw_drift_mirror_fixed=fixed,
    )


@dataclass(frozen=True, eq=False)
class MssMotionData:
    """First-order motion RAOs and the frequency-dependent coefficients, 3 DOF, zero speed.

    Attributes
    ----------
    freqs, headings : numpy.ndarray
        The grid of :class:`MssWaveData` (rad/s; rad, MSS convention).
    motion_amp : numpy.ndarray
        (3, nf, nh) motion RAO amplitudes per unit wave amplitude: surge, sway (m/m) and
        yaw (rad/m), = motionRAO.amp{1, 2, 6}(:, :, 1).
    motion_phase : numpy.ndarray
        (3, nf, nh) their phases (rad), = motionRAO.phase{1, 2, 6}; same convention as
        the force RAOs (``x_k = amp a cos(omega t + phase + eps)``).
    added_mass : numpy.ndarray
        (nf, 3, 3) ``A(omega)`` rows/columns 1, 2, 6.
    damping : numpy.ndarray
        (nf, 3, 3) ``B(omega) + Bv(omega)`` rows/columns 1, 2, 6.
    """

    freqs: np.ndarray
    headings: np.ndarray
    motion_amp: np.ndarray
    motion_phase: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray

    def __post_init__(self) -> None:
        for key in ("freqs", "headings", "motion_amp", "motion_phase", "added_mass", "damping"):
            object.__setattr__(self, key, _frozen(getattr(self, key)))
        nf, nh = self.freqs.size, self.headings.size
        for key in ("motion_amp", "motion_phase"):
            if getattr(self, key).shape != (3, nf, nh):
                raise ValueError(f"{key} must have shape (3, {nf}, {nh}), got {getattr(self, key).shape}")
        for key in ("added_mass", "damping"):
            if getattr(self, key).shape != (nf, 3, 3):
                raise ValueError(f"{key} must have shape ({nf}, 3, 3), got {getattr(self, key).shape}")


def load_mss_motion_data(path: str | Path) -> MssMotionData:
    """Motion RAOs (3 DOF, first speed) and ``A(omega)``, ``B(omega) + Bv(omega)`` of an MSS .mat.

    Raises
    ------
    ConfigError
        If a field is missing or has an unexpected layout (the message names the field).
    """
    path = Path(path)
    ves = _read_vessel_struct(path)
    freqs = _array(path, ves, "freqs", (1,))
    headings = _array(path, ves, "headings", (1,))
    if headings.max() > 2.0 * np.pi + 1e-6:
        headings = np.deg2rad(headings)
    nf, nh = freqs.size, headings.size
    motion_w = _array(path, ves, "motionRAO.w", (1,))
    if motion_w.shape != freqs.shape or np.max(np.abs(motion_w - freqs)) > 1e-4:
        raise ConfigError(f"{path}: vessel.motionRAO.w: must equal vessel.freqs (to 1e-4 rad/s)")
    cells = (0, 1, 5)
    amp = np.stack([_cell_table(path, ves, "motionRAO.amp", k, nf, nh) for k in cells])
    phase = np.stack([_cell_table(path, ves, "motionRAO.phase", k, nf, nh) for k in cells])
    added = np.stack([_at_frequency(path, ves, "A", nf, i) for i in range(nf)])
    damp = np.stack(
        [_at_frequency(path, ves, "B", nf, i) + _at_frequency(path, ves, "Bv", nf, i) for i in range(nf)]
    )
    return MssMotionData(freqs, headings, amp, phase, added, damp)
