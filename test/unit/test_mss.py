"""Tests of dp_core.mss against the MSS supply vessel .mat (skipped without shared/)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mss_data import SUPPLY_MAT, needs_mat

from dp_core.config import ConfigError
from dp_core.mss import MSS_DEFAULTS, MssWaveData, load_mss_vessel, load_mss_wave_data
from dp_core.vessel import Vessel
from dp_core.vessel_params import load_vessel

REPO = Path(__file__).resolve().parents[2]
SUPPLY_YAML = REPO / "config" / "vessel" / "supply.yaml"


@pytest.fixture(scope="module")
def waves() -> MssWaveData:
    return load_mss_wave_data(SUPPLY_MAT)


def _deg_index(data: MssWaveData, deg: float) -> int:
    i = int(np.argmin(np.abs(data.headings - np.deg2rad(deg))))
    assert np.rad2deg(data.headings[i]) == pytest.approx(deg, abs=1e-6)
    return i


@needs_mat
def test_mss_vessel_equals_yaml():
    yaml_params = load_vessel(SUPPLY_YAML)
    mat_params = load_mss_vessel(SUPPLY_MAT, companion=yaml_params)
    for key in ("M_RB", "M_A", "D"):
        a, b = getattr(mat_params, key), getattr(yaml_params, key)
        scale = np.sqrt(np.outer(np.diag(np.abs(b)), np.diag(np.abs(b))))  # per-element magnitude
        assert np.all(np.abs(a - b) <= 1e-6 * scale), key
    for key in ("lpp", "beam", "draft", "mass", "rho_water", "x_g"):
        assert getattr(mat_params, key) == pytest.approx(getattr(yaml_params, key), rel=1e-6), key
    # wave-frequency coefficients at the same tabulated frequency
    wf_mat, wf_yaml = mat_params.wave_frequency, yaml_params.wave_frequency
    assert wf_mat.frequency == pytest.approx(wf_yaml.frequency, rel=1e-6)
    for key in ("M_A", "D"):
        a, b = getattr(wf_mat, key), getattr(wf_yaml, key)
        scale = np.sqrt(np.outer(np.diag(np.abs(b)), np.diag(np.abs(b))))
        assert np.all(np.abs(a - b) <= 1e-6 * scale), f"wave_frequency.{key}"
    # non-hydrodynamic fields come from the companion
    assert mat_params.area_lateral_wind == yaml_params.area_lateral_wind
    assert mat_params.cn_max == yaml_params.cn_max
    # and the two models behave alike
    nu = np.array([0.5, 0.2, 0.01])
    np.testing.assert_allclose(
        Vessel(mat_params).nu_dot(np.zeros(3), nu, np.zeros(3), (0.3, 0.1)),
        Vessel(yaml_params).nu_dot(np.zeros(3), nu, np.zeros(3), (0.3, 0.1)),
        rtol=1e-5,
    )


@needs_mat
def test_mss_vessel_defaults_without_companion():
    p = load_mss_vessel(SUPPLY_MAT)
    assert p.name == "supply"
    assert p.loa == pytest.approx(MSS_DEFAULTS["loa_over_lpp"] * p.lpp)
    assert p.area_frontal_submerged == pytest.approx(p.beam * p.draft)
    assert p.area_lateral_submerged == pytest.approx(p.lpp * p.draft)
    assert p.area_frontal_wind == pytest.approx(MSS_DEFAULTS["frontal_wind_over_b2"] * p.beam**2)


def test_missing_mat_file_is_config_error(tmp_path):
    path = tmp_path / "nothing.mat"
    with pytest.raises(ConfigError, match=str(path)):
        load_mss_vessel(path)


@needs_mat
def test_bad_mat_field_names_field(tmp_path):
    from scipy.io import loadmat, savemat

    raw = loadmat(str(SUPPLY_MAT), squeeze_me=False, struct_as_record=True)["vessel"]
    bad = tmp_path / "bad.mat"
    mrb = raw["MRB"][0, 0].copy()
    mrb[5, 5] = -1.0
    savemat(str(bad), {"vessel": {"main": raw["main"][0, 0], "MRB": mrb, "A": raw["A"][0, 0],
                                  "B": raw["B"][0, 0], "Bv": raw["Bv"][0, 0],
                                  "freqs": raw["freqs"][0, 0]}})  # fmt: skip
    with pytest.raises(ConfigError) as info:
        load_mss_vessel(bad)
    assert str(info.value).startswith(f"{bad}: vessel.MRB:")


@needs_mat
def test_wave_data_layout(waves):
    nf, nh = waves.freqs.size, waves.headings.size
    assert (nf, nh) == (36, 36)
    for arr in (waves.force_amp, waves.force_phase, waves.drift):
        assert arr.shape == (3, nf, nh)
    assert np.all(np.diff(waves.freqs) > 0) and waves.freqs[0] == pytest.approx(0.10472, abs=1e-4)
    np.testing.assert_allclose(np.rad2deg(waves.headings), np.arange(0.0, 360.0, 10.0), atol=1e-6)
    assert np.all(waves.force_amp >= 0.0)


@needs_mat
def test_wave_data_physics_fixes_axis_order(waves):
    """Symmetry of a port-starboard symmetric hull tells frequency and heading axes apart."""
    head, beam, follow = (_deg_index(waves, d) for d in (180.0, 90.0, 0.0))
    k = int(np.argmin(np.abs(waves.freqs - 0.6)))  # a mid frequency
    surge, sway, yaw = waves.force_amp[:, k, :]
    # surge force vanishes in beam seas, sway and yaw vanish in head and following seas
    assert surge[beam] < 1e-6 * surge.max()
    assert sway[head] < 1e-6 * sway.max() and sway[follow] < 1e-6 * sway.max()
    assert yaw[head] < 1e-6 * yaw.max()
    # amplitudes are even in heading about the x-axis: beta and 2 pi - beta
    mirror = [_deg_index(waves, 360.0 - d) for d in range(10, 180, 10)]
    lower = [_deg_index(waves, d) for d in range(10, 180, 10)]
    np.testing.assert_allclose(waves.force_amp[:, :, mirror], waves.force_amp[:, :, lower])
    # mean drift: pushed along the waves' travel, odd in sway and yaw
    assert np.all(waves.drift[0, -10:, head] < 0.0)  # head seas push astern
    assert np.all(waves.drift[1, 1:, beam] > 0.0)  # waves travelling to starboard push to starboard
    np.testing.assert_allclose(waves.drift[1][:, mirror], -waves.drift[1][:, lower])
    np.testing.assert_allclose(waves.drift[2][:, mirror], -waves.drift[2][:, lower])
    assert waves.yaw_drift_mirror_fixed


@needs_mat
def test_wave_data_raw_cells_and_mirror_option(waves):
    from scipy.io import loadmat

    raw = loadmat(str(SUPPLY_MAT), squeeze_me=True, struct_as_record=False)["vessel"]
    for row, cell in enumerate((0, 1, 5)):
        np.testing.assert_array_equal(waves.force_amp[row], raw.forceRAO.amp[cell][:, :, 0])
        np.testing.assert_array_equal(waves.force_phase[row], raw.forceRAO.phase[cell][:, :, 0])
    np.testing.assert_array_equal(waves.drift[:2], np.stack([raw.driftfrc.amp[c][:, :, 0] for c in (0, 1)]))
    unfixed = load_mss_wave_data(SUPPLY_MAT, fix_yaw_drift_mirror=False)
    assert not unfixed.yaw_drift_mirror_fixed
    np.testing.assert_array_equal(unfixed.drift[2], raw.driftfrc.amp[2][:, :, 0])
    lower = slice(0, 19)  # 0..180 deg is the file's own data and is kept as it is
    np.testing.assert_array_equal(waves.drift[2][:, lower], unfixed.drift[2][:, lower])


def test_wave_data_shape_checked():
    with pytest.raises(ValueError, match="drift must have shape"):
        MssWaveData(
            freqs=np.ones(4),
            headings=np.ones(5),
            force_amp=np.zeros((3, 4, 5)),
            force_phase=np.zeros((3, 4, 5)),
            drift=np.zeros((3, 5, 4)),
        )
