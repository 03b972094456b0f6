"""The compiled kernels (dp_core._jit) compute what their plain-Python source computes.

Each kernel is numba-compiled from the Python function written in the module that owns
the physics; ``py_func`` is that source run by the interpreter.  Agreement to round-off
says the compiled path is the readable one (and the ``DP_NO_JIT=1`` fallback works).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dp_core import _jit, vessel, wave_motion
from dp_core.environment import wave_loads, waves, wind

pytestmark = pytest.mark.skipif(not _jit.HAVE_NUMBA, reason="numba not installed (nothing compiled)")

rng = np.random.default_rng(12)


def test_wave_loads_kernel() -> None:
    n, n_grid = 40, 12
    kmat = rng.normal(size=(n, 3))
    eps = rng.uniform(0, 2 * math.pi, n)
    amp = rng.uniform(0.1, 1.0, n)
    rows1 = rng.normal(size=(n_grid + 1, 3, n)) + 1j * rng.normal(size=(n_grid + 1, 3, n))
    rows2 = rng.normal(size=(n_grid + 1, 3, n)) + 1j * rng.normal(size=(n_grid + 1, 3, n))
    band = np.sort(rng.integers(0, 5, n)).astype(np.int64)
    tail = rng.normal(size=(n_grid + 1, 3))
    er, ei = waves.phasors(12.5, 3.0, -2.0, kmat, eps)
    np.testing.assert_allclose(er, np.cos(kmat @ [12.5, 3.0, -2.0] + eps), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(ei, np.sin(kmat @ [12.5, 3.0, -2.0] + eps), rtol=1e-12, atol=1e-15)
    for psi in (-3.0, 0.0, 1.3, 6.2):
        args = (
            er,
            ei,
            psi,
            amp,
            rows1,
            rows2,
            band,
            5,
            n_grid / (2 * math.pi),
            n_grid,
            tail,
        )
        for a, b in zip(waves._wave_loads(*args), waves._wave_loads.py_func(*args)):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())


def test_first_order_pair_kernel() -> None:
    from dp_core import rao_motion

    n, n_grid = 40, 12
    kmat, eps = rng.normal(size=(n, 3)), rng.uniform(0, 2 * math.pi, n)
    rows = rng.normal(size=(n_grid + 1, 3, n)) + 1j * rng.normal(size=(n_grid + 1, 3, n))
    er, ei = waves.phasors(12.5, 3.0, -2.0, kmat, eps)
    omega = np.ascontiguousarray(kmat[:, 0])
    for psi in (-3.0, 0.0, 1.3, 6.2):
        args = (er, ei, omega, psi, rows, n_grid / (2 * math.pi), n_grid)
        got = rao_motion._first_order_pair(*args)
        np.testing.assert_allclose(got, rao_motion._first_order_pair.py_func(*args), rtol=1e-12, atol=1e-12)


def test_waterplane_kernel() -> None:
    x = np.linspace(-40, 40, 9)
    b = 9.0 * (1 - np.abs(x / 40) ** 3)
    w = np.full(9, 10.0)
    k = np.array([0.0, 1e-4, 0.05, 0.3])
    beta = np.array([0.0, 1.0, 2.5, 4.0])
    args = (k, beta, x, b, w, 1.1, 7.0, 6.0, 1025.0 * 9.81)
    np.testing.assert_allclose(
        wave_loads._waterplane_rao(*args), wave_loads._waterplane_rao.py_func(*args), rtol=1e-12
    )


def test_harmonic_sum_kernel() -> None:
    om, ph, amp = rng.uniform(0, 1, 30), rng.uniform(0, 6, 30), rng.normal(size=(3, 30))
    got = wind._harmonic_sum(7.0, om, ph, amp)
    np.testing.assert_allclose(got, wind._harmonic_sum.py_func(7.0, om, ph, amp), rtol=1e-13)


def test_rk4_and_zoh_kernels() -> None:
    # C-inertia rows 1-2, M^-1, D, kx, ky, 2 kn, absolute damping flag (vessel._make_fast_step)
    k = rng.normal(size=28)
    s = (1.0, 2.0, 0.3, 0.5, -0.2, 0.01, 1e5, -2e4, 3e6, 0.05, 0.4, -0.3)
    for flag in (0.0, 1.0):
        k[27] = flag
        np.testing.assert_allclose(vessel._rk4_step(*s, k), vessel._rk4_step.py_func(*s, k), rtol=1e-13)
    ad, bd, u = rng.normal(size=(6, 6)), rng.normal(size=(6, 3)), rng.normal(size=3)
    x1 = rng.normal(size=6)
    x2 = x1.copy()
    assert wave_motion._zoh_step(ad, bd, x1, u) and wave_motion._zoh_step.py_func(ad, bd, x2, u)
    np.testing.assert_allclose(x1, x2, rtol=1e-13)
    before = x1.copy()
    assert not wave_motion._zoh_step(ad, bd, x1, np.array([0.0, math.nan, 0.0]))
    np.testing.assert_array_equal(x1, before)


def test_kalman_update_kernels_against_the_textbook_update() -> None:
    """gain2/gain1 + fuse + symmetrise = K = P H' S^-1, P - K H P, x + K nu (and the
    scaled correction alpha dx with P - alpha (2 - alpha) K S K')."""
    from dp_core import kalman_update as ku

    n = 9
    a = rng.normal(size=(n, n))
    P0 = a @ a.T + n * np.eye(n)
    H = np.zeros((2, n))
    H[0, 0] = H[1, 1] = 1.0
    R = np.array([[4.0, 0.5], [0.5, 9.0]])
    inn = np.array([1.5, -2.0])
    for alpha in (1.0, 0.4):
        P, s = P0.copy(), np.zeros(n - 3)
        PHt, K, dx = np.zeros((n, 2)), np.zeros((n, 2)), np.zeros(n)
        d2 = ku.gain2(P, H, R[0, 0], R[0, 1], R[1, 1], inn[0], inn[1], PHt, K, dx)
        S = H @ P0 @ H.T + R
        K_ref = P0 @ H.T @ np.linalg.inv(S)
        np.testing.assert_allclose(K, K_ref, rtol=1e-12)
        np.testing.assert_allclose(dx, K_ref @ inn, rtol=1e-12)
        assert d2 == pytest.approx(inn @ np.linalg.solve(S, inn), rel=1e-12)
        pos = ku.fuse(P, K, PHt, s, dx, alpha)
        ku.symmetrise(P)
        np.testing.assert_allclose(pos, alpha * (K_ref @ inn)[:3], rtol=1e-12)
        np.testing.assert_allclose(s, alpha * (K_ref @ inn)[3:], rtol=1e-12)
        P_ref = P0 - alpha * (2.0 - alpha) * K_ref @ S @ K_ref.T
        np.testing.assert_allclose(P, P_ref, rtol=1e-10, atol=1e-10)
    h = rng.normal(size=(1, n))
    h[0, :3] = 0.0
    P, PHt, K1, dx = P0.copy(), np.zeros((n, 1)), np.zeros(n), np.zeros(n)
    d2 = ku.gain1(P, h, 2.0, 0.7, PHt, K1, dx)
    S1 = float((h @ P0 @ h.T)[0, 0]) + 2.0
    np.testing.assert_allclose(K1, (P0 @ h.T).ravel() / S1, rtol=1e-12)
    assert d2 == pytest.approx(0.49 / S1, rel=1e-12)
    x = rng.normal(size=n)
    assert ku.predicted(h, x[3:]) == pytest.approx(float((h @ x)[0]), rel=1e-12)
    F, Qd, Fs = rng.normal(size=(n, n)), np.eye(n), rng.normal(size=(n, n - 3))
    P, work, new = P0.copy(), np.zeros((n, n)), np.zeros(n)
    ku.propagate(F, 0.8, 0.6, P, Qd, work, Fs, x[3:], new)
    np.testing.assert_allclose(F[0:2, 0:2], [[0.8, 0.6], [-0.6, 0.8]])
    np.testing.assert_allclose(P, F @ P0 @ F.T + Qd, rtol=1e-12)
    np.testing.assert_allclose(new, Fs @ x[3:], rtol=1e-12)


def test_plant_allocation_and_wind_kernels_run_as_their_source() -> None:
    from dp_core import allocation, plant, thrusters
    from dp_core.paths import config_path

    tp = thrusters.load_thrusters(config_path("thrusters/supply_rated.yaml"))  # with interaction
    alloc = allocation.Allocator(tp)
    for tau in ((1e5, 2e5, 3e6), (5e6, 5e6, 0.0), (0.0, 0.0, 1e9), (-2e5, 1e5, -4e6)):
        args = (alloc._k, *tau, True, 0.2, -0.1)
        assert allocation._allocate(*args) == pytest.approx(allocation._allocate.py_func(*args), rel=1e-12)
    ra = (alloc._k, 0.4, 0.6, 1.0, -2.5, 0.3, 0.5, 0.2, 2.9, 0.1)
    assert allocation._rate_aware(*ra) == pytest.approx(allocation._rate_aware.py_func(*ra), rel=1e-12)
    th = thrusters.AzimuthThrusters(tp)
    x1, x2 = np.array([0.3, 0.5, 0.1, 3.0]), np.array([0.3, 0.5, 0.1, 3.0])
    cmd = (0.9, 0.1, -2.0, 0.2, 0.1)
    got = thrusters._step(x1, th._kv, *cmd)
    assert got == pytest.approx(thrusters._step.py_func(x2, th._kv, *cmd), rel=1e-12)
    np.testing.assert_allclose(x1, x2, rtol=1e-13)
    k = rng.normal(size=28)
    k[27] = 0.0
    ad, bd = 0.1 * rng.normal(size=(6, 6)), rng.normal(size=(6, 3))
    outs, xis = [], []
    for fn in (plant._plant_step, plant._plant_step.py_func):
        xt, xi, out = np.array([0.3, 0.5, 0.1, 3.0]), np.full(6, 0.01), np.zeros(15)
        args = (xt, th._kv, *cmd[:4], 0.05, 1e4, 2e4, 3e5, k, np.array([1.0, 2.0, 0.3]),
                np.array([0.1, 0.0, 0.01]), 0.2, -0.1, True, ad, bd, xi, 1e3, 2e3, 3e4, out)  # fmt: skip
        assert fn(*args) is True
        outs.append(tuple(out))
        xis.append(xi)
    np.testing.assert_allclose(outs[0], outs[1], rtol=1e-12)
    np.testing.assert_allclose(xis[0], xis[1], rtol=1e-12)
    wk = np.array([0.9, 0.55, 0.8, 0.55, 300.0, 900.0, 0.1, 1.225, 82.8])
    for beta in (0.0, 1.0, 2.5, -2.0):
        wl = (15.0, beta, 0.3, 0.5, -0.2, wk)
        assert wind._wind_load(*wl) == pytest.approx(wind._wind_load.py_func(*wl), rel=1e-12)
