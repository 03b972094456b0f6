"""Thrust allocation for the two azimuths: exactness, saturation, angle holding."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from dp_core.allocation import Allocation, Allocator
from dp_core.thrusters import AzimuthThrusters, ThrusterParams, configuration_matrix, load_thrusters

REPO = Path(__file__).resolve().parents[2]
DEFAULT = REPO / "config" / "thrusters" / "azimuths.yaml"


@pytest.fixture(scope="module")
def shipped() -> ThrusterParams:
    return load_thrusters(DEFAULT)


@pytest.fixture(scope="module")
def params(shipped) -> ThrusterParams:
    """The shipped geometry without thruster bias (minimum-norm allocation)."""
    return dataclasses.replace(shipped, allocation_bias=0.0)


@pytest.fixture(scope="module")
def unequal() -> ThrusterParams:
    """Unequal units, to catch code that assumes K_1 == K_2."""
    return ThrusterParams(
        l_x=[-35.0, 28.0], l_y=[0.0, 0.0], max_thrust=[4.0e5, 2.5e5], max_thrust_rate=0.1, max_slew_rate=0.2
    )


def B_of(p: ThrusterParams) -> np.ndarray:
    return configuration_matrix(p) @ np.diag(np.repeat(p.max_thrust, 2))


def scale_of(p: ThrusterParams) -> np.ndarray:
    """Force/moment scale for relative comparisons."""
    k = p.max_thrust.sum()
    return np.array([k, k, k * np.max(np.abs(p.l_x))])


def analytic_feasible(p: ThrusterParams, tau: np.ndarray) -> bool:
    """Feasibility for units on the centreline, from eq. 26 directly.

    (Y, N) fix u_y1, u_y2; the surge force can then be split freely, so the
    largest |X| is K_1 sqrt(1 - u_y1^2) + K_2 sqrt(1 - u_y2^2).
    """
    (k1, k2), (l1, l2) = p.max_thrust, p.l_x
    uy = np.linalg.solve([[k1, k2], [l1 * k1, l2 * k2]], tau[1:])
    if np.any(np.abs(uy) > 1.0):
        return False
    return abs(tau[0]) <= k1 * math.sqrt(1 - uy[0] ** 2) + k2 * math.sqrt(1 - uy[1] ** 2)


def random_attainable(p: ThrusterParams, n: int, seed: int) -> np.ndarray:
    """tau of random cartesian commands inside both thrust circles."""
    rng = np.random.default_rng(seed)
    f = np.sqrt(rng.uniform(0.0, 1.0, (n, 2)))
    a = rng.uniform(-math.pi, math.pi, (n, 2))
    u = np.stack([f[:, 0] * np.cos(a[:, 0]), f[:, 0] * np.sin(a[:, 0]), f[:, 1] * np.cos(a[:, 1]),
                  f[:, 1] * np.sin(a[:, 1])], axis=1)  # fmt: skip
    return u @ B_of(p).T


def min_norm_fractions(p: ThrusterParams, tau: np.ndarray) -> np.ndarray:
    u = np.linalg.pinv(B_of(p)) @ tau
    return np.hypot(u[0::2], u[1::2])


@pytest.mark.parametrize("which", ["params", "unequal"])
def test_exact_and_minimum_norm_for_random_feasible_tau(request, which):
    p = request.getfixturevalue(which)
    alloc = Allocator(p)
    th = AzimuthThrusters(p)
    scale = scale_of(p)
    taus = random_attainable(p, 3000, seed=11)
    checked = 0
    for tau_d in taus:
        f_min = min_norm_fractions(p, tau_d)
        if np.any(f_min > 1.0):
            continue
        res = alloc.allocate(tau_d)
        assert not res.saturated
        assert np.all((res.fraction >= 0.0) & (res.fraction <= 1.0))
        np.testing.assert_allclose(res.fraction, f_min, rtol=1e-9, atol=1e-12)  # minimum norm
        applied = th.force(res.fraction, res.angle)
        assert np.all(np.abs(applied - tau_d) <= 1e-9 * scale), (tau_d, applied)
        assert np.all(np.abs(res.tau - applied) <= 1e-9 * scale)
        checked += 1
    assert checked >= 1000


def test_exact_when_only_a_surge_split_makes_it_feasible(params):
    """Beyond the minimum-norm set: surge moved to the unit that has room, still exact."""
    alloc = Allocator(params)
    th = AzimuthThrusters(params)
    scale = scale_of(params)
    checked = 0
    for tau_d in random_attainable(params, 4000, seed=3):
        if np.all(min_norm_fractions(params, tau_d) <= 1.0):
            continue
        res = alloc.allocate(tau_d)
        assert not res.saturated
        assert np.all(res.fraction <= 1.0)
        assert np.all(np.abs(th.force(res.fraction, res.angle) - tau_d) <= 1e-9 * scale)
        checked += 1
    assert checked >= 50


def test_feasibility_agrees_with_eq26(params, unequal):
    rng = np.random.default_rng(8)
    for p in (params, unequal):
        alloc = Allocator(p)
        k = p.max_thrust.sum()
        taus = rng.uniform(-1.0, 1.0, (2000, 3)) * [k, k, 0.6 * k * 35.0]
        verdicts = [alloc.feasible(t) == analytic_feasible(p, t) for t in taus]
        assert all(verdicts)
        n_feasible = sum(analytic_feasible(p, t) for t in taus)
        assert 200 < n_feasible < 1800  # both kinds were exercised


def test_infeasible_keeps_yaw_moment_and_scales_horizontal_force(params, unequal):
    rng = np.random.default_rng(21)
    for p in (params, unequal):
        alloc = Allocator(p)
        k = p.max_thrust.sum()
        n_checked = 0
        while n_checked < 200:
            tau_d = rng.uniform(-1.5, 1.5, 3) * [k, k, 0.3 * k * 30.0]
            if analytic_feasible(p, tau_d) or not analytic_feasible(p, np.array([0.0, 0.0, tau_d[2]])):
                continue
            res = alloc.allocate(tau_d)
            assert res.saturated
            assert res.tau[2] == pytest.approx(tau_d[2], rel=1e-9)  # N kept
            s = res.tau[:2] @ tau_d[:2] / (tau_d[:2] @ tau_d[:2])
            assert 0.0 <= s < 1.0
            np.testing.assert_allclose(res.tau[:2], s * tau_d[:2], atol=1e-6 * k)  # same direction
            # as little as needed: on the boundary of what eq. 26 allows
            assert analytic_feasible(p, np.array([*(s * (1 - 1e-6) * tau_d[:2]), tau_d[2]]))
            assert not analytic_feasible(p, np.array([*(s * (1 + 1e-6) * tau_d[:2]), tau_d[2]]))
            assert np.all(res.fraction <= 1.0) and np.max(res.fraction) == pytest.approx(1.0)
            th = AzimuthThrusters(p)
            np.testing.assert_allclose(th.force(res.fraction, res.angle), res.tau, atol=1e-9 * k * 35)
            n_checked += 1


def test_yaw_moment_alone_infeasible_gives_pure_maximum_moment(params):
    alloc = Allocator(params)
    (k1, k2), (l1, l2) = params.max_thrust, params.l_x
    assert k1 == k2
    n_max = k1 * (l2 - l1)  # equal units: a full couple, u_y1 = -1, u_y2 = +1
    res = alloc.allocate([3.0e5, -2.0e5, -1.5 * n_max])
    assert res.saturated
    np.testing.assert_allclose(res.tau, [0.0, 0.0, -n_max], atol=1e-6 * n_max)
    np.testing.assert_allclose(res.fraction, [1.0, 1.0])


def test_max_force_matches_eq26(params):
    alloc = Allocator(params)
    (k1, _), (l1, l2) = params.max_thrust, params.l_x
    assert alloc.max_force(0.0) == pytest.approx(params.max_thrust.sum(), rel=1e-9)
    assert alloc.max_force(math.pi) == pytest.approx(params.max_thrust.sum(), rel=1e-9)
    # pure sway with N = 0: u_y1 l1 + u_y2 l2 = 0, the unit with the shorter arm limits
    ratio = min(abs(l1), abs(l2)) / max(abs(l1), abs(l2))
    assert alloc.max_force(math.pi / 2) == pytest.approx(k1 * (1 + ratio), rel=1e-9)
    assert math.isnan(alloc.max_force(0.0, moment=2 * k1 * (l2 - l1)))


def test_no_half_turn_for_a_tiny_demand_reversal(params):
    alloc = Allocator(params)
    k = params.max_thrust[0]
    first = alloc.allocate([0.004 * k, 0.0, 0.0])
    np.testing.assert_allclose(first.angle, [0.0, 0.0], atol=1e-12)
    reverse = [-0.004 * k, 0.0, 0.0]
    # without the current angle the minimum-norm direction swings round by pi
    np.testing.assert_allclose(np.abs(alloc.allocate(reverse).angle), [math.pi, math.pi])
    held = alloc.allocate(reverse, current_angle=first.angle)
    np.testing.assert_array_equal(held.angle, first.angle)
    np.testing.assert_array_equal(held.fraction, [0.0, 0.0])
    assert not held.saturated
    # a tiny sideways demand: the angle is held, the along-angle part is produced
    side = alloc.allocate([0.004 * k, 0.002 * k, 0.0], current_angle=first.angle)
    np.testing.assert_array_equal(side.angle, first.angle)
    np.testing.assert_allclose(side.tau, [0.004 * k, 0.0, 0.0], rtol=1e-12)


def test_deadband_error_is_bounded_and_reported(params):
    alloc = Allocator(params)
    th = AzimuthThrusters(params)
    rng = np.random.default_rng(4)
    k = params.max_thrust[0]
    lever = np.max(np.abs(params.l_x))
    for _ in range(500):
        tau_d = rng.uniform(-1, 1, 3) * [0.02 * k, 0.02 * k, 0.01 * k * lever]
        res = alloc.allocate(tau_d, current_angle=rng.uniform(-math.pi, math.pi, 2))
        err = np.abs(res.tau - tau_d)
        bound = 2 * alloc.deadband * k
        assert err[0] <= bound and err[1] <= bound and err[2] <= bound * lever
        np.testing.assert_allclose(th.force(res.fraction, res.angle), res.tau, atol=1e-6)


def test_above_deadband_follows_demand_even_with_current_angle(params):
    alloc = Allocator(params)
    k = params.max_thrust[0]
    res = alloc.allocate([-0.2 * k, 0.0, 0.0], current_angle=[0.0, 0.0])
    np.testing.assert_allclose(res.angle, [math.pi, math.pi])
    np.testing.assert_allclose(res.tau, [-0.2 * k, 0.0, 0.0], atol=1e-6)


def test_commands_in_range_for_any_demand(params):
    alloc = Allocator(params)
    rng = np.random.default_rng(9)
    k = params.max_thrust.sum()
    for tau_d in rng.standard_normal((1000, 3)) * [2 * k, 2 * k, 40 * k] * rng.uniform(0, 3, (1000, 1)):
        res = alloc.allocate(tau_d, current_angle=rng.uniform(-math.pi, math.pi, 2))
        assert isinstance(res, Allocation)
        assert res.fraction.shape == (2,) and res.angle.shape == (2,) and res.tau.shape == (3,)
        assert np.all((res.fraction >= 0.0) & (res.fraction <= 1.0))
        assert np.all((res.angle > -math.pi) & (res.angle <= math.pi))
        assert res.saturated == (not analytic_feasible(params, tau_d))


@pytest.mark.parametrize(
    ("tau", "current"),
    [
        ([math.nan, 0.0, 0.0], None),
        ([0.0, 0.0], None),
        (np.zeros((3, 1)), None),
        ([0.0, 0.0, 0.0], [0.0, math.inf]),
        ([0.0, 0.0, 0.0], [0.0]),
    ],
)
def test_rejects_bad_input(params, tau, current):
    with pytest.raises(ValueError):
        Allocator(params).allocate(tau, current_angle=current)


def test_rejects_bad_deadband(params):
    with pytest.raises(ValueError):
        Allocator(params, deadband=-0.01)


# -- thruster biasing -------------------------------------------------------------


def test_shipped_file_biases_the_thrusters(shipped):
    assert 0.0 < shipped.allocation_bias <= 0.5


def test_bias_at_zero_demand_is_an_opposing_surge_pair(shipped):
    res = Allocator(shipped).allocate([0.0, 0.0, 0.0], [0.0, 0.0])
    np.testing.assert_allclose(res.fraction, [shipped.allocation_bias] * 2, rtol=1e-12)
    assert res.angle[0] == pytest.approx(0.0, abs=1e-12)  # aft unit pushes forward
    assert abs(res.angle[1]) == pytest.approx(math.pi, abs=1e-12)  # forward unit pushes aft
    assert np.all(np.abs(res.tau) <= 1e-6 * scale_of(shipped))
    assert not res.saturated


@pytest.mark.parametrize("bias", [0.1, 0.2, 0.5])
def test_bias_keeps_allocation_exact_and_feasibility_unchanged(params, bias):
    p = dataclasses.replace(params, allocation_bias=bias)
    plain, biased = Allocator(params), Allocator(p)
    th = AzimuthThrusters(p)
    scale = scale_of(p)
    k = p.max_thrust
    taus = random_attainable(p, 2000, seed=5) * 1.2  # some beyond reach
    shifted = 0
    for tau_d in taus:
        a, b = plain.allocate(tau_d), biased.allocate(tau_d)
        assert a.saturated == b.saturated  # which t is chosen never changes feasibility
        applied = th.force(b.fraction, b.angle)
        np.testing.assert_allclose(applied, a.tau, atol=1e-6 * scale.max())
        assert np.all(np.abs(applied - b.tau) <= 1e-9 * scale)
        assert np.all((b.fraction >= 0.0) & (b.fraction <= 1.0 + 1e-12))
        if b.saturated:
            continue
        u = np.linalg.pinv(B_of(p)) @ tau_d
        ux_aft = b.fraction[0] * math.cos(b.angle[0])
        ux_fwd = b.fraction[1] * math.cos(b.angle[1])
        # The bias is all in surge and cancels: K1 dux1 = -K2 dux2.
        assert k[0] * (ux_aft - u[0]) == pytest.approx(-k[1] * (ux_fwd - u[2]), abs=1e-6 * k.sum())
        # The bias is a floor: where it fits in both circles, the aft unit pushes forward
        # and the forward unit aft by at least ``bias`` each, with the least shift doing so.
        t_floor = max(0.0, bias - u[0], (u[2] + bias) * k[1] / k[0])  # in aft-unit fraction
        full = np.array([u[0] + t_floor, u[1], u[2] - t_floor * k[0] / k[1], u[3]])
        if np.all(np.hypot(full[0::2], full[1::2]) <= 1.0):
            assert ux_aft - u[0] == pytest.approx(t_floor, abs=1e-9)
            assert ux_aft >= bias - 1e-9 and ux_fwd <= -bias + 1e-9
            shifted += t_floor > 0.0
    assert shifted >= 200


def test_bias_floor_keeps_each_unit_on_its_side_through_a_surge_reversal(shipped):
    """Neither unit's surge component crosses zero, so a reversing demand does not swing it
    round (exp6 seed 30: the forward unit's did, with a bias added to the minimum-norm split)."""
    alloc = Allocator(shipped)
    b = shipped.allocation_bias
    for X in np.linspace(-6e5, 6e5, 121):
        for Y in (-1e5, 0.0, 1e5):
            a = alloc.allocate([X, Y, 2e6])
            assert a.fraction[0] * math.cos(a.angle[0]) >= b - 1e-9
            assert a.fraction[1] * math.cos(a.angle[1]) <= -b + 1e-9


def test_bias_outside_range_is_rejected(params):
    with pytest.raises(ValueError, match="allocation_bias"):
        dataclasses.replace(params, allocation_bias=0.6)
    with pytest.raises(ValueError, match="allocation_bias"):
        dataclasses.replace(params, allocation_bias=-0.1)


# -- rate-aware allocation (module doc, step 5) ------------------------------------------
def test_rate_aware_cuts_thrust_of_a_unit_far_from_its_angle(params):
    """A unit that must turn 150 deg gets no thrust while it slews; tau is what is delivered."""
    alloc = Allocator(params)
    th = AzimuthThrusters(params)
    tau_d = th.force([0.3, 0.3], [math.radians(80.0), math.radians(-100.0)])
    ideal = alloc.allocate(tau_d)
    start_angle = (ideal.angle[0], ideal.angle[1] - math.radians(150.0))
    a = alloc.allocate(tau_d, start_angle, ideal.fraction, period=0.1)
    assert a.slew_limited
    np.testing.assert_allclose(a.angle, ideal.angle, atol=1e-12)  # the target stays commanded
    assert a.fraction[0] == pytest.approx(ideal.fraction[0])  # on its angle: unchanged
    assert a.fraction[1] == 0.0  # more than 90 deg to go: no thrust
    # reported tau: the aft unit at its angle, the forward unit ramping down while it slews
    half = 0.5 * params.max_slew_rate * 0.1
    mid = start_angle[1] + half
    f_mid = ideal.fraction[1] - 0.5 * params.max_thrust_rate * 0.1
    expect = th.force(ideal.fraction * [1.0, 0.0], ideal.angle) + th.force([0.0, f_mid], [0.0, mid])
    np.testing.assert_allclose(a.tau, expect, rtol=1e-9, atol=1e-6)
    assert np.linalg.norm(a.tau - tau_d) > 0.1 * np.linalg.norm(tau_d)


def test_rate_aware_equals_ideal_when_units_are_on_their_commands(params):
    alloc = Allocator(params)
    for tau in random_attainable(params, 50, seed=7) * 0.5:
        ideal = alloc.allocate(tau)
        a = alloc.allocate(tau, ideal.angle, ideal.fraction, period=0.1)
        assert not a.slew_limited
        np.testing.assert_allclose(a.fraction, ideal.fraction, atol=1e-12)
        np.testing.assert_allclose(a.tau, ideal.tau, rtol=1e-9, atol=1e-6)


def test_rate_aware_thrust_cut_follows_cos_power(params):
    alloc = Allocator(params, slew_exponent=3.0)
    th = AzimuthThrusters(params)
    tau_d = th.force([0.5, 0.5], [0.0, 0.0])
    err = math.radians(40.0)
    a = alloc.allocate(tau_d, (-err, 0.0), (0.5, 0.5), period=0.1)
    to_go = err - 0.5 * params.max_slew_rate * 0.1
    assert a.fraction[0] == pytest.approx(0.5 * math.cos(to_go) ** 3)
    assert a.fraction[1] == pytest.approx(0.5)


def test_rate_aware_predicts_its_own_state_without_measurements(params):
    """No measured state: it tracks the units from its own commands with the plant's limits."""
    alloc = Allocator(params)
    th = AzimuthThrusters(params)
    tau_d = th.force([0.4, 0.4], [math.radians(90.0), math.radians(-90.0)])
    for _ in range(200):
        a = alloc.allocate(tau_d, period=0.1)
        th.step(a.fraction, a.angle, 0.1)
        f, ang = alloc.predicted_state
        np.testing.assert_allclose(f, th.fraction, atol=1e-12)
        np.testing.assert_allclose(ang, th.angle, atol=1e-12)
    np.testing.assert_allclose(a.tau, tau_d, rtol=1e-9, atol=1e-3)


def test_rate_aware_rejects_bad_period_and_exponent(params):
    alloc = Allocator(params)
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="period"):
            alloc.allocate([1e5, 0.0, 0.0], period=bad)
    for bad in (0.5, 21.0):
        with pytest.raises(ValueError, match="slew_exponent"):
            Allocator(params, slew_exponent=bad)
