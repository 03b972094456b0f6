"""Wave and wind spectra, directional spreading and sum-of-harmonics realisations.

All spectra are one-sided and written in angular frequency: ``S(omega)`` in
``unit^2 * s / rad`` so that the variance is ``integral_0^inf S(omega) d omega``.
Frequency-domain formulas published per hertz are converted with
``S_omega(omega) = S_f(omega / 2 pi) / (2 pi)``.

Contents
--------
* :func:`jonswap` -- JONSWAP wave spectrum (DNV-RP-C205 form), normalised so
  that its zeroth moment is exactly ``Hs^2 / 16`` for every ``gamma``.
* :func:`spectral_moment` -- ``m_n = integral omega^n S d omega``.
* :func:`cos2s_spreading` -- normalised ``cos^(2s)`` directional spreading.
* :data:`GUST_SPECTRA` -- longitudinal wind-gust spectra keyed by name
  (``"harris"``, ``"norsok"``), each ``f(omega, mean_speed_10m) -> S``.
* :func:`gauss_markov` -- spectrum of a first-order Gauss-Markov process.
* :class:`Harmonics` / :func:`realise` -- a deterministic sum-of-harmonics
  realisation of any spectrum (random frequencies inside bins, random phases),
  evaluated as a function of time.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.special import gammaln

__all__ = [
    "GUST_SPECTRA",
    "Harmonics",
    "cos2s_spreading",
    "gauss_markov",
    "gauss_markov_harmonics",
    "gust_spectrum",
    "harris",
    "jonswap",
    "norsok",
    "realise",
    "spectral_moment",
]

#: Gravitational acceleration used by the wave models (m/s^2).
G = 9.81


# ---------------------------------------------------------------------------
# Waves
# ---------------------------------------------------------------------------
def _jonswap_shape(x: np.ndarray, gamma: float) -> np.ndarray:
    """Un-normalised JONSWAP shape in ``x = omega / omega_p``.

    ``x^-5 exp(-5/4 x^-4) gamma^r`` with ``r = exp(-(x - 1)^2 / (2 sigma^2))``,
    ``sigma = 0.07`` for ``x <= 1`` and ``0.09`` above (DNV-RP-C205 (2010)
    sec. 3.5.5).  Zero at ``x <= 0``.
    """
    x = np.asarray(x, dtype=float)
    out = np.zeros_like(x)
    pos = x > 0.0
    xp = x[pos]
    sigma = np.where(xp <= 1.0, 0.07, 0.09)
    r = np.exp(-((xp - 1.0) ** 2) / (2.0 * sigma**2))
    out[pos] = xp**-5 * np.exp(-1.25 * xp**-4) * gamma**r
    return out


@lru_cache(maxsize=64)
def _jonswap_norm(gamma: float) -> float:
    """``integral_0^inf shape(x) dx`` for the JONSWAP shape (computed once per gamma).

    For ``gamma = 1`` it is exactly 1/5 (Pierson-Moskowitz).  DNV-RP-C205
    approximates the ratio to the PM value by ``A_gamma = 1 - 0.287 ln(gamma)``;
    here it is integrated numerically so ``m0 = Hs^2/16`` holds exactly.
    """
    # shape ~ x^-5 for large x (tail integral x^-4/4 beyond x = 40 is 1.6e-7 of it)
    x = np.concatenate([np.linspace(0.2, 3.0, 20001), np.linspace(3.0, 40.0, 20001)[1:]])
    body = float(np.trapezoid(_jonswap_shape(x, gamma), x))
    return body + 40.0**-4 / 4.0


def jonswap(omega: np.ndarray | float, hs: float, tp: float, gamma: float = 3.3) -> np.ndarray:
    """JONSWAP wave spectrum ``S(omega)`` (m^2 s/rad), DNV-RP-C205 (2010) form.

    ``S(omega) = alpha Hs^2 omega_p^4 omega^-5 exp(-5/4 (omega/omega_p)^-4) gamma^r``
    with ``omega_p = 2 pi / Tp``, ``r = exp(-(omega - omega_p)^2 / (2 sigma^2 omega_p^2))``,
    ``sigma = 0.07`` (``omega <= omega_p``) / ``0.09`` (above).  The constant
    ``alpha`` is chosen so that ``m0 = integral S d omega = Hs^2 / 16`` exactly for
    every ``gamma`` (DNV's ``A_gamma = 1 - 0.287 ln gamma`` is an approximation of
    this factor).  ``gamma = 1`` is the Pierson-Moskowitz spectrum.

    Parameters
    ----------
    omega : array_like
        Angular frequencies (rad/s); ``S = 0`` at ``omega <= 0``.
    hs : float
        Significant wave height (m), > 0.
    tp : float
        Peak period (s), > 0.
    gamma : float
        Peak enhancement factor, >= 1 (DNV: 1 <= gamma <= 7 is the usual range).

    Returns
    -------
    numpy.ndarray
        ``S(omega)`` with the shape of ``omega``.
    """
    if not hs > 0.0:
        raise ValueError(f"hs must be > 0 m, got {hs}")
    if not tp > 0.0:
        raise ValueError(f"tp must be > 0 s, got {tp}")
    if not gamma >= 1.0:
        raise ValueError(f"gamma must be >= 1, got {gamma}")
    wp = 2.0 * math.pi / tp
    x = np.asarray(omega, dtype=float) / wp
    return hs**2 / 16.0 * _jonswap_shape(x, float(gamma)) / (wp * _jonswap_norm(float(gamma)))


def spectral_moment(omega: np.ndarray, S: np.ndarray, n: int) -> float:
    """Spectral moment ``m_n = integral omega^n S(omega) d omega`` (trapezoidal rule).

    Parameters
    ----------
    omega : array_like
        (m,) increasing angular frequencies (rad/s).
    S : array_like
        (m,) spectral density at ``omega``.
    n : int
        Order of the moment (``m0`` = variance, ``Hs = 4 sqrt(m0)``).
    """
    omega = np.asarray(omega, dtype=float)
    S = np.asarray(S, dtype=float)
    if omega.ndim != 1 or omega.shape != S.shape:
        raise ValueError(f"omega and S must be 1-D of equal length, got {omega.shape} and {S.shape}")
    return float(np.trapezoid(omega**n * S, omega))


def cos2s_spreading(theta: np.ndarray | float, s: float) -> np.ndarray:
    """Normalised ``cos^(2s)`` directional spreading function (1/rad).

    ``D(theta) = Gamma(1 + s) / (sqrt(pi) Gamma(1/2 + s)) cos^(2s)(theta)`` for
    ``|theta| <= pi/2`` and 0 outside, so that ``integral D d theta = 1``
    (DNV-RP-C205 (2010) eq. 3.5.8 with ``n = 2s``).  ``theta`` is the direction
    relative to the mean wave direction (rad).

    Parameters
    ----------
    theta : array_like
        Direction relative to the mean (rad), any range (wrapped to (-pi, pi]).
    s : float
        Spreading exponent, > 0 (larger = narrower; ``s = 0`` is not a valid
        spreading, the wave model treats it as long-crested).
    """
    if not s > 0.0:
        raise ValueError(f"spreading exponent s must be > 0, got {s}")
    th = np.angle(np.exp(1j * np.asarray(theta, dtype=float)))
    c = math.exp(gammaln(1.0 + s) - gammaln(0.5 + s)) / math.sqrt(math.pi)
    return np.where(np.abs(th) <= 0.5 * math.pi, c * np.abs(np.cos(th)) ** (2.0 * s), 0.0)


# ---------------------------------------------------------------------------
# Wind gusts (longitudinal component, one-sided, per rad/s)
# ---------------------------------------------------------------------------
#: Harris (1971) integral length scale (m) and surface drag coefficient, as used
#: by Fossen (2011), *Handbook of Marine Craft Hydrodynamics and Motion Control*, sec. 8.1.
HARRIS_LENGTH = 1800.0
HARRIS_KAPPA = 0.0026


def harris(omega: np.ndarray | float, mean_speed: float) -> np.ndarray:
    """Harris (1971) gust spectrum ``S(omega)`` ((m/s)^2 s/rad).

    Per hertz: ``S(f) = 4 kappa L U10 / (2 + (L f / U10)^2)^(5/6)``, i.e.
    ``f S(f) / (kappa U10^2) = 4 x / (2 + x^2)^(5/6)`` with ``x = L f / U10``,
    ``L = 1800 m``, ``kappa = 0.0026`` (Fossen 2011, sec. 8.1).  Its variance is
    ``4 kappa U10^2 * 1.669 = 0.0174 U10^2`` (turbulence intensity about 13 %).

    Parameters
    ----------
    omega : array_like
        Angular frequency (rad/s), >= 0.
    mean_speed : float
        Mean wind speed at 10 m, U10 (m/s), > 0.
    """
    if not mean_speed > 0.0:
        raise ValueError(f"mean wind speed must be > 0 m/s for a gust spectrum, got {mean_speed}")
    f = np.asarray(omega, dtype=float) / (2.0 * math.pi)
    s_f = (
        4.0
        * HARRIS_KAPPA
        * HARRIS_LENGTH
        * mean_speed
        / (2.0 + (HARRIS_LENGTH * f / mean_speed) ** 2) ** (5.0 / 6.0)
    )
    return s_f / (2.0 * math.pi)


def norsok(omega: np.ndarray | float, mean_speed: float, z: float = 10.0) -> np.ndarray:
    """NORSOK N-003 (Frøya) gust spectrum ``S(omega)`` ((m/s)^2 s/rad).

    Per hertz (NORSOK N-003 (2007) sec. 6.3, also DNV-RP-C205 sec. 2.3)::

        S(f) = 320 (U0/10)^2 (z/10)^0.45 / (1 + f~^n)^(5/(3n)),
        f~ = 172 f (z/10)^(2/3) (U0/10)^-0.75,  n = 0.468,

    with ``U0`` the one-hour mean speed at 10 m.  At ``U0 = 10 m/s`` its variance is
    about ``(1.0 m/s)^2``.

    Parameters
    ----------
    omega : array_like
        Angular frequency (rad/s), >= 0.
    mean_speed : float
        One-hour mean wind speed at 10 m, U0 (m/s), > 0.
    z : float
        Height above sea level (m) at which the spectrum applies.
    """
    if not mean_speed > 0.0:
        raise ValueError(f"mean wind speed must be > 0 m/s for a gust spectrum, got {mean_speed}")
    n = 0.468
    f = np.asarray(omega, dtype=float) / (2.0 * math.pi)
    u = mean_speed / 10.0
    zz = z / 10.0
    ft = 172.0 * f * zz ** (2.0 / 3.0) * u**-0.75
    s_f = 320.0 * u**2 * zz**0.45 / (1.0 + ft**n) ** (5.0 / (3.0 * n))
    return s_f / (2.0 * math.pi)


#: Gust spectra by name: ``GUST_SPECTRA[name](omega, mean_speed_10m) -> S(omega)``.
GUST_SPECTRA: dict[str, Callable[[np.ndarray, float], np.ndarray]] = {
    "harris": harris,
    "norsok": norsok,
}


def gust_spectrum(name: str) -> Callable[[np.ndarray, float], np.ndarray]:
    """The gust spectrum function called ``name`` (a key of :data:`GUST_SPECTRA`)."""
    try:
        return GUST_SPECTRA[name]
    except KeyError:
        raise ValueError(f"unknown gust spectrum {name!r}; known: {', '.join(GUST_SPECTRA)}") from None


def gauss_markov(omega: np.ndarray | float, std: float, time_constant: float) -> np.ndarray:
    """One-sided spectrum of a first-order Gauss-Markov process.

    ``x_dot = -x / T + w`` with stationary standard deviation ``std`` has
    ``S(omega) = (2 std^2 T / pi) / (1 + (omega T)^2)`` (variance ``std^2``).
    """
    if std < 0.0 or not time_constant > 0.0:
        raise ValueError(f"need std >= 0 and time_constant > 0, got {std}, {time_constant}")
    w = np.asarray(omega, dtype=float)
    return (2.0 * std**2 * time_constant / math.pi) / (1.0 + (w * time_constant) ** 2)


#: Band of slow Gauss-Markov harmonics relative to 1/T: [1e-2, 1e2] / T holds 99 % of
#: the variance ((2/pi) (atan(100) - atan(0.01)) = 0.987).
GAUSS_MARKOV_BAND = (1e-2, 1e2)


def gauss_markov_harmonics(
    std: float, time_constant: float, rng: np.random.Generator, n: int = 40
) -> Harmonics | None:
    """Sum-of-harmonics realisation of a first-order Gauss-Markov process.

    ``n`` log-spaced components over ``GAUSS_MARKOV_BAND / time_constant``;
    ``None`` when ``std == 0`` (no variation).
    """
    if std == 0.0:
        return None
    lo, hi = GAUSS_MARKOV_BAND[0] / time_constant, GAUSS_MARKOV_BAND[1] / time_constant
    return realise(lambda w: gauss_markov(w, std, time_constant), lo, hi, n, rng)


# ---------------------------------------------------------------------------
# Sum-of-harmonics realisations
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Harmonics:
    """A finite sum of cosines ``x(t) = sum_i a_i cos(omega_i t + phi_i)``.

    Attributes
    ----------
    omega : numpy.ndarray
        (n,) angular frequencies (rad/s).
    amplitude : numpy.ndarray
        (n,) amplitudes.
    phase : numpy.ndarray
        (n,) phases (rad).
    """

    omega: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray

    def __call__(self, t: float | np.ndarray) -> float | np.ndarray:
        """Value at time(s) ``t`` (s): a float for scalar ``t``, else an array like ``t``."""
        t_arr = np.asarray(t, dtype=float)
        val = np.cos(np.multiply.outer(t_arr, self.omega) + self.phase) @ self.amplitude
        return float(val) if t_arr.ndim == 0 else val

    @property
    def variance(self) -> float:
        """Time-average variance ``sum a_i^2 / 2``."""
        return float(0.5 * np.sum(self.amplitude**2))


def realise(
    spectrum: Callable[[np.ndarray], np.ndarray],
    omega_min: float,
    omega_max: float,
    n: int,
    rng: np.random.Generator,
    spacing: str = "log",
) -> Harmonics:
    """Sum-of-harmonics realisation of a one-sided spectrum.

    The band ``[omega_min, omega_max]`` is cut into ``n`` bins (equal width, or
    equal ratio for ``spacing="log"``).  Each bin gives one cosine whose frequency
    is drawn uniformly inside the bin (so the sum does not repeat itself), whose
    amplitude is ``sqrt(2 * integral_bin S d omega)`` (so the variance of the sum
    is the band variance of the spectrum) and whose phase is uniform in
    ``[0, 2 pi)``.

    Parameters
    ----------
    spectrum : callable
        ``S(omega)`` for an array of angular frequencies.
    omega_min, omega_max : float
        Band (rad/s), ``0 < omega_min < omega_max`` for log spacing.
    n : int
        Number of components, >= 1.
    rng : numpy.random.Generator
        Source of the random frequencies and phases.
    spacing : {"log", "linear"}
        Bin spacing.
    """
    edges = _bin_edges(omega_min, omega_max, n, spacing)
    sub = np.linspace(0.0, 1.0, 9)
    grid = edges[:-1, None] + np.diff(edges)[:, None] * sub[None, :]
    band_var = np.trapezoid(spectrum(grid), grid, axis=1)
    omega = edges[:-1] + np.diff(edges) * rng.uniform(0.0, 1.0, n)
    phase = rng.uniform(0.0, 2.0 * math.pi, n)
    return Harmonics(omega=omega, amplitude=np.sqrt(2.0 * np.maximum(band_var, 0.0)), phase=phase)


_SPACINGS: dict[str, Callable[[float, float, int], np.ndarray]] = {
    "linear": lambda lo, hi, n: np.linspace(lo, hi, n + 1),
    "log": lambda lo, hi, n: np.geomspace(lo, hi, n + 1),
}


def _bin_edges(lo: float, hi: float, n: int, spacing: str) -> np.ndarray:
    if spacing not in _SPACINGS:
        raise ValueError(f"spacing must be one of {', '.join(_SPACINGS)}, got {spacing!r}")
    if n < 1:
        raise ValueError(f"number of components must be >= 1, got {n}")
    if not (0.0 <= lo < hi) or (spacing == "log" and lo <= 0.0):
        raise ValueError(f"need 0 < omega_min < omega_max, got {lo}, {hi}")
    return _SPACINGS[spacing](lo, hi, n)
