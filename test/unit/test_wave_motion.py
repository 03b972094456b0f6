"""First-order wave-frequency motion superposed on the low-frequency model (dp_core.wave_motion)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from mss_data import SUPPLY_MAT, needs_mat

from dp_core.config import ConfigError, Section
from dp_core.environment.wave_loads import MssWaveLoads, ParametricWaveLoads
from dp_core.simulate import Scenario, simulate
from dp_core.vessel_params import load_vessel
from dp_core.wave_motion import WaveFrequencyMotion, WaveFrequencyParams

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "config" / "scenarios"


@pytest.fixture(scope="module")
def vp():
    return load_vessel(REPO / "config" / "vessel" / "supply.yaml")


@pytest.fixture(scope="module")
def model(vp):
    return WaveFrequencyMotion(vp.M_RB, vp.wave_frequency, 0.05)


def _fit_amplitude(x: np.ndarray, t: np.ndarray, w: float) -> complex:
    """Complex amplitude c of x(t) ~ Re(c e^{j w t}) by least squares."""
    basis = np.column_stack([np.cos(w * t), -np.sin(w * t)])
    a, b = np.linalg.lstsq(basis, x, rcond=None)[0]
    return complex(a, b)


@pytest.mark.parametrize("w", [0.4, 0.63, 1.0])
def test_discrete_response_equals_analytic_transfer(model, w):
    # a sinusoidal sway force held over each step (ZOH); steady state after 400 s
    dt = model.dt
    n = round(700.0 / dt)
    force = np.array([2e5, 1e6, 3e7])
    xs = np.empty((n, 3))
    for k in range(n):
        model.step(force * math.cos(w * (k + 0.5) * dt))  # mid-step value: ZOH delay cancels
        xs[k] = model.xi
    model.reset()
    t = (np.arange(n) + 1) * dt
    sel = t > 400.0
    want = model.response(w) @ force
    for i in range(3):
        got = _fit_amplitude(xs[sel, i], t[sel], w)
        assert abs(got - want[i]) <= 0.01 * abs(want[i]), (i, got, want[i])


def test_at_rest_without_force_and_transients_die_out(model):
    for _ in range(200):
        model.step(np.zeros(3))
    assert np.all(model.xi == 0.0) and np.all(model.xi_dot == 0.0)
    for _ in range(20):
        model.step([1e6, 1e6, 1e8])  # a 1 s push
    moved = np.abs(model.xi).max()
    for _ in range(round(600.0 / model.dt)):
        model.step(np.zeros(3))
    assert moved > 0.0 and np.abs(model.xi).max() < 1e-3 * moved  # back to zero-mean motion
    model.reset()


def test_total_rotates_the_body_motion_into_ned(model):
    model.reset()
    model._x[:] = [1.0, 0.5, 0.01, 0.1, 0.2, 0.003]
    eta, nu = model.total(np.array([10.0, 20.0, math.pi / 2]), np.array([0.5, 0.0, 0.0]))
    # heading east: body x is east, body y (starboard) is south
    np.testing.assert_allclose(eta, [10.0 - 0.5, 20.0 + 1.0, math.pi / 2 + 0.01], atol=1e-12)
    np.testing.assert_allclose(nu, [0.6, 0.2, 0.003], atol=1e-12)
    eta, _ = model.total(np.array([0.0, 0.0, math.pi - 0.005]), np.zeros(3))
    assert eta[2] == pytest.approx(-math.pi + 0.005)  # wrapped
    model.reset()


def test_bad_arguments(vp, model):
    wf = vp.wave_frequency
    with pytest.raises(ValueError, match="dt"):
        WaveFrequencyMotion(vp.M_RB, wf, 0.0)
    with pytest.raises(ValueError, match="corner_frequency"):
        WaveFrequencyMotion(vp.M_RB, wf, 0.05, corner_frequency=0.5)
    with pytest.raises(ValueError, match="m_rb"):
        WaveFrequencyMotion(np.eye(2), wf, 0.05)
    with pytest.raises(ValueError, match="params"):
        WaveFrequencyMotion(vp.M_RB, {"frequency": 0.6}, 0.05)
    with pytest.raises(ValueError, match="positive definite"):
        WaveFrequencyMotion(-vp.M_RB, wf, 0.05)
    with pytest.raises(ValueError, match="shape"):
        model.step([1.0, 2.0])
    with pytest.raises(ValueError, match="finite"):
        model.step([1.0, math.nan, 0.0])
    with pytest.raises(ValueError, match="frequency"):
        WaveFrequencyParams(frequency=-1.0, M_A=np.eye(3), D=np.eye(3))
    with pytest.raises(ValueError, match="M_A"):
        WaveFrequencyParams(frequency=0.6, M_A=np.eye(2), D=np.eye(3))


def _section(m_a, d, freq="{value: 0.63, unit: rad/s}") -> Section:
    import yaml

    text = f"frequency: {freq}\nM_A: {{value: {m_a}, unit: SI}}\nD: {{value: {d}, unit: SI}}\n"
    return Section(yaml.safe_load(text), "vessel.yaml", "vessel.wave_frequency")


GOOD_MA = "[[2.0e6, 0, 0], [0, 6.5e6, -1.0e7], [0, -1.0e7, 2.5e9]]"
GOOD_D = "[[5.0e5, 0, 0], [0, 1.5e6, -2.7e6], [0, -2.7e6, 4.8e8]]"


@pytest.mark.parametrize(
    ("m_a", "d", "freq", "key"),
    [
        (GOOD_MA, GOOD_D, "{value: 0.63, unit: s}", "frequency"),
        (GOOD_MA, GOOD_D, "{value: -0.63, unit: rad/s}", "frequency"),
        (GOOD_MA, GOOD_D, "0.63", "frequency"),
        ("[[2.0e6, 0, 0], [0, 6.5e6, -1.0e7], [0, 1.0e7, 2.5e9]]", GOOD_D, None, "M_A"),
        ("[[-9.0e6, 0, 0], [0, 6.5e6, 0], [0, 0, 2.5e9]]", GOOD_D, None, "M_A"),
        (GOOD_MA, "[[5.0e5, 0, 0], [0, -1.5e6, 0], [0, 0, 4.8e8]]", None, "D"),
        (GOOD_MA, "[[5.0e5, 0, 0], [0, 1.0, 1.0e6], [0, 1.0e6, 1.0]]", None, "D"),
        (GOOD_MA, "[[5.0e5, 0], [0, 1.5e6]]", None, "D"),
    ],
)
def test_bad_yaml_names_the_key(vp, m_a, d, freq, key):
    sec = _section(m_a, d, freq) if freq else _section(m_a, d)
    with pytest.raises(ConfigError, match=rf"^vessel.yaml: vessel.wave_frequency.{key}: "):
        WaveFrequencyParams.from_section(sec, vp.M_RB)


def test_good_yaml_loads(vp):
    p = WaveFrequencyParams.from_section(_section(GOOD_MA, GOOD_D), vp.M_RB)
    assert p.frequency == pytest.approx(0.63) and p.D[2, 2] == pytest.approx(4.8e8)


def _shipx_motion_rao(dof: int, omega: np.ndarray, beta_deg: float) -> np.ndarray:
    import scipy.io

    v = scipy.io.loadmat(SUPPLY_MAT, squeeze_me=True, struct_as_record=False)["vessel"]
    amp = np.asarray(v.motionRAO.amp[dof])[:, :, 0]  # (nf, nh) at zero speed; rad/m for yaw
    j = int(np.argmin(np.abs(np.degrees(v.headings) - beta_deg)))
    return np.interp(omega, v.freqs, amp[:, j])


@needs_mat
@pytest.mark.parametrize("beta_deg", [230.0, 270.0])
def test_motion_rao_against_shipx(vp, model, beta_deg):
    """Parametric force RAO through the wave-frequency model versus ShipX's motion RAOs.

    Bow-quartering (the exp5/exp6 sea: from 45 deg off the bow, beta 225 deg) and beam
    seas, 0.5-1.0 rad/s: sway and yaw within a factor 1.5 of ShipX, and closer to it
    than the same force through the low-frequency model of eq. 20 (A(w_min), D(w_min)).
    """
    omega = np.array([0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
    beta = np.full_like(omega, math.radians(beta_deg))
    forces = ParametricWaveLoads.from_vessel(vp).force_complex(omega, beta)  # (3, n)
    M, D = vp.M_RB + vp.M_A, vp.D
    wf = np.abs(np.einsum("nij,jn->in", model.response(omega), forces))
    lf = np.abs(
        np.stack([np.linalg.solve(-(w**2) * M + 1j * w * D, forces[:, k]) for k, w in enumerate(omega)], 1)
    )
    print(f"\nmotion RAO, beta {beta_deg:g} deg (sway m/m, yaw deg/m)")
    print(" omega  sway: WF model  LF model  ShipX | yaw: WF model  LF model  ShipX")
    ratios = {}
    for dof, row in ((1, 1), (5, 2)):
        ship = _shipx_motion_rao(dof, omega, beta_deg)
        scale = 1.0 if dof == 1 else math.degrees(1.0)
        ratios[row] = (wf[row] / ship, lf[row] / ship)
        ratios[(row, "vals")] = (wf[row] * scale, lf[row] * scale, ship * scale)
    for k, w in enumerate(omega):
        s, y = ratios[(1, "vals")], ratios[(2, "vals")]
        print(
            f" {w:5.2f}  {s[0][k]:13.3f} {s[1][k]:9.3f} {s[2][k]:6.3f} | "
            f"{y[0][k]:12.3f} {y[1][k]:9.3f} {y[2][k]:6.3f}"
        )
    # yaw in beam seas is tiny in both (ShipX: roll coupling only): compare sway there
    rows = (1, 2) if beta_deg != 270.0 else (1,)
    for row in rows:
        r_wf, r_lf = ratios[row]
        assert np.all((r_wf > 1 / 1.5) & (r_wf < 1.5)), (row, r_wf)
        # closer over the band (RMS of the log ratio), not necessarily at every frequency
        assert np.sqrt(np.mean(np.log(r_wf) ** 2)) < 0.5 * np.sqrt(np.mean(np.log(r_lf) ** 2)), (
            row,
            r_wf,
            r_lf,
        )


@needs_mat
def test_mss_loads_through_the_model_match_shipx_bow_quartering(vp, model):
    """The same check with ShipX's own force RAOs: isolates the inertia/damping model."""
    from dp_core.mss import load_mss_wave_data

    omega = np.array([0.5, 0.63, 0.8, 1.0])
    beta = np.full_like(omega, math.radians(230.0))
    forces = MssWaveLoads(load_mss_wave_data(SUPPLY_MAT)).force_complex(omega, beta)
    wf = np.abs(np.einsum("nij,jn->in", model.response(omega), forces))
    for dof, row in ((1, 1), (5, 2)):
        ratio = wf[row] / _shipx_motion_rao(dof, omega, 230.0)
        print(f"\nShipX force RAO through the WF model / ShipX motion RAO, dof {dof}: {np.round(ratio, 2)}")
        assert np.all((ratio > 1 / 1.4) & (ratio < 1.4)), (dof, ratio)


def test_batch_run_superposes_the_wave_motion():
    sc = Scenario.load(SCENARIOS / "exp5_full_environment.yaml")
    res = simulate(sc, duration=1500.0)
    sel = res.t > 300.0
    wave = res.eta_wave[sel]
    assert np.all(np.isfinite(wave))
    # zero-mean, wave-frequency motion of a plausible size (Hs 4 m: decimetres to a metre)
    for i, (lo, hi) in enumerate(((0.05, 1.0), (0.1, 1.5), (math.radians(0.1), math.radians(2.0)))):
        std = wave[:, i].std()
        assert lo < std < hi, (i, std)
        assert abs(wave[:, i].mean()) < 0.2 * std, (i, wave[:, i].mean(), std)
    # the wave-drift load is what acts on the low-frequency model; it has a mean
    assert np.abs(res.tau_wave_drift[sel, 1].mean()) > 1e4
    calm = simulate(Scenario.load(SCENARIOS / "exp2_nonlinear_offset.yaml"), duration=20.0)
    assert np.all(calm.eta_wave == 0.0)


def test_scenario_with_waves_needs_the_vessel_wave_frequency(tmp_path):
    vessel = (REPO / "config" / "vessel" / "supply.yaml").read_text()
    start = vessel.index("  wave_frequency:")
    end = vessel.index("\n  # Cross-flow drag")
    vessel = vessel.replace(
        "shipx_file: supply_shipx.npz", f"shipx_file: {REPO / 'config' / 'vessel' / 'supply_shipx.npz'}"
    )
    (tmp_path / "vessel.yaml").write_text(vessel[:start] + vessel[end + 1 :])
    sc = Scenario.load(SCENARIOS / "exp5_full_environment.yaml")
    sc = dataclasses.replace(sc, files={**sc.files, "vessel": tmp_path / "vessel.yaml"})
    with pytest.raises(ConfigError, match=r"vessel.yaml: vessel.wave_frequency: missing"):
        simulate(sc, duration=1.0)
