"""Mean wave drift as the spectral integral, for ``mean_drift: full_spectrum``.

A realisation (:class:`dp_core.environment.waves.Waves`) gives the mean drift
``sum_c A_c^2 D_c`` of its components, which differs from the sea state's in two ways:
the components cover ``omega_min .. omega_max`` only (``0.5 .. 3 omega_p`` by default),
and short waves carry little energy but large, reflected drift; and a short-crested sea
has few direction bins (5 by default) with each component's direction drawn uniformly
inside its bin, so the spreading inside a bin is not followed.  With
``mean_drift: full_spectrum`` the mean part of the second-order load is the sea state's

    tau_mean(psi) = 2 int int S(omega) D(theta) F(omega, beta) d theta d omega

(``beta`` the relative heading of direction ``theta`` at vessel heading ``psi``; ``F``
the load model's drift coefficients in N/m^2, ``S`` JONSWAP, ``D`` the ``cos^(2s)``
spreading, long-crested: the mean direction only), the integral the static capability
balance uses too; the realisation keeps the slowly varying part.  ``Waves`` adds
``tau_mean - sum_c A_c^2 D_c`` per heading-grid row as a steady load.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dp_core.environment.spectra import cos2s_spreading, jonswap

__all__ = ["N_OMEGA", "N_THETA", "OMEGA_FLOOR", "OMEGA_TOP", "spectral_mean_drift"]

#: Lower end (rad/s) of the frequency integral (periods over 300 s carry no energy).
OMEGA_FLOOR = 0.02
#: Upper end (rad/s), or twice the realised band's top if that is higher.
OMEGA_TOP = 4.0
#: Frequency points of the integral and direction points over +-90 deg (midpoints).
N_OMEGA = 600
N_THETA = 64


def spectral_mean_drift(params: Any, model: Any, psi: np.ndarray) -> np.ndarray:
    """Mean drift ``(len(psi), 3)`` (N, N, N*m, body) of the sea state ``params``.

    Parameters
    ----------
    params : WaveParams
        Sea state (``hs``, ``tp``, ``gamma``, ``direction_from``, ``spreading``) and its
        realised band (the integral reaches past its top).
    model : WaveLoadModel
        Anything with ``drift(omega, beta_rel)`` (N/m^2, shape ``(3, *S)``).
    psi : array_like
        Vessel headings (rad), a scalar or 1-D.
    """
    psi = np.atleast_1d(np.asarray(psi, dtype=float))
    if psi.ndim != 1:
        raise ValueError(f"psi must be a scalar or 1-D, got shape {psi.shape}")
    omega = np.linspace(OMEGA_FLOOR, max(OMEGA_TOP, 2.0 * params.band[1]), N_OMEGA)
    if params.long_crested:
        theta, weight = np.zeros(1), np.ones(1)
    else:
        edges = np.linspace(-0.5 * math.pi, 0.5 * math.pi, N_THETA + 1)
        theta = 0.5 * (edges[:-1] + edges[1:])
        weight = cos2s_spreading(theta, params.spreading)
        weight = weight / weight.sum()
    chi = params.direction_from + theta + math.pi  # directions of travel (NED)
    beta = np.mod(chi[None, :] - psi[:, None], 2.0 * math.pi)  # (headings, directions)
    s = jonswap(omega, params.hs, params.tp, params.gamma)
    om = np.broadcast_to(omega[None, None, :], (*beta.shape, omega.size))
    dens = np.asarray(model.drift(om, np.broadcast_to(beta[..., None], om.shape)))  # (3, h, d, w)
    per_direction = 2.0 * np.trapezoid(dens * s, omega, axis=-1)  # (3, h, d)
    out = (per_direction @ weight).T
    if not np.all(np.isfinite(out)):
        raise ValueError("wave load model returned non-finite drift coefficients")
    return out
