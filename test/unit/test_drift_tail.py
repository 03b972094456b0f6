"""Mean drift of the spectrum outside the realised band (dp_core.environment.drift_tail,
``mean_drift: full_spectrum``): analytic integrals, the realised sum plus the tail, the choice."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.integrate import quad

from dp_core.config import ConfigError, Section
from dp_core.environment import mean_drift_choice, validate_wave_load_choice
from dp_core.environment.drift_tail import OMEGA_FLOOR, OMEGA_TOP, mean_drift_outside_band
from dp_core.environment.spectra import jonswap
from dp_core.environment.waves import WaveParams, Waves
from dp_core.simulate import Scenario, build
from dp_core.vessel import load_vessel

REPO = Path(__file__).resolve().parents[2]
NPZ = REPO / "config" / "vessel" / "supply_shipx.npz"


class _CosDrift:
    """Drift coefficients ``c_i cos(beta - beta_i)``, independent of frequency (N/m^2)."""

    C = np.array([2.0e4, -3.0e4, 5.0e5])
    PHASE = np.array([0.0, 0.5 * math.pi, 1.0])

    def force_rao(self, omega, beta):
        shape = np.broadcast(np.asarray(omega), np.asarray(beta)).shape
        return np.zeros((3, *shape)), np.zeros((3, *shape))

    def drift(self, omega, beta):
        omega, beta = np.broadcast_arrays(np.asarray(omega, float), np.asarray(beta, float))
        col = (slice(None),) + (None,) * beta.ndim
        return self.C[col] * np.cos(beta[None] - self.PHASE[col])


def _outside(hs: float, tp: float, gamma: float, lo: float, hi: float) -> float:
    """``2 int S d omega`` outside ``[lo, hi]`` within the integration limits (quad)."""
    s = lambda w: float(jonswap(w, hs, tp, gamma))  # noqa: E731
    below = quad(s, OMEGA_FLOOR, lo, limit=200)[0] if lo > OMEGA_FLOOR else 0.0
    return 2.0 * (below + quad(s, hi, max(OMEGA_TOP, 2.0 * hi), limit=200)[0])


@pytest.mark.parametrize("psi", [0.0, 0.7, -2.0])
def test_long_crested_tail_is_the_spectral_integral_outside_the_band(psi):
    p = WaveParams(hs=4.0, tp=10.0, gamma=3.3, direction_from=math.radians(30.0))
    tail = mean_drift_outside_band(p, _CosDrift(), np.array([psi]))[0]
    beta = (p.direction_from + math.pi - psi) % (2 * math.pi)
    expected = _outside(4.0, 10.0, 3.3, *p.band) * _CosDrift.C * np.cos(beta - _CosDrift.PHASE)
    np.testing.assert_allclose(tail, expected, rtol=2e-4, atol=1e-6 * np.abs(_CosDrift.C).max())


def test_short_crested_tail_averages_over_the_spreading():
    """cos^2 spreading (s = 1): the mean of cos(theta) is (4/3) / (pi/2) = 8 / (3 pi)."""
    p = WaveParams(hs=3.0, tp=8.0, direction_from=0.0, spreading=1.0)
    psi = math.pi  # heading south: waves from north come from astern, beta = 0
    tail = mean_drift_outside_band(p, _CosDrift(), np.array([psi]))[0]
    mean_cos = 8.0 / (3.0 * math.pi)
    # beta = theta: sum over the spreading of c cos(theta - phase) = c cos(phase) E[cos theta]
    expected = _outside(3.0, 8.0, 3.3, *p.band) * _CosDrift.C * np.cos(_CosDrift.PHASE) * mean_cos
    np.testing.assert_allclose(tail, expected, rtol=2e-3, atol=1e-6 * np.abs(_CosDrift.C).max())


def test_realised_plus_tail_is_the_whole_spectrum():
    """A frequency-independent drift: the realised sum plus the tail equals 2 c m0 (m0 = Hs^2/16)."""
    p = WaveParams(hs=4.0, tp=10.0, direction_from=0.0)
    model = _CosDrift()
    psi = math.pi  # beta = 0
    full = Waves(p, model, seed=3, full_spectrum_drift=True).mean_drift(psi)
    total = 2.0 * quad(lambda w: float(jonswap(w, 4.0, 10.0)), OMEGA_FLOOR, OMEGA_TOP, limit=200)[0]
    np.testing.assert_allclose(full, total * model.C * np.cos(model.PHASE), rtol=2e-3, atol=1.0)
    assert total == pytest.approx(4.0**2 / 8.0, rel=0.02)  # the limits hold nearly all of m0


def test_the_tail_is_a_steady_shift_of_the_second_order_load_and_off_by_default():
    p = WaveParams(hs=4.0, tp=10.0, direction_from=math.radians(45.0))
    model = _CosDrift()
    plain, full = Waves(p, model, seed=5), Waves(p, model, seed=5, full_spectrum_drift=True)
    for t, psi in ((10.0, 0.2), (500.0, 1.3), (1234.5, -0.4)):
        eta = np.array([3.0, -2.0, psi])
        (f1, d1), (g1, d2) = plain.force(t, eta), full.force(t, eta)
        np.testing.assert_array_equal(f1, g1)  # the first order is untouched
        shift = full.mean_drift(psi) - plain.mean_drift(psi)
        np.testing.assert_allclose(d2 - d1, shift, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(shift, mean_drift_outside_band(p, model, np.array([psi]))[0], rtol=2e-3)
    assert np.all(plain._tail == 0.0)


def test_first_order_only_sea_has_no_tail():
    p = WaveParams(hs=4.0, tp=10.0, include_second_order=False)
    w = Waves(p, _CosDrift(), seed=1, full_spectrum_drift=True)
    assert not w.full_spectrum_drift
    np.testing.assert_array_equal(w.force(3.0, np.zeros(3))[1], np.zeros(3))


def _waves_sec(tmp_path: Path, **keys) -> Section:
    (tmp_path / "s.yaml").write_text("")
    base = {"hs": {"value": 3.0, "unit": "m"}, "tp": {"value": 9.0, "unit": "s"}}
    return Section({"waves": {**base, **keys}}, str(tmp_path / "s.yaml")).section("waves")


def test_choice_from_the_vessel_file_and_the_scenario(tmp_path):
    vessel = load_vessel(REPO / "config" / "vessel" / "supply.yaml")
    assert mean_drift_choice(_waves_sec(tmp_path), vessel) == "full_spectrum"  # the vessel's default
    assert mean_drift_choice(_waves_sec(tmp_path, model="parametric"), vessel) == "realised"
    sec = _waves_sec(tmp_path, model="shipx", shipx_file=str(NPZ), mean_drift="realised")
    assert mean_drift_choice(sec, vessel) == "realised"
    with pytest.raises(ConfigError, match=r"waves\.mean_drift: only allowed with a model: key"):
        mean_drift_choice(_waves_sec(tmp_path, mean_drift="full_spectrum"), vessel)
    bad = _waves_sec(tmp_path, model="shipx", shipx_file=str(NPZ), mean_drift="all")
    with pytest.raises(ConfigError, match=r"waves\.mean_drift.*realised.*full_spectrum"):
        validate_wave_load_choice(bad)


@pytest.mark.parametrize(
    "name, full",
    [
        ("exp6_full_environment_noise.yaml", False),  # the thesis's loads: realised band only
        ("exp6_full_environment_noise_shipx.yaml", True),
    ],
)
def test_scenarios_build_the_sea_they_name(name, full):
    parts = build(Scenario.load(REPO / "config" / "scenarios" / name))
    assert parts["environment"].waves.full_spectrum_drift is full


def test_bad_choice_in_a_scenario_is_one_line(tmp_path):
    src = REPO / "config" / "scenarios" / "exp6_full_environment_noise_shipx.yaml"
    data = yaml.safe_load(src.read_text())
    data["scenario"]["environment"]["waves"]["mean_drift"] = "everything"
    with pytest.raises(ConfigError) as exc:
        Scenario.load(src, data=data)
    msg = str(exc.value)
    assert "\n" not in msg and "mean_drift" in msg and "full_spectrum" in msg, msg
