"""dp_core.frames.wrap_scalar (compiled) agrees with wrap_angle to the bit."""

from __future__ import annotations

import math

import numpy as np

from dp_core.frames import wrap_angle, wrap_scalar


def test_wrap_scalar_is_wrap_angle_bit_for_bit():
    rng = np.random.default_rng(11)
    edges = [math.pi, -math.pi, 2 * math.pi, -2 * math.pi, 3 * math.pi, -3 * math.pi, 0.0, -0.0, 1e-300]
    edges += [np.nextafter(math.pi, 4.0), np.nextafter(-math.pi, -4.0), 1e6 * math.pi + 0.5]
    values = np.concatenate([rng.normal(size=20000) * 10.0, rng.normal(size=5000) * 1e5, edges])
    values = np.concatenate([values, np.arange(-40, 41) * math.pi, np.arange(-40, 41) * 2.0 * math.pi])
    for v in values.tolist():
        a, b = wrap_angle(v), wrap_scalar(v)
        assert a == b and math.copysign(1.0, a) == math.copysign(1.0, b), (v, a, b)
        assert -math.pi < b <= math.pi
