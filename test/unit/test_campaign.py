"""dp-campaign: spec checking, backends, determinism, resume after SIGKILL, failures.

Every campaign here is tiny (30 s of exp6 sim time per case, a few seeds), so the
file runs in well under a minute.  Dask runs on 127.0.0.1 only; every process a test
starts is stopped by its PID (process group) in a ``finally``.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from campaign_specs import SCENARIO, write_spec

from dp_core.campaign.cli import FAILED_BASE, main
from dp_core.campaign.journal import Journal
from dp_core.campaign.spec import load_spec
from dp_core.cli import batch_main

ROOT = Path(__file__).resolve().parents[2]
CORE = ROOT / "src" / "dp_core"
TIMING = {"wall_s"}


GRID = "  grid:\n    environment.wind.direction_from: {values: [0, 90], unit: deg}\n"


def metrics_by_case(out: Path) -> dict[str, dict]:
    """case_id -> every result column but timing, from results.parquet."""
    rows = pq.read_table(out / "results.parquet").to_pylist()
    return {r["case_id"]: {k: v for k, v in r.items() if k not in TIMING} for r in rows}


def journal_lines(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "journal.jsonl").read_text().splitlines() if line.strip()]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def env_for_children() -> dict[str, str]:
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONPATH"] = os.pathsep.join([str(CORE), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env["MPLBACKEND"] = "Agg"
    return env


def group_alive(pgid: int) -> bool:
    """True while a live (not zombie) process of the session/group ``pgid`` exists."""
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    out = subprocess.run(["ps", "-o", "stat=", "-s", str(pgid)], capture_output=True, text=True).stdout
    return any(not st.startswith("Z") for st in out.split())


def stop_group(proc: subprocess.Popen) -> None:
    """Stop a child started with ``start_new_session=True`` and its children, by PID."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=10)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait(timeout=10)


# -- spec ------------------------------------------------------------------------


def test_spec_cases_cross_grid_and_seeds(tmp_path: Path) -> None:
    spec = load_spec(write_spec(tmp_path, GRID, seeds="{from: 1, to: 3}"), validate=False)
    cases = spec.cases()
    assert len(cases) == 6
    assert [(c.values, c.seed) for c in cases[:3]] == [((0,), 1), ((0,), 2), ((0,), 3)]
    assert len({c.case_id for c in cases}) == 6
    again = load_spec(write_spec(tmp_path, GRID, seeds="{from: 1, to: 3}"), validate=False)
    assert [c.case_id for c in again.cases()] == [c.case_id for c in cases]
    data = spec.scenario_mapping(spec.overrides((90,)))
    assert data["scenario"]["environment"]["wind"]["direction_from"] == {
        "value": 90,
        "unit": "deg",
        "source": "campaign grid",
    }
    assert data["scenario"]["evaluation"]["warmup"]["value"] == 10
    assert spec.scenario_data["scenario"]["environment"]["wind"]["direction_from"]["value"] == 45.0


def test_spec_seed_values_and_relative_scenario(tmp_path: Path) -> None:
    rel = os.path.relpath(SCENARIO, tmp_path)
    p = tmp_path / "rel.yaml"
    p.write_text(
        f"campaign:\n  scenario: {rel}\n  seeds: {{values: [4, 2]}}\n"
        "  set: {evaluation.warmup: {value: 10, unit: s}}\n  duration: {value: 30, unit: s}\n"
    )
    spec = load_spec(p)
    assert spec.scenario_path == SCENARIO.resolve()
    assert spec.seeds == (4, 2)
    assert spec.grid == ()


BAD = {
    "unknown_key": ("  gird: {}\n", "campaign.gird: unknown key; allowed keys"),
    "unknown_scenario_path": (
        "  grid:\n    environment.wnd.direction_from: {values: [0], unit: deg}\n",
        "campaign.grid.environment.wnd.direction_from: unknown scenario path",
    ),
    "unknown_leaf": (
        "  grid:\n    environment.wind.speeed: {values: [1], unit: m/s}\n",
        "campaign.grid.environment.wind.speeed: scenario exp6_full_environment_noise.yaml rejects "
        "environment.wind.speeed=1: scenario.environment.wind.speeed: unknown key; allowed keys",
    ),
    "wrong_unit": (
        "  grid:\n    environment.wind.direction_from: {values: [0, 90], unit: m}\n",
        "campaign.grid.environment.wind.direction_from: unit 'm' is not an angle unit; "
        "allowed units: rad, deg",
    ),
    "missing_unit": (
        "  grid:\n    environment.waves.hs: {values: [2, 4]}\n",
        "campaign.grid.environment.waves.hs: needs a unit",
    ),
    "empty_grid": ("  grid: {}\n", "campaign.grid: empty"),
    "seed_in_grid": (
        "  grid:\n    seed: {values: [1, 2]}\n",
        "campaign.grid.seed: each case's seed comes from campaign.seeds; give the seeds there",
    ),
    "duration_in_grid_and_campaign": (
        "  grid:\n    duration: {values: [40, 50], unit: s}\n",
        "campaign.grid.duration: campaign.duration replaces the scenario's in every case",
    ),
    "empty_values": (
        "  grid:\n    environment.waves.hs: {values: [], unit: m}\n",
        "campaign.grid.environment.waves.hs.values: must be a non-empty list",
    ),
    "bad_choice": (
        "  grid:\n    controller_type: {values: [lqg, mpc]}\n",
        "controller_type: must be one of lqg, pid",
    ),
    "unknown_metric": (
        "  metrics: [horizontal_max_mm]\n",
        "campaign.metrics: unknown metric 'horizontal_max_mm'",
    ),
    "controller_type_without_its_file": (
        "  grid:\n    controller_type: {values: [lqg, pid]}\n",
        "scenario.files.controller: lqg.yaml is a controller file of type 'lqg', but controller_type "
        "is 'pid'; give one of type 'pid' (in a campaign grid, pair files.controller with "
        "controller_type: `with: controller_type`)",
    ),
    "dt_not_dividing_the_control_period": (
        "  grid:\n    dt: {values: [0.05, 0.03], unit: s}\n",
        "campaign.grid.dt: scenario exp6_full_environment_noise.yaml rejects dt=0.03: scenario.dt: "
        "controller period 0.1 s must be a multiple of dt 0.03 s",
    ),
    "fault_after_the_end": (
        "  grid:\n    faults:\n      values:\n        - []\n"
        "        - [{kind: gyro_dropout, start: {value: 40, unit: s}, duration: {value: 5, unit: s}}]\n",
        "campaign.duration: faults[0] (gyro_dropout) starts at 40 s, at or after the end of the run "
        "(30 s): it would never act (with faults=",
    ),
    "with_unknown_key": (
        "  grid:\n    environment.waves.hs: {values: [2, 4], unit: m}\n"
        "    environment.waves.tp: {values: [8, 10], unit: s, with: environment.waves.h}\n",
        "campaign.grid.environment.waves.tp.with: 'environment.waves.h' is not a grid key; "
        "grid keys: environment.waves.hs, environment.waves.tp",
    ),
    "with_itself": (
        "  grid:\n    environment.waves.tp: {values: [8, 10], unit: s, with: environment.waves.tp}\n",
        "campaign.grid.environment.waves.tp.with: names the key itself",
    ),
    "with_a_paired_key": (
        "  grid:\n    environment.waves.hs: {values: [2, 4], unit: m}\n"
        "    environment.waves.tp: {values: [8, 10], unit: s, with: environment.waves.hs}\n"
        "    environment.wind.mean_speed: {values: [20, 40], unit: kn, with: environment.waves.tp}\n",
        "campaign.grid.environment.wind.mean_speed.with: 'environment.waves.tp' is itself paired with "
        "'environment.waves.hs'; pair with 'environment.waves.hs'",
    ),
    "with_other_length": (
        "  grid:\n    environment.waves.hs: {values: [2, 4], unit: m}\n"
        "    environment.waves.tp: {values: [8, 10, 12], unit: s, with: environment.waves.hs}\n",
        "campaign.grid.environment.waves.tp.with: 3 values, but 'environment.waves.hs' has 2",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_spec_one_line_exit_2_nothing_started(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    body, expected = BAD[case]
    spec = write_spec(tmp_path, body)
    out = tmp_path / "out"
    assert main([str(spec), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert str(spec) in err[0]
    assert expected in err[0], err[0]
    assert not out.exists()


@pytest.mark.parametrize("value", ["two", "0", ""])
def test_bad_thread_count_in_environment_exit_2(
    value: str, tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", value)
    out = tmp_path / "out"
    assert main([str(write_spec(tmp_path)), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "OPENBLAS_NUM_THREADS" in err[0] and "integer >= 1" in err[0], err
    assert not out.exists()


def test_bad_seeds_and_missing_scenario(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    spec = write_spec(tmp_path, seeds="{from: 5, to: 3}")
    assert main([str(spec), "--out", str(tmp_path / "o")]) == 2
    assert "campaign.seeds: empty" in capsys.readouterr().err
    p = tmp_path / "missing.yaml"
    p.write_text("campaign:\n  scenario: nowhere/exp9.yaml\n  seeds: [1]\n")
    assert main([str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{p}: campaign.scenario: file not found: nowhere/exp9.yaml" in err[0]
    assert not (tmp_path / "o").exists()


def test_unwritable_out_exit_2_nothing_started(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main([str(write_spec(tmp_path)), "--out", str(blocker / "out"), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: --out {blocker / 'out'}: cannot create the folder (Not a directory)"], err


def test_unreachable_scheduler_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    spec = write_spec(tmp_path, seeds="[1]")
    port = free_port()  # nothing listens there
    out = tmp_path / "out"
    rc = main(
        [str(spec), "--out", str(out), "--scheduler", f"tcp://127.0.0.1:{port}", "--connect-timeout", "2"]
    )
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}" in err[0], err
    assert not out.exists()


def test_out_dir_of_another_campaign_rejected(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "campaign.json").write_text(json.dumps({"fingerprint": "0123"}))
    assert main([str(write_spec(tmp_path, seeds="[1]")), "--out", str(out)]) == 2
    assert "holds results of another campaign" in capsys.readouterr().err


# -- running ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """The 4-case grid campaign (2 wind directions x 2 seeds) on the local pool with 2 workers."""
    tmp = tmp_path_factory.mktemp("ref")
    spec = write_spec(tmp, GRID + "  metrics: [horizontal_max_m, peak_fraction]\n")
    out = tmp / "out"
    assert main([str(spec), "--out", str(out), "--workers", "2"]) == 0
    return spec, metrics_by_case(out)


def test_results_table_report_and_figures(reference: tuple[Path, dict]) -> None:
    spec, rows = reference
    out = spec.parent / "out"
    assert len(rows) == 4
    table = pq.read_table(out / "results.parquet")
    cols = table.column_names
    for c in ("case", "seed", "environment.wind.direction_from", "wall_s", "status", "error"):
        assert c in cols
    for m in ("horizontal_max_m", "horizontal_rms_m", "horizontal_p95_m", "heading_max_deg", "peak_fraction"):
        assert m in cols
    assert table.schema.field("environment.wind.direction_from").metadata == {b"unit": b"deg"}
    assert all(r["status"] == "ok" for r in rows.values())
    assert (out / "results.csv").read_text().count("\n") == 5
    report = (out / "report.md").read_text()
    assert "cases: 4, ok 4, failed 0" in report
    assert (out / "figures" / "dist_horizontal_max_m.png").stat().st_size > 1000
    assert (out / "figures" / "horizontal_max_m_vs_environment_wind_direction_from.png").exists()
    # a different wind direction gives a different run
    a = {(r["environment.wind.direction_from"], r["seed"]): r["horizontal_rms_m"] for r in rows.values()}
    assert a[(0, 1)] != a[(90, 1)]


def test_same_metrics_with_one_worker(reference: tuple[Path, dict], tmp_path: Path) -> None:
    spec, rows = reference
    out = tmp_path / "out1"
    assert main([str(spec), "--out", str(out), "--workers", "1"]) == 0
    assert metrics_by_case(out) == rows


def test_same_metrics_on_dask_local_cluster(reference: tuple[Path, dict], tmp_path: Path) -> None:
    spec, rows = reference
    out = tmp_path / "outd"
    assert main([str(spec), "--out", str(out), "--cluster", "local", "--workers", "2"]) == 0
    assert metrics_by_case(out) == rows


def _worker_state() -> tuple[bool, bool, bool, int]:
    """In a Dask worker: simulator imported before any case, profiler on, fast event-loop
    ticks, BLAS threads."""
    import dask
    import threadpoolctl

    tick = dask.config.get("distributed.admin.tick.interval")
    return (
        "dp_core.simulate" in sys.modules,
        bool(dask.config.get("distributed.worker.profile.enabled")),
        tick in ("20ms", 0.02),
        max(p["num_threads"] for p in threadpoolctl.threadpool_info()),
    )


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="workers are forked on Linux only")
def test_local_cluster_workers_forked_without_profiler(tmp_path: Path) -> None:
    """LocalCluster workers start from the validated parent (simulator loaded), quietly; config restored."""
    import dask

    from dp_core.campaign.backends import DaskBackend

    load_spec(write_spec(tmp_path))  # imports the simulator and loads its kernels, as dp-campaign does
    before = dask.config.get("distributed.worker.profile.enabled")
    backend = DaskBackend(None, workers=1, connect_timeout=30.0)
    backend.start()
    try:
        states = list(backend.client.run(_worker_state).values())
    finally:
        backend.close()
    assert states == [(True, False, False, 1)]  # one BLAS thread, though forked from this process
    assert dask.config.get("distributed.worker.profile.enabled") == before


_BLAS_THREADS = (
    "import numpy, threadpoolctl\n"
    "from dp_core.campaign.worker import init_worker\n"
    "from dp_core.campaign.spec import load_spec\n"
    "import sys\n"
    "init_worker(load_spec(sys.argv[1]))\n"
    "print(max(p['num_threads'] for p in threadpoolctl.threadpool_info()))\n"
)


@pytest.mark.parametrize(("user_value", "expected"), [(None, "1"), ("2", "2")])
def test_pool_worker_one_blas_thread_unless_user_chose(
    user_value: str | None, expected: str, tmp_path: Path
) -> None:
    """A pool worker runs one BLAS thread (as Dask's nanny asks); a count in the environment is kept."""
    env = {
        k: v
        for k, v in env_for_children().items()
        if k not in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
    }
    if user_value is not None:
        env["OPENBLAS_NUM_THREADS"] = user_value
    out = subprocess.run(
        [sys.executable, "-c", _BLAS_THREADS, str(write_spec(tmp_path))],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    assert out.stdout.split()[-1] == expected


def test_real_dask_scheduler_and_two_workers(reference: tuple[Path, dict], tmp_path: Path) -> None:
    """``dask scheduler`` + two ``dask worker`` processes on loopback, as docs/campaigns.md says."""
    spec, rows = reference
    dask = Path(sys.executable).with_name("dask")
    port = free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = env_for_children()
    procs: list[subprocess.Popen] = []
    log = tmp_path / "dask.log"
    try:
        with open(log, "w") as fh:
            procs.append(
                subprocess.Popen(
                    [str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                    env=env,
                    stdout=fh,
                    stderr=subprocess.STDOUT,
                    start_new_session=True,
                )
            )
            for i in range(2):
                procs.append(
                    subprocess.Popen(
                        [
                            str(dask),
                            "worker",
                            addr,
                            "--host",
                            "127.0.0.1",
                            "--no-dashboard",
                            "--nworkers",
                            "1",
                            "--nthreads",
                            "1",
                            "--name",
                            f"w{i}",
                        ],
                        env=env,
                        stdout=fh,
                        stderr=subprocess.STDOUT,
                        start_new_session=True,
                    )
                )
        out = tmp_path / "outs"
        rc = main([str(spec), "--out", str(out), "--scheduler", addr, "--connect-timeout", "30"])
        assert rc == 0, log.read_text()[-2000:]
        assert metrics_by_case(out) == rows
        workers = {r["worker"] for r in journal_lines(out)}
        assert len(workers) >= 1
    finally:
        for p in reversed(procs):
            stop_group(p)


def test_failing_case_recorded_and_counted(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    # a set point 1e308 m away passes every check at load; the control law's force overflows
    spec = write_spec(
        tmp_path,
        "  grid:\n    setpoint.north: {values: [0, 1.0e+308], unit: m}\n  metrics: [horizontal_max_m]\n",
        seeds="[1, 2]",
    )
    out = tmp_path / "out"
    rc = main([str(spec), "--out", str(out), "--workers", "2"])
    assert rc == FAILED_BASE + 2
    rows = pq.read_table(out / "results.parquet").to_pylist()
    failed = [r for r in rows if r["status"] == "failed"]
    assert [r["setpoint.north"] for r in failed] == [1e308, 1e308]
    assert all("non-finite force" in r["error"] and "\n" not in r["error"] for r in failed)
    assert all(r["status"] == "ok" and r["horizontal_max_m"] > 0 for r in rows if r["setpoint.north"] == 0)
    assert "## Failed cases" in (out / "report.md").read_text()
    assert "2 failed" in capsys.readouterr().err


def test_half_written_journal_line_reruns_that_case(reference: tuple[Path, dict], tmp_path: Path) -> None:
    spec, rows = reference
    out = tmp_path / "outh"
    shutil.copytree(spec.parent / "out", out)  # the finished reference campaign
    lines = (out / "journal.jsonl").read_bytes().splitlines(keepends=True)
    torn = json.loads(lines[-1])["case_id"]
    kept = [json.loads(x) for x in lines[:-1]]
    (out / "journal.jsonl").write_bytes(b"".join(lines[:-1]) + lines[-1][: len(lines[-1]) // 2])
    assert main([str(spec), "--out", str(out), "--workers", "2"]) == 0
    after = journal_lines(out)
    assert [r["case_id"] for r in after].count(torn) == 1
    assert after[: len(kept)] == kept  # nothing else recomputed
    assert len(after) == 4
    assert metrics_by_case(out) == rows


def test_journal_skips_torn_line_in_the_middle(tmp_path: Path) -> None:
    p = tmp_path / "journal.jsonl"
    p.write_text(
        '{"case_id": "a", "status": "ok"}\n{"case_id": "b", "sta\n{"case_id": "c", "status": "ok"}\n'
    )
    j = Journal(p)
    assert sorted(j.load()) == ["a", "c"]
    assert j.dropped_partial


def test_resume_after_sigkill_runs_every_case_once(tmp_path: Path) -> None:
    spec = write_spec(tmp_path, GRID + "  metrics: [horizontal_max_m]\n", seeds="{from: 1, to: 4}")  # 8 cases
    out = tmp_path / "outk"
    cmd = [sys.executable, "-m", "dp_core.campaign", str(spec), "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(
        cmd, env=env_for_children(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True
    )
    journal = out / "journal.jsonl"
    try:
        while proc.poll() is None:  # wait for the first finished cases, then kill mid-run
            if journal.exists() and journal.read_bytes().count(b"\n") >= 2:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        # the pool's workers stop with their parent (PR_SET_PDEATHSIG), not left waiting for work
        for _ in range(200):
            if not group_alive(proc.pid):
                break
            time.sleep(0.05)
        assert not group_alive(proc.pid), "pool workers outlived the killed campaign process"
    finally:
        stop_group(proc)  # the pool's worker processes are in the same group
    before = journal_lines(out)
    assert 2 <= len(before) < 8
    rc = subprocess.run(cmd, env=env_for_children(), capture_output=True, timeout=300)
    assert rc.returncode == 0, rc.stderr.decode()[-2000:]
    after = journal_lines(out)
    ids = [r["case_id"] for r in after]
    assert len(ids) == len(set(ids)) == 8, "every case exactly once"
    assert set(ids) == {c.case_id for c in load_spec(spec).cases()}
    assert after[: len(before)] == before, "journalled cases were not recomputed"
    assert f"{len(before)} from the journal, {8 - len(before)} run now" in rc.stderr.decode()
    assert len(pq.read_table(out / "results.parquet")) == 8


# -- dp-batch --seed ----------------------------------------------------------------


def scenario_copy(tmp: Path, name: str, seed: int) -> Path:
    """exp6 with absolute file names, a 10 s warm-up and ``seed``."""
    text = SCENARIO.read_text().replace("seed: 6", f"seed: {seed}")
    text = text.replace("warmup: {value: 300.0, unit: s}", "warmup: {value: 10.0, unit: s}")
    for part in ("vessel", "thrusters", "sensors", "controller"):
        text = text.replace(f"../{part}/", f"{SCENARIO.parents[1]}/{part}/")
    p = tmp / name
    p.write_text(text)
    return p


def test_dp_batch_seed_writes_metrics_like_the_scenario_seed(tmp_path: Path) -> None:
    base = scenario_copy(tmp_path, "exp6_seed6.yaml", 6)
    out = tmp_path / "b"
    assert batch_main([str(base), "--seed", "7", "--duration", "20", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    for k in ("horizontal_max_m", "horizontal_rms_m", "horizontal_p95_m", "heading_max_deg", "peak_fraction"):
        assert k in m
    # the same scenario file with seed: 7 written into it gives the same run
    copy = scenario_copy(tmp_path, "exp6_seed7.yaml", 7)
    assert batch_main([str(copy), "--duration", "20", "--out", str(tmp_path / "c")]) == 0
    m2 = json.loads((tmp_path / "c" / "metrics.json").read_text())
    timing = {"wall_seconds", "realtime_factor"}
    assert {k: v for k, v in m.items() if k not in timing} == {k: v for k, v in m2.items() if k not in timing}
    assert batch_main([str(base), "--duration", "20", "--out", str(tmp_path / "d")]) == 0
    m3 = json.loads((tmp_path / "d" / "metrics.json").read_text())
    assert m3["horizontal_rms_m"] != m["horizontal_rms_m"]
    with pytest.raises(SystemExit) as exc:
        batch_main([str(base), "--seed", "-1", "--out", str(tmp_path / "e")])
    assert exc.value.code == 2


@pytest.mark.parametrize(
    ("duration", "expected"),
    [
        ("-5", "--duration: duration must be finite and at least 10 time steps (0.5 s), got -5 s"),
        ("0", "at least 10 time steps"),
        ("nan", "got nan s"),
        ("5", "--duration: 5 s leaves nothing after the scenario's 10 s warm-up"),
        ("1e12", "the recorded series would take"),
        ("20", "--duration: faults[0] (gyro_dropout) starts at 25 s, at or after the end of the run (20 s)"),
    ],
)
def test_dp_batch_bad_duration_one_line_exit_2(
    duration: str, expected: str, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    base = scenario_copy(tmp_path, "exp6_seed6.yaml", 6)
    faulty = tmp_path / "faulty.yaml"  # derived: the copy plus a fault at 25 s
    faulty.write_text(
        f"scenario:\n  base: {base}\n  faults:\n"
        "    - {kind: gyro_dropout, start: {value: 25, unit: s}, duration: {value: 5, unit: s}}\n"
    )
    out = tmp_path / "b"
    scenario = faulty if "faults[0]" in expected else base
    assert batch_main([str(scenario), "--duration", duration, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0], err
    assert not out.exists()


def test_dp_batch_unwritable_out_one_line_exit_2_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    import dp_core.cli

    base = scenario_copy(tmp_path, "exp6_seed6.yaml", 6)
    monkeypatch.setattr(dp_core.cli, "simulate", lambda *a, **k: pytest.fail("ran before --out was checked"))
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert batch_main([str(base), "--duration", "20", "--out", str(blocker / "b")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: --out {blocker / 'b'}: cannot create the folder (Not a directory)"], err


SEA_STATES = (
    "  grid:\n"
    "    environment.wind.direction_from: {values: [0, 90], unit: deg}\n"
    "    environment.waves.hs: {values: [2, 3, 4], unit: m}\n"
    "    environment.waves.tp: {values: [8, 10, 10], unit: s, with: environment.waves.hs}\n"
)


def test_paired_axes_go_one_to_one(tmp_path: Path) -> None:
    spec = load_spec(write_spec(tmp_path, SEA_STATES, seeds="[1]"), validate=False)
    assert [a.linked for a in spec.grid] == [None, None, "environment.waves.hs"]
    assert spec.combinations() == [
        (0, 2, 8),
        (0, 3, 10),
        (0, 4, 10),
        (90, 2, 8),
        (90, 3, 10),
        (90, 4, 10),
    ]
    data = spec.scenario_mapping(spec.overrides((90, 4, 10)))["scenario"]["environment"]["waves"]
    assert (data["hs"]["value"], data["tp"]["value"]) == (4, 10)
    # without pairing the same values are crossed, and a repeated value is an error there
    crossed = load_spec(write_spec(tmp_path, SEA_STATES.replace(", with: environment.waves.hs", "").replace(
        "[8, 10, 10]", "[8, 10]"), seeds="[1]"), validate=False)  # fmt: skip
    assert len(crossed.combinations()) == 12


def test_lqg_and_pid_paired_with_their_files(tmp_path: Path) -> None:
    body = (
        "  grid:\n    controller_type: {values: [lqg, pid]}\n"
        f"    files.controller: {{values: [{ROOT}/config/controller/lqg.yaml, "
        f"{ROOT}/config/controller/pid.yaml], with: controller_type}}\n"
        "  metrics: [horizontal_max_m]\n"
    )
    out = tmp_path / "out"
    assert main([str(write_spec(tmp_path, body, seeds="[1]")), "--out", str(out), "--workers", "2"]) == 0
    rows = pq.read_table(out / "results.parquet").to_pylist()
    assert [(r["controller_type"], Path(r["files.controller"]).name) for r in rows] == [
        ("lqg", "lqg.yaml"),
        ("pid", "pid.yaml"),
    ]
    assert all(r["status"] == "ok" for r in rows)
    assert rows[0]["horizontal_max_m"] != rows[1]["horizontal_max_m"]
    meta = json.loads((out / "campaign.json").read_text())
    assert meta["grid"]["files.controller"]["with"] == "controller_type"
    # one table per independent axis; the paired file is a column of it, not a second table
    report = (out / "report.md").read_text()
    assert "## Against `controller_type`" in report
    assert "## Against `files.controller`" not in report
    assert "| controller_type | files.controller (paired) | horizontal_max_m |" in report
    row = next(line for line in report.splitlines() if line.startswith("| pid |"))
    assert row.split(" | ")[1].endswith("pid.yaml")
    assert f"{rows[1]['horizontal_max_m']:.3g} / {rows[1]['horizontal_max_m']:.3g}" in row


def test_shipped_example_specs_are_valid() -> None:
    spec = load_spec(ROOT / "config" / "campaigns" / "exp6_wind_directions.yaml")
    assert spec.grid_keys == ("environment.wind.direction_from",)
    assert len(spec.cases()) == 80
    pair = load_spec(ROOT / "config" / "campaigns" / "exp6_lqg_vs_pid.yaml")
    assert [Path(f).name for _, f in pair.combinations()] == ["lqg.yaml", "pid.yaml"]
    assert len(pair.cases()) == 40


FAULTS = (
    "  grid:\n    faults:\n      values:\n        - []\n"
    "        - [{kind: thruster_failure, start: {value: 12, unit: s}, thruster: azimuth_aft,\n"
    "            mode: zero_thrust}]\n"
    "  metrics: [horizontal_max_m]\n"
)


def test_grid_over_a_faults_list(tmp_path: Path) -> None:
    spec = write_spec(tmp_path, FAULTS, seeds="[1]")
    out = tmp_path / "out"
    assert main([str(spec), "--out", str(out), "--workers", "2"]) == 0
    rows = pq.read_table(out / "results.parquet").to_pylist()
    assert json.loads(rows[0]["faults"]) == []
    assert json.loads(rows[1]["faults"])[0]["kind"] == "thruster_failure"
    assert rows[0]["horizontal_max_m"] != rows[1]["horizontal_max_m"]


def test_bad_fault_in_grid_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    spec = write_spec(tmp_path, FAULTS.replace("thruster_failure", "thruster_meltdown"), seeds="[1]")
    assert main([str(spec), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{spec}: campaign.grid.faults: " in err[0], err
    assert not (tmp_path / "o").exists()


def test_local_pool_starts_no_more_processes_than_cases(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from dp_core.campaign import backends

    sizes: list[int] = []
    real = backends.ProcessPoolExecutor

    def recording(*args, **kwargs):
        sizes.append(kwargs["max_workers"])
        return real(*args, **kwargs)

    monkeypatch.setattr(backends, "ProcessPoolExecutor", recording)
    spec = load_spec(write_spec(tmp_path, seeds="[1]"))
    got: list[dict] = []
    backends.LocalPool(8).run(spec, spec.cases(), got.append)
    assert sizes == [1] and [r["status"] for r in got] == ["ok"]
    backends.LocalPool(8).run(spec, [], got.append)  # nothing left (a finished campaign resumed)
    assert sizes == [1] and len(got) == 1


def test_local_cluster_starts_no_more_workers_than_cases_left(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from dp_core.campaign import backends

    sizes: list[int | None] = []

    class Recording(backends.DaskBackend):
        def start(self) -> None:  # the size it was given; no cluster started
            sizes.append(self.workers)
            raise backends.BackendError("stopped by the test")

    monkeypatch.setattr(backends, "DaskBackend", Recording)
    spec = write_spec(tmp_path, seeds="[1, 2, 3]")
    out = tmp_path / "out"
    assert main([str(spec), "--out", str(out), "--cluster", "local", "--workers", "8"]) == 2
    assert main([str(spec), "--out", str(out), "--cluster", "local", "--workers", "2"]) == 2
    # two of three cases journalled: one left
    assert main([str(spec), "--out", str(out), "--workers", "1"]) == 0
    journal = out / "journal.jsonl"
    journal.write_text("".join(journal.read_text().splitlines(keepends=True)[:2]))
    assert main([str(spec), "--out", str(out), "--cluster", "local", "--workers", "8"]) == 2
    assert sizes == [3, 2, 1]
