"""The six thesis experiments in the batch simulator.

Each scenario runs once (cached per test module) with the shipped parameter
files; the assertions are the claims of the thesis made into numbers by the
issue.  95th-percentile figures are printed for the record.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest

from dp_core.config import ConfigError
from dp_core.simulate import Scenario, evaluate, high_frequency_rms, simulate

SCENARIOS = Path(__file__).resolve().parents[2] / "config" / "scenarios"


@functools.cache
def run(name: str) -> tuple:
    sc = Scenario.load(SCENARIOS / f"{name}.yaml")
    res = simulate(sc)
    m = evaluate(res)
    print(f"\n{name}: " + ", ".join(f"{k}={v:.3g}" for k, v in sorted(m.items())))
    return res, m


def test_exp1_linear_model_returns_to_zero() -> None:
    res, m = run("exp1_linear_offset")
    assert res.scenario.plant == "linear"
    assert m["final_horizontal_m"] < 0.5
    assert m["final_heading_deg"] < 0.5


def test_exp2_nonlinear_overshoot_and_settling() -> None:
    _, m = run("exp2_nonlinear_offset")
    assert m["overshoot_m"] < 5.0
    assert m["overshoot_deg"] < 5.0
    assert m["settle_time_s"] <= 300.0, "within 1 m and 1 deg by 300 s"


def test_exp3_current_without_integral_leaves_an_offset() -> None:
    _, m = run("exp3_current_no_integral")
    assert m["steady_offset_m"] > 1.0


def test_exp4_current_with_integral_returns_to_set_point() -> None:
    res, m = run("exp4_current_integral")
    assert res.scenario.warmup == 900.0
    assert m["horizontal_max_m"] < 0.2, "error after 900 s"


@pytest.mark.parametrize(
    "name",
    [
        "exp5_full_environment",
        "exp6_full_environment_noise",
    ],
)
def test_full_environment_holds_position(name: str) -> None:
    res, m = run(name)
    assert res.t[-1] - res.scenario.warmup >= 1800.0 - 1e-6
    print(f"{name}: p95 horizontal {m['horizontal_p95_m']:.2f} m, p95 heading {m['heading_p95_deg']:.2f} deg")
    assert m["horizontal_max_m"] < 10.0


@pytest.mark.parametrize(
    "name",
    [
        "exp5_full_environment",
        "exp6_full_environment_noise",
    ],
)
def test_full_environment_holds_heading(name: str) -> None:
    _, m = run(name)
    assert m["heading_max_deg"] < 5.0


@pytest.mark.parametrize("name", ["exp5_full_environment", "exp6_full_environment_noise"])
def test_full_environment_p95_within_bounds(name: str) -> None:
    # Not the bound (that is the max, above), a weaker one that holds: 95 % of the time.
    _, m = run(name)
    assert m["horizontal_p95_m"] < 12.0
    assert m["heading_p95_deg"] < 5.0


def test_exp5_thrusters_near_maximum() -> None:
    _, m = run("exp5_full_environment")
    assert 0.8 <= m["peak_fraction"] <= 1.0


def test_exp6_thrust_commands_smooth() -> None:
    _, m = run("exp6_full_environment_noise")
    assert m["hf_fraction_rms"] < 0.02


def test_exp6_angle_commands_smooth() -> None:
    # 0.88 deg with the thruster bias (config/thrusters/azimuths.yaml), 1.5-1.8 deg without.
    _, m = run("exp6_full_environment_noise")
    assert m["hf_angle_rms_deg"] < 1.0


def test_exp6_noise_reaches_the_controller() -> None:
    # The claim "commands are smooth" means something only if the measurements are noisy.
    res, _ = run("exp6_full_environment_noise")
    sel = res.t > res.scenario.warmup
    gps_err = res.gps[sel] - res.eta[sel, :2]
    assert 2.0 < float(np.std(gps_err[:, 0])) < 4.0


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
