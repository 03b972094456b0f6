"""The six thesis experiments in the batch simulator, judged by the claims of tools/experiments.py.

The pass bounds are written once, in ``tools/experiments.py`` (``CLAIMS``), which
``make experiments`` also uses; each scenario runs once here (cached).
"""

from __future__ import annotations

import functools
import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from dp_core.config import ConfigError
from dp_core.metrics import high_frequency_rms
from dp_core.simulate import Scenario

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "config" / "scenarios"


def _tool():
    spec = importlib.util.spec_from_file_location("experiments_tool", REPO / "tools" / "experiments.py")
    tool = importlib.util.module_from_spec(spec)
    sys.modules["experiments_tool"] = tool  # its dataclasses look their module up
    spec.loader.exec_module(tool)
    return tool


TOOL = _tool()


@functools.cache
def run(name: str) -> tuple:
    m, res = TOOL.batch_metrics(Scenario.load(SCENARIOS / f"{name}.yaml"))
    print(f"\n{name}: " + ", ".join(f"{k}={v:.3g}" for k, v in sorted(m.items())))
    return res, m


@pytest.mark.parametrize("claim", TOOL.CLAIMS, ids=[c.scenario for c in TOOL.CLAIMS])
def test_thesis_claim_holds(claim) -> None:
    _, m = run(claim.scenario)
    text, ok = claim.check(m)
    print(f"{claim.experiment}: {text}")
    assert ok, text


def test_full_environment_runs_1800_s_after_the_warmup() -> None:
    for name in ("exp5_full_environment", "exp6_full_environment_noise"):
        res, _ = run(name)
        assert res.t[-1] - res.scenario.warmup >= 1800.0 - 1e-6


def test_exp6_noise_reaches_the_controller() -> None:
    # The claim "commands are smooth" means something only if the measurements are noisy.
    res, m = run("exp6_full_environment_noise")
    sel = res.t > res.scenario.warmup
    gps_err = res.gps[sel] - res.eta[sel, :2]
    assert 2.0 < float(np.std(gps_err[:, 0])) < 4.0
    assert "noise_ratio_max" in m


def test_noise_ratio_is_one_for_unfiltered_proportional_feedback() -> None:
    """dp_core.metrics.noise_command_ratio: a demand that is the raw-noise feedback gives 1."""
    from dp_core.metrics import noise_command_ratio

    rng = np.random.default_rng(1)
    t = np.arange(0.0, 600.0, 0.1)
    err = np.column_stack([rng.normal(0, 3, t.size), rng.normal(0, 3, t.size), rng.normal(0, 0.03, t.size)])
    psi = 0.3 + 0.1 * np.sin(0.01 * t)
    K = np.diag([1e5, 2e5, 3e7])
    c, s = np.cos(psi), np.sin(psi)
    body = np.column_stack([c * err[:, 0] + s * err[:, 1], -s * err[:, 0] + c * err[:, 1], err[:, 2]])
    np.testing.assert_allclose(noise_command_ratio(t, -(body @ K.T), err, psi, K, warmup=0.0), 1.0)
    smooth = np.column_stack([np.sin(0.05 * t)] * 3) * 1e5  # no content above 0.2 Hz
    assert np.all(noise_command_ratio(t, smooth, err, psi, K, warmup=0.0) < 0.02)  # FFT leakage only


def test_high_frequency_rms_of_a_sine() -> None:
    fs = 10.0
    t = np.arange(0, 600, 1 / fs)
    slow = np.sin(2 * math.pi * 0.01 * t)
    fast = 0.1 * np.sin(2 * math.pi * 1.0 * t)
    assert high_frequency_rms(slow + fast, fs, 0.2) == pytest.approx(0.1 / math.sqrt(2), rel=1e-3)
    assert high_frequency_rms(slow, fs, 0.2) < 1e-6


def _write_scenario(tmp_path: Path, text: str) -> Path:
    for sub in ("vessel", "thrusters", "sensors", "controller"):
        d = tmp_path / sub
        d.mkdir(exist_ok=True)
        for src in (SCENARIOS.parent / sub).glob("*.yaml"):
            (d / src.name).write_text(src.read_text())
        for src in (SCENARIOS.parent / sub).glob("*.npz"):  # the vessel's ShipX tables
            (d / src.name).write_bytes(src.read_bytes())
    (tmp_path / "scenarios").mkdir(exist_ok=True)
    p = tmp_path / "scenarios" / "bad.yaml"
    p.write_text(text)
    return p


GOOD = (SCENARIOS / "exp4_current_integral.yaml").read_text()


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("duration: {value: 1200.0, unit: s}", "duration: {value: -5.0, unit: s}", "scenario.duration"),
        ("duration: {value: 1200.0, unit: s}", "duration: {value: 1200.0, unit: m}", "scenario.duration"),
        ("plant: nonlinear", "plant: quantum", "scenario.plant"),
        ("thrusters: ../thrusters/azimuths.yaml", "thrusters: ../none.yaml", "scenario.files.thrusters"),
        ("speed: {value: 2.0, unit: kn", "speed: {value: 2.0, unit: kg", "speed"),
        ("  seed: 4\n", "  seed: 4\n  sead: 5\n", "sead"),
    ],
)
def test_bad_scenario_fails_at_load_with_one_line(tmp_path: Path, old: str, new: str, key: str) -> None:
    assert old in GOOD
    path = _write_scenario(tmp_path, GOOD.replace(old, new))
    with pytest.raises(ConfigError) as info:
        Scenario.load(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert str(path) in msg
    assert key in msg
