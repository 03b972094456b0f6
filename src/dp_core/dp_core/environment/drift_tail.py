"""Mean wave drift of the spectrum outside the band a sea realises.

A realisation (:class:`dp_core.environment.waves.Waves`) sums regular components
over ``omega_min .. omega_max`` only (``0.5 .. 3 omega_p`` by default), so its mean
drift ``sum_c A_c^2 D_c`` is the spectral integral over that band.  Short waves carry
little energy but large drift coefficients (they are reflected), so the band's mean
drift can miss a noticeable part of the whole spectrum's (``docs/decisions.md``).  The rest of the spectrum's mean drift,

    tau_tail(psi) = 2 int_{outside the band} int S(omega) D(theta) F(omega, beta) d theta d omega,

(``beta`` the relative heading of direction ``theta`` at vessel heading ``psi``) is a
steady load (its slowly varying part is left out with the components that would carry
it), added to the second-order load when a scenario asks for
``mean_drift: full_spectrum``; the static capability balance integrates the same
full spectrum.  ``F`` are the load model's drift coefficients (N/m^2), ``S`` JONSWAP,
``D`` the ``cos^(2s)`` spreading (long-crested: the mean direction only).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dp_core.environment.spectra import cos2s_spreading, jonswap

__all__ = ["OMEGA_FLOOR", "OMEGA_TOP", "mean_drift_outside_band"]

#: Lower end (rad/s) of the integral below the band (periods over 300 s carry no energy).
OMEGA_FLOOR = 0.02
#: Upper end (rad/s) of the integral above the band, or twice ``omega_max`` if higher.
OMEGA_TOP = 4.0
#: Integration points per frequency segment and direction points over +-90 deg.
N_OMEGA = 400
N_THETA = 64


def mean_drift_outside_band(params: Any, model: Any, psi: np.ndarray) -> np.ndarray:
    """Mean drift ``(len(psi), 3)`` (N, N, N*m, body) of the spectrum outside ``params.band``.

    Parameters
    ----------
    params : WaveParams
        Sea state (``hs``, ``tp``, ``gamma``, ``direction_from``, ``spreading``) and band.
    model : WaveLoadModel
        Anything with ``drift(omega, beta_rel)`` (N/m^2, shape ``(3, *S)``).
    psi : array_like
        Vessel headings (rad).
    """
    psi = np.atleast_1d(np.asarray(psi, dtype=float))
    if psi.ndim != 1:
        raise ValueError(f"psi must be a scalar or 1-D, got shape {psi.shape}")
    lo, hi = params.band
    segments = []
    if lo > OMEGA_FLOOR:
        segments.append(np.linspace(OMEGA_FLOOR, lo, N_OMEGA))
    segments.append(np.linspace(hi, max(OMEGA_TOP, 2.0 * hi), N_OMEGA))
    if params.long_crested:
        theta, weight = np.zeros(1), np.ones(1)
    else:
        edges = np.linspace(-0.5 * math.pi, 0.5 * math.pi, N_THETA + 1)
        theta = 0.5 * (edges[:-1] + edges[1:])
        weight = cos2s_spreading(theta, params.spreading)
        weight = weight / weight.sum()
    chi = params.direction_from + theta + math.pi  # directions of travel (NED)
    beta = np.mod(chi[None, :] - psi[:, None], 2.0 * math.pi)  # (headings, directions)
    out = np.zeros((psi.size, 3))
    for omega in segments:
        s = jonswap(omega, params.hs, params.tp, params.gamma)
        om = np.broadcast_to(omega[None, None, :], (*beta.shape, omega.size))
        dens = np.asarray(model.drift(om, np.broadcast_to(beta[..., None], om.shape)))  # (3, h, d, w)
        per_direction = 2.0 * np.trapezoid(dens * s, omega, axis=-1)  # (3, h, d)
        out += (per_direction @ weight).T
    if not np.all(np.isfinite(out)):
        raise ValueError("wave load model returned non-finite drift coefficients outside the band")
    return out
