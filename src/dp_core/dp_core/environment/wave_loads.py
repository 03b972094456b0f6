"""Hull wave-load models: force RAOs and drift coefficients per unit wave amplitude.

Load models (the :class:`WaveLoadModel` protocol): :class:`ParametricWaveLoads`
(the shipped default, from the main dimensions) and :class:`MssWaveLoads` (ShipX
RAOs from an MSS vessel file).

The relative heading ``beta``, the force RAO phase and the drift coefficients follow
the conventions written down in :mod:`dp_core.environment.waves` (its module
docstring): ``beta`` is the MSS/ShipX heading of wave travel relative to the bow
(``0`` following sea, ``pi`` head sea), a component ``a cos(omega t + eps)`` gives
``a |F_i| cos(omega t + eps + phase_i)``, and ``D_i`` is the mean load per squared
amplitude (N/m^2).  :class:`dp_core.environment.waves.Waves` sums the loads over the
components of a sea.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from dp_core._jit import jit
from dp_core.environment.spectra import G
from dp_core.frames import TWO_PI

__all__ = [
    "HullShape",
    "MssWaveLoads",
    "ParametricWaveLoads",
    "WaveLoadModel",
]


class WaveLoadModel(Protocol):
    """Wave loads per unit amplitude as functions of frequency and relative heading.

    ``omega`` (rad/s) and ``beta_rel`` (rad, MSS convention, see module docstring)
    broadcast against each other to a shape ``S``; the results have shape ``(3, *S)``
    for surge, sway, yaw.
    """

    def force_rao(self, omega: np.ndarray, beta_rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First-order force RAO: amplitude (N/m, N*m/m) and phase (rad)."""
        ...

    def drift(self, omega: np.ndarray, beta_rel: np.ndarray) -> np.ndarray:
        """Mean drift coefficients (N/m^2, N*m/m^2): mean load per squared amplitude."""
        ...


# ---------------------------------------------------------------------------
# Parametric load model
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class HullShape:
    """Fore-aft asymmetric waterline and stern reflection of :class:`ParametricWaveLoads`.

    Waterline half-breadth: ``B/2`` on a parallel middle body; forward of it an entrance
    of length ``L_e``, ``b = B/2 (1 - s^n_e)`` with ``s`` from 0 at the shoulder to 1 at
    the stem (``n_e = 1``: a straight wedge of half-angle ``atan(B / (2 L_e))``); aft of
    it a run of length ``L_r``, ``b = B/2 (1 - (1 - t) s^n_r)`` ending on a transom of
    half-breadth ``t B/2``.  The short-wave reflection limit of the waterline segments
    in the run is scaled by a factor falling linearly from 1 at the start of the run to
    ``stern_reflection`` at the transom: there the sections rise (buttocks, skeg, a
    shallow transom immersion) and a wall of small draft reflects little of a wave
    (Ursell 1947, the transmission past a surface-piercing barrier grows as its draft
    shrinks), while the bow is the full draft.

    Attributes
    ----------
    entrance_length, run_length : float
        ``L_e``, ``L_r`` (m), > 0, ``L_e + L_r <= L_pp``.
    entrance_exponent, run_exponent : float
        ``n_e``, ``n_r`` > 0.
    transom_ratio : float
        ``t`` in ``[0, 1)``: transom breadth over the beam.
    stern_reflection : float
        In ``[0, 1]``: reflection at the transom relative to the full-draft hull.
    """

    entrance_length: float
    entrance_exponent: float
    run_length: float
    run_exponent: float
    transom_ratio: float
    stern_reflection: float

    def __post_init__(self) -> None:
        for key in ("entrance_length", "entrance_exponent", "run_length", "run_exponent"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"{key} must be finite and > 0, got {v}")
        if not 0.0 <= self.transom_ratio < 1.0:
            raise ValueError(f"transom_ratio must be in [0, 1), got {self.transom_ratio}")
        if not 0.0 <= self.stern_reflection <= 1.0:
            raise ValueError(f"stern_reflection must be in [0, 1], got {self.stern_reflection}")

    def half_breadth(self, x: np.ndarray, lpp: float, beam: float) -> np.ndarray:
        """``b(x)`` (m) at stations ``x`` (m, forward positive, midships 0)."""
        if self.entrance_length + self.run_length > lpp:
            raise ValueError(
                f"entrance_length + run_length must be <= lpp {lpp} m, got "
                f"{self.entrance_length} + {self.run_length} m"
            )
        x_e = 0.5 * lpp - self.entrance_length
        x_r = -0.5 * lpp + self.run_length
        s_e = np.clip((x - x_e) / self.entrance_length, 0.0, 1.0)
        s_r = np.clip((x_r - x) / self.run_length, 0.0, 1.0)
        fore = 1.0 - s_e**self.entrance_exponent
        aft = 1.0 - (1.0 - self.transom_ratio) * s_r**self.run_exponent
        return 0.5 * beam * np.where(x > x_e, fore, aft)

    def reflection(self, x: np.ndarray, lpp: float) -> np.ndarray:
        """Reflection factor of waterline segments at ``x`` (m): 1 outside the run."""
        s_r = np.clip((-0.5 * lpp + self.run_length - x) / self.run_length, 0.0, 1.0)
        return 1.0 - (1.0 - self.stern_reflection) * s_r


def _dsinc(u: float) -> float:
    """Derivative of ``sin(u)/u``: ``(u cos u - sin u) / u^2`` (series near 0)."""
    if abs(u) < 1e-3:
        return -u / 3.0 + u**3 / 30.0
    return (u * math.cos(u) - math.sin(u)) / u**2


_dsinc_jit = jit(_dsinc)


@jit
def _waterplane_rao(
    k: np.ndarray,
    beta: np.ndarray,
    x: np.ndarray,
    b: np.ndarray,
    w: np.ndarray,
    c_volume: float,
    a22_width: float,
    draft: float,
    rho_g: float,
) -> np.ndarray:
    """The waterplane sums of :meth:`ParametricWaveLoads.force_complex`, shape ``(3, n)``.

    For every ``(k, beta)`` the Froude-Krylov + sway-diffraction force and moment:
    a trapezoidal sum over the stations ``x`` (half-breadths ``b``, weights ``w``) of
    the analytic breadth integrals (``sinc`` and its derivative).
    """
    n = k.shape[0]
    out = np.empty((3, n), dtype=np.complex128)
    for p in range(n):
        kk = k[p]
        kx = kk * math.cos(beta[p])
        ky = kk * math.sin(beta[p])
        depth = -math.expm1(-kk * draft) / kk if kk > 0.0 else draft  # D(k)
        sx = 0j
        sy = 0j
        sn = 0j
        for j in range(x.shape[0]):
            u = ky * b[j]
            z = u / math.pi  # numpy's sinc(z) = sin(pi z) / (pi z)
            y = math.pi * (z if z != 0.0 else 1.0e-20)
            sinc = math.sin(y) / y
            phase = kx * x[j]
            e = complex(math.cos(phase), -math.sin(phase)) * w[j]
            area = c_volume * 2.0 * b[j] * sinc  # FK breadth integral (scaled to the true volume)
            sway = area + a22_width * sinc  # + diffraction (added mass) in sway
            moment_y = 2j * (c_volume * b[j] ** 2 * _dsinc_jit(u))  # integral y e^{-j k_y y} dy
            sx += e * area
            sy += e * sway
            sn += e * (x[j] * ky * sway - kx * moment_y)
        pre = 1j * rho_g * depth
        out[0, p] = pre * kx * sx
        out[1, p] = pre * ky * sy
        out[2, p] = pre * sn
    return out


class ParametricWaveLoads:
    """Wave loads of a wall-sided parametric hull, from the main dimensions only.

    Hull: vertical sides of draft ``T`` on a waterline with half-breadth
    ``b(x) = B/2 (1 - |2x/L|^n)`` (fore-aft symmetric, centred on the body origin
    at midships).  The waterplane coefficient is ``C_WP = (1 + 2 C_B) / 3``
    (Schneekluth & Bertram 1998, *Ship Design for Efficiency and Economy*, sec. 2.3)
    and ``n = C_WP / (1 - C_WP)`` gives that area.

    First-order force (per unit amplitude, deep water).  For a wall-sided body the
    Froude-Krylov horizontal force is a Fourier integral over the waterplane (Gauss'
    theorem on the incident pressure ``rho g a e^{kz} e^{-j k.x}``)::

        F_FK   = j k_vec rho g D(k) c_V  integral_Awp e^{-j k.x} dA,      D(k) = (1 - e^{-kT}) / k
        N_FK   = j rho g D(k) c_V integral_Awp (x k_y - y k_x) e^{-j k.x} dA

    with ``c_V = C_B / C_WP`` so that the long-wave limit is ``rho nabla`` times the
    fluid acceleration (G. I. Taylor).  Diffraction is added strip-wise in sway
    only (slender body: the surge added mass is small): each strip carries the
    low-frequency sway added mass of a vertical plate of draft T at a rigid free
    surface, ``a22 = rho pi T^2 / 2`` per metre (double-body image of a plate of
    height 2T; DNV-RP-C205 (2010) Table A-1), times the draft-averaged fluid
    acceleration, with the same breadth factor ``sinc(k_y b)`` as the
    Froude-Krylov term.  The integrals over the breadth are analytic (``sinc`` and
    its derivative) and over the length a trapezoidal sum.  The short-wave
    cut-off comes out of the waterplane transform: the force falls once the
    wavelength is shorter than the waterline length (head/following seas) or the
    beam (beam seas).

    Mean drift (per squared amplitude)::

        D_i(omega, beta) = R^2(k) D_inf,i(beta),      R^2 = (k d)^4 / (1 + (k d)^4),  d = T + B/2

    ``D_inf`` is the short-wave (total reflection) limit on the illuminated part of
    the waterline (Faltinsen 1990, *Sea Loads on Ships and Offshore Structures*,
    sec. 5.3): ``F = -1/2 rho g integral (k_hat . n)^2 n dl`` over the segments with
    ``k_hat . n < 0`` (``n`` the outward normal) and ``N = -1/2 rho g integral
    (k_hat . n)^2 (x n_y - y n_x) dl``.  For a wall of projected width ``W`` normal
    to the waves this is the reflection limit ``1/2 rho g W``.  ``R^2`` is an
    engineering estimate of how much of that limit a freely floating hull reflects:
    nothing in long waves (the hull follows them), everything in short ones, with
    the half-way point at a wavelength ``2 pi (T + B/2)``.

    Check against ShipX for the MSS supply vessel (printed by the tests): the beam-sea
    sway force RAO is 0.91-1.68 times ShipX's over 0.4-1.2 rad/s and the long-wave
    phases agree within a few degrees; the beam-sea sway drift is 0.55-1.07 times
    ShipX's over 0.6-1.5 rad/s; the head-sea surge drift peak is about 3x lower
    (ShipX has a pitch-resonance peak near 1 rad/s this model does not).

    Parameters
    ----------
    lpp, beam, draft : float
        Main dimensions (m).
    block_coefficient : float
        ``C_B = nabla / (L B T)`` in ``(0, 1]``.
    rho_water : float
        Water density (kg/m^3).
    g : float
        Gravity (m/s^2).
    n_strips : int
        Number of stations along the length.
    """

    def __init__(
        self,
        lpp: float,
        beam: float,
        draft: float,
        block_coefficient: float,
        rho_water: float = 1025.0,
        g: float = G,
        n_strips: int = 81,
        hull: HullShape | None = None,
    ) -> None:
        for name, value in (
            ("lpp", lpp),
            ("beam", beam),
            ("draft", draft),
            ("rho_water", rho_water),
            ("g", g),
        ):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0, got {value}")
        if not 0.0 < block_coefficient <= 1.0:
            raise ValueError(f"block_coefficient must be in (0, 1], got {block_coefficient}")
        if n_strips < 5:
            raise ValueError(f"n_strips must be >= 5, got {n_strips}")
        self.lpp, self.beam, self.draft = float(lpp), float(beam), float(draft)
        self.block_coefficient = float(block_coefficient)
        self.rho_water, self.g = float(rho_water), float(g)
        self.rho_g = self.rho_water * self.g

        cwp = (1.0 + 2.0 * self.block_coefficient) / 3.0
        exponent = cwp / (1.0 - cwp) if cwp < 0.995 else 200.0
        x = np.linspace(-0.5 * lpp, 0.5 * lpp, n_strips)
        self.hull = hull
        if hull is None:
            b = 0.5 * beam * (1.0 - np.abs(2.0 * x / lpp) ** exponent)
        else:
            b = hull.half_breadth(x, lpp, beam)
        w = np.full(n_strips, lpp / (n_strips - 1))
        w[[0, -1]] *= 0.5
        self.waterplane_coefficient = float(np.sum(w * 2.0 * b) / (lpp * beam))
        self._x, self._b, self._w = x, b, w
        self._c_volume = self.block_coefficient / self.waterplane_coefficient
        self._a22_width = 0.5 * math.pi * self.draft  # a22 / (rho T) per metre (m)
        self.drift_length = self.draft + 0.5 * self.beam

        # short-wave drift limit on a 1-deg grid of beta (periodic)
        self._beta_grid = np.linspace(0.0, TWO_PI, 361)
        self._drift_inf = self._short_wave_drift(self._beta_grid)  # (3, 361)

    @classmethod
    def from_vessel(cls, vessel_params: Any, hull: HullShape | None = None) -> ParametricWaveLoads:
        """Build from an object with ``lpp, beam, draft, mass, rho_water`` (e.g. VesselParams).

        ``C_B = mass / (rho_water lpp beam draft)`` (displacement from the mass).
        """
        vp = vessel_params
        cb = float(vp.mass) / (float(vp.rho_water) * float(vp.lpp) * float(vp.beam) * float(vp.draft))
        if not 0.0 < cb <= 1.0:
            raise ValueError(f"block coefficient mass/(rho L B T) = {cb:.3f} is outside (0, 1]")
        return cls(vp.lpp, vp.beam, vp.draft, cb, vp.rho_water, hull=hull)

    # -- first order ---------------------------------------------------------
    def force_complex(self, omega: np.ndarray, beta_rel: np.ndarray) -> np.ndarray:
        """Complex force RAO ``|F| e^{j phase}``, shape ``(3, *S)``."""
        omega, beta = np.broadcast_arrays(np.asarray(omega, dtype=float), np.asarray(beta_rel, dtype=float))
        k = np.ascontiguousarray(omega**2 / self.g).ravel()
        out = _waterplane_rao(
            k,
            np.ascontiguousarray(beta).ravel(),
            self._x,
            self._b,
            self._w,
            self._c_volume,
            self._a22_width,
            self.draft,
            self.rho_g,
        )
        return out.reshape((3, *omega.shape))

    def force_rao(self, omega: np.ndarray, beta_rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Force RAO amplitude (N/m, N*m/m) and phase (rad), each ``(3, *S)``."""
        f = self.force_complex(omega, beta_rel)
        return np.abs(f), np.angle(f)

    # -- second order --------------------------------------------------------
    def _short_wave_drift(self, beta: np.ndarray) -> np.ndarray:
        """Total-reflection drift limit ``D_inf(beta)`` (N/m^2, N*m/m^2), shape ``(3, nb)``."""
        x, b = self._x, self._b
        # closed waterline: starboard side stern->bow, port side bow->stern, transom port->starboard
        px = np.concatenate([x, x[-2::-1], x[:1]])
        py = np.concatenate([b, -b[-2::-1], b[:1]])
        dx, dy = np.diff(px), np.diff(py)
        length = np.hypot(dx, dy)
        keep = length > 0.0
        dx, dy, length = dx[keep], dy[keep], length[keep]
        nx, ny = -dy / length, dx / length  # outward normal (counter-clockwise in x-y with y starboard)
        mx = 0.5 * (px[1:] + px[:-1])[keep]
        my = 0.5 * (py[1:] + py[:-1])[keep]
        kdotn = np.cos(beta)[:, None] * nx + np.sin(beta)[:, None] * ny  # (nb, nseg)
        reflect = np.ones_like(mx) if self.hull is None else self.hull.reflection(mx, self.lpp)
        lit = np.where(kdotn < 0.0, kdotn**2 * length * reflect, 0.0)
        c = -0.5 * self.rho_g
        return np.stack([c * lit @ nx, c * lit @ ny, c * lit @ (mx * ny - my * nx)])

    def reflection_factor(self, omega: np.ndarray) -> np.ndarray:
        """``R^2(omega) = (k d)^4 / (1 + (k d)^4)`` with ``d = T + B/2``."""
        kd4 = (np.asarray(omega, dtype=float) ** 2 / self.g * self.drift_length) ** 4
        return kd4 / (1.0 + kd4)

    def drift(self, omega: np.ndarray, beta_rel: np.ndarray) -> np.ndarray:
        """Mean drift coefficients ``(3, *S)`` (N/m^2, N*m/m^2)."""
        omega, beta = np.broadcast_arrays(np.asarray(omega, dtype=float), np.asarray(beta_rel, dtype=float))
        bw = np.mod(beta, TWO_PI)
        limit = np.stack([np.interp(bw, self._beta_grid, row) for row in self._drift_inf])
        return self.reflection_factor(omega) * limit


# ---------------------------------------------------------------------------
# MSS ShipX load model
# ---------------------------------------------------------------------------
class MssWaveLoads:
    """Wave loads interpolated from MSS (ShipX/Veres) tables.

    Parameters
    ----------
    mss_wave_data : object
        Anything with the fields of ``dp_core.mss.MssWaveData``: ``freqs`` (nf,) rad/s
        increasing, ``headings`` (nh,) rad in the MSS convention (0 following, pi head
        sea; either the full circle or 0..pi, which is mirrored with sway and yaw
        changing sign), ``force_amp`` (3, nf, nh) N/m, ``force_phase`` (3, nf, nh) rad,
        ``drift`` (3, nf, nh) N/m^2 for surge, sway, yaw at zero speed.

    Notes
    -----
    The complex RAO ``amp e^{j phase}`` and the drift are interpolated bilinearly
    in frequency and heading (periodic).  Below the first tabulated frequency both go
    linearly to 0 at ``omega = 0``; above the last they are held at the last value.
    Moments are about the reference point of the data set (the MSS vessel origin).
    """

    def __init__(self, mss_wave_data: Any) -> None:
        d = mss_wave_data
        freqs = np.asarray(d.freqs, dtype=float)
        heads = np.asarray(d.headings, dtype=float)
        amp = np.asarray(d.force_amp, dtype=float)
        phase = np.asarray(d.force_phase, dtype=float)
        drift = np.asarray(d.drift, dtype=float)
        nf, nh = freqs.size, heads.size
        if freqs.ndim != 1 or nf < 2 or np.any(np.diff(freqs) <= 0.0) or freqs[0] <= 0.0:
            raise ValueError("freqs must be a 1-D increasing array of positive frequencies (rad/s)")
        if (
            heads.ndim != 1
            or nh < 2
            or np.any(np.diff(heads) <= 0.0)
            or heads[0] < 0.0
            or heads[-1] >= TWO_PI
        ):
            raise ValueError("headings must be a 1-D increasing array in [0, 2 pi) (rad)")
        for name, arr in (("force_amp", amp), ("force_phase", phase), ("drift", drift)):
            if arr.shape != (3, nf, nh):
                raise ValueError(f"{name} must have shape (3, {nf}, {nh}), got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must be finite")
        rao = amp * np.exp(1j * phase)
        if heads[-1] <= math.pi + 1e-9:  # half circle: mirror beta -> 2 pi - beta
            sign = np.array([1.0, -1.0, -1.0])[:, None, None]
            inner = (heads > 1e-9) & (heads < math.pi - 1e-9)
            mirrored = (TWO_PI - heads[inner])[::-1]
            heads = np.concatenate([heads, mirrored])
            rao = np.concatenate([rao, sign * rao[:, :, inner][:, :, ::-1]], axis=2)
            drift = np.concatenate([drift, sign * drift[:, :, inner][:, :, ::-1]], axis=2)
        # periodic closure in heading, zero at omega = 0
        heads = np.append(heads, heads[0] + TWO_PI)
        rao = np.concatenate([rao, rao[:, :, :1]], axis=2)
        drift = np.concatenate([drift, drift[:, :, :1]], axis=2)
        self.freqs = np.concatenate([[0.0], freqs])
        self.headings = heads
        self._rao = np.concatenate([np.zeros((3, 1, heads.size), complex), rao], axis=1)
        self._drift = np.concatenate([np.zeros((3, 1, heads.size)), drift], axis=1)

    def _interp(self, table: np.ndarray, omega: np.ndarray, beta: np.ndarray) -> np.ndarray:
        omega, beta = np.broadcast_arrays(np.asarray(omega, dtype=float), np.asarray(beta, dtype=float))
        f, h = self.freqs, self.headings
        i = np.clip(np.searchsorted(f, omega, side="right") - 1, 0, f.size - 2)
        t = np.clip((omega - f[i]) / (f[i + 1] - f[i]), 0.0, 1.0)
        bw = np.mod(beta, TWO_PI)
        # headings may start above 0: shift into [h0, h0 + 2 pi)
        bw = np.where(bw < h[0], bw + TWO_PI, bw)
        j = np.clip(np.searchsorted(h, bw, side="right") - 1, 0, h.size - 2)
        u = (bw - h[j]) / (h[j + 1] - h[j])
        return (
            (1 - t) * (1 - u) * table[:, i, j]
            + t * (1 - u) * table[:, i + 1, j]
            + (1 - t) * u * table[:, i, j + 1]
            + t * u * table[:, i + 1, j + 1]
        )

    def force_complex(self, omega: np.ndarray, beta_rel: np.ndarray) -> np.ndarray:
        """Complex force RAO ``|F| e^{j phase}``, shape ``(3, *S)``."""
        return self._interp(self._rao, omega, beta_rel)

    def force_rao(self, omega: np.ndarray, beta_rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Force RAO amplitude (N/m, N*m/m) and phase (rad), each ``(3, *S)``."""
        f = self.force_complex(omega, beta_rel)
        return np.abs(f), np.angle(f)

    def drift(self, omega: np.ndarray, beta_rel: np.ndarray) -> np.ndarray:
        """Mean drift coefficients ``(3, *S)`` (N/m^2, N*m/m^2)."""
        return self._interp(self._drift, omega, beta_rel)


def _force_complex(model: Any, omega: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """Complex RAO of any load model (uses ``force_complex`` when it has one)."""
    if hasattr(model, "force_complex"):
        return model.force_complex(omega, beta)
    amp, phase = model.force_rao(omega, beta)
    return np.asarray(amp) * np.exp(1j * np.asarray(phase))
