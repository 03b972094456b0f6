"""Measurement-update kernels of :class:`dp_core.estimator.KalmanEstimator` (numba).

The time update is :func:`propagate`.  A measurement ``y = H x + v`` (one or two rows,
``v ~ N(0, R)``) is fused in two steps so that the estimator's gate can decide in
between:

1. :func:`gain1` / :func:`gain2`: ``PH' = P H'``, ``S = H P H' + R``, the gain
   ``K = PH' S^-1``, the correction ``dx = K nu`` of the innovation ``nu`` and the
   normalised innovation squared ``d2 = nu' S^-1 nu``;
2. :func:`fuse`: ``P <- P - c K (PH')'`` in place, with ``c = alpha (2 - alpha)``
   for the correction scaled to ``alpha dx`` (``alpha = 1``: the full one), and the
   correction ``alpha dx`` added to the state's non-position part.

:func:`symmetrise` restores the exact symmetry of ``P`` once per cycle.  The
estimator's heading-aligned frame, the wrapping of the heading and the state update
stay with the estimator; these are its matrix arithmetic, in place, on small arrays.
"""

from __future__ import annotations

import numpy as np

from dp_core._jit import jit

__all__ = ["fuse", "fuse_consider", "gain1", "gain2", "predicted", "propagate", "symmetrise"]


@jit
def propagate(
    F: np.ndarray, c: float, sn: float, P: np.ndarray, Qd: np.ndarray, work: np.ndarray,
    Fs: np.ndarray, s: np.ndarray, new: np.ndarray,
) -> None:  # fmt: skip
    """Time update: ``new = Fs @ s`` and ``P <- F P F' + Qd`` in place, after setting the
    frame rotation ``F[0:2, 0:2] = [[c, sn], [-sn, c]]`` (``work``: (n, n) scratch)."""
    n = P.shape[0]
    for i in range(Fs.shape[0]):
        acc = 0.0
        for k in range(Fs.shape[1]):
            acc += Fs[i, k] * s[k]
        new[i] = acc
    F[0, 0] = c
    F[1, 1] = c
    F[0, 1] = sn
    F[1, 0] = -sn
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += F[i, k] * P[k, j]
            work[i, j] = acc
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += work[i, k] * F[j, k]
            P[i, j] = acc + Qd[i, j]


@jit
def _ph(P: np.ndarray, H: np.ndarray, out: np.ndarray) -> None:
    """``out = P @ H.T`` for ``H`` of shape (m, n)."""
    n = P.shape[0]
    for j in range(H.shape[0]):
        for i in range(n):
            acc = 0.0
            for k in range(n):
                h = H[j, k]
                if h != 0.0:
                    acc += P[i, k] * h
            out[i, j] = acc


@jit
def gain1(
    P: np.ndarray, H: np.ndarray, r: float, inn: float, PHt: np.ndarray, K: np.ndarray, dx: np.ndarray
) -> float:
    """Scalar measurement (``H`` (1, n), variance ``r``): fills ``PHt`` (n, 1), ``K`` (n,),
    ``dx`` (n,) and returns ``d2 = inn^2 / S``."""
    _ph(P, H, PHt)
    n = P.shape[0]
    s = r
    for k in range(n):
        s += H[0, k] * PHt[k, 0]
    for i in range(n):
        K[i] = PHt[i, 0] / s
        dx[i] = K[i] * inn
    return inn * inn / s


@jit
def gain2(
    P: np.ndarray,
    H: np.ndarray,
    r00: float,
    r01: float,
    r11: float,
    i0: float,
    i1: float,
    PHt: np.ndarray,
    K: np.ndarray,
    dx: np.ndarray,
) -> float:
    """Two-row measurement (``H`` (2, n), ``R = [[r00, r01], [r01, r11]]``, innovation
    ``(i0, i1)``): fills ``PHt`` and ``K`` (n, 2), ``dx`` (n,), returns ``d2``."""
    _ph(P, H, PHt)
    n = P.shape[0]
    a, b, d = r00, r01, r11
    for k in range(n):
        a += H[0, k] * PHt[k, 0]
        b += H[0, k] * PHt[k, 1]
        d += H[1, k] * PHt[k, 1]
    det = a * d - b * b
    s00, s01, s11 = d / det, -b / det, a / det
    for i in range(n):
        k0 = PHt[i, 0] * s00 + PHt[i, 1] * s01
        k1 = PHt[i, 0] * s01 + PHt[i, 1] * s11
        K[i, 0] = k0
        K[i, 1] = k1
        dx[i] = k0 * i0 + k1 * i1
    return (d * i0 * i0 - 2.0 * b * i0 * i1 + a * i1 * i1) / det


@jit
def fuse(P: np.ndarray, K: np.ndarray, PHt: np.ndarray, s: np.ndarray, dx: np.ndarray, alpha: float):
    """Apply the correction ``alpha dx``: ``P -= alpha (2 - alpha) K PHt'`` in place,
    ``s[: n - 3] += alpha dx[3:]`` (``s`` = the states after the position), and return
    the position part ``alpha dx[0:3]`` (heading-aligned north, east, heading)."""
    n = P.shape[0]
    m = PHt.shape[1]
    Km = K.reshape((n, m))
    c = alpha * (2.0 - alpha)
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for q in range(m):
                acc += Km[i, q] * PHt[j, q]
            P[i, j] -= c * acc
    for i in range(3, n):
        s[i - 3] += alpha * dx[i]
    return alpha * dx[0], alpha * dx[1], alpha * dx[2]


def fuse_consider(
    P: np.ndarray, K: np.ndarray, PHt: np.ndarray, H: np.ndarray, R: np.ndarray,
    s: np.ndarray, dx: np.ndarray, alpha: float, keep: np.ndarray,
) -> tuple[float, float, float]:  # fmt: skip
    """:func:`fuse` with the states where ``keep`` (n,) is 0 as *consider* states
    (Schmidt-Kalman): the measurement does not correct them, and the covariance stays
    consistent with that gain, ``P <- P - K~ PH'' - PH' K~' + K~ S K~'`` with
    ``K~ = alpha K`` zeroed in the consider rows and ``S = H PH' + R`` (``R`` (m, m)).

    With ``keep`` all ones this is :func:`fuse`.  Plain numpy: used only in an outage.
    """
    n = P.shape[0]
    m = PHt.shape[1]
    Kt = alpha * K.reshape((n, m)) * keep[:, None]
    S = H @ PHt + R
    P -= Kt @ PHt.T + PHt @ Kt.T - Kt @ S @ Kt.T
    d = alpha * keep * dx
    s[: n - 3] += d[3:]
    return float(d[0]), float(d[1]), float(d[2])


@jit
def predicted(H: np.ndarray, s: np.ndarray) -> float:
    """``H[0] @ x`` for a row without position entries, from ``s`` = ``x[3:]``."""
    acc = 0.0
    for k in range(3, H.shape[1]):
        acc += H[0, k] * s[k - 3]
    return acc


@jit
def symmetrise(P: np.ndarray) -> None:
    """``P <- (P + P') / 2`` in place."""
    n = P.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            v = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = v
            P[j, i] = v
