"""Linear-quadratic gains and zero-order-hold discretisation, on scipy.linalg alone.

The controller and estimator designs need four Riccati-based gains and a ZOH
discretisation.  They are written here with the same conventions and the same
arithmetic as python-control 0.10 (``lqr``, ``lqe``, ``dlqr``, ``dlqe`` with scipy's
solvers, no slycot) and ``scipy.signal.cont2discrete(..., method="zoh")``, so the
designs are unchanged to the last bit (``test_lq_design.py`` compares them), without
importing python-control and scipy.signal, which cost about 2 s at every process start
(a node, ``dp-batch``, a campaign worker).

Conventions: ``u = -K x``; estimator gains ``L`` for ``x_dot = A x + L (y - C x)``
(continuous) and the predictor ``x[k+1] = A x[k] + B u[k] + L (y[k] - C x[k])``
(discrete, python-control's ``dlqe``).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["dlqe", "dlqr", "lqe", "lqr", "zoh"]

#: ``(gain, Riccati solution, closed-loop eigenvalues)``
Gains = tuple[np.ndarray, np.ndarray, np.ndarray]


def _matrix(name: str, a: object, rows: int | None = None, cols: int | None = None) -> np.ndarray:
    """``a`` as a 2-D float array, its shape checked."""
    m = np.array(a, ndmin=2, dtype=float)
    if m.ndim != 2 or (rows is not None and m.shape[0] != rows) or (cols is not None and m.shape[1] != cols):
        want = f"({'n' if rows is None else rows}, {'m' if cols is None else cols})"
        raise ValueError(f"{name} must have shape {want}, got {m.shape}")
    if not np.all(np.isfinite(m)):
        raise ValueError(f"{name} must be finite")
    return m


def _symmetric(name: str, a: object, n: int) -> np.ndarray:
    m = _matrix(name, a, n, n)
    if not np.allclose(m, m.T, rtol=1e-10, atol=0.0):
        raise ValueError(f"{name} must be symmetric")
    return m


def _square(name: str, a: object) -> np.ndarray:
    m = _matrix(name, a)
    return _matrix(name, m, m.shape[0], m.shape[0])


def _regulator_problem(A: object, B: object, Q: object, R: object) -> tuple[np.ndarray, ...]:
    """``A`` (n, n), ``B`` (n, m), ``Q`` (n, n) and ``R`` (m, m) checked, as float arrays."""
    A = _square("A", A)
    n = A.shape[0]
    B = _matrix("B", B, n)
    return A, B, _symmetric("Q", Q, n), _symmetric("R", R, B.shape[1])


def lqr(A: object, B: object, Q: object, R: object) -> Gains:
    """Continuous LQR: ``K, X, E`` for ``u = -K x`` minimising ``int x'Qx + u'Ru``.

    ``X`` solves ``A'X + XA - XBR^-1B'X + Q = 0``, ``K = R^-1 B'X``, ``E = eig(A - BK)``.
    """
    A, B, Q, R = _regulator_problem(A, B, Q, R)
    X = scipy.linalg.solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ X)
    E, _ = np.linalg.eig(A - B @ K)
    return K, X, E


def lqe(A: object, G: object, C: object, QN: object, RN: object) -> Gains:
    """Continuous Kalman gain ``L, P, E`` for process noise ``G w`` (``E{ww'} = QN``) and
    measurement noise ``v`` (``E{vv'} = RN``): the LQR of the dual system."""
    A = _matrix("A", A)
    n = A.shape[0]
    G = _matrix("G", G, n)
    C = _matrix("C", C, None, n)
    QN = _symmetric("QN", QN, G.shape[1])
    K, P, E = lqr(A.T, C.T, G @ QN @ G.T, RN)
    return K.T, P, E


def dlqr(A: object, B: object, Q: object, R: object) -> Gains:
    """Discrete LQR: ``K, X, E`` for ``u[k] = -K x[k]`` minimising ``sum x'Qx + u'Ru``.

    ``X`` solves the discrete algebraic Riccati equation, ``K = (B'XB + R)^-1 B'XA``,
    ``E = eig(A - BK)``.
    """
    A, B, Q, R = _regulator_problem(A, B, Q, R)
    S = np.zeros(B.shape)  # no cross weight; passed as python-control does, same arithmetic
    X = scipy.linalg.solve_discrete_are(A, B, Q, R, e=None, s=S)
    K = scipy.linalg.solve(B.T @ X @ B + R, B.T @ X @ A + S.T)
    E = scipy.linalg.eigvals(A - B @ K)
    return K, X, E


def dlqe(A: object, G: object, C: object, QN: object, RN: object) -> Gains:
    """Discrete steady-state predictor gain ``L, P, E`` (python-control's ``dlqe``):
    ``L = A P C' (C P C' + RN)^-1`` with ``P`` the steady one-step prediction covariance."""
    A = _square("A", A)
    n = A.shape[0]
    G = _matrix("G", G, n)
    C = _matrix("C", C, None, n)
    QN = _symmetric("QN", QN, G.shape[1])
    RN = _symmetric("RN", RN, C.shape[0])
    At, Ct, W = A.T, C.T, G @ QN @ G.T
    P = scipy.linalg.solve_discrete_are(At, Ct, W, RN, e=None, s=None)
    LT = scipy.linalg.solve(Ct.T @ P @ Ct + RN, Ct.T @ P @ At)
    E = scipy.linalg.eigvals(At - Ct @ LT)
    return LT.T, P, E


def zoh(A: object, B: object, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation ``(Ad, Bd)`` of ``x_dot = A x + B u`` over ``dt`` (s):
    ``expm(dt [[A, B], [0, 0]])`` split into its top blocks."""
    A = _square("A", A)
    n = A.shape[0]
    B = _matrix("B", B, n)
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be finite and > 0, got {dt}")
    m = B.shape[1]
    em = np.vstack((np.hstack((A, B)), np.hstack((np.zeros((m, n)), np.zeros((m, m))))))
    ms = scipy.linalg.expm(dt * em)[:n, :]
    return ms[:, :n], ms[:, n:]
