"""Irregular waves and wave loads (thesis sec. 2.2.2, eq. 22).

The sea state, its realisation and the compiled summation of the loads of its
components; the hull load models the sum is taken over (force RAOs and drift
coefficients per unit amplitude) are in :mod:`dp_core.environment.wave_loads`.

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dp_core._jit import jit
from dp_core.config import Section
from dp_core.environment.spectra import G, cos2s_spreading, jonswap
from dp_core.environment.spectral_drift import spectral_mean_drift
from dp_core.environment.wave_loads import WaveLoadModel, _force_complex
from dp_core.frames import TWO_PI

__all__ = [
    "WaveParams",
    "Waves",
    "relative_wave_heading",
]


def relative_wave_heading(direction_from: float | np.ndarray, psi: float | np.ndarray) -> float | np.ndarray:
    """MSS wave heading ``beta = direction_from + pi - psi`` wrapped to ``[0, 2 pi)``.

    ``0`` following sea, ``pi/2`` beam sea from port, ``pi`` head sea, ``3 pi/2`` from starboard.
    """
    return np.mod(np.asarray(direction_from, dtype=float) + math.pi - psi, TWO_PI)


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
        wp = TWO_PI / self.tp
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
        phase = rng.uniform(0.0, TWO_PI, (nf, nd))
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

        n_grid = max(1, round(TWO_PI / heading_step))
        self._n_grid = n_grid
        self._inv_step = n_grid / TWO_PI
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
        psi_grid = todo * (TWO_PI / self._n_grid)
        beta = np.mod(self._chi[None, :] - psi_grid[:, None], TWO_PI)  # (rows, N)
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
        g0 = min(int((psi % TWO_PI) * self._inv_step), self._n_grid - 1)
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
        p = (psi % TWO_PI) * self._inv_step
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
    p = (psi % TWO_PI) * inv_step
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
