"""Level 1 capability (dp_core.capability) against a hand calculation, and bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from dp_core.capability import StaticCapability, load_spec
from dp_core.capability.cli import main

REPO = Path(__file__).resolve().parents[2]
RATED = REPO / "config" / "capability" / "supply_rated.yaml"


def _wind_only_spec(tmp_path: Path, thrusters: str) -> Path:
    """Copy of the rated spec with a wind-only table (no waves, no current) and one direction."""
    table = tmp_path / "wind_only.yaml"
    levels = "\n".join(
        f"    - {{number: {n}, wind: {{value: {v}, unit: m/s}}, hs: {{value: 0.0, unit: m}}, "
        f"tz: {{value: 5.0, unit: s}}, current: {{value: 0.0, unit: m/s}}}}"
        for n, v in ((1, 10.0), (2, 20.0), (3, 40.0))
    )
    table.write_text(
        "beaufort:\n  tp_over_tz: {value: 1.286, unit: '1'}\n  gamma: {value: 3.3, unit: '1'}\n"
        f"  levels:\n{levels}\n"
    )
    cfg = REPO / "config"
    spec = tmp_path / "spec.yaml"
    spec.write_text(
        "capability:\n  name: hand\n  files:\n"
        f"    vessel: {cfg / 'vessel' / 'supply.yaml'}\n    thrusters: {thrusters}\n"
        f"    environments: {table}\n"
        "  directions: {start: {value: 90, unit: deg}, stop: {value: 90, unit: deg},"
        " step: {value: 10, unit: deg}}\n"
        "  level3: {enabled: false}\n"
    )
    return spec


def test_beam_wind_limit_equals_hand_calculation(tmp_path):
    """Beam wind from starboard on the rated azimuths: the forward unit limits.

    Blendermann (offshore supply row) at 90 deg: C_Y = CD_t = 0.90 (the sin^2(2 gamma)
    term vanishes), C_N = 0.1 C_Y (centroid 0.1 L_oa forward), C_X = 0; so per unit
    dynamic pressure q: Y = -0.90 * 590, N = -0.09 * 590 * 88 (to port, bow to port).
    Balance with sway forces only: F1 + F2 = -Y, -35 F1 + 30 F2 = -N, so
    F1 = (N - 30 Y) / 65, F2 = -Y - F1; the first unit to reach its bollard thrust
    sets q* = min(363 kN / F1, 206 kN / F2), V* = sqrt(2 q* / 1.226).
    """
    spec = load_spec(_wind_only_spec(tmp_path, str(REPO / "config" / "thrusters" / "supply_rated.yaml")))
    y, n = -0.90 * 590.0, -0.09 * 590.0 * 88.0
    f1 = (n - 30.0 * y) / 65.0
    f2 = -y - f1
    q = min(363e3 / abs(f1), 206e3 / abs(f2))
    v_hand = math.sqrt(2.0 * q / 1.226)
    result = StaticCapability(spec).limit(math.radians(90.0))
    assert 25.0 < v_hand < 35.0
    assert result.wind_speed_m_s == pytest.approx(v_hand, rel=2e-3)
    assert result.beaufort == 2 and not result.above_table


def test_failed_unit_holds_only_head_and_stern():
    spec = load_spec(RATED)
    cap = StaticCapability(spec)
    assert cap.limit(0.0, "azimuth_aft").wind_speed_m_s > 10.0
    assert cap.limit(math.radians(90.0), "azimuth_aft").wind_speed_m_s == 0.0


def test_lp_and_fast_feasibility_agree():
    spec = load_spec(RATED)
    cap = StaticCapability(spec)
    for d in (20.0, 60.0, 100.0, 150.0, 250.0):
        for v in (8.0, 14.0, 22.0):
            tau = cap.environment_load(math.radians(d), v)
            s = cap.scale(tau)
            if abs(s - 1.0) > 0.01:  # away from the boundary the two tests must agree
                assert cap.held(tau) == (s >= 1.0), (d, v, s)


def test_cli_writes_outputs(tmp_path):
    out = tmp_path / "cap"
    assert main([str(RATED), "--out", str(out), "--no-level3", "--no-thesis-check"]) == 0
    data = json.loads((out / "capability.json").read_text())
    assert set(data["level1"]) == {"intact", "azimuth_aft_failed", "azimuth_fwd_failed"}
    rows = data["level1"]["intact"]
    assert [r["direction_deg"] for r in rows] == pytest.approx(np.arange(0.0, 360.0, 10.0))
    assert {"direction_deg", "wind_speed_m_s", "beaufort"} <= set(rows[0])
    for case in data["level1"]:
        assert (out / f"level1_{case}.png").stat().st_size > 1000
    assert "Level 1" in (out / "report.md").read_text()


POWER_FWD = "    power:\n      value: 1200\n"


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        ((POWER_FWD, POWER_FWD.replace("1200", "-1200")), r"azimuth_fwd\.power: must be > 0"),
        (("      unit: kW\n", "      unit: hp\n"), r"azimuth_aft\.power: unit 'hp' is not a power unit"),
        (("  azimuth_fwd:\n", "  azimuth_bow:\n"), r"thrusters\.azimuth_bow: unknown key; allowed keys"),
        ((POWER_FWD, POWER_FWD.replace("power", "rated_power")), r"azimuth_fwd\.rated_power: unknown key"),
    ],
)
def test_bad_thruster_file_is_one_line_exit_2(tmp_path, capsys, edit, match):
    text = (REPO / "config" / "thrusters" / "supply_rated.yaml").read_text()
    old, new = edit
    assert old in text
    bad = tmp_path / "bad_thrusters.yaml"
    bad.write_text(text.replace(old, new, 1))
    spec = _wind_only_spec(tmp_path, str(bad))
    assert main([str(spec), "--out", str(tmp_path / "o"), "--no-level3"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and str(bad) in err
    assert __import__("re").search(match, err), err


def test_unwritable_out_is_one_line_exit_2(tmp_path, capsys):
    spec = _wind_only_spec(tmp_path, str(REPO / "config" / "thrusters" / "supply_rated.yaml"))
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main([str(spec), "--out", str(blocker / "o"), "--no-level3"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"--out {blocker / 'o'}: cannot create the folder (Not a directory)", err


def test_missing_rating_names_unit(tmp_path, capsys):
    text = (REPO / "config" / "thrusters" / "supply_rated.yaml").read_text()
    start = text.index("    power:\n      value: 1200")
    end = text.index("    max_thrust:", start)
    bad = tmp_path / "no_power.yaml"
    bad.write_text(text[:start] + text[end:])
    assert main([str(_wind_only_spec(tmp_path, str(bad))), "--out", str(tmp_path / "o"), "--no-level3"]) == 2
    err = capsys.readouterr().err
    assert "azimuth_fwd.power: missing rating" in err


def test_bad_spec_case_is_one_line(tmp_path, capsys):
    spec = _wind_only_spec(tmp_path, str(REPO / "config" / "thrusters" / "supply_rated.yaml"))
    spec.write_text(spec.read_text() + "  cases: [intact, bow_tunnel_failed]\n")
    assert main([str(spec), "--no-level3"]) == 2
    err = capsys.readouterr().err
    assert "capability.cases: unknown case 'bow_tunnel_failed'; allowed: intact, azimuth_aft_failed" in err


def test_level3_scenario_is_the_spec_environment(tmp_path):
    """A Level 3 run is a valid scenario with the spec's files, co-linear loads and ShipX waves."""
    import yaml

    from dp_core.capability.dynamic import scenario_dict
    from dp_core.environment.wave_loads import MssWaveLoads
    from dp_core.simulate import Scenario, build

    spec = load_spec(RATED)
    path = tmp_path / "l3.yaml"
    path.write_text(yaml.safe_dump(scenario_dict(spec, math.radians(60.0), 12.0, seed=3)))
    sc = Scenario.load(path)
    env = build(sc)["environment"]
    assert isinstance(env.waves.load_model, MssWaveLoads)
    assert env.wind.params.direction_from == pytest.approx(math.radians(60.0))
    assert env.waves.params.direction_from == pytest.approx(math.radians(60.0))
    hs, tp, cur = spec.table.at_wind(12.0)
    assert env.waves.params.hs == pytest.approx(hs) and env.waves.params.tp == pytest.approx(tp)
    assert env.current.params.speed == pytest.approx(cur)
    assert sc.files["thrusters"].name == "supply_rated.yaml" and not sc.sensor_noise and sc.seed == 3


def test_polar_plot_skips_a_case_without_rows(tmp_path):
    from dp_core.capability.cli import polar_plot

    rows = [{"direction_deg": d, "wind_speed_m_s": 10.0} for d in range(0, 360, 10)]
    out = tmp_path / "p.png"
    polar_plot(out, "t", {"Level 1": rows, "Level 3": []}, np.array([5.0, 10.0, 20.0]), np.array([3, 5, 8]))
    assert out.stat().st_size > 1000


def test_failed_case_scenario_carries_the_thruster_failure(tmp_path):
    import yaml

    from dp_core.capability.dynamic import _failure, scenario_dict
    from dp_core.simulate import Scenario

    spec = load_spec(RATED)
    d = scenario_dict(spec, 0.0, 10.0, 1, faults=[_failure("azimuth_fwd", 0.0)], duration=400.0)
    path = tmp_path / "f.yaml"
    path.write_text(yaml.safe_dump(d))
    sc = Scenario.load(path)
    (f,) = sc.faults
    assert f.kind == "thruster_failure" and f.start == 0.0 and sc.duration == 400.0


def test_simulate_stop_ends_the_run_at_the_first_true():
    """``simulate(stop=...)``: the capability runs end once they have left the footprint."""
    from dp_core.simulate import Scenario, simulate

    sc = Scenario.load(REPO / "config" / "scenarios" / "exp1_linear_offset.yaml")
    full = simulate(sc, duration=20.0)
    cut = simulate(sc, duration=20.0, stop=lambda t, eta: t >= 5.0)
    assert cut.t[-1] == pytest.approx(5.0) and np.all(np.isfinite(cut.t))
    n = cut.t.size
    assert np.array_equal(cut.eta, full.eta[:n]) and full.t.size > n


def test_transient_counts_a_run_past_the_loss_limit_as_lost():
    """Footprint 1 mm, loss 2 mm: every seed leaves, is lost, stops early, never recovers."""
    import dataclasses

    from dp_core.capability.dynamic import transient

    spec = load_spec(RATED)
    l3 = dataclasses.replace(
        spec.level3,
        footprint_position=0.001,
        transient_loss=0.002,
        failure_time=150.0,
        warmup=100.0,
        transient_window=100.0,
        transient_seeds=(1,),
    )
    spec = dataclasses.replace(spec, level3=l3)
    r = transient((spec, math.radians(90.0), 5.0, "azimuth_aft"))
    (s,) = r["seeds"]
    assert r["lost"] and s["lost"] and s["recovery_position_s"] is None and r["recovery_s"] is None
    assert s["peak_position_m"] > 0.002


def _spec_copy(tmp_path: Path, old: str, new: str) -> Path:
    """The rated spec with ``old`` replaced by ``new`` and its file paths made absolute."""
    text = RATED.read_text()
    assert old in text
    text = text.replace(old, new, 1).replace("../", f"{RATED.parent.parent}/")
    text = text.replace("environments: beaufort", f"environments: {RATED.parent}/beaufort")
    bad = tmp_path / "bad_spec.yaml"
    bad.write_text(text)
    return bad


L3_LOSS = "transient_loss: {value: 20.0, unit: m"


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (L3_LOSS, L3_LOSS.replace("20.0", "4.0"),
         r"level3\.transient_loss: must be larger than footprint_position"),
        (L3_LOSS, L3_LOSS.replace("20.0", "-20.0"), r"level3\.transient_loss: must be > 0"),
        ("footprint_position: {value: 5.0, unit: m", "footprint_position: {value: 5.0, unit: furlong",
         r"level3\.footprint_position: unit 'furlong' is not a length unit"),
        ("transient_window: {value: 300.0, unit: s", "transient_window: {value: 300.0, unit: m",
         r"level3\.transient_window: unit 'm' is not a time unit"),
        ("transient_seeds: [1, 2]", "transient_seeds: [-1]",
         r"level3\.transient_seeds: must be a non-empty list of non-negative integers"),
        ("    thrusters: ../thrusters/supply_rated.yaml\n", "", r"files\.thrusters: missing required key"),
        ("cases: [intact, azimuth_aft_failed,", "cases: [intact, azimuth_stern_failed,",
         r"capability\.cases: unknown case 'azimuth_stern_failed'; allowed: intact, azimuth_aft_failed"),
    ],
)  # fmt: skip
def test_bad_spec_is_one_line_exit_2(tmp_path, capsys, old, new, match):
    """Bad capability spec: one line naming the spec file, the key and what is allowed; exit 2."""
    bad = _spec_copy(tmp_path, old, new)
    assert main([str(bad), "--out", str(tmp_path / "o"), "--no-level3", "--no-thesis-check"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and str(bad) in err
    assert __import__("re").search(match, err), err


def test_spec_copy_is_valid(tmp_path):
    """The unchanged copy loads: the bad-spec cases above fail on their edit alone."""
    spec = load_spec(_spec_copy(tmp_path, "name: supply_rated", "name: supply_rated"))
    assert spec.level3.transient_loss == 20.0 and spec.level3.transient_seeds == (1, 2)


def test_agreement_paragraph_follows_the_rows():
    """The Level 1 / Level 3 comparison names the directions from the rows, not a fixed text."""
    from dp_core.capability.dynamic import _agreement
    from dp_core.capability.static import Level1Result

    spec = load_spec(RATED)

    def l1(d, v):
        return Level1Result(d, v, 5, False, (0.0, 0.0, 0.0))

    def l3(v, pos=1.0, head=1.0):
        return {"wind_speed_m_s": v, "tried": [{"max_position_m": pos, "max_heading_deg": head}]}

    rows1 = {
        "intact": [l1(0.0, 20.0), l1(90.0, 10.0)],
        "azimuth_aft_failed": [l1(0.0, 20.0), l1(90.0, 0.0)],
    }
    rows3 = {"intact": [l3(20.0), l3(7.0)], "azimuth_aft_failed": [l3(0.0, 6.0, 1.0), l3(0.0, 0.5, 40.0)]}
    text = "\n".join(_agreement(spec, rows1, rows3))
    assert "Level 3 holds the Level 1 environment from 0 deg and is below it in the other 1 of 2" in text
    assert "Level 1 holds from 0 deg, Level 3 from no direction." in text
    assert "does not from 0 deg (at the lowest fraction: 0 deg 6.0 m, 1.0 deg)" in text
    assert "on heading alone (position within 5 m) in 1:" in text
