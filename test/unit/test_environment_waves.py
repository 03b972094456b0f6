"""Irregular waves and wave loads, thesis eq. 22 (dp_core.environment.waves, .wave_loads)."""

import math
import types
from pathlib import Path

import numpy as np
import pytest
from mss_data import SUPPLY_MAT

from dp_core.config import ConfigError, Section
from dp_core.environment.wave_loads import MssWaveLoads, ParametricWaveLoads
from dp_core.environment.waves import WaveParams, Waves, relative_wave_heading

MSS_FILE = SUPPLY_MAT
RHO, G = 1025.0, 9.81


@pytest.fixture(scope="module")
def vessel():
    """Stand-in for VesselParams: the MSS supply vessel's main data (Lpp, B, T, m)."""
    return types.SimpleNamespace(lpp=82.8, loa=88.0, beam=19.2, draft=6.0, mass=6.362e6, rho_water=RHO)


@pytest.fixture(scope="module")
def parametric(vessel):
    return ParametricWaveLoads.from_vessel(vessel)


@pytest.fixture(scope="module")
def mss_data():
    """MssWaveData-like object read straight from supply.mat (zero speed, DOFs 1, 2, 6)."""
    if not MSS_FILE.exists():
        pytest.skip(f"reference data {MSS_FILE} not available")
    import scipy.io

    v = scipy.io.loadmat(MSS_FILE, squeeze_me=True, struct_as_record=False)["vessel"]
    dofs = (0, 1, 5)  # surge, sway, yaw
    return types.SimpleNamespace(
        freqs=np.asarray(v.freqs, float),
        headings=np.asarray(v.headings, float),
        force_amp=np.stack([np.asarray(v.forceRAO.amp[k], float)[:, :, 0] for k in dofs]),
        force_phase=np.stack([np.asarray(v.forceRAO.phase[k], float)[:, :, 0] for k in dofs]),
        drift=np.stack([np.asarray(v.driftfrc.amp[k], float)[:, :, 0] for k in dofs]),
    )


@pytest.fixture(scope="module")
def mss(mss_data):
    return MssWaveLoads(mss_data)


# -- conventions ----------------------------------------------------------------
def test_relative_heading_convention():
    """MSS: 0 following, pi/2 from port, pi head sea, 3 pi/2 from starboard."""
    psi = math.radians(30.0)
    cases = [
        (psi, math.pi),
        (psi + math.pi, 0.0),
        (psi - math.pi / 2, math.pi / 2),
        (psi + math.pi / 2, 1.5 * math.pi),
    ]
    for direction_from, beta in cases:  # head, following, from port, from starboard
        got = relative_wave_heading(direction_from, psi)
        assert 0.0 <= got < 2 * math.pi
        assert abs(math.remainder(got - beta, 2 * math.pi)) < 1e-12


@pytest.mark.parametrize("model_name", ["parametric", "mss"])
def test_mean_drift_pushes_vessel_with_the_waves(request, model_name):
    model = request.getfixturevalue(model_name)
    psi = math.radians(20.0)
    head = Waves(WaveParams(hs=3.0, tp=8.0, direction_from=psi), model, seed=1).mean_drift(psi)
    assert head[0] < 0  # head sea pushes astern
    from_stbd = Waves(WaveParams(hs=3.0, tp=8.0, direction_from=psi + math.pi / 2), model, seed=1)
    from_port = Waves(WaveParams(hs=3.0, tp=8.0, direction_from=psi - math.pi / 2), model, seed=1)
    assert from_stbd.mean_drift(psi)[1] < 0 < from_port.mean_drift(psi)[1]
    assert abs(from_stbd.mean_drift(psi)[1]) > 5 * abs(head[1])


def test_first_order_phase_convention_matches_shipx_in_long_waves(parametric, mss):
    """F = |F| a cos(wt + eps + phase): surge lags 90 deg in head seas, leads in following seas."""
    w = np.array([0.3, 0.4, 0.5])
    for beta, dof, expect in [(math.pi, 0, -90.0), (0.0, 0, 90.0), (math.pi / 2, 1, 90.0)]:
        for model in (parametric, mss):
            _, ph = model.force_rao(w, beta)
            np.testing.assert_allclose(np.degrees(ph[dof]), expect, atol=15.0)


# -- parametric model against analytic limits and ShipX ---------------------------
def test_parametric_box_matches_froude_krylov_closed_form():
    """C_B = 1 (a box): surge FK in head seas = rho g (1 - e^{-kT}) B (2/k) |sin(kL/2)|."""
    L, B, T = 80.0, 20.0, 6.0
    box = ParametricWaveLoads(L, B, T, 1.0, RHO, n_strips=401)
    w = np.array([0.2, 0.3, 0.4, 0.5, 0.6])
    k = w**2 / G
    amp, _ = box.force_rao(w, math.pi)
    exact = RHO * G * (1 - np.exp(-k * T)) * B * 2 / k * np.abs(np.sin(k * L / 2))
    np.testing.assert_allclose(amp[0], exact, rtol=0.03)


def test_parametric_short_wave_drift_is_the_wall_limit():
    """Box in short waves: 1/2 rho g L in beam seas, 1/2 rho g B in head seas."""
    L, B, T = 80.0, 20.0, 6.0
    box = ParametricWaveLoads(L, B, T, 1.0, RHO, n_strips=401)
    w = 6.0  # k d >> 1
    assert box.drift(w, math.pi / 2)[1] == pytest.approx(0.5 * RHO * G * L, rel=0.02)
    # the |2x/L|^200 ends are slightly rounded, so the bow reflects a little less than a flat wall
    assert box.drift(w, math.pi)[0] == pytest.approx(-0.5 * RHO * G * B, rel=0.05)
    assert abs(box.drift(0.05, math.pi / 2)[1]) < 1e-3 * 0.5 * RHO * G * L  # long waves: ~0


def test_parametric_sway_force_rao_within_factor_3_of_shipx_in_beam_seas(parametric, mss):
    w = np.linspace(0.4, 1.2, 9)
    beta = math.pi / 2
    amp_p, _ = parametric.force_rao(w, beta)
    amp_m, _ = mss.force_rao(w, beta)
    print("\nbeam-sea sway force RAO (MN/m)\n omega  parametric  ShipX  ratio")
    for wi, p, m in zip(w, amp_p[1], amp_m[1]):
        print(f" {wi:5.2f}  {p / 1e6:9.3f}  {m / 1e6:6.3f}  {p / m:5.2f}")
    ratio = amp_p[1] / amp_m[1]
    assert np.all((ratio > 1 / 3) & (ratio < 3))


def test_parametric_drift_within_factor_3_of_shipx_in_beam_seas(parametric, mss):
    w = np.linspace(0.6, 1.5, 10)
    dp_ = parametric.drift(w, math.pi / 2)[1]
    dm = mss.drift(w, math.pi / 2)[1]
    print("\nbeam-sea sway drift (kN/m^2)\n omega  parametric  ShipX")
    for wi, p, m in zip(w, dp_, dm):
        print(f" {wi:5.2f}  {p / 1e3:9.1f}  {m / 1e3:6.1f}")
    assert np.all((dp_ / dm > 1 / 3) & (dp_ / dm < 3))


def test_mss_loads_interpolate_the_table(mss, mss_data):
    i, j = 20, 9  # a tabulated frequency, 90 deg
    amp, ph = mss.force_rao(mss_data.freqs[i], mss_data.headings[j])
    np.testing.assert_allclose(amp, mss_data.force_amp[:, i, j], rtol=1e-9)
    np.testing.assert_allclose(np.exp(1j * ph), np.exp(1j * mss_data.force_phase[:, i, j]), atol=1e-9)
    np.testing.assert_allclose(mss.drift(mss_data.freqs[i], mss_data.headings[j]), mss_data.drift[:, i, j])
    # half-circle tables are mirrored: sway and yaw change sign at 2 pi - beta
    half = types.SimpleNamespace(
        freqs=mss_data.freqs,
        headings=mss_data.headings[:19],
        force_amp=mss_data.force_amp[:, :, :19],
        force_phase=mss_data.force_phase[:, :, :19],
        drift=mss_data.drift[:, :, :19],
    )
    mirrored = MssWaveLoads(half)
    d = mirrored.drift(0.8, 2 * math.pi - math.radians(60))
    np.testing.assert_allclose(d * [1, -1, -1], mss.drift(0.8, math.radians(60)), rtol=1e-9, atol=1e-6)


def test_mss_loads_reject_bad_shapes(mss_data):
    bad = types.SimpleNamespace(**{**vars(mss_data), "drift": mss_data.drift[:2]})
    with pytest.raises(ValueError, match="drift"):
        MssWaveLoads(bad)


# -- realisation ---------------------------------------------------------------------
@pytest.mark.parametrize(("spreading", "nd"), [(0.0, 1), (2.0, 5)])
def test_three_hour_elevation_has_the_right_hs(parametric, spreading, nd):
    hs = 4.0
    p = WaveParams(hs=hs, tp=9.0, spreading=spreading, n_frequencies=100 if nd == 1 else 40, n_directions=nd)
    waves = Waves(p, parametric, seed=21)
    t = np.arange(0.0, 3 * 3600.0, 0.5)
    zeta = waves.elevation(t, north=30.0, east=-12.0)
    assert 4 * np.std(zeta) == pytest.approx(hs, rel=0.05)
    assert abs(np.mean(zeta)) < 0.02 * hs


def test_same_seed_same_sea_different_seed_different(parametric):
    p = WaveParams(hs=2.0, tp=7.0, spreading=1.0, n_frequencies=20, n_directions=3)
    t = np.linspace(0.0, 600.0, 301)
    a, b, c = (Waves(p, parametric, seed=s) for s in (5, 5, 6))
    np.testing.assert_array_equal(a.elevation(t), b.elevation(t))
    assert not np.allclose(a.elevation(t), c.elevation(t))
    eta = np.array([3.0, 4.0, 0.7])
    for x, y in zip(a.force(12.0, eta), b.force(12.0, eta)):
        np.testing.assert_array_equal(x, y)
    assert not np.allclose(a.force(12.0, eta)[0], c.force(12.0, eta)[0])


def test_frequencies_are_perturbed_within_bins(parametric):
    p = WaveParams(hs=2.0, tp=8.0, n_frequencies=50)
    w = Waves(p, parametric, seed=2).components.omega
    lo, hi = p.band
    edges = np.linspace(lo, hi, 51)
    assert np.all((w >= edges[:-1]) & (w <= edges[1:]))
    assert np.std(np.diff(w)) > 0.1 * (hi - lo) / 50  # not an equally spaced comb


class _ConstantLoads:
    """Load model with frequency-independent RAO and drift (for exact checks)."""

    F = np.array([2.0e5 * np.exp(0.4j), 3.0e5 * np.exp(-1.1j), 1.0e6 * np.exp(2.0j)])
    D = np.array([-1.0e4, 2.0e4, 5.0e4])

    def force_rao(self, omega, beta):
        shape = np.broadcast(omega, beta).shape
        f = np.broadcast_to(self.F.reshape((3,) + (1,) * len(shape)), (3, *shape))
        return np.abs(f), np.angle(f)

    def drift(self, omega, beta):
        shape = np.broadcast(omega, beta).shape
        return np.broadcast_to(self.D.reshape((3,) + (1,) * len(shape)), (3, *shape)).copy()


def test_first_order_and_newman_drift_exact_for_two_components():
    p = WaveParams(hs=2.0, tp=8.0, n_frequencies=2, drift_band=10.0)  # one band: the full Newman sum
    waves = Waves(p, _ConstantLoads(), seed=9)
    c = waves.components
    eta = np.array([5.0, -3.0, 0.4])
    k = c.omega**2 / G
    chi = c.direction_from + math.pi
    for t in (0.0, 7.3, 100.0):
        theta = c.omega * t - k * (np.cos(chi) * eta[0] + np.sin(chi) * eta[1]) + c.phase
        tau1, tau2 = waves.force(t, eta)
        F = _ConstantLoads.F
        exp1 = np.array([np.sum(c.amplitude * np.abs(f) * np.cos(theta + np.angle(f))) for f in F])
        a1, a2 = c.amplitude
        exp2 = _ConstantLoads.D * (a1**2 + a2**2 + 2 * a1 * a2 * math.cos(theta[0] - theta[1]))
        np.testing.assert_allclose(tau1, exp1, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(tau2, exp2, rtol=1e-9)
    np.testing.assert_allclose(waves.mean_drift(0.4), _ConstantLoads.D * np.sum(c.amplitude**2), rtol=1e-12)


def test_drift_band_keeps_close_pairs_and_drops_distant_ones():
    """Two components: their difference-frequency term is summed only when their bands touch."""
    for band, kept in ((2.0, True), (0.05, False)):
        p = WaveParams(hs=2.0, tp=8.0, n_frequencies=2, drift_band=band)
        waves = Waves(p, _ConstantLoads(), seed=9)
        c = waves.components
        assert abs(c.omega[1] - c.omega[0]) > 2 * 0.05  # the two bins are ~1 rad/s apart
        for t in (0.0, 7.3, 100.0):
            theta = c.omega * t + c.phase
            a1, a2 = c.amplitude
            cross = 2 * a1 * a2 * math.cos(theta[0] - theta[1]) if kept else 0.0
            exp2 = _ConstantLoads.D * (a1**2 + a2**2 + cross)
            np.testing.assert_allclose(waves.force(t, np.array([0.0, 0.0, 0.4]))[1], exp2, rtol=1e-9)


def _banded_newman(c, D, theta, drift_band):
    """Brute-force O(N^2) double sum of the module docstring (the fast sum is O(N))."""
    b = np.floor((c.omega - c.omega.min()) / drift_band)
    w = np.abs(b[:, None] - b[None, :]) <= 1
    a = c.amplitude
    cos = np.cos(theta[:, None] - theta[None, :])
    pair = w * a[:, None] * a[None, :] * cos  # (N, N)
    return np.array([np.sum(pair * 0.5 * (d[:, None] + d[None, :])) for d in D])


def test_heading_grid_interpolation_matches_direct_evaluation(parametric):
    p = WaveParams(hs=3.0, tp=8.0, direction_from=0.2, n_frequencies=60)
    waves = Waves(p, parametric, seed=4)
    c = waves.components
    psi = math.radians(37.3)  # between grid points
    beta = relative_wave_heading(c.direction_from, psi)
    F = parametric.force_complex(c.omega, beta)
    D = parametric.drift(c.omega, beta)
    errs = []
    for t in np.linspace(0.0, 300.0, 25):
        theta = c.omega * t + c.phase
        exp1 = (F * c.amplitude * np.exp(1j * theta)).sum(axis=1).real
        exp2 = _banded_newman(c, D, theta, p.drift_band)
        tau1, tau2 = waves.force(t, np.array([0.0, 0.0, psi]))
        errs.append(np.concatenate([np.abs(tau1 - exp1)[:2], np.abs(tau2 - exp2)[:2], exp1[:2], exp2[:2]]))
    errs = np.abs(np.array(errs))
    # errors relative to the largest value of each signal over the record (5-deg grid, linear interpolation)
    rel = errs[:, :4].max(axis=0) / errs[:, 4:].max(axis=0)
    print(f"\nheading-grid interpolation error (X1, Y1, X2, Y2): {np.round(100 * rel, 2)} %")
    assert np.all(rel < 0.01)


def test_slowly_varying_drift_averages_to_the_mean_drift(parametric):
    psi = 0.3
    p = WaveParams(hs=4.0, tp=9.0, direction_from=psi + 2.0, include_first_order=False, n_frequencies=60)
    waves = Waves(p, parametric, seed=8)
    eta = np.array([0.0, 0.0, psi])
    tau2 = np.array([waves.force(t, eta)[1] for t in np.arange(0.0, 6 * 3600.0, 2.0)])
    np.testing.assert_allclose(tau2.mean(axis=0)[:2], waves.mean_drift(psi)[:2], rtol=0.05)
    assert tau2[:, 1].std() > 0.2 * abs(tau2[:, 1].mean())  # it does vary slowly
    assert np.all(waves.force(10.0, eta)[0] == 0.0)  # first order switched off


def test_slow_drift_is_slow_and_full_newman_is_not(parametric):
    """The exp6 sea: the banded drift has (almost) nothing above 2 x drift_band, the
    full-band Newman sum half of its variance above 0.3 rad/s; both have the same mean."""
    from scipy import signal

    psi = 0.0
    kw = dict(hs=4.0, tp=10.0, direction_from=math.radians(45.0), spreading=2.0, include_first_order=False)
    dt = 0.5
    t = np.arange(0.0, 4 * 3600.0, dt)
    eta = np.array([0.0, 0.0, psi])
    out = {}
    for name, band in (("banded", 0.1), ("full", 100.0)):
        waves = Waves(WaveParams(**kw, drift_band=band), parametric, seed=6)
        y = np.array([waves.force(ti, eta)[1][1] for ti in t])  # sway
        f, pxx = signal.welch(y - y.mean(), fs=1.0 / dt, nperseg=4096)
        om = 2 * math.pi * f
        above = np.trapezoid(pxx[om > 0.25], f[om > 0.25]) / np.trapezoid(pxx, f)
        out[name] = (y.mean(), waves.mean_drift(psi)[1], above, y.min())
        print(
            f"\n{name}: sway drift mean {y.mean() / 1e3:.0f} kN (mean_drift {out[name][1] / 1e3:.0f}), "
            f"min {y.min() / 1e3:.0f} kN, variance above 0.25 rad/s {100 * above:.1f} %"
        )
    assert out["banded"][1] == out["full"][1]  # the diagonal (mean drift) is untouched
    for name in out:
        assert out[name][0] == pytest.approx(out[name][1], rel=0.1)
    assert out["banded"][2] < 0.02
    assert out["full"][2] > 0.3


# -- parameters ----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"hs": 0.0, "tp": 8.0}, "hs"),
        ({"hs": 2.0, "tp": -1.0}, "tp"),
        ({"hs": 2.0, "tp": 8.0, "gamma": 0.5}, "gamma"),
        ({"hs": 2.0, "tp": 8.0, "spreading": 2.0, "n_directions": 1}, "n_directions"),
        ({"hs": 2.0, "tp": 8.0, "n_directions": 4}, "n_directions"),
        ({"hs": 2.0, "tp": 8.0, "omega_min": 1.0, "omega_max": 0.5}, "omega_min"),
        ({"hs": 2.0, "tp": 8.0, "drift_band": 0.0}, "drift_band"),
        ({"hs": 2.0, "tp": 8.0, "drift_band": math.inf}, "drift_band"),
    ],
)
def test_params_reject_bad_values(kw, match):
    with pytest.raises(ValueError, match=match):
        WaveParams(**kw)


def _sec(data):
    return Section(data, "scen.yaml", "environment.waves")


def test_from_section_units_and_errors():
    p = WaveParams.from_section(
        _sec(
            {
                "hs": {"value": 13, "unit": "ft", "source": "thesis"},
                "tp": {"value": 9, "unit": "s"},
                "direction_from": {"value": 180, "unit": "deg"},
                "spreading": 2,
                "n_frequencies": 40,
                "n_directions": 5,
            }
        )
    )
    assert p.hs == pytest.approx(13 * 0.3048) and p.direction_from == pytest.approx(math.pi)
    # default resolution: 100 x 1 long-crested, 40 x 5 short-crested
    tp = {"value": 9, "unit": "s"}
    long = WaveParams.from_section(_sec({"hs": {"value": 2, "unit": "m"}, "tp": tp}))
    short = WaveParams.from_section(_sec({"hs": {"value": 2, "unit": "m"}, "tp": tp, "spreading": 2}))
    assert (long.n_frequencies, long.n_directions) == (100, 1)
    assert (short.n_frequencies, short.n_directions) == (40, 5)
    assert long.drift_band == 0.1
    hs = {"value": 2, "unit": "m"}
    band = {"value": 0.05, "unit": "rad/s"}
    assert WaveParams.from_section(_sec({"hs": hs, "tp": tp, "drift_band": band})).drift_band == 0.05
    bad = [
        ({"hs": {"value": 0, "unit": "m"}, "tp": tp}, "hs"),
        ({"hs": {"value": -2, "unit": "m"}, "tp": tp}, "hs"),
        ({"hs": {"value": 2, "unit": "m"}, "tp": {"value": 0, "unit": "s"}}, "tp"),
        ({"hs": {"value": 2, "unit": "s"}, "tp": tp}, "hs"),  # wrong unit
        ({"hs": 2.0, "tp": tp}, "hs"),  # missing unit
        ({"hs": {"value": 2, "unit": "m"}, "tp": tp, "gamma": 0.2}, "gamma"),
        ({"hs": {"value": 2, "unit": "m"}, "tp": tp, "spreading": 3, "n_directions": 2}, "n_directions"),
        ({"hs": {"value": 2, "unit": "m"}, "tp": tp, "n_directions": 5}, "n_directions"),
        ({"hs": {"value": 2, "unit": "m"}, "tp": tp, "n_frequencies": 0}, "n_frequencies"),
        ({"hs": {"value": 2, "unit": "m"}, "tp": tp, "height": 3}, "height"),
        ({"hs": hs, "tp": tp, "drift_band": {"value": 0, "unit": "rad/s"}}, "drift_band"),
        ({"hs": hs, "tp": tp, "drift_band": {"value": 0.1, "unit": "m"}}, "drift_band"),
    ]
    for data, key in bad:
        with pytest.raises(ConfigError, match=f"^scen.yaml: environment.waves.{key}: "):
            WaveParams.from_section(_sec(data))


def test_hull_shape_transom_reflects_its_breadth_times_stern_reflection():
    """Short-wave following-sea surge drift of a wedge-bow, transom-stern hull: the transom
    (half-breadth t B/2, reflection factor r) is the only lit surface normal to the waves."""
    from dp_core.environment.wave_loads import HullShape

    L, B, T = 80.0, 20.0, 6.0
    t, r = 0.8, 0.5
    hull = HullShape(20.0, 1.0, 10.0, 1.0, t, r)
    m = ParametricWaveLoads(L, B, T, 0.7, RHO, n_strips=401, hull=hull)
    d_inf = m.drift(np.array([50.0]), np.array([0.0]))[:, 0]  # beta 0: following sea, R^2 = 1
    # the run's sides (slope (1 - t) B/2 over 10 m) also catch a little: bound from the transom alone
    transom = 0.5 * RHO * 9.81 * t * B * r
    assert transom <= d_inf[0] <= 1.1 * transom
    assert abs(d_inf[1]) < 1e-6 * transom


def test_hull_shape_file_loads_and_rejects_bad_values(tmp_path):
    from dp_core.environment import load_hull_shape

    hull = load_hull_shape(Path(__file__).resolve().parents[2] / "config/vessel/supply_wave_hull.yaml")
    assert 0.0 < hull.stern_reflection <= 1.0
    bad = tmp_path / "hull.yaml"
    bad.write_text(
        "hull: {entrance_length: {value: 16, unit: m}, entrance_exponent: 1,"
        " run_length: {value: 45, unit: m},"
        " run_exponent: 1.5, transom_ratio: 1.2, stern_reflection: 0.75}\n"
    )
    with pytest.raises(ConfigError, match="transom_ratio"):
        load_hull_shape(bad)


def test_model_parametric_hull_reads_its_hull_file_and_needs_it(vessel, tmp_path):
    from dp_core.environment import wave_load_model_from_section

    cfg = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "x.yaml"
    sec = Section({"model": "parametric_hull", "hull_file": "../vessel/supply_wave_hull.yaml"}, str(cfg))
    model = wave_load_model_from_section(sec, vessel)
    assert model.hull is not None and model.hull.transom_ratio > 0.0
    with pytest.raises(ConfigError, match="hull_file"):
        wave_load_model_from_section(Section({"model": "parametric_hull"}, str(cfg)), vessel)
    with pytest.raises(ConfigError, match="hull_file"):
        wave_load_model_from_section(Section({"hull_file": "h.yaml"}, str(cfg)), vessel)


@pytest.mark.parametrize("model_name", ["parametric", "mss"])
def test_heading_rows_filled_when_needed_equal_the_full_table(request, model_name):
    """The RAO rows of a grid heading are filled when the vessel first comes near it; they
    and the loads are those of the table filled at once."""
    model = request.getfixturevalue(model_name)
    p = WaveParams(hs=3.0, tp=9.0, direction_from=0.7)
    lazy, full = Waves(p, model, seed=3), Waves(p, model, seed=3)
    full._ensure_rows(0, full._n_grid + 1)
    assert lazy._filled.sum() < 4
    for t, psi in ((0.0, 0.1), (5.0, -0.4), (9.0, 3.1), (12.0, 6.27), (15.0, -3.14)):
        eta = np.array([2.0, -1.0, psi])
        for a, b in zip(lazy.force(t, eta), full.force(t, eta)):
            np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(lazy.mean_drift(psi), full.mean_drift(psi))
    done = lazy._filled
    assert 4 < done.sum() < lazy._n_grid
    np.testing.assert_array_equal(lazy._rows1[done], full._rows1[done])
    np.testing.assert_array_equal(lazy._rows2[done], full._rows2[done])
