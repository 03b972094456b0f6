"""Azimuth thruster model (thesis eq. 26-27) and its rate and slew limits."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from dp_core.config import ConfigError
from dp_core.thrusters import (
    THRUSTER_NAMES,
    AzimuthThrusters,
    ThrusterParams,
    configuration_matrix,
    load_thrusters,
)

REPO = Path(__file__).resolve().parents[2]
DEFAULT = REPO / "config" / "thrusters" / "azimuths.yaml"


@pytest.fixture(scope="module")
def params() -> ThrusterParams:
    return load_thrusters(DEFAULT)


def make(**overrides) -> ThrusterParams:
    base = dict(
        l_x=[-35.0, 30.0],
        l_y=[0.0, 0.0],
        max_thrust=[4.0e5, 5.0e5],
        max_thrust_rate=0.1,
        max_slew_rate=math.radians(12.0),
    )
    base.update(overrides)
    return ThrusterParams(**base)


# -- parameters ------------------------------------------------------------------
def test_default_file_geometry(params):
    assert params.names == THRUSTER_NAMES == ("azimuth_aft", "azimuth_fwd")
    assert params.l_x[0] < 0.0 < params.l_x[1]
    assert abs(abs(params.l_x[0]) - abs(params.l_x[1])) > 1.0
    np.testing.assert_array_equal(params.l_y, [0.0, 0.0])
    assert params.max_thrust[0] == params.max_thrust[1] > 0.0  # thesis: same size
    # unit conversion of the slew rate (written in deg/s)
    raw = yaml.safe_load(DEFAULT.read_text())["thrusters"]["max_slew_rate"]
    assert raw["unit"] == "deg/s"
    assert params.max_slew_rate == pytest.approx(math.radians(raw["value"]))


def test_params_are_read_only(params):
    with pytest.raises(ValueError):
        params.l_x[0] = 1.0


@pytest.mark.parametrize(
    "override",
    [
        {"l_x": [-30.0, 30.0]},
        {"l_x": [35.0, 30.0]},
        {"l_x": [-35.0]},
        {"max_thrust": [0.0, 1.0e5]},
        {"max_thrust_rate": 0.0},
        {"max_slew_rate": math.nan},
        {"l_y": [0.0, math.inf]},
    ],
)
def test_params_reject_bad_values(override):
    with pytest.raises(ValueError):
        make(**override)


def _write(tmp_path: Path, mutate) -> Path:
    data = yaml.safe_load(DEFAULT.read_text())
    mutate(data["thrusters"])
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    ("mutate", "key"),
    [
        (lambda t: t["azimuth_fwd"]["l_x"].update(value=35.0), "thrusters.azimuth_fwd.l_x"),
        (lambda t: t["azimuth_aft"]["l_x"].update(value=5.0), "thrusters.azimuth_aft.l_x"),
        (lambda t: t["azimuth_aft"]["l_x"].update(unit="deg"), "thrusters.azimuth_aft.l_x"),
        (lambda t: t["azimuth_fwd"]["max_thrust"].update(value=-1.0), "thrusters.azimuth_fwd.max_thrust"),
        (lambda t: t["max_thrust_rate"].update(value=0.0), "thrusters.max_thrust_rate"),
        (lambda t: t["max_slew_rate"].update(unit="m/s"), "thrusters.max_slew_rate"),
        (lambda t: t.pop("max_slew_rate"), "thrusters.max_slew_rate"),
        (lambda t: t["azimuth_aft"].update(l_z=1.0), "thrusters.azimuth_aft.l_z"),
        (lambda t: t["allocation_bias"].update(value=0.6), "thrusters.allocation_bias"),
        (lambda t: t["allocation_bias"].update(value=float("nan")), "thrusters.allocation_bias"),
        (lambda t: t["allocation_bias"].update(unit="m"), "thrusters.allocation_bias"),
    ],
)
def test_bad_yaml_names_file_and_key(tmp_path, mutate, key):
    path = _write(tmp_path, mutate)
    with pytest.raises(ConfigError) as err:
        load_thrusters(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: {key}:"), msg
    assert "\n" not in msg


# -- force (eq. 26-27) -------------------------------------------------------------
def test_configuration_matrix_is_eq27():
    p = make(l_y=[1.5, -2.0])
    T = configuration_matrix(p)
    expected = np.array([[1, 0, 1, 0], [0, 1, 0, 1], [-1.5, -35.0, 2.0, 30.0]], dtype=float)
    np.testing.assert_array_equal(T, expected)
    np.testing.assert_array_equal(AzimuthThrusters(p).configuration_matrix(), T)


def test_aft_unit_to_starboard_gives_sway_and_negative_yaw(params):
    th = AzimuthThrusters(params)
    K1 = params.max_thrust[0]
    tau = th.force([1.0, 0.0], [math.pi / 2, 0.0])
    np.testing.assert_allclose(tau, [0.0, K1, params.l_x[0] * K1], atol=1e-6)
    assert tau[1] > 0.0 and tau[2] < 0.0


def test_forward_unit_to_port_gives_negative_sway_and_negative_yaw(params):
    th = AzimuthThrusters(params)
    K2 = params.max_thrust[1]
    tau = th.force([0.0, 0.5], [0.0, -math.pi / 2])
    np.testing.assert_allclose(tau, [0.0, -0.5 * K2, -0.5 * K2 * params.l_x[1]], atol=1e-6)
    assert tau[2] < 0.0


def test_surge_does_not_couple_into_yaw(params):
    th = AzimuthThrusters(params)
    tau = th.force([0.7, 0.3], [math.pi, math.pi])  # both astern
    K1, K2 = params.max_thrust
    np.testing.assert_allclose(tau, [-(0.7 * K1 + 0.3 * K2), 0.0, 0.0], atol=1e-6)


def test_off_centreline_surge_force_makes_a_moment():
    # forward thrust on the starboard side (l_y > 0) turns the bow to port: N < 0
    p = make(l_y=[2.0, 0.0])
    tau = AzimuthThrusters(p).force([1.0, 0.0], [0.0, 0.0])
    np.testing.assert_allclose(tau, [4.0e5, 0.0, -2.0 * 4.0e5], atol=1e-6)


def test_force_matches_matrix_form_for_random_commands():
    p = make(l_y=[0.8, -1.1])
    th = AzimuthThrusters(p)
    T = configuration_matrix(p)
    K = np.diag(np.repeat(p.max_thrust, 2))
    rng = np.random.default_rng(5)
    for _ in range(200):
        f = rng.uniform(0.0, 1.0, 2)
        a = rng.uniform(-4.0, 4.0, 2)
        u = np.array([f[0] * np.cos(a[0]), f[0] * np.sin(a[0]), f[1] * np.cos(a[1]), f[1] * np.sin(a[1])])
        np.testing.assert_allclose(th.force(f, a), T @ K @ u, rtol=1e-12, atol=1e-6)


@pytest.mark.parametrize(
    ("fraction", "angle"),
    [
        ([math.nan, 0.0], [0.0, 0.0]),
        ([0.5, 0.5], [0.0, math.inf]),
        ([0.5, 0.5, 0.5], [0.0, 0.0]),
        (np.zeros((2, 1)), [0.0, 0.0]),
        ([1.2, 0.0], [0.0, 0.0]),
        ([-0.1, 0.0], [0.0, 0.0]),
        ("ab", [0.0, 0.0]),
    ],
)
def test_force_rejects_bad_input(params, fraction, angle):
    with pytest.raises(ValueError):
        AzimuthThrusters(params).force(fraction, angle)


# -- limits ----------------------------------------------------------------------
def _steps_until(th, cmd_f, cmd_a, dt, done, limit=10_000):
    for n in range(1, limit):
        th.step(cmd_f, cmd_a, dt)
        if done(th):
            return n
    raise AssertionError("never reached the command")


def test_time_to_full_thrust_is_one_over_rate(params):
    th = AzimuthThrusters(params)
    dt = 0.05
    n = _steps_until(th, [1.0, 1.0], [0.0, 0.0], dt, lambda t: np.all(t.fraction == 1.0))
    assert abs(n * dt - 1.0 / params.max_thrust_rate) <= dt + 1e-9
    # and back down at the same rate
    n = _steps_until(th, [0.0, 0.0], [0.0, 0.0], dt, lambda t: np.all(t.fraction == 0.0))
    assert abs(n * dt - 1.0 / params.max_thrust_rate) <= dt + 1e-9


def test_thrust_rate_per_step(params):
    th = AzimuthThrusters(params)
    dt = 0.05
    tau = th.step([1.0, 0.2], [0.0, 0.0], dt)
    step = params.max_thrust_rate * dt
    np.testing.assert_allclose(th.fraction, [step, step])
    np.testing.assert_allclose(tau, [step * params.max_thrust.sum(), 0.0, 0.0])


def test_commands_are_clipped_to_unit_interval(params):
    th = AzimuthThrusters(params)
    th.reset([0.5, 0.5], [0.0, 0.0])
    for _ in range(400):
        th.step([1.7, -0.4], [0.0, 0.0], 0.05)
    np.testing.assert_array_equal(th.fraction, [1.0, 0.0])


def test_slew_takes_the_short_way_across_pi(params):
    th = AzimuthThrusters(params)
    start, target = math.radians(170.0), math.radians(-170.0)
    th.reset([0.0, 0.0], [start, -start])
    dt = 0.05
    seen = []

    def done(t):
        seen.append(t.angle.copy())
        return np.allclose(t.angle, [target, -target], atol=0.0, rtol=0.0)

    n = _steps_until(th, [0.0, 0.0], [target, -target], dt, done)
    expected_time = math.radians(20.0) / params.max_slew_rate
    assert abs(n * dt - expected_time) <= dt + 1e-9
    seen = np.array(seen)
    assert np.all(np.abs(seen) >= math.radians(170.0) - 1e-12)  # never through 0
    assert np.all((seen > -math.pi) & (seen <= math.pi))


def test_slew_rate_per_step_and_wrapped_command(params):
    th = AzimuthThrusters(params)
    th.step([0.0, 0.0], [2 * math.pi + 1.0, -1.0], 0.1)
    np.testing.assert_allclose(th.angle, [params.max_slew_rate * 0.1, -params.max_slew_rate * 0.1])
    th.reset([0.0, 0.0], [0.0, 0.0])
    th.step([0.0, 0.0], [4 * math.pi + 0.01, 0.0], 1.0)  # within one step: lands exactly
    assert th.angle[0] == pytest.approx(0.01, abs=1e-12)


def test_force_follows_actual_angle_while_slewing(params):
    th = AzimuthThrusters(params)
    th.reset([1.0, 0.0], [0.0, 0.0])
    tau = th.step([1.0, 0.0], [math.pi / 2, 0.0], 1.0)
    a = params.max_slew_rate
    K1 = params.max_thrust[0]
    np.testing.assert_allclose(tau, [K1 * math.cos(a), K1 * math.sin(a), params.l_x[0] * K1 * math.sin(a)])


@pytest.mark.parametrize(
    ("cmd_f", "cmd_a", "dt"),
    [
        ([math.nan, 0.0], [0.0, 0.0], 0.05),
        ([0.0, 0.0], [0.0, -math.inf], 0.05),
        ([0.0], [0.0, 0.0], 0.05),
        ([0.0, 0.0], [0.0, 0.0], 0.0),
        ([0.0, 0.0], [0.0, 0.0], math.nan),
    ],
)
def test_step_rejects_bad_input_and_keeps_state(params, cmd_f, cmd_a, dt):
    th = AzimuthThrusters(params)
    th.reset([0.3, 0.4], [0.1, 0.2])
    with pytest.raises(ValueError):
        th.step(cmd_f, cmd_a, dt)
    np.testing.assert_array_equal(th.fraction, [0.3, 0.4])
    np.testing.assert_array_equal(th.angle, [0.1, 0.2])
