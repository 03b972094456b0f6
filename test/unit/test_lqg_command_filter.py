"""Command low-pass of the LQG controller (LQGParams.command_filter_time)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from controller_files import controller_text

from dp_core.config import ConfigError
from dp_core.lqg import LQGController, LQGParams, load_lqg

REPO = Path(__file__).resolve().parents[2]
LQG_YAML = REPO / "config" / "controller" / "lqg.yaml"
# MSS supply vessel M = M_RB + M_A and linear D (as in test_lqg.py)
M = np.array([[7.2085e6, 0.0, 0.0], [0.0, 9.1791e6, -4.0591e7], [0.0, -4.0591e7, 4.0672e9]])
D = np.diag([1.2984e5, 8.2665e4, 1.8314e8])


def _gps(n: float, e: float) -> SimpleNamespace:
    return SimpleNamespace(north=n, east=e)


def _gyro(psi: float) -> SimpleNamespace:
    return SimpleNamespace(psi=psi)


def load_feedback() -> LQGParams:
    """The shipped settings without the wind feed-forward (tested in test_feedforward.py)."""
    return dataclasses.replace(load_lqg(LQG_YAML), wind_feedforward=None)


@pytest.fixture(scope="module")
def shipped() -> LQGParams:
    return load_feedback()


def _pair(params: LQGParams, T: tuple[float, float, float]) -> tuple[LQGController, LQGController]:
    raw = LQGController(M, D, dataclasses.replace(params, command_filter_time=(0.0, 0.0, 0.0)))
    filt = LQGController(M, D, dataclasses.replace(params, command_filter_time=T))
    return raw, filt


def test_shipped_yaml_reads_per_dof_time_constants(shipped):
    assert shipped.command_filter_time.shape == (3,)
    assert np.all(shipped.command_filter_time > 0.0)


def test_filter_is_exact_first_order_recursion_on_the_regulator_output(shipped):
    """y_k = y_{k-1} + a (u_k - y_{k-1}), a = 1 - exp(-dt/T), u the unfiltered law."""
    T = (2.0, 1.0, 4.0)
    raw, filt = _pair(shipped, T)
    a = 1.0 - np.exp(-shipped.dt / np.array(T))
    rng = np.random.default_rng(3)
    y = np.zeros(3)
    for k in range(200):
        fix = _gps(10.0 + rng.normal(0, 3), -5.0 + rng.normal(0, 3)) if k % 10 == 0 else None
        head = _gyro(math.radians(5.0 + rng.normal(0, 2)))
        u = raw.step(fix, head, np.zeros(3))
        out = filt.step(fix, head, np.zeros(3))
        y = y + a * (u - y)
        np.testing.assert_allclose(out, y, rtol=1e-9, atol=1e-6)
        # both estimators see the same delivered force, so their states stay equal
        raw.report_applied(out, False)
        filt.report_applied(out, False)


def test_filter_removes_high_frequency_noise_but_keeps_the_mean(shipped):
    """Gyro noise: the > 0.2 Hz part of the yaw moment shrinks; the mean is kept."""
    raw, filt = _pair(shipped, (2.0, 2.0, 2.0))
    rng = np.random.default_rng(8)
    n_r, n_f = [], []
    for k in range(3000):
        fix = _gps(2.0, 1.0) if k % 10 == 0 else None
        head = _gyro(math.radians(3.0 + rng.normal(0, 2)))
        n_r.append(raw.step(fix, head, np.zeros(3))[2])
        tf = filt.step(fix, head, np.zeros(3))
        n_f.append(tf[2])
        raw.report_applied(tf, False)
        filt.report_applied(tf, False)

    def hf(x: list[float]) -> float:
        y = np.asarray(x[1000:])
        k = np.arange(y.size)
        y = y - np.polyval(np.polyfit(k, y, 1), k)  # the integral's slow trend is not noise
        X = np.fft.rfft(y)
        f = np.fft.rfftfreq(len(x) - 1000, shipped.dt)
        X[f <= 0.2] = 0.0
        return float(np.std(np.fft.irfft(X, n=len(x) - 1000)))

    # |1 / (2 j w + 1)| <= 0.37 for w >= 2 pi 0.2 rad/s
    gain = 1.0 / math.hypot(1.0, 2.0 * 2.0 * math.pi * 0.2)
    assert hf(n_f) < 1.05 * gain * hf(n_r)
    np.testing.assert_allclose(np.mean(n_f[1000:]), np.mean(n_r[1000:]), rtol=0.02)


def test_zero_time_constant_is_the_plain_regulator(shipped):
    raw, off = _pair(shipped, (0.0, 0.0, 0.0))
    for k in range(20):
        fix = _gps(8.0, 3.0) if k % 10 == 0 else None
        np.testing.assert_array_equal(
            raw.step(fix, _gyro(0.1), np.zeros(3)), off.step(fix, _gyro(0.1), np.zeros(3))
        )


@pytest.mark.parametrize("bad", [(-1.0, 0.0, 0.0), (0.0, math.nan, 0.0), (1.0, 1.0)])
def test_bad_time_constants_rejected(shipped, bad):
    with pytest.raises(ValueError, match="command_filter_time"):
        dataclasses.replace(shipped, command_filter_time=bad)


def test_bad_yaml_time_constant_is_a_config_error(tmp_path):
    text = controller_text("lqg.yaml")
    old = "    sway:\n      value: 3.0\n      unit: s"
    assert old in text
    path = tmp_path / "lqg.yaml"
    path.write_text(text.replace(old, "    sway:\n      value: -1.0\n      unit: s"))
    with pytest.raises(ConfigError, match="sway"):
        load_lqg(path)
    path.write_text(text.replace("command_filter:\n  time_constant:", "command_filter:\n  tau:"))
    with pytest.raises(ConfigError, match="tau"):
        load_lqg(path)
