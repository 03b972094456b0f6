"""Irregular waves and wave loads (thesis sec. 2.2.2, eq. 22).

One module of about 800 lines on purpose: the sea state, its realisation and both load
models share the component arrays and the one compiled summation kernel; split apart,
each part would reach into the others' arrays.

Sea state
---------
A JONSWAP spectrum (Hs, Tp, gamma) times a ``cos^(2s)`` spreading function around
the mean direction, realised as a sum of ``n_frequencies x n_directions`` regular
components (deep water, ``k = omega^2 / g``)::

    zeta(t, x) = sum_c A_c cos(omega_c t - k_c . x + eps_c),   A_c = sqrt(2 S(omega) d omega D(theta) d theta)

Each component's frequency is drawn uniformly inside its frequency bin (so the
record has no repetition period and different directions do not share a
frequency), its direction uniformly inside its direction bin, its phase uniformly
in ``[0, 2 pi)``; ``S d omega`` and ``D d theta`` are integrated over the bins, so the
variance of ``zeta`` is the band variance of the spectrum.  Everything comes from
the seed: same seed, same sea.

Heading conventions (written down once, tested in ``test_environment_waves.py``)
--------------------------------------------------------------------------------
* ``direction_from`` (NED): where the waves come FROM, clockwise from north (rad),
  like the wind.  The waves travel towards ``chi = direction_from + pi``.
* ``beta`` (relative, used by every load model): the MSS/ShipX wave heading, the
  direction of wave TRAVEL relative to the bow, positive towards starboard::

      beta = chi - psi = direction_from + pi - psi        (mod 2 pi, in [0, 2 pi))

  ``beta = 0`` following sea (from astern), ``pi/2`` beam sea from port (travelling
  to starboard), ``pi`` head sea, ``3 pi/2`` beam sea from starboard.
  :func:`relative_wave_heading` computes it.
* Force RAO phase: a component ``zeta(t) = a cos(omega t + eps)`` at the body origin
  gives ``F_i(t) = a |F_i| cos(omega t + eps + phase_i)``.  (This is the convention of
  the MSS ShipX tables: in long head seas the surge force lags the elevation by 90 deg,
  in following seas it leads by 90 deg, as the Froude-Krylov pressure gradient says.)
* Drift coefficients ``D_i(omega, beta)`` are mean forces per squared amplitude (N/m^2):
  one component of amplitude ``a`` gives the mean load ``a^2 D_i``.
* Encounter frequency = wave frequency (the vessel is at DP speeds).

Loads
-----
First order: ``tau1 = sum_c A_c |F(omega_c, beta_c)| cos(omega_c t - k_c . x + eps_c + phase)``.
Second order: Newman's (1974) approximation of the difference-frequency QTF,
``T_ij = (D_i + D_j) / 2``, kept to small difference frequencies::

    tau2 = sum_i sum_j w_ij A_i A_j (D_i + D_j)/2 cos(theta_i - theta_j)
    theta_i = omega_i t - k_i . x + eps_i

(mean drift ``sum A_i^2 D_i`` plus the slowly varying drift at the difference
frequencies).  Newman's approximation replaces the off-diagonal QTF by its
diagonal, which is only valid when ``omega_i - omega_j`` is small (Newman 1974;
Faltinsen 1990 sec. 5.4), and the low-frequency vessel model it drives is meant for
the slow motion (DP natural periods of one to a few minutes).  Summed over the whole
wave band (``w_ij = 1``) it gave, in the Hs 4 m sea of exp6, half of the "slowly
varying" sway and yaw variance above 0.3 rad/s (periods under 21 s) and sway peaks
11 times the mean drift.  So the pairs are weighted by their difference frequency:
the components are grouped into bands of width ``drift_band`` (``b_i = floor((omega_i
- omega_min) / drift_band)``) and ``w_ij = 1`` when ``|b_i - b_j| <= 1``, else 0.  Every
pair closer than ``drift_band`` is kept, none further apart than twice it (a taper
between), every diagonal term is kept (the mean drift is exact), and the sum is still
O(N)::

    tau2 = Re[sum_b P_b conj(Q_{b-1} + Q_b + Q_{b+1})],
    P_b = sum_{i in b} A_i D_i e^{j theta_i},   Q_b = sum_{i in b} A_i e^{j theta_i}

A ``drift_band`` wider than the wave band gives the full Newman sum.

Because the RAOs depend on the heading only through ``beta``, ``A_c F_c`` and
``A_c D_c`` are precomputed at construction on a heading grid (default every 5 deg)
and interpolated linearly in ``psi``; a call then costs one complex exponential per
component and one small matrix-vector product.

Load models (the :class:`WaveLoadModel` protocol): :class:`ParametricWaveLoads`
(the shipped default, from the main dimensions) and :class:`MssWaveLoads` (ShipX
RAOs from an MSS vessel file).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from dp_core._jit import jit
from dp_core.config import Section
from dp_core.environment.spectra import G, cos2s_spreading, jonswap
from dp_core.environment.spectral_drift import spectral_mean_drift

__all__ = [
    "HullShape",
    "MssWaveLoads",
    "ParametricWaveLoads",
    "WaveLoadModel",
    "WaveParams",
    "Waves",
    "relative_wave_heading",
]

_TWO_PI = 2.0 * math.pi


def relative_wave_heading(direction_from: float | np.ndarray, psi: float | np.ndarray) -> float | np.ndarray:
    """MSS wave heading ``beta = direction_from + pi - psi`` wrapped to ``[0, 2 pi)``.

    ``0`` following sea, ``pi/2`` beam sea from port, ``pi`` head sea, ``3 pi/2`` from starboard.
    """
    return np.mod(np.asarray(direction_from, dtype=float) + math.pi - psi, _TWO_PI)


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
        self._beta_grid = np.linspace(0.0, _TWO_PI, 361)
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
        bw = np.mod(beta, _TWO_PI)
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
            or heads[-1] >= _TWO_PI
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
            mirrored = (_TWO_PI - heads[inner])[::-1]
            heads = np.concatenate([heads, mirrored])
            rao = np.concatenate([rao, sign * rao[:, :, inner][:, :, ::-1]], axis=2)
            drift = np.concatenate([drift, sign * drift[:, :, inner][:, :, ::-1]], axis=2)
        # periodic closure in heading, zero at omega = 0
        heads = np.append(heads, heads[0] + _TWO_PI)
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
        bw = np.mod(beta, _TWO_PI)
        # headings may start above 0: shift into [h0, h0 + 2 pi)
        bw = np.where(bw < h[0], bw + _TWO_PI, bw)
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


# ---------------------------------------------------------------------------
# Sea state and realisation
# ---------------------------------------------------------------------------
#: Default band relative to the peak frequency 2 pi / Tp.  JONSWAP (gamma 3.3) has
#: < 0.01 % of its variance below 0.5 omega_p and about 1 % above 3 omega_p.
DEFAULT_BAND = (0.5, 3.0)
#: Default numbers of frequency and direction bins, indexed by "short-crested".
DEFAULT_N_FREQUENCIES = {False: 100, True: 40}
DEFAULT_N_DIRECTIONS = {False: 1, True: 5}
#: Default difference-frequency band of the slowly varying drift (rad/s): every pair
#: of components under 0.1 rad/s apart (periods over 63 s, the DP natural periods of
#: one to a few minutes) is summed, none over 0.2 rad/s (31 s) apart.
DEFAULT_DRIFT_BAND = 0.1


@dataclass(frozen=True)
class WaveParams:
    """Sea state and realisation parameters (SI).

    Attributes
    ----------
    hs : float
        Significant wave height (m), > 0.
    tp : float
        Peak period (s), > 0.
    gamma : float
        JONSWAP peak enhancement, >= 1 (1 = Pierson-Moskowitz).
    direction_from : float
        Mean direction the waves come FROM, clockwise from north (rad).
    spreading : float
        ``cos^(2s)`` spreading exponent s >= 0; ``0`` means long-crested.
    n_frequencies : int or None
        Number of frequency bins; ``None`` = 100 (long-crested) or 40 (short-crested).
    n_directions : int or None
        Number of direction bins over ``+-pi/2``: 1 for long-crested seas, >= 3
        otherwise; ``None`` = 1 (long-crested) or 5 (short-crested).  The defaults
        give 100 or 200 components.
    omega_min, omega_max : float or None
        Frequency band (rad/s); ``None`` = ``(0.5, 3.0) * 2 pi / Tp``.
    include_first_order, include_second_order : bool
        Compute the first-order force and/or the second-order drift.
    drift_band : float
        Width (rad/s) of the difference-frequency bands of the slowly varying drift
        (module docstring): pairs of components closer than this are summed, none
        further apart than twice it.  Default ``DEFAULT_DRIFT_BAND``.
    """

    hs: float
    tp: float
    gamma: float = 3.3
    direction_from: float = 0.0
    spreading: float = 0.0
    n_frequencies: int | None = None
    n_directions: int | None = None
    omega_min: float | None = None
    omega_max: float | None = None
    include_first_order: bool = True
    include_second_order: bool = True
    drift_band: float = DEFAULT_DRIFT_BAND

    def __post_init__(self) -> None:
        if self.n_frequencies is None:
            object.__setattr__(self, "n_frequencies", DEFAULT_N_FREQUENCIES[self.spreading > 0.0])
        if self.n_directions is None:
            object.__setattr__(self, "n_directions", DEFAULT_N_DIRECTIONS[self.spreading > 0.0])
        for key in ("hs", "tp", "gamma", "direction_from", "spreading"):
            if not math.isfinite(getattr(self, key)):
                raise ValueError(f"waves {key} must be finite, got {getattr(self, key)}")
        if not self.hs > 0.0:
            raise ValueError(f"hs must be > 0 m, got {self.hs}")
        if not self.tp > 0.0:
            raise ValueError(f"tp must be > 0 s, got {self.tp}")
        if not self.gamma >= 1.0:
            raise ValueError(f"gamma must be >= 1, got {self.gamma}")
        if self.spreading < 0.0:
            raise ValueError(f"spreading must be >= 0, got {self.spreading}")
        if not (math.isfinite(self.drift_band) and self.drift_band > 0.0):
            raise ValueError(f"drift_band must be finite and > 0 rad/s, got {self.drift_band}")
        if self.n_frequencies < 1:
            raise ValueError(f"n_frequencies must be >= 1, got {self.n_frequencies}")
        if self.spreading == 0.0 and self.n_directions != 1:
            raise ValueError("n_directions must be 1 for long-crested waves (spreading = 0)")
        if self.spreading > 0.0 and self.n_directions < 3:
            raise ValueError("short-crested waves (spreading > 0) need n_directions >= 3")
        lo, hi = self.band
        if not 0.0 < lo < hi:
            raise ValueError(f"need 0 < omega_min < omega_max, got {lo}, {hi}")

    @property
    def long_crested(self) -> bool:
        """True when all energy comes from ``direction_from``."""
        return self.spreading == 0.0

    @property
    def band(self) -> tuple[float, float]:
        """Realised frequency band ``(omega_min, omega_max)`` (rad/s)."""
        wp = _TWO_PI / self.tp
        lo = DEFAULT_BAND[0] * wp if self.omega_min is None else self.omega_min
        hi = DEFAULT_BAND[1] * wp if self.omega_max is None else self.omega_max
        return lo, hi

    @classmethod
    def from_section(cls, sec: Section) -> WaveParams:
        """Read a ``waves:`` mapping (``enabled`` is handled by the caller)."""
        d = cls.__dataclass_fields__
        sec.reject_unknown({"enabled", *d})
        params = dict(
            hs=sec.quantity("hs", "length", gt=0.0),
            tp=sec.quantity("tp", "time", gt=0.0),
            gamma=sec.number("gamma", d["gamma"].default, ge=1.0),
            direction_from=sec.quantity("direction_from", "angle", 0.0),
            spreading=sec.number("spreading", 0.0, ge=0.0),
            n_frequencies=sec.integer("n_frequencies", min=1, max=2000) if "n_frequencies" in sec else None,
            n_directions=sec.integer("n_directions", min=1, max=200) if "n_directions" in sec else None,
            omega_min=sec.quantity("omega_min", "angular_rate", None, gt=0.0),
            omega_max=sec.quantity("omega_max", "angular_rate", None, gt=0.0),
            include_first_order=sec.boolean("include_first_order", True),
            include_second_order=sec.boolean("include_second_order", True),
            drift_band=sec.quantity("drift_band", "angular_rate", d["drift_band"].default, gt=0.0),
        )
        try:
            return cls(**params)
        except ValueError as exc:  # cross-field checks: report them against the section
            key = "n_directions" if "n_directions" in str(exc) else "omega_max"
            raise sec.error(key, str(exc)) from None


@dataclass(frozen=True)
class WaveComponents:
    """The regular components of a realisation (all ``(N,)``).

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies (rad/s).
    direction_from : numpy.ndarray
        Directions the components come from, clockwise from north (rad).
    amplitude : numpy.ndarray
        Amplitudes (m).
    phase : numpy.ndarray
        Phases (rad).
    """

    omega: np.ndarray
    direction_from: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray

    @staticmethod
    def draw(params: WaveParams, rng: np.random.Generator) -> WaveComponents:
        """Draw the components of ``params`` (see the module docstring)."""
        lo, hi = params.band
        nf = params.n_frequencies
        edges = np.linspace(lo, hi, nf + 1)
        sub = np.linspace(0.0, 1.0, 17)
        grid = edges[:-1, None] + (hi - lo) / nf * sub[None, :]
        s_bin = np.trapezoid(jonswap(grid, params.hs, params.tp, params.gamma), grid, axis=1)  # (nf,)
        if params.long_crested:
            d_edges = np.array([0.0, 0.0])
            d_bin = np.array([1.0])
        else:
            nd = params.n_directions
            d_edges = np.linspace(-0.5 * math.pi, 0.5 * math.pi, nd + 1)
            dgrid = d_edges[:-1, None] + math.pi / nd * sub[None, :]
            d_bin = np.trapezoid(cos2s_spreading(dgrid, params.spreading), dgrid, axis=1)
            d_bin /= d_bin.sum()  # exact normalisation over the discretised half-plane
        nd = d_bin.size
        omega = edges[:-1, None] + (hi - lo) / nf * rng.uniform(0.0, 1.0, (nf, nd))
        theta = d_edges[:-1][None, :] + np.diff(d_edges)[None, :] * rng.uniform(0.0, 1.0, (nf, nd))
        phase = rng.uniform(0.0, _TWO_PI, (nf, nd))
        amp = np.sqrt(2.0 * np.outer(s_bin, d_bin))
        return WaveComponents(
            omega=omega.ravel(),
            direction_from=(params.direction_from + theta).ravel(),
            amplitude=amp.ravel(),
            phase=phase.ravel(),
        )


class Waves:
    """A seeded irregular sea and the wave loads it puts on the vessel.

    Parameters
    ----------
    params : WaveParams
        Sea state and realisation settings.
    load_model : WaveLoadModel
        RAOs and drift coefficients (:class:`ParametricWaveLoads`, :class:`MssWaveLoads`).
    seed : int
        Seed of the random frequencies, directions and phases.
    heading_step : float
        Spacing (rad) of the precomputed vessel-heading grid.
    g : float
        Gravity for the deep-water dispersion relation (m/s^2).
    full_spectrum_drift : bool
        Make the mean of the second-order load the sea state's spectral integral
        (:mod:`dp_core.environment.spectral_drift`: the whole spectrum, the spreading
        followed inside the direction bins), the components giving the slowly varying
        part; default off: the mean drift of the realised components.
    """

    def __init__(
        self,
        params: WaveParams,
        load_model: WaveLoadModel,
        seed: int = 0,
        heading_step: float = math.radians(5.0),
        g: float = G,
        full_spectrum_drift: bool = False,
    ) -> None:
        if not 0.0 < heading_step <= math.radians(30.0):
            raise ValueError(f"heading_step must be in (0, 30 deg], got {heading_step}")
        self.params = params
        self.load_model = load_model
        self.seed = seed
        self.heading_step = heading_step
        comp = WaveComponents.draw(params, np.random.default_rng(seed))
        self.components = comp
        n = comp.omega.size
        k = comp.omega**2 / g
        chi = comp.direction_from + math.pi  # direction of travel
        self._omega = comp.omega
        self._kn = k * np.cos(chi)
        self._ke = k * np.sin(chi)
        self._eps = comp.phase
        self._amp = comp.amplitude
        # phase of every component = _kmat @ [t, north, east] + eps
        self._kmat = np.ascontiguousarray(np.column_stack([comp.omega, -self._kn, -self._ke]))
        self.phasor_cache = PhasorCache(self._kmat, self._eps)

        n_grid = max(1, round(_TWO_PI / heading_step))
        self._n_grid = n_grid
        self._inv_step = n_grid / _TWO_PI
        self._chi = chi
        # RAO and drift rows per grid heading, filled when the vessel first comes near that
        # heading (a DP run visits a few of the grid's headings; each row is the same
        # function of its own heading whenever it is filled)
        self._rows1 = np.zeros((n_grid + 1, 3, n), dtype=complex)
        self._rows2 = np.zeros((n_grid + 1, 3, n), dtype=complex)
        # steady correction per grid heading: spectral mean drift - the components' (zero when off)
        self.full_spectrum_drift = bool(full_spectrum_drift) and params.include_second_order
        self._tail = np.zeros((n_grid + 1, 3))
        self._filled = np.zeros(n_grid + 1, dtype=bool)
        self._ensure_rows(0, 1)  # a load model that cannot be evaluated fails here
        # difference-frequency bands of the slowly varying drift (module docstring)
        band = np.floor((comp.omega - comp.omega.min()) / params.drift_band).astype(np.int64)
        self._band = band
        self._n_bands = int(band.max()) + 1

    def _ensure_rows(self, lo: int, hi: int) -> None:
        """Fill the grid rows ``lo .. hi - 1`` (clipped to the grid) not filled yet."""
        lo, hi = max(0, lo), min(self._n_grid + 1, hi)
        todo = np.flatnonzero(~self._filled[lo:hi]) + lo
        if todo.size == 0:
            return
        psi_grid = todo * (_TWO_PI / self._n_grid)
        beta = np.mod(self._chi[None, :] - psi_grid[:, None], _TWO_PI)  # (rows, N)
        om = np.broadcast_to(self._omega, beta.shape)
        params, model = self.params, self.load_model
        if params.include_first_order:
            self._rows1[todo] = np.moveaxis(_force_complex(model, om, beta), 0, 1) * self._amp
        if params.include_second_order:
            self._rows2[todo] = np.moveaxis(np.asarray(model.drift(om, beta)), 0, 1) * self._amp
        if self.full_spectrum_drift:
            realised = self._rows2[todo].real @ self._amp  # sum_c A_c^2 D_c, (rows, 3)
            self._tail[todo] = spectral_mean_drift(params, model, psi_grid) - realised
        if not (np.all(np.isfinite(self._rows1[todo])) and np.all(np.isfinite(self._rows2[todo]))):
            raise ValueError("wave load model returned non-finite values")
        self._filled[todo] = True

    def _grid_index(self, psi: float) -> int:
        """Lower grid row of the heading ``psi`` (rad), as the load kernel computes it; the
        rows around it are filled on the way."""
        g0 = min(int((psi % _TWO_PI) * self._inv_step), self._n_grid - 1)
        if not (self._filled[g0] and self._filled[g0 + 1]):
            self._ensure_rows(g0 - 1, g0 + 3)  # a row either side: rounding at a row's edge
        return g0

    @property
    def n_components(self) -> int:
        """Number of regular components."""
        return int(self._omega.size)

    def elevation(self, t: float | np.ndarray, north: float = 0.0, east: float = 0.0) -> float | np.ndarray:
        """Surface elevation (m, up positive) at time(s) ``t`` (s) and a point (m, NED)."""
        t_arr = np.asarray(t, dtype=float)
        offset = self._eps - self._kn * north - self._ke * east
        val = np.cos(np.multiply.outer(t_arr, self._omega) + offset) @ self._amp
        return float(val) if t_arr.ndim == 0 else val

    def force(self, t: float, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First- and second-order wave loads ``(tau1, tau2)`` (each ``[X, Y, N]``, body).

        Parameters
        ----------
        t : float
            Time (s).
        eta : array_like
            ``[north, east, psi]`` (m, m, rad) of the body origin.
        """
        if len(eta) != 3:
            raise ValueError(f"eta must have 3 elements, got {len(eta)}")
        psi = float(eta[2])
        self._grid_index(psi)
        er, ei = self.phasor_cache.at(float(t), float(eta[0]), float(eta[1]))
        return _wave_loads(
            er,
            ei,
            psi,
            self._amp,
            self._rows1,
            self._rows2,
            self._band,
            self._n_bands,
            self._inv_step,
            self._n_grid,
            self._tail,
        )

    def first_order_tables(self, psi: float) -> tuple[np.ndarray, float, int]:
        """``(rows1, inv_step, n_grid)`` of the first-order sum, with the grid rows around
        the heading ``psi`` (rad) filled: for kernels that sum another quantity of the same
        components against :attr:`phasor_cache` (``dp_core.rao_motion``) exactly as
        :meth:`force` does."""
        self._grid_index(psi)
        return self._rows1, self._inv_step, self._n_grid

    def mean_drift(self, psi: float) -> np.ndarray:
        """Mean second-order load ``sum_c A_c^2 D_c`` (N, N, N*m) at heading ``psi`` (rad);
        with ``full_spectrum_drift`` the spectral integral instead (interpolated between
        grid headings as the rows are)."""
        p = (psi % _TWO_PI) * self._inv_step
        g0 = self._grid_index(psi)
        w = p - g0
        m = self._rows2[g0 : g0 + 2].real @ self._amp
        tail = self._tail[g0 : g0 + 2]
        return m[0] + w * (m[1] - m[0]) + (tail[0] + w * (tail[1] - tail[0]))


class PhasorCache:
    """:func:`phasors` of one set of components at the last ``(t, north, east)`` asked.

    The wave loads and the RAO motion of a run evaluate the same components at the same
    instant and low-frequency pose once each per step (:class:`dp_core.rao_motion.RaoWaveMotion`
    shares its sea's cache): the second asks for what the first computed. A pure
    function of its arguments, so a hit returns what a new evaluation would, to the bit.
    The arrays returned are the cache's own: callers read them only.
    """

    def __init__(self, kmat: np.ndarray, eps: np.ndarray) -> None:
        self.kmat, self.eps = kmat, eps
        self._key: tuple[float, float, float] | None = None
        self._value: tuple[np.ndarray, np.ndarray] = (np.empty(0), np.empty(0))

    def at(self, t: float, north: float, east: float) -> tuple[np.ndarray, np.ndarray]:
        """``(cos theta_c, sin theta_c)`` at time ``t`` (s) and the point ``(north, east)`` (m)."""
        key = (t, north, east)
        if key != self._key:  # a NaN never matches: evaluated, and the kernel's answer kept
            self._value = phasors(t, north, east, self.kmat, self.eps)
            self._key = key
        return self._value


@jit
def phasors(
    t: float, north: float, east: float, kmat: np.ndarray, eps: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``cos theta_c``, ``sin theta_c`` of every component, ``theta_c = omega_c t - k_c . x +
    eps_c`` (``kmat`` rows ``[omega, -k_north, -k_east]``): the phases every wave sum uses."""
    n = eps.shape[0]
    er = np.empty(n)
    ei = np.empty(n)
    for c in range(n):
        theta = kmat[c, 0] * t + kmat[c, 1] * north + kmat[c, 2] * east + eps[c]
        er[c] = math.cos(theta)
        ei[c] = math.sin(theta)
    return er, ei


@jit
def grid_weight(psi: float, inv_step: float, n_grid: int) -> tuple[int, float]:
    """Lower heading-grid row of ``psi`` (rad) and the linear weight of the row above."""
    p = (psi % _TWO_PI) * inv_step
    g0 = min(int(p), n_grid - 1)
    return g0, p - g0


@jit
def interpolated_sum(rows: np.ndarray, g0: int, w: float, i: int, xr: np.ndarray, xi: np.ndarray) -> float:
    """``Re sum_c rows[g, i, c] (xr_c + j xi_c)`` at the grid rows ``g0`` and ``g0 + 1``,
    linear in between with weight ``w``; only the real parts: ``Re(r x) = Re r Re x -
    Im r Im x``, the same products and sums as the complex accumulation's real part."""
    a0 = 0.0
    a1 = 0.0
    for c in range(xr.shape[0]):
        r = rows[g0, i, c]
        a0 += r.real * xr[c] - r.imag * xi[c]
        r = rows[g0 + 1, i, c]
        a1 += r.real * xr[c] - r.imag * xi[c]
    return a0 + w * (a1 - a0)


@jit
def _wave_loads(
    er: np.ndarray,
    ei: np.ndarray,
    psi: float,
    amp: np.ndarray,
    rows1: np.ndarray,
    rows2: np.ndarray,
    band: np.ndarray,
    n_bands: int,
    inv_step: float,
    n_grid: int,
    tail: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """First- and second-order loads of :meth:`Waves.force` (the summation kernel).

    Phasors ``e_c = exp(j theta_c) = er_c + j ei_c``, ``theta_c = omega_c t - k_c . x +
    eps_c`` (:func:`phasors`, at the instant and pose of the loads); the
    heading-grid rows ``g0`` and ``g0 + 1`` against them, interpolated linearly in psi;
    the banded drift ``Re[sum_c A_c D_c e_c conj(S_b(c))]`` with ``S_b = Q_{b-1} + Q_b +
    Q_{b+1}`` and ``Q_b = sum_{c in b} A_c e_c`` (module docstring), plus the steady
    correction ``tail`` of the mean drift (grid rows, zero when off: adding it is exact).
    """
    n = er.shape[0]
    e = np.empty(n, dtype=np.complex128)
    q = np.zeros(n_bands + 2, dtype=np.complex128)  # Q_b at b + 1 (zero pads at both ends)
    for c in range(n):
        e[c] = complex(er[c], ei[c])
        q[band[c] + 1] += amp[c] * e[c]
    dr = np.empty(n)
    di = np.empty(n)
    for c in range(n):
        b = band[c] + 1
        d = e[c] * (q[b - 1] + q[b] + q[b + 1]).conjugate()
        dr[c] = d.real
        di[c] = d.imag
    g0, w = grid_weight(psi, inv_step, n_grid)
    tau1 = np.zeros(3)
    tau2 = np.zeros(3)
    for i in range(3):
        tau1[i] = interpolated_sum(rows1, g0, w, i, er, ei)
        tau2[i] = interpolated_sum(rows2, g0, w, i, dr, di) + (
            tail[g0, i] + w * (tail[g0 + 1, i] - tail[g0, i])
        )
    return tau1, tau2
