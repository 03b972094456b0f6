"""``dp-campaign --dry-run``: the plan of a campaign, nothing run or written."""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

import pytest
from campaign_specs import SCENARIO, write_spec

from dp_core.campaign.cli import main
from dp_core.campaign.plan import probe_cost
from dp_core.simulate import Scenario

PLAN_GRID = (
    "  grid:\n"
    "    environment.wind.direction_from: {values: [0, 45, 90], unit: deg}\n"
    "    environment.wind.mean_speed:\n"
    "      {values: [30, 40, 60], unit: kn, with: environment.wind.direction_from}\n"
)


def _spec(tmp: Path, seeds: str = "{from: 3, to: 5}", extra: str = "") -> Path:
    return write_spec(tmp, PLAN_GRID + extra, seeds=seeds, name="plan.yaml")


def test_dry_run_prints_the_plan_and_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "results"
    assert main([str(_spec(tmp_path)), "--out", str(out), "--dry-run", "--workers", "1"]) == 0
    text = capsys.readouterr().out
    assert "9 cases = 3 grid points x 3 seeds" in text
    assert "seeds: 3 (3-5)" in text
    assert "environment.wind.direction_from: 0, 45, 90 deg" in text
    assert "environment.wind.mean_speed (with environment.wind.direction_from): 30, 40, 60 kn" in text
    assert "evaluation.warmup = 10 s" in text
    assert "run length: 30 s each, 270 s of sim time in all" in text
    assert f"results folder {out}: new, all 9 cases to run" in text
    assert text.rstrip().endswith("nothing run (--dry-run)")
    assert not out.exists()
    m = re.search(
        r"estimate: ([\d.]+) s on 1 worker \(([\d.]+) s of worker time\) at the speed of a 30 s probe", text
    )
    assert m is not None, text  # 9 cases of 30 s: seconds, whatever the machine's state
    assert 0.0 < float(m.group(1)) == float(m.group(2)) < 60.0
    assert main([str(_spec(tmp_path)), "--dry-run"]) == 0  # --out is optional for a dry run


def test_dry_run_counts_the_journal_without_cutting_it(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    spec, out = _spec(tmp_path, seeds="[1]"), tmp_path / "results"
    assert main([str(spec), "--out", str(out), "--workers", "1"]) == 0
    journal = out / "journal.jsonl"
    lines = journal.read_text().splitlines()
    assert len(lines) == 3
    # two finished cases and a half-written third, as after a kill mid-write
    torn = "\n".join(lines[:2]) + "\n" + lines[2][: len(lines[2]) // 2]
    journal.write_text(torn)
    capsys.readouterr()
    assert main([str(spec), "--out", str(out), "--dry-run"]) == 0
    text = capsys.readouterr().out
    assert "2 of 3 cases journalled, 1 to run; a partial line would be dropped" in text
    assert journal.read_text() == torn  # read, not cut
    assert main([str(spec), "--out", str(out), "--workers", "1"]) == 0  # the real run resumes it
    assert sorted(json.loads(x)["case_id"] for x in journal.read_text().splitlines()) == sorted(
        json.loads(x)["case_id"] for x in lines
    )


def test_dry_run_refuses_what_the_run_refuses(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    bad = _spec(tmp_path, extra="  metrics: [no_such_metric]\n")
    assert main([str(bad), "--dry-run"]) == 2
    assert "unknown metric 'no_such_metric'" in capsys.readouterr().err
    other = tmp_path / "other"
    other.mkdir()
    (other / "campaign.json").write_text(json.dumps({"fingerprint": "not this one"}))
    assert main([str(_spec(tmp_path)), "--out", str(other), "--dry-run"]) == 2
    assert "holds results of another campaign" in capsys.readouterr().err
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main([str(_spec(tmp_path)), "--out", str(blocker / "out"), "--dry-run"]) == 2
    assert "cannot create the folder (Not a directory)" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main([str(_spec(tmp_path))])  # neither --out nor --dry-run
    assert exc.value.code == 2
    assert "--out" in capsys.readouterr().err


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_dry_run_estimate_when_the_probe_fails(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    # the first case's set point 1e308 m away overflows the control law at run time (the
    # campaign would record it as failed): the plan says so instead of estimating
    spec = tmp_path / "bad_case.yaml"
    spec.write_text(
        "campaign:\n"
        f"  scenario: {SCENARIO}\n"
        "  duration: {value: 30, unit: s}\n"
        "  seeds: [1]\n"
        "  set:\n"
        "    evaluation.warmup: {value: 10, unit: s}\n"
        "  grid:\n"
        "    setpoint.north: {values: [1.0e+308, 0], unit: m}\n"
    )
    assert main([str(spec), "--dry-run", "--workers", "2"]) == 0
    text = capsys.readouterr().out
    assert "2 cases = 2 grid points x 1 seeds" in text
    assert "estimate: none, the probe run of the first case failed (FloatingPointError" in text


def test_probe_cost_splits_the_fixed_part_from_the_loop() -> None:
    sc = Scenario.load(SCENARIO)
    probe_cost(sc, 1, 1.0)  # imports and compiled kernels loaded: the next call times only the run
    t0 = time.perf_counter()
    fixed, per_s = probe_cost(sc, 1, 20.0)  # shorter than the probe: the run's own length
    whole = time.perf_counter() - t0
    assert fixed > 0.0 and per_s > 0.0
    # the two parts make up the probe: 20 s of loop plus the fixed part
    assert fixed + 20.0 * per_s == pytest.approx(whole, rel=0.05, abs=0.005)
