"""Mean drift as the spectral integral (dp_core.environment.spectral_drift, ``mean_drift:
full_spectrum``): analytic integrals, the realisation's mean replaced, the choice."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.integrate import quad

from dp_core.config import ConfigError, Section
from dp_core.environment import mean_drift_choice, validate_wave_load_choice
from dp_core.environment.spectra import jonswap
from dp_core.environment.spectral_drift import OMEGA_FLOOR, OMEGA_TOP, spectral_mean_drift
from dp_core.environment.waves import WaveParams, Waves
from dp_core.simulate import Scenario, build
from dp_core.vessel_params import load_vessel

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


def _two_m0(hs: float, tp: float, gamma: float) -> float:
    """``2 int S d omega`` over the integration limits (scipy quad): about Hs^2 / 8."""
    return 2.0 * quad(lambda w: float(jonswap(w, hs, tp, gamma)), OMEGA_FLOOR, OMEGA_TOP, limit=400)[0]


@pytest.mark.parametrize("psi", [0.0, 0.7, -2.0])
def test_long_crested_integral(psi):
    p = WaveParams(hs=4.0, tp=10.0, gamma=3.3, direction_from=math.radians(30.0))
    got = spectral_mean_drift(p, _CosDrift(), psi)[0]
    beta = (p.direction_from + math.pi - psi) % (2 * math.pi)
    expected = _two_m0(4.0, 10.0, 3.3) * _CosDrift.C * np.cos(beta - _CosDrift.PHASE)
    np.testing.assert_allclose(got, expected, rtol=1e-4, atol=1e-6 * np.abs(_CosDrift.C).max())
    assert _two_m0(4.0, 10.0, 3.3) == pytest.approx(4.0**2 / 8.0, rel=1e-3)  # nearly all of m0


def test_short_crested_integral_averages_over_the_spreading():
    """cos^2 spreading (s = 1): the mean of cos(theta) is (4/3) / (pi/2) = 8 / (3 pi)."""
    p = WaveParams(hs=3.0, tp=8.0, direction_from=0.0, spreading=1.0)
    got = spectral_mean_drift(p, _CosDrift(), np.array([math.pi]))[0]  # heading south: beta = theta
    expected = _two_m0(3.0, 8.0, 3.3) * _CosDrift.C * np.cos(_CosDrift.PHASE) * 8.0 / (3.0 * math.pi)
    np.testing.assert_allclose(got, expected, rtol=1e-3, atol=1e-6 * np.abs(_CosDrift.C).max())


def test_shipx_table_integral_against_an_independent_quadrature():
    """ShipX drift, head and beam seas: against scipy quad of the table interpolated here."""
    from dp_core.environment.shipx import load_shipx, shipx_wave_loads

    wave, _ = load_shipx(NPZ)
    model = shipx_wave_loads(NPZ)
    for d_from in (0.0, 90.0):
        p = WaveParams(hs=4.0, tp=10.0, direction_from=math.radians(d_from))
        beta = (math.radians(d_from) + math.pi) % (2 * math.pi)
        col = int(np.argmin(np.abs(np.asarray(wave.headings) - beta)))
        assert abs(wave.headings[col] - beta) < 1e-6  # a tabulated heading: no heading interpolation
        f = np.concatenate([[0.0], wave.freqs])
        got = spectral_mean_drift(p, model, 0.0)[0]
        for k in range(3):
            table = np.concatenate([[0.0], wave.drift[k, :, col]])
            dens = lambda w, f=f, table=table: float(np.interp(w, f, table) * jonswap(w, 4.0, 10.0))  # noqa: E731
            ref = 2.0 * quad(dens, OMEGA_FLOOR, OMEGA_TOP, points=list(f[1:]), limit=400)[0]
            assert got[k] == pytest.approx(ref, rel=1e-3, abs=1e-3 * np.abs(got).max())


def test_the_mean_is_the_integral_whatever_the_seed_and_the_bins():
    """Short-crested, 5 direction bins: the realised mean drift moves with the seed and the
    bins; with full_spectrum_drift it is the integral at the grid headings."""
    p = WaveParams(hs=4.0, tp=10.0, direction_from=math.radians(60.0), spreading=2.0)
    model = _CosDrift()
    grid = 2 * math.pi / 72  # the default 5 deg heading grid
    for psi in (0.0, 7 * grid):
        want = spectral_mean_drift(p, model, psi)[0]
        means = [Waves(p, model, seed=s, full_spectrum_drift=True).mean_drift(psi) for s in (1, 2, 3)]
        for m in means:
            np.testing.assert_allclose(m, want, rtol=1e-9, atol=1e-6)
    plain = [Waves(p, model, seed=s).mean_drift(0.0) for s in (1, 2)]
    assert not np.allclose(plain[0], plain[1], rtol=1e-6)  # the realised mean is the seed's


def test_the_correction_is_a_steady_shift_of_the_second_order_load_and_off_by_default():
    p = WaveParams(hs=4.0, tp=10.0, direction_from=math.radians(45.0))
    model = _CosDrift()
    plain, full = Waves(p, model, seed=5), Waves(p, model, seed=5, full_spectrum_drift=True)
    for t, psi in ((10.0, 0.2), (500.0, 1.3), (1234.5, -0.4)):
        eta = np.array([3.0, -2.0, psi])
        (f1, d1), (g1, d2) = plain.force(t, eta), full.force(t, eta)
        np.testing.assert_array_equal(f1, g1)  # the first order is untouched
        shift = full.mean_drift(psi) - plain.mean_drift(psi)
        np.testing.assert_allclose(d2 - d1, shift, rtol=1e-9, atol=1e-6)
    assert np.all(plain._tail == 0.0)


def test_first_order_only_sea_has_no_correction():
    p = WaveParams(hs=4.0, tp=10.0, include_second_order=False)
    w = Waves(p, _CosDrift(), seed=1, full_spectrum_drift=True)
    assert not w.full_spectrum_drift
    np.testing.assert_array_equal(w.force(3.0, np.zeros(3))[1], np.zeros(3))


def test_bad_heading_shape():
    with pytest.raises(ValueError, match="scalar or 1-D"):
        spectral_mean_drift(WaveParams(hs=1.0, tp=8.0), _CosDrift(), np.zeros((2, 2)))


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
        ("exp6_full_environment_noise.yaml", False),  # the thesis's loads: the realised mean
        ("exp6_full_environment_noise_shipx.yaml", True),
    ],
)
def test_scenarios_build_the_sea_they_name(name, full):
    parts = build(Scenario.load(REPO / "config" / "scenarios" / name))
    assert parts["environment"].waves.full_spectrum_drift is full


def test_bad_choice_in_a_scenario_is_one_line():
    src = REPO / "config" / "scenarios" / "exp6_full_environment_noise_shipx.yaml"
    data = yaml.safe_load(src.read_text())
    data["scenario"]["environment"]["waves"]["mean_drift"] = "everything"
    with pytest.raises(ConfigError) as exc:
        Scenario.load(src, data=data)
    msg = str(exc.value)
    assert "\n" not in msg and "mean_drift" in msg and "full_spectrum" in msg, msg
