"""Wave and wind spectra, spreading and harmonic realisations (dp_core.environment.spectra)."""

import math

import numpy as np
import pytest
from scipy.special import beta as beta_fn

from dp_core.environment.spectra import (
    GUST_SPECTRA,
    HARRIS_KAPPA,
    cos2s_spreading,
    gauss_markov,
    gauss_markov_harmonics,
    gust_spectrum,
    harris,
    jonswap,
    norsok,
    realise,
    spectral_moment,
)


def _omega_grid(tp: float) -> np.ndarray:
    wp = 2 * math.pi / tp
    return np.linspace(0.2 * wp, 60 * wp, 200_001)


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 5.0, 7.0])
def test_jonswap_zeroth_moment_is_hs2_over_16(gamma):
    hs, tp = 4.0, 9.0
    w = _omega_grid(tp)
    m0 = spectral_moment(w, jonswap(w, hs, tp, gamma), 0)
    assert m0 == pytest.approx(hs**2 / 16, rel=0.02)
    assert 4 * math.sqrt(m0) == pytest.approx(hs, rel=0.01)


def test_gamma_one_is_pierson_moskowitz_closed_form():
    hs, tp = 3.0, 8.0
    wp = 2 * math.pi / tp
    w = np.linspace(0.3, 3.0, 50)
    pm = 5 / 16 * hs**2 * wp**4 * w**-5 * np.exp(-1.25 * (w / wp) ** -4)
    np.testing.assert_allclose(jonswap(w, hs, tp, 1.0), pm, rtol=1e-4)


@pytest.mark.parametrize("gamma", [1.0, 3.3, 5.0])
def test_jonswap_peak_and_zero_crossing_period_match_dnv(gamma):
    """Peak at 2 pi/Tp; Tz/Tp = 0.6673 + 0.05037 g - 0.006230 g^2 + 0.0003341 g^3 (DNV-RP-C205 3.5.5)."""
    hs, tp = 4.0, 10.0
    w = _omega_grid(tp)
    S = jonswap(w, hs, tp, gamma)
    assert w[np.argmax(S)] == pytest.approx(2 * math.pi / tp, rel=0.005)
    tz = 2 * math.pi * math.sqrt(spectral_moment(w, S, 0) / spectral_moment(w, S, 2))
    dnv = tp * (0.6673 + 0.05037 * gamma - 0.006230 * gamma**2 + 0.0003341 * gamma**3)
    assert tz == pytest.approx(dnv, rel=0.02)


@pytest.mark.parametrize("gamma", [2.0, 3.3, 5.0])
def test_jonswap_peak_height_matches_dnv_normalising_factor(gamma):
    """Our exact normalisation agrees with DNV's A_gamma = 1 - 0.287 ln(gamma) to a few %."""
    hs, tp = 4.0, 9.0
    wp = 2 * math.pi / tp
    ratio = jonswap(wp, hs, tp, gamma) / (jonswap(wp, hs, tp, 1.0) * gamma)
    assert float(ratio) == pytest.approx(1 - 0.287 * math.log(gamma), rel=0.04)


@pytest.mark.parametrize(
    ("hs", "tp", "gamma"), [(0.0, 9.0, 3.3), (-1.0, 9.0, 3.3), (4.0, 0.0, 3.3), (4.0, 9.0, 0.9)]
)
def test_jonswap_rejects_bad_parameters(hs, tp, gamma):
    with pytest.raises(ValueError):
        jonswap(1.0, hs, tp, gamma)


def test_spectral_moment_checks_shapes_and_integrates():
    w = np.linspace(0.0, 2.0, 2001)
    assert spectral_moment(w, np.ones_like(w), 1) == pytest.approx(2.0, rel=1e-9)  # int_0^2 w dw
    with pytest.raises(ValueError):
        spectral_moment(w, np.ones(3), 0)


@pytest.mark.parametrize("s", [0.5, 1.0, 2.0, 5.0, 15.0])
def test_cos2s_spreading_is_normalised(s):
    th = np.linspace(-math.pi, math.pi, 200_001)
    D = cos2s_spreading(th, s)
    assert np.trapezoid(D, th) == pytest.approx(1.0, rel=1e-4)
    assert np.all(D[np.abs(th) > math.pi / 2 + 1e-9] == 0.0)
    assert cos2s_spreading(0.0, s) > cos2s_spreading(0.3, s)


def test_cos2s_rejects_zero_exponent():
    with pytest.raises(ValueError):
        cos2s_spreading(0.0, 0.0)


@pytest.mark.parametrize("u10", [5.0, 15.0, 30.0])
def test_harris_variance_matches_closed_form(u10):
    """int S dw = 4 kappa U^2 * 2^(-1/3) * B(1/2, 1/3) / 2 (Beta-function integral of the Hz form)."""
    w = np.geomspace(1e-6, 1e4, 400_001)
    var = np.trapezoid(harris(w, u10), w)
    exact = 4 * HARRIS_KAPPA * u10**2 * 2 ** (-1 / 3) * 0.5 * beta_fn(0.5, 1 / 3)
    assert var == pytest.approx(exact, rel=0.01)
    assert math.sqrt(var) / u10 == pytest.approx(0.132, abs=0.003)  # turbulence intensity


@pytest.mark.parametrize("u10", [5.0, 10.0, 30.0])
def test_norsok_variance_matches_closed_form(u10):
    """int_0^inf (1 + (c f)^n)^(-a) df = B(1/n, a - 1/n) / (n c)."""
    n, a = 0.468, 5 / (3 * 0.468)
    c = 172.0 * (u10 / 10) ** -0.75
    exact = 320 * (u10 / 10) ** 2 * beta_fn(1 / n, a - 1 / n) / (n * c)
    w = np.geomspace(1e-7, 1e5, 400_001)
    assert np.trapezoid(norsok(w, u10), w) == pytest.approx(exact, rel=0.01)


def test_gust_spectra_table_and_lookup():
    assert set(GUST_SPECTRA) == {"harris", "norsok"}
    assert gust_spectrum("harris") is harris
    with pytest.raises(ValueError, match="unknown gust spectrum"):
        gust_spectrum("davenport")
    with pytest.raises(ValueError):
        harris(0.1, 0.0)


def test_gauss_markov_spectrum_variance():
    w = np.geomspace(1e-8, 1e6, 200_001)
    assert np.trapezoid(gauss_markov(w, 2.0, 300.0), w) == pytest.approx(4.0, rel=0.01)


def test_realise_band_variance_and_bins():
    rng = np.random.default_rng(3)
    h = realise(lambda w: gauss_markov(w, 1.5, 100.0), 1e-4, 1.0, 60, rng)
    w = np.geomspace(1e-4, 1.0, 100_001)
    band = np.trapezoid(gauss_markov(w, 1.5, 100.0), w)
    assert h.variance == pytest.approx(band, rel=0.01)
    edges = np.geomspace(1e-4, 1.0, 61)
    assert np.all((h.omega >= edges[:-1]) & (h.omega <= edges[1:]))
    # deterministic in the seed
    h2 = realise(lambda w: gauss_markov(w, 1.5, 100.0), 1e-4, 1.0, 60, np.random.default_rng(3))
    np.testing.assert_array_equal(h.phase, h2.phase)
    assert h(12.5) == h2(12.5)


def test_gauss_markov_harmonics_off_and_on():
    assert gauss_markov_harmonics(0.0, 100.0, np.random.default_rng(0)) is None
    h = gauss_markov_harmonics(0.3, 100.0, np.random.default_rng(0))
    # the realised band [0.01, 100]/T holds (2/pi)(atan 100 - atan 0.01) of the variance
    frac = 2 / math.pi * (math.atan(100) - math.atan(0.01))
    assert h.variance == pytest.approx(0.09 * frac, rel=0.01)
