"""First-order motion from the ShipX motion RAOs (dp_core.rao_motion, first_order_motion: rao)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from dp_core.config import ConfigError, Section
from dp_core.environment import Environment
from dp_core.plant import make_wave_motion
from dp_core.rao_motion import RaoWaveMotion
from dp_core.simulate import Scenario, build, simulate
from dp_core.vessel_params import load_vessel

REPO = Path(__file__).resolve().parents[2]
NPZ = REPO / "config" / "vessel" / "supply_shipx.npz"
SHIPX_EXP6 = REPO / "config" / "scenarios" / "exp6_full_environment_noise_shipx.yaml"


def _env(tmp_path: Path, ramp: float = 0.0, **waves) -> Environment:
    (tmp_path / "scenario.yaml").write_text("")
    sea = {
        "hs": {"value": 3.0, "unit": "m"},
        "tp": {"value": 9.0, "unit": "s"},
        "direction_from": {"value": 40.0, "unit": "deg"},  # relative heading 220 deg: a table column
        "spreading": 0,
        "model": "shipx",
        "shipx_file": str(NPZ),
        "first_order_motion": "rao",
    }
    sec = Section(
        {"waves": {**sea, **waves}, "ramp": {"value": ramp, "unit": "s"}}, str(tmp_path / "scenario.yaml")
    )
    return Environment.from_section(sec, load_vessel(REPO / "config" / "vessel" / "supply.yaml"), seed=3)


def _motion(env: Environment) -> RaoWaveMotion:
    wm = make_wave_motion(env.waves.params, None, 0.05, environment=env)
    assert isinstance(wm, RaoWaveMotion)
    return wm


def test_displacement_is_the_superposition_of_the_tabulated_raos(tmp_path):
    """At heading 0 and the origin: xi_k = sum_c A_c Re[H_k(w_c, 220 deg) e^{j(w_c t + eps_c)}]
    with H linear in frequency between the tabulated ShipX values (zero at w = 0)."""
    env = _env(tmp_path)
    data = np.load(NPZ)
    col = int(np.argmin(np.abs(np.degrees(data["headings"]) - 220.0)))
    assert np.degrees(data["headings"][col]) == pytest.approx(220.0)
    freqs = np.concatenate([[0.0], data["freqs"]])
    comp = env.waves.components
    H = np.empty((3, comp.omega.size), complex)
    for k in range(3):
        table = np.concatenate(
            [[0.0], data["motion_amp"][k, :, col] * np.exp(1j * data["motion_phase"][k, :, col])]
        )
        H[k] = np.interp(comp.omega, freqs, table.real) + 1j * np.interp(comp.omega, freqs, table.imag)
    wm = _motion(env)
    for t in (0.0, 13.7, 250.0, 1234.5):
        e = comp.amplitude * np.exp(1j * (comp.omega * t + comp.phase))
        got = wm.at(t, np.zeros(3))
        np.testing.assert_allclose(got[:3], (H * e).real.sum(axis=1), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(got[3:], (H * 1j * comp.omega * e).real.sum(axis=1), rtol=1e-9, atol=1e-12)


def test_rate_is_the_time_derivative_with_the_ramp(tmp_path):
    env = _env(tmp_path, ramp=100.0)
    wm = _motion(env)
    eta = np.array([3.0, -2.0, 0.3])
    assert np.all(wm.at(0.0, eta) == 0.0)  # the ramp starts from rest
    h = 1e-4
    for t in (30.0, 80.0, 400.0):  # during and after the ramp
        dx = (wm.at(t + h, eta)[:3] - wm.at(t - h, eta)[:3]) / (2 * h)
        np.testing.assert_allclose(wm.at(t, eta)[3:], dx, rtol=1e-5, atol=1e-8)
    full = RaoWaveMotion(env.waves, env.motion_rao)  # no ramp
    np.testing.assert_allclose(wm.at(50.0, eta)[:3], 0.5 * full.at(50.0, eta)[:3], rtol=1e-12)


class _RateRao:
    """The velocity RAO ``j omega H`` as a load model: the rate as its own wave sum."""

    def __init__(self, rao) -> None:
        self._rao = rao

    def force_complex(self, omega, beta_rel):
        return 1j * np.asarray(omega) * self._rao.force_complex(omega, beta_rel)

    def force_rao(self, omega, beta_rel):
        f = self.force_complex(omega, beta_rel)
        return np.abs(f), np.angle(f)

    def drift(self, omega, beta_rel):
        return np.zeros((3, *np.broadcast(np.asarray(omega), np.asarray(beta_rel)).shape))


def test_one_kernel_equals_the_wave_sums(tmp_path):
    """The displacement against its table's own wave-load sum (``Waves.force``) to the bit,
    the rate against the wave sum of a ``j omega H`` table to round-off, over headings
    across the grid (rows filled on the way)."""
    import dataclasses

    from dp_core.environment.waves import Waves
    from dp_core.rao_motion import motion_rao_model

    env = _env(tmp_path, spreading=4)
    wm = _motion(env)
    params = dataclasses.replace(env.waves.params, include_first_order=True, include_second_order=False)
    rate = Waves(
        params,
        _RateRao(motion_rao_model(env.motion_rao)),
        env.waves.seed,
        heading_step=env.waves.heading_step,
    )
    rng = np.random.default_rng(11)
    for _ in range(50):
        t = float(rng.uniform(0.0, 3000.0))
        eta = np.array([rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-7.0, 7.0)])
        x = wm.at(t, eta)
        np.testing.assert_array_equal(x[:3], wm._disp.force(t, eta)[0])
        want = rate.force(t, eta)[0]
        np.testing.assert_allclose(x[3:], want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    with pytest.raises(ValueError, match="3 elements"):
        wm.at(0.0, np.zeros(2))


def test_batch_run_superposes_the_rao_motion():
    data = yaml.safe_load(SHIPX_EXP6.read_text())
    data["scenario"]["environment"]["waves"]["first_order_motion"] = "rao"
    sc = Scenario.load(SHIPX_EXP6, data=data)
    parts = build(sc)
    assert isinstance(parts["plant"].wave_motion, RaoWaveMotion) and not parts["plant"].wave_load_driven
    res = simulate(sc, duration=200.0)
    env = parts["environment"]
    check = RaoWaveMotion(env.waves, env.motion_rao, env.ramp, env.ramp_rate)
    for i in (0, 500, 1000, 1999):
        lf = res.eta[i] - res.eta_wave[i]
        xi = check.at(res.t[i], lf)[:3]
        c, s = math.cos(lf[2]), math.sin(lf[2])
        np.testing.assert_allclose(
            res.eta_wave[i, :2], [c * xi[0] - s * xi[1], s * xi[0] + c * xi[1]], atol=1e-9
        )
        assert res.eta_wave[i, 2] == pytest.approx(xi[2], abs=1e-12)
    assert np.abs(res.eta_wave[1000:]).max() > 0.1  # the sea moves the vessel


@pytest.mark.parametrize(
    ("waves", "match"),
    [
        (
            {"model": "parametric", "first_order_motion": "rao"},
            r"waves\.first_order_motion: rao needs model: shipx",
        ),
        (
            {"model": "shipx", "shipx_file": str(NPZ), "first_order_motion": "exact"},
            r"first_order_motion: must be one of force, rao",
        ),
        ({"first_order_motion": "rao"}, r"waves\.first_order_motion: only allowed with a model: key"),
    ],
)
def test_bad_motion_choice_is_one_line(tmp_path, waves, match):
    (tmp_path / "scenario.yaml").write_text("")
    sea = {"hs": {"value": 3.0, "unit": "m"}, "tp": {"value": 9.0, "unit": "s"}, **waves}
    sec = Section({"waves": sea}, str(tmp_path / "scenario.yaml"), "scenario.environment")
    with pytest.raises(ConfigError, match=match) as info:
        Environment.from_section(sec, load_vessel(REPO / "config" / "vessel" / "supply.yaml"), seed=1)
    assert "\n" not in str(info.value)


def test_the_motion_shares_the_loads_phasors(tmp_path):
    """The RAO motion reads the phasors of its sea's cache: what the loads computed at an
    instant and pose is what the motion uses there, equal to the bit to a fresh evaluation."""
    from dp_core.environment.waves import phasors

    env = _env(tmp_path, spreading=4)
    wm = _motion(env)
    cache = env.waves.phasor_cache
    assert wm._phasors is cache
    eta = np.array([4.0, -1.5, 0.2])
    env.waves.force(37.25, eta)
    er, ei = cache.at(37.25, 4.0, -1.5)
    assert cache.at(37.25, 4.0, -1.5)[0] is er  # a hit: the same arrays, not a new evaluation
    fresh = phasors(37.25, 4.0, -1.5, cache.kmat, cache.eps)
    np.testing.assert_array_equal(er, fresh[0])
    np.testing.assert_array_equal(ei, fresh[1])
    shared = wm.at(37.25, eta)
    other = RaoWaveMotion(_env(tmp_path, spreading=4).waves, env.motion_rao)  # its own cache, cold
    np.testing.assert_array_equal(shared, other.at(37.25, eta))
    moved = cache.at(37.25, 4.0, -1.25)[0]  # another pose: evaluated again
    assert moved is not er and not np.array_equal(moved, er)
