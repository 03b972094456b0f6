"""Ocean current, thesis sec. 2.2.1 (dp_core.environment.current)."""

import math

import numpy as np
import pytest

from dp_core.config import ConfigError, Section
from dp_core.environment.current import Current, CurrentParams


def test_constant_current_is_exact():
    V, d = 1.0289, math.radians(45.0)  # 2 kn towards north-east
    c = Current(CurrentParams(speed=V, direction_to=d), seed=5)
    for t in (0.0, 1.0, 3600.0, 1e7):
        v = c.velocity_ned(t)
        assert v.shape == (2,)
        assert v[0] == V * math.cos(d) and v[1] == V * math.sin(d)
        assert c.speed_direction(t) == (V, d)


def test_direction_to_is_oceanographic():
    """direction_to = pi/2: the water flows towards the east."""
    v = Current(CurrentParams(speed=0.5, direction_to=math.pi / 2)).velocity_ned(0.0)
    assert v[1] == pytest.approx(0.5) and abs(v[0]) < 1e-12


def test_returned_vector_is_a_copy():
    c = Current(CurrentParams(speed=1.0))
    c.velocity_ned(0.0)[0] = 99.0
    assert c.velocity_ned(0.0)[0] == 1.0


def test_slow_variation_is_seeded_and_time_deterministic():
    p = CurrentParams(speed=1.0, direction_to=0.3, speed_std=0.1, direction_std=0.05, time_constant=600.0)
    a, b, c = Current(p, seed=11), Current(p, seed=11), Current(p, seed=12)
    times = np.linspace(0.0, 3 * 3600.0, 7)
    va = np.array([a.velocity_ned(t) for t in times])
    vb = np.array([b.velocity_ned(t) for t in times[::-1]])[::-1]
    np.testing.assert_array_equal(va, vb)
    assert not np.allclose(va, [c.velocity_ned(t) for t in times])
    # the variation is slow: almost no change over one 0.05 s step, some over an hour
    assert np.linalg.norm(a.velocity_ned(100.05) - a.velocity_ned(100.0)) < 1e-3
    assert np.linalg.norm(a.velocity_ned(3700.0) - a.velocity_ned(100.0)) > 1e-3


def test_slow_variation_statistics():
    p = CurrentParams(speed=1.0, speed_std=0.1, time_constant=200.0)
    c = Current(p, seed=3)
    s = np.array([c.speed_direction(t)[0] for t in np.arange(0.0, 48 * 3600.0, 20.0)])
    assert s.mean() == pytest.approx(1.0, abs=0.05)
    assert s.std() == pytest.approx(0.1, rel=0.35)
    assert np.all(s >= 0.0)


@pytest.mark.parametrize(
    "kw",
    [
        {"speed": -0.1},
        {"speed": 1.0, "speed_std": -0.1},
        {"speed": 1.0, "time_constant": 0.0},
        {"speed": float("nan")},
    ],
)
def test_params_reject_bad_values(kw):
    with pytest.raises(ValueError):
        CurrentParams(**kw)


def test_from_section():
    sec = Section(
        {
            "speed": {"value": 2, "unit": "kn", "source": "thesis"},
            "direction_to": {"value": 90, "unit": "deg"},
        },
        "s.yaml",
        "environment.current",
    )
    p = CurrentParams.from_section(sec)
    assert p.speed == pytest.approx(2 * 1852 / 3600)
    assert p.direction_to == pytest.approx(math.pi / 2)
    for data, key in [
        ({"speed": {"value": 2, "unit": "deg"}}, "speed"),
        ({"speed": {"value": -1, "unit": "m/s"}}, "speed"),
        ({}, "speed"),
        ({"speed": {"value": 1, "unit": "m/s"}, "direction": 0.0}, "direction"),
    ]:
        with pytest.raises(ConfigError, match=f"^s.yaml: environment.current.{key}: "):
            CurrentParams.from_section(Section(data, "s.yaml", "environment.current"))
