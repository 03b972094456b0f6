"""Tests of dp_core.vessel and dp_core.vessel_params: parameters, equations of motion, integrators."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.linalg import expm

from dp_core.config import ConfigError
from dp_core.frames import wrap_angle
from dp_core.vessel import LinearVessel, Vessel, rotation
from dp_core.vessel_params import VesselParams, load_vessel

REPO = Path(__file__).resolve().parents[2]
SUPPLY = REPO / "config" / "vessel" / "supply.yaml"


@pytest.fixture(scope="module")
def params() -> VesselParams:
    return load_vessel(SUPPLY)


@pytest.fixture(scope="module")
def vessel(params: VesselParams) -> Vessel:
    return Vessel(params)


def no_drag(params: VesselParams) -> VesselParams:
    return dataclasses.replace(params, cx_max=0.0, cy_max=0.0, cn_max=0.0)


def lossless(params: VesselParams) -> VesselParams:
    return dataclasses.replace(no_drag(params), D=np.zeros((3, 3)))


def run(model: Vessel, eta, nu, tau, dt: float, n: int, current=(0.0, 0.0)):
    eta, nu = np.asarray(eta, float), np.asarray(nu, float)
    for _ in range(n):
        eta, nu = model.step(eta, nu, tau, dt, current)
    return eta, nu


# -- kinematics ---------------------------------------------------------------
def test_wrap_angle_interval():
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(3.0 * math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-0.5) == pytest.approx(-0.5)
    assert wrap_angle(2.0 * math.pi + 0.25) == pytest.approx(0.25)
    a = np.linspace(-20.0, 20.0, 4001)
    w = wrap_angle(a)
    assert np.all(w > -math.pi) and np.all(w <= math.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)


def test_rotation_eq2():
    r = rotation(math.pi / 2)
    np.testing.assert_allclose(r @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)  # surge -> east
    psi = 0.7
    np.testing.assert_allclose(rotation(psi).T @ rotation(psi), np.eye(3), atol=1e-15)
    assert np.linalg.det(rotation(psi)) == pytest.approx(1.0)


# -- parameters -----------------------------------------------------------------
def test_default_file_is_supply():
    # load_vessel() with no path reads vessel/supply.yaml of the configuration (DP_CONFIG_DIR here)
    default, supply = load_vessel(), load_vessel(SUPPLY)
    np.testing.assert_array_equal(default.M_RB, supply.M_RB)
    np.testing.assert_array_equal(default.D, supply.D)


def test_mass_matrix_symmetric_positive_definite(params, vessel):
    m = vessel.M
    np.testing.assert_array_equal(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0.0)
    np.testing.assert_allclose(vessel.Minv @ m, np.eye(3), atol=1e-12)
    # rigid-body coupling of the CG 5.39 m aft of the origin
    assert params.M_RB[1, 2] == pytest.approx(params.mass * params.x_g, rel=1e-6)
    assert params.x_g == pytest.approx(-5.386, abs=1e-3)


def test_params_are_read_only(params):
    with pytest.raises(ValueError):
        params.M_RB[0, 0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.mass = 1.0  # type: ignore[misc]


def test_params_shape_checked(params):
    with pytest.raises(ValueError, match="D must have shape"):
        dataclasses.replace(params, D=np.zeros((2, 2)))


# -- force terms ----------------------------------------------------------------
def test_coriolis_skew_and_power_free(vessel):
    rng = np.random.default_rng(1)
    for _ in range(50):
        nu = rng.normal(size=3) * [2.0, 1.0, 0.05]
        c = vessel.coriolis(nu)
        np.testing.assert_allclose(c, -c.T, atol=0.0)
        scale = np.linalg.norm(nu) * np.linalg.norm(c @ nu) + 1.0
        assert abs(nu @ c @ nu) <= 1e-12 * scale


def test_coriolis_off_cg_centripetal(params):
    # Pure yaw about an origin 5.39 m ahead of the CG: C_RB(nu) nu = [-m x_g r^2, 0, 0].
    rb_only = Vessel(dataclasses.replace(params, M_A=np.zeros((3, 3))))
    r = 0.03
    np.testing.assert_allclose(
        rb_only.coriolis([0.0, 0.0, r]) @ [0.0, 0.0, r], [-params.mass * params.x_g * r**2, 0.0, 0.0]
    )
    # Munk moment from C_A: pure translation gives N = (A22 - A11) u v on the left-hand side.
    a_only = Vessel(dataclasses.replace(params, M_RB=np.diag([1.0, 1.0, 1.0])))
    u, v = 1.2, -0.4
    expected_n = (params.M_A[1, 1] - params.M_A[0, 0]) * u * v
    np.testing.assert_allclose((a_only.coriolis([u, v, 0.0]) @ [u, v, 0.0])[2], expected_n, rtol=1e-12)


def test_crossflow_drag_directions(params, vessel):
    q = 0.5 * params.rho_water
    ahead = vessel.crossflow_drag([1.5, 0.0, 0.0])
    np.testing.assert_allclose(ahead, [q * params.area_frontal_submerged * params.cx_max * 1.5**2, 0, 0])
    # atan2 gives sin(pi) ~ 1e-16, hence the small absolute tolerance (N, N*m)
    astern = vessel.crossflow_drag([-1.5, 0.0, 0.0])
    np.testing.assert_allclose(astern, -ahead, atol=1e-6)
    port = vessel.crossflow_drag([0.0, -0.7, 0.0])
    np.testing.assert_allclose(
        port, [0, -q * params.area_lateral_submerged * params.cy_max * 0.7**2, 0], atol=1e-6
    )
    # moving ahead and to starboard at 45 deg: yaw term positive on the left-hand side,
    # i.e. the moment on the hull turns the bow to port (towards broadside)
    d = vessel.crossflow_drag([1.0, 1.0, 0.0])
    n_expected = q * params.area_lateral_submerged * params.lpp * params.cn_max * 2.0
    assert d[2] == pytest.approx(n_expected)
    assert d[2] > 0.0
    # resistance always opposes the relative translation
    rng = np.random.default_rng(2)
    for _ in range(20):
        nu_r = np.append(rng.normal(size=2), 0.0)
        assert vessel.crossflow_drag(nu_r)[:2] @ nu_r[:2] > 0.0
    np.testing.assert_array_equal(vessel.crossflow_drag([0.0, 0.0, 0.3]), np.zeros(3))


def test_relative_velocity_eq21(vessel):
    # heading east, current 1 m/s towards north: the water comes from port, nu_r = [0, +1, 0]
    nu_r = vessel.relative_velocity([0.0, 0.0, math.pi / 2], [0.0, 0.0, 0.0], (1.0, 0.0))
    np.testing.assert_allclose(nu_r, [0.0, 1.0, 0.0], atol=1e-15)


# -- integration ------------------------------------------------------------------
def test_fast_step_equals_reference(vessel, params):
    rng = np.random.default_rng(3)
    for model in (vessel, LinearVessel(params)):
        for _ in range(40):
            eta = rng.normal(size=3) * [100.0, 100.0, 2.0]
            nu = rng.normal(size=3) * [1.0, 0.5, 0.02]
            tau = rng.normal(size=3) * [2e5, 2e5, 5e6]
            cur = tuple(rng.normal(size=2))
            dt = rng.uniform(0.01, 1.0)
            e1, n1 = model.step(eta, nu, tau, dt, cur)
            e2, n2 = model.step_reference(eta, nu, tau, dt, cur)
            np.testing.assert_allclose(e1, e2, rtol=1e-10, atol=1e-10)
            np.testing.assert_allclose(n1, n2, rtol=1e-10, atol=1e-12)
        # and along a trajectory
        eta_f = eta_r = np.array([0.0, 0.0, 3.0])
        nu_f = nu_r = np.array([1.0, -0.3, 0.01])
        tau = np.array([1e5, -5e4, 2e6])
        for _ in range(300):
            eta_f, nu_f = model.step(eta_f, nu_f, tau, 0.1, (0.3, -0.5))
            eta_r, nu_r = model.step_reference(eta_r, nu_r, tau, 0.1, (0.3, -0.5))
        np.testing.assert_allclose(eta_f, eta_r, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(nu_f, nu_r, rtol=1e-10, atol=1e-12)


def test_step_wraps_heading_and_checks_inputs(vessel):
    eta, _ = vessel.step([0.0, 0.0, math.pi - 1e-3], [0.0, 0.0, 0.1], np.zeros(3), 0.1)
    assert -math.pi < eta[2] < 0.0
    with pytest.raises(ValueError, match="eta must have shape"):
        vessel.step([0.0, 0.0], np.zeros(3), np.zeros(3), 0.1)
    with pytest.raises(ValueError, match="tau must have shape"):
        vessel.step(np.zeros(3), np.zeros(3), np.zeros((3, 1)), 0.1)
    with pytest.raises(ValueError, match="current_ned must have shape"):
        vessel.step(np.zeros(3), np.zeros(3), np.zeros(3), 0.1, (1.0, 2.0, 3.0))
    with pytest.raises(ValueError, match="dt"):
        vessel.step(np.zeros(3), np.zeros(3), np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="nu must have shape"):
        vessel.nu_dot(np.zeros(3), np.zeros(4), np.zeros(3))


def test_kinetic_energy_conserved_without_damping(params):
    model = Vessel(lossless(params))
    eta, nu = np.zeros(3), np.array([1.0, 0.2, 0.02])
    e0 = model.kinetic_energy(nu)
    assert e0 == pytest.approx(0.5 * nu @ (params.M_RB + params.M_A) @ nu)
    eta, nu1 = run(model, eta, nu, np.zeros(3), 0.05, 12_000)  # 600 s
    assert abs(model.kinetic_energy(nu1) / e0 - 1.0) < 1e-6
    # the motion did happen: the vessel turned and the velocity vector rotated in the body frame
    assert abs(eta[2]) > 1.0
    assert np.linalg.norm(nu1 - nu) > 0.5


def test_pure_surge_free_decay_matches_exponential(params):
    model = Vessel(no_drag(params))
    m11, d11 = model.M[0, 0], model.D[0, 0]
    u0, dt = 2.0, 0.05
    eta, nu = np.zeros(3), np.array([u0, 0.0, 0.0])
    for k in range(1, 6001):
        eta, nu = model.step(eta, nu, np.zeros(3), dt)
        if k % 1000 == 0:
            t = k * dt
            assert nu[0] == pytest.approx(u0 * math.exp(-t * d11 / m11), rel=1e-9)
            assert eta[0] == pytest.approx(u0 * m11 / d11 * (1.0 - math.exp(-t * d11 / m11)), rel=1e-9)
    assert nu[1] == 0.0 and nu[2] == 0.0 and eta[1] == 0.0


def test_heading_east_surge_moves_east(vessel):
    eta, _ = run(vessel, [0.0, 0.0, math.pi / 2], [1.0, 0.0, 0.0], np.zeros(3), 0.1, 600)
    assert eta[1] > 30.0  # ~ u0 T_surge (1 - exp(-60 s / T_surge)) = 36 m
    assert abs(eta[0]) < 1e-9 * eta[1]
    assert eta[2] == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("set_deg", [90.0, 0.0, 30.0])
def test_drift_with_current(vessel, set_deg):
    speed = 0.8
    cur = (speed * math.cos(math.radians(set_deg)), speed * math.sin(math.radians(set_deg)))
    eta, nu = run(vessel, np.zeros(3), np.zeros(3), np.zeros(3), 0.5, 3000, cur)  # 1500 s
    ground = (rotation(eta[2]) @ nu)[:2]
    np.testing.assert_allclose(ground, cur, atol=1e-3)
    along = eta[:2] @ np.array(cur) / speed  # displacement downstream
    cross = abs(eta[0] * cur[1] - eta[1] * cur[0]) / speed
    assert along > 0.8 * speed * 1500.0
    assert cross < 0.02 * along


# -- current load ------------------------------------------------------------------
@pytest.mark.parametrize("model_cls", [Vessel, LinearVessel])
def test_current_load_equivalence(params, model_cls):
    model = model_cls(params)
    rng = np.random.default_rng(4)
    for _ in range(30):
        eta = rng.normal(size=3) * [50.0, 50.0, 2.0]
        nu = rng.normal(size=3) * [1.0, 0.5, 0.02]
        tau = rng.normal(size=3) * [1e5, 1e5, 1e6]
        cur = tuple(rng.normal(size=2))
        in_current = model.nu_dot(eta, nu, tau, cur)
        with_load = model.nu_dot(eta, nu, tau + model.current_load(eta, nu, cur))
        np.testing.assert_allclose(with_load, in_current, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(model.current_load(eta, nu, (0.0, 0.0)), np.zeros(3))


@pytest.mark.parametrize("model_cls", [Vessel, LinearVessel])
@pytest.mark.parametrize("damping", ["relative", "absolute"])
def test_current_load_kernel_matches_reference(params, model_cls, damping):
    model = model_cls(dataclasses.replace(params, linear_damping=damping))
    rng = np.random.default_rng(7)
    for _ in range(30):
        eta = rng.normal(size=3) * [50.0, 50.0, 2.0]
        nu = rng.normal(size=3) * [1.0, 0.5, 0.02]
        cur = tuple(rng.normal(size=2))
        ref = model.current_load_reference(eta, nu, cur)
        np.testing.assert_allclose(model.current_load(eta, nu, cur), ref, rtol=1e-12, atol=1e-9)


# -- linear model ---------------------------------------------------------------------
def test_linear_vessel_eq28(params):
    lin = LinearVessel(params)
    m, d = params.M_RB + params.M_A, params.D
    rng = np.random.default_rng(5)
    for _ in range(20):
        eta = rng.normal(size=3) * [50.0, 50.0, 2.0]
        nu = rng.normal(size=3) * [1.0, 0.5, 0.02]
        tau = rng.normal(size=3) * [1e5, 1e5, 1e6]
        cur = rng.normal(size=2)
        nu_r = nu - rotation(eta[2]).T @ np.append(cur, 0.0)
        np.testing.assert_allclose(lin.nu_dot(eta, nu, tau, cur), np.linalg.solve(m, tau - d @ nu_r))
        np.testing.assert_allclose(lin.eta_dot(eta, nu), rotation(eta[2]) @ nu)
    np.testing.assert_array_equal(lin.coriolis(nu), np.zeros((3, 3)))
    np.testing.assert_array_equal(lin.crossflow_drag(nu), np.zeros(3))


def test_linear_vessel_matches_eq29_solution(params):
    lin = LinearVessel(params)
    m_inv_d = np.linalg.solve(lin.M, lin.D)
    b = np.linalg.inv(lin.M)
    # eq. 29: x = [eta, nu], x_dot = A x + B tau, A = [[0, I], [0, -M^-1 D]]
    a = np.block([[np.zeros((3, 3)), np.eye(3)], [np.zeros((3, 3)), -m_inv_d]])
    bb = np.vstack([np.zeros((3, 3)), b])
    aug = np.zeros((7, 7))  # constant tau appended as a state
    aug[:6, :6] = a
    t_end, dt = 200.0, 0.1

    def exact(x0: np.ndarray, tau: np.ndarray) -> np.ndarray:
        aug[:6, 6] = bb @ tau
        return (expm(aug * t_end) @ np.append(x0, 1.0))[:6]

    # surge only at psi = 0 (stays at psi = 0, so R(psi) = I exactly): all six states
    x0 = np.array([5.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    tau = np.array([2e5, 0.0, 0.0])
    eta, nu = run(lin, x0[:3], x0[3:], tau, dt, int(t_end / dt))
    np.testing.assert_allclose(np.concatenate([eta, nu]), exact(x0, tau), rtol=1e-9, atol=1e-9)
    # coupled sway-yaw: nu and psi obey eq. 29 whatever the heading
    x0 = np.array([0.0, 0.0, 0.2, 0.3, -0.2, 0.004])
    tau = np.array([1e5, -8e4, 4e6])
    eta, nu = run(lin, x0[:3], x0[3:], tau, dt, int(t_end / dt))
    want = exact(x0, tau)
    np.testing.assert_allclose(nu, want[3:], rtol=1e-9, atol=1e-12)
    assert eta[2] == pytest.approx(wrap_angle(want[2]), abs=1e-9)


# -- bad YAML ----------------------------------------------------------------------
def _write_variant(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load(SUPPLY.read_text())
    # the copy lives elsewhere: its ShipX file named by absolute path
    data["vessel"]["wave_loads"]["shipx_file"] = str(
        SUPPLY.parent / data["vessel"]["wave_loads"]["shipx_file"]
    )
    edit(data["vessel"])
    path = tmp_path / "bad_vessel.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _non_pd(v):
    # sway-yaw coupling larger than sqrt(M22 M33) = 1.9e8: M_RB alone stays positive definite
    v["M_A"]["value"][1][2] = v["M_A"]["value"][2][1] = -2.5e8


def _asym(v):
    v["M_A"]["value"][1][2] = v["M_A"]["value"][1][2] * 1.01


BAD_CASES = {
    "missing key": (lambda v: v.pop("beam"), "vessel.beam", "missing"),
    "mass in m": (lambda v: v["mass"].update(unit="m"), "vessel.mass", "not a mass unit"),
    "negative mass": (lambda v: v["mass"].update(value=-6.0e6), "vessel.mass", "must be >"),
    "non-PD M": (_non_pd, "vessel.M_A", "positive definite"),
    "asymmetric M_A": (_asym, "vessel.M_A", "symmetric"),
    "M_RB inconsistent with mass": (lambda v: v["mass"].update(value=6.0e6), "vessel.M_RB", "must equal"),
    "zero damping": (lambda v: v["D"]["value"][0].__setitem__(0, 0.0), "vessel.D", "diagonal must be > 0"),
    "negative drag": (lambda v: v["cy_max"].update(value=-0.1), "vessel.cy_max", ">= 0"),
    "unknown key": (lambda v: v.update(mas=1.0), "vessel.mas", "unknown key"),
}


@pytest.mark.parametrize("case", list(BAD_CASES))
def test_bad_yaml_names_file_and_key(tmp_path, case):
    edit, key, what = BAD_CASES[case]
    path = _write_variant(tmp_path, edit)
    with pytest.raises(ConfigError) as info:
        load_vessel(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}: {key}:"), msg
    assert what in msg
    assert "\n" not in msg


def test_tiny_asymmetry_is_symmetrised(tmp_path):
    def nudge(v):
        v["M_A"]["value"][1][2] = v["M_A"]["value"][1][2] * (1.0 + 1e-9)

    p = load_vessel(_write_variant(tmp_path, nudge))
    np.testing.assert_array_equal(p.M_A, p.M_A.T)


def test_absolute_linear_damping_leaves_the_current_to_the_drag():
    """linear_damping: absolute: D acts on nu, the current loads the hull through d(nu_r) only."""
    rel = load_vessel()
    ab = dataclasses.replace(rel, linear_damping="absolute")
    vc = (-1.029, 0.0)  # 2 kn from ahead
    load_rel = Vessel(rel).current_load(np.zeros(3), np.zeros(3), vc)
    load_abs = Vessel(ab).current_load(np.zeros(3), np.zeros(3), vc)
    drag = -Vessel(rel).crossflow_drag(np.array([1.029, 0.0, 0.0]))
    np.testing.assert_allclose(load_abs, drag, atol=1e-6)
    assert load_rel[0] < 30.0 * load_abs[0] < 0.0  # thesis: D11 v_c dominates (134 kN vs 2.7 kN)
    # the fast RK4 step and the readable reference agree in the new mode too
    v = Vessel(ab)
    eta, nu, tau = np.array([1.0, -2.0, 0.3]), np.array([0.4, -0.2, 0.01]), np.array([1e5, -5e4, 2e6])
    e1, n1 = v.step(eta, nu, tau, 0.1, (0.3, -0.4))
    e2, n2 = v.step_reference(eta, nu, tau, 0.1, (0.3, -0.4))
    np.testing.assert_allclose(np.concatenate([e1, n1]), np.concatenate([e2, n2]), rtol=1e-9, atol=1e-12)
    with pytest.raises(ValueError, match="linear_damping must be one of"):
        dataclasses.replace(rel, linear_damping="blended")
