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
from dp_core.environment import waves, wind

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
    for psi in (-3.0, 0.0, 1.3, 6.2):
        args = (12.5, 3.0, -2.0, psi, kmat, eps, amp, rows1, rows2, band, 5, n_grid / (2 * math.pi), n_grid)
        for a, b in zip(waves._wave_loads(*args), waves._wave_loads.py_func(*args)):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())


def test_waterplane_kernel() -> None:
    x = np.linspace(-40, 40, 9)
    b = 9.0 * (1 - np.abs(x / 40) ** 3)
    w = np.full(9, 10.0)
    k = np.array([0.0, 1e-4, 0.05, 0.3])
    beta = np.array([0.0, 1.0, 2.5, 4.0])
    args = (k, beta, x, b, w, 1.1, 7.0, 6.0, 1025.0 * 9.81)
    np.testing.assert_allclose(waves._waterplane_rao(*args), waves._waterplane_rao.py_func(*args), rtol=1e-12)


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
