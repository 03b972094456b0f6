"""``make robustness``: the storm population and the exp6 fault cases (issue 11).

Storms: exp5 and exp6 over held-out seeds (default 1001-1500; the allocation was tuned
on exp6 seeds 1-50) with the campaign runner (``dp_core.campaign``, local pool of
``--workers`` processes; resumable: a killed run continues where it stopped), each run
``--duration`` s including the scenario's 300 s warm-up.  Per scenario: losses (max
horizontal error over the whole run > 50 m), the fraction of seeds within 10 m and
5 deg after the warm-up, and p50/p95/p99/max of the maximum horizontal and heading
errors.

Faults: every ``config/scenarios/faults/exp6_*.yaml`` in the batch simulator, beside the
fault-free exp6 run of the same seed: max horizontal/heading error during and after the
fault, recovery time, largest estimate step, and pass/fail against the goals of the
issue.

Sweep (with the faults, unless ``--no-sweep``): the fault cases moved to other starts
on held-out seeds (``SWEEP_*``), the count meeting each goal and the worst run; and DP
engaged on a drifting vessel, the GPS or the gyro out from the start (``STARTUP_*``).

Graph (``--graph``): the issue's fault cases again in the node graph, one OS process per
node (``dp_vessel_sim.graph.run_graph``, ``--graph-rtf``), from the same files, beside a
fault-free graph run of the same seed; the controller kill and restart is a real
SIGKILL of the controller process and a new one started with the same arguments
(taking over from ``/dp/thrusters/state``).  Errors from the monitor's ground truth
(``/dp/vessel/odom``), estimate steps from the bag's ``/dp/controller/estimate``.  Needs
the workspace environment (``make robustness`` runs it there).

Writes ``results/robustness.json`` and ``results/robustness.md``.

    python tools/robustness.py [--seeds 500] [--first 1001] [--duration 900] [--workers 2]
                               [--storms-only | --faults-only] [--no-sweep] [--graph [--graph-only]]
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src" / "dp_core"))

from robustness_report import write_report  # noqa: E402

from dp_core.simulate import Scenario, simulate  # noqa: E402

SCENARIOS = REPO / "config" / "scenarios"
STORMS = ("exp5_full_environment", "exp6_full_environment_noise")
FAULT_DIR = SCENARIOS / "faults"
LOSS_M = 50.0
BOUND_M, BOUND_DEG = 10.0, 5.0
# Goals of issue 11 per fault case (max horizontal m, max heading deg), or "reference":
# no visible effect, < 1 m (and 1 deg) more than the fault-free run.
GOALS = {
    "gyro_dropout": (10.0, 10.0),
    "gps_dropout": (20.0, math.inf),
    "gps_freeze": (20.0, math.inf),  # no goal in the issue: taken as the GPS dropout's
    "heading_spike": "reference",
    "wrong_frame": "reference",
    "gps_jump": "reference",
    "thruster_aft_zero": (20.0, math.inf),
    "thruster_fwd_zero": (20.0, math.inf),
    "thruster_aft_stuck": (20.0, math.inf),
    "thruster_fwd_stuck": (20.0, math.inf),
    "controller_restart_takeover": (10.0, math.inf),
}


# -- storms ------------------------------------------------------------------------
def run_storms(
    names, first: int, n: int, duration: float, workers: int, out_root: Path, run: bool = True
) -> dict:
    """Run each storm scenario over seeds first..first+n-1 with the campaign runner
    (``run=False``: summarise what the campaign folders already hold)."""
    from dp_core.campaign.backends import LocalPool
    from dp_core.campaign.journal import Journal
    from dp_core.campaign.runner import run_campaign
    from dp_core.campaign.spec import load_spec

    out = {}
    for name in names:
        d = out_root / name
        d.mkdir(parents=True, exist_ok=True)
        spec_file = d / "spec.yaml"
        spec_file.write_text(
            "campaign:\n"
            f"  name: robustness_{name}\n"
            f"  scenario: {SCENARIOS / (name + '.yaml')}\n"
            f"  duration: {{value: {duration:g}, unit: s}}\n"
            f"  seeds: {{from: {first}, to: {first + n - 1}}}\n"
            "  metrics: [horizontal_max_m, heading_max_deg, horizontal_max_run_m]\n"
        )
        spec = load_spec(spec_file)
        t0 = time.perf_counter()
        if run:
            with LocalPool(workers) as backend:
                run_campaign(spec, d, backend, stream=sys.stderr)
        recs = [r for r in Journal(d / "journal.jsonl").load().values() if r["seed"] in spec.seeds]
        out[name] = summarise_storm(recs, duration, time.perf_counter() - t0)
        out[name]["requested_seeds"] = n
    return out


def _pcts(x: np.ndarray) -> dict:
    return {
        "p50": float(np.percentile(x, 50)),
        "p95": float(np.percentile(x, 95)),
        "p99": float(np.percentile(x, 99)),
        "max": float(np.max(x)),
    }


def summarise_storm(recs: list[dict], duration: float, wall: float) -> dict:
    ok = [r for r in recs if r["status"] == "ok"]
    h = np.array([r["metrics"]["horizontal_max_m"] for r in ok])
    d = np.array([r["metrics"]["heading_max_deg"] for r in ok])
    run_h = np.array([r["metrics"]["horizontal_max_run_m"] for r in ok])
    within = (h <= BOUND_M) & (d <= BOUND_DEG)
    seeds = sorted(r["seed"] for r in ok)
    return {
        "seeds": len(ok),
        "seed_range": [seeds[0], seeds[-1]] if seeds else [],
        "failed_runs": len(recs) - len(ok),
        "duration_s": duration,
        "losses": int(np.sum(run_h > LOSS_M)),
        "lost_seeds": sorted(int(r["seed"]) for r, x in zip(ok, run_h, strict=True) if x > LOSS_M),
        "within_bounds_fraction": float(np.mean(within)),
        "beyond_10m_fraction": float(np.mean(h > BOUND_M)),
        "beyond_5deg_fraction": float(np.mean(d > BOUND_DEG)),
        "max_horizontal_m": _pcts(h),
        "max_heading_deg": _pcts(d),
        "outside_seeds": sorted(int(r["seed"]) for r, w in zip(ok, within, strict=True) if not w),
        "wall_s": wall,
    }


# -- faults -------------------------------------------------------------------------
RESTART_AT, RESTART_DURATION = 500.0, 900.0  # as the fault cases


def _series(path: Path, restart: str = "") -> dict:
    sc = Scenario.load(path)
    faults = sc.faults
    if restart:  # the controller object replaced mid-run (batch stand-in for a kill + restart)
        from dp_core.faults import Fault

        r = simulate(sc, duration=RESTART_DURATION, restart_at=RESTART_AT, takeover=restart == "takeover")
        faults = (Fault(f"controller_restart ({restart})", RESTART_AT, 0.0),)
    else:
        r = simulate(sc)
    e = r.error_ned
    return {
        "name": sc.name,
        "faults": faults,
        "warmup": sc.warmup,
        "t": r.t,
        "h": np.hypot(e[:, 0], e[:, 1]),
        "d": np.degrees(np.abs(e[:, 2])),
        "step": np.r_[0.0, np.hypot(*np.diff(r.eta_hat[:, :2], axis=0).T)],
    }


def fault_row(case: str, run: dict, ref: dict) -> dict:
    f = run["faults"][0]
    t, h, d = run["t"], run["h"], run["d"]
    during = (t >= f.start) & (t < f.end)
    after = t >= f.end
    normal = (t >= run["warmup"]) & (t < f.start)
    envelope = float(ref["h"][(ref["t"] >= run["warmup"]) & (ref["t"] < f.start)].max()) + 1.0
    # recovery: from the fault's end until the error stays inside the fault-free envelope
    rec = math.nan
    if after.any():
        out_idx = np.flatnonzero(after & (h > envelope))
        rec = 0.0 if out_idx.size == 0 else float(t[out_idx[-1]] - f.end)
        if out_idx.size and out_idx[-1] == len(t) - 1:
            rec = math.inf
    sel = t >= f.start
    ref_sel = ref["t"] >= f.start
    row = {
        "case": case,
        "mode": "batch",
        "fault": f.label,
        "max_horizontal_m": float(h[sel].max()),
        "max_heading_deg": float(d[sel].max()),
        "during_max_horizontal_m": float(h[during].max()) if during.any() else math.nan,
        "during_max_heading_deg": float(d[during].max()) if during.any() else math.nan,
        "after_max_horizontal_m": float(h[after].max()) if after.any() else math.nan,
        "after_max_heading_deg": float(d[after].max()) if after.any() else math.nan,
        "before_max_horizontal_m": float(h[normal].max()),
        "reference_max_horizontal_m": float(ref["h"][ref_sel].max()),
        "reference_max_heading_deg": float(ref["d"][ref_sel].max()),
        "recovery_time_s": rec,
        "largest_estimate_step_m": float(run["step"][sel].max()),
    }
    goal = GOALS.get(case)
    if goal == "reference":
        row["goal"] = "< fault-free + 1 m / 1 deg"
        row["pass"] = bool(
            row["max_horizontal_m"] < row["reference_max_horizontal_m"] + 1.0
            and row["max_heading_deg"] < row["reference_max_heading_deg"] + 1.0
        )
    elif goal is not None:
        gh, gd = goal
        row["goal"] = f"< {gh:g} m" + ("" if math.isinf(gd) else f", < {gd:g} deg")
        row["pass"] = bool(row["max_horizontal_m"] < gh and row["max_heading_deg"] < gd)
    else:
        row["goal"], row["pass"] = "-", None
    return row


def _fault_job(job: str) -> tuple[str, dict]:
    path, _, restart = job.partition("#")
    return job, _series(Path(path), restart)


def run_faults(workers: int) -> list[dict]:
    """Every shipped exp6 fault case and the fault-free run, on a pool of ``workers``."""
    files = sorted(FAULT_DIR.glob("exp6_*.yaml"))
    ref_file = SCENARIOS / "exp6_full_environment_noise.yaml"
    duration = Scenario.load(files[0]).duration
    jobs = [str(f) for f in files]
    restarts = [f"{ref_file}#takeover", f"{ref_file}#cold"]
    with Pool(workers) as pool:  # seam: the campaign runner returns metrics, not time series
        res = dict(pool.map(_fault_job, jobs + restarts))
        ref = _series_ref(ref_file, duration)
    rows = [fault_row(Path(p).stem.removeprefix("exp6_"), res[p], ref) for p in jobs]
    rows += [fault_row("controller_restart_" + j.partition("#")[2], res[j], ref) for j in restarts]
    return rows


def _series_ref(path: Path, duration: float, seed: int | None = None) -> dict:
    import dataclasses

    sc = dataclasses.replace(Scenario.load(path), duration=duration)
    if seed is not None:
        sc = dataclasses.replace(sc, seed=seed)
    r = simulate(sc)
    e = r.error_ned
    return {"t": r.t, "h": np.hypot(e[:, 0], e[:, 1]), "d": np.degrees(np.abs(e[:, 2]))}


# -- fault timings and seeds not used to tune --------------------------------------------
# The shipped cases have one seed and one start (500 s). The sweep moves each fault to
# starts and seeds the tuning never saw: seeds 2001-2008 (the gyro-outage heading limit
# was chosen on seeds 6, 1001, 1002 at starts 300-450 s; the single-failure strategy on
# seed 6 at 500 s) x starts 350, 550, 650 s, each run SWEEP_AFTER s past the start.
SWEEP_CASES = (
    "gyro_dropout",
    "gps_dropout",
    "gps_jump",
    "heading_spike",
    "thruster_aft_zero",
    "thruster_fwd_zero",
)
SWEEP_SEEDS = tuple(range(2001, 2009))
SWEEP_STARTS = (350.0, 550.0, 650.0)
SWEEP_AFTER = 300.0


def _moved_fault_run(
    case: str, seed: int, start: float, duration: float | None, after: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """exp6 of ``seed`` with the fault of ``case``'s file moved to ``start`` (s), lasting
    ``duration`` (s; None: the file's), run until ``after`` s past its end: time (s),
    horizontal error (m) and heading error (deg) per step, and the run's length (s)."""
    import dataclasses

    sc = Scenario.load(FAULT_DIR / f"exp6_{case}.yaml")
    f = dataclasses.replace(sc.faults[0], start=start)
    if duration is not None:
        f = dataclasses.replace(f, duration=duration)
    end = start + (0.0 if math.isinf(f.duration) else f.duration)
    sc = dataclasses.replace(sc, seed=seed, faults=(f,), duration=end + after)
    r = simulate(sc)
    e = r.error_ned
    return r.t, np.hypot(e[:, 0], e[:, 1]), np.degrees(np.abs(e[:, 2])), sc.duration


def _sweep_job(job: tuple[str, int, float]) -> dict:
    case, seed, start = job
    t, h, d, run_s = _moved_fault_run(case, seed, start, None, SWEEP_AFTER)
    sel = t >= start
    ref = _sweep_ref(seed)
    ref_sel = (ref["t"] >= start) & (ref["t"] <= run_s)
    return {
        "case": case,
        "seed": seed,
        "start_s": start,
        "max_horizontal_m": float(h[sel].max()),
        "max_heading_deg": float(d[sel].max()),
        "reference_max_horizontal_m": float(ref["h"][ref_sel].max()),
        "reference_max_heading_deg": float(ref["d"][ref_sel].max()),
    }


@functools.cache
def _sweep_ref(seed: int) -> dict:
    """Fault-free exp6 of ``seed``, long enough for every sweep run (cut to each one's length)."""
    longest = max(SWEEP_STARTS) + 120.0 + SWEEP_AFTER  # the longest sweep fault lasts 120 s
    return _series_ref(SCENARIOS / "exp6_full_environment_noise.yaml", longest, seed)


def _sweep_pass(r: dict) -> bool:
    goal = GOALS[r["case"]]
    if goal == "reference":
        return (
            r["max_horizontal_m"] < r["reference_max_horizontal_m"] + 1.0
            and r["max_heading_deg"] < r["reference_max_heading_deg"] + 1.0
        )
    gh, gd = goal
    return r["max_horizontal_m"] < gh and r["max_heading_deg"] < gd


def run_sweep(workers: int) -> dict:
    """Each SWEEP_CASES fault at SWEEP_STARTS x SWEEP_SEEDS: per case the runs meeting the
    case's goal, losses (> LOSS_M) and the worst run."""
    jobs = [(c, s, t) for c in SWEEP_CASES for s in SWEEP_SEEDS for t in SWEEP_STARTS]
    with Pool(workers) as pool:
        runs = pool.map(_sweep_job, jobs)
    out = {}
    for case in SWEEP_CASES:
        rs = [r for r in runs if r["case"] == case]
        worst = max(rs, key=lambda r: r["max_horizontal_m"])
        out[case] = {
            "runs": len(rs),
            "seeds": list(SWEEP_SEEDS),
            "starts_s": list(SWEEP_STARTS),
            "passed": sum(_sweep_pass(r) for r in rs),
            "losses": sum(r["max_horizontal_m"] > LOSS_M for r in rs),
            "max_horizontal_m": worst["max_horizontal_m"],
            "max_heading_deg": max(r["max_heading_deg"] for r in rs),
            "worst": {k: worst[k] for k in ("seed", "start_s")},
            "failed": [
                {k: r[k] for k in ("seed", "start_s", "max_horizontal_m", "max_heading_deg")}
                for r in rs
                if not _sweep_pass(r)
            ],
        }
    return out


# -- a reference missing at start-up --------------------------------------------------
# DP engaged on a vessel already drifting in the weather: the GPS (or the gyro) is out
# for the first STARTUP_OUTAGES s of exp6 while the environment ramps up, the estimator
# starts when it comes; seeds STARTUP_SEEDS (the start-up handling and the
# controllers' yaw_moment_limit were chosen on seeds 2001-2008, 4242, 7 and 11). Goal,
# set before the first sweep: back within BOUND_M / BOUND_DEG from STARTUP_SETTLE s
# after the reference returns to the end of the run.
STARTUP_OUTAGES = {"gps_dropout": 120.0, "gyro_dropout": 60.0}
STARTUP_SEEDS = tuple(range(6001, 6049))
STARTUP_RUN = 600.0
STARTUP_SETTLE = 300.0


def _startup_job(job: tuple[str, int]) -> dict:
    case, seed = job
    outage = STARTUP_OUTAGES[case]
    t, h, d, _ = _moved_fault_run(case, seed, 0.0, outage, STARTUP_RUN - outage)
    late = t >= outage + STARTUP_SETTLE
    return {
        "case": case,
        "seed": seed,
        "max_horizontal_m": float(h.max()),
        "settled_horizontal_m": float(h[late].max()),
        "settled_heading_deg": float(d[late].max()),
    }


def run_startup(workers: int) -> dict:
    """Each STARTUP_OUTAGES reference out from the start, on STARTUP_SEEDS: per case the runs
    back within the storm bounds after STARTUP_SETTLE s, the losses, and every miss."""
    jobs = [(c, s) for c in STARTUP_OUTAGES for s in STARTUP_SEEDS]
    with Pool(workers) as pool:
        runs = pool.map(_startup_job, jobs)
    out = {}
    for case, outage in STARTUP_OUTAGES.items():
        rs = [r for r in runs if r["case"] == case]
        for r in rs:
            r["recovered"] = r["settled_horizontal_m"] <= BOUND_M and r["settled_heading_deg"] <= BOUND_DEG
        out[case] = {
            "runs": len(rs),
            "seeds": list(STARTUP_SEEDS),
            "outage_s": outage,
            "run_s": STARTUP_RUN,
            "settle_s": STARTUP_SETTLE,
            "bounds": [BOUND_M, BOUND_DEG],
            "recovered": sum(r["recovered"] for r in rs),
            "losses": sum(r["settled_horizontal_m"] > LOSS_M for r in rs),
            "max_horizontal_m": max(r["max_horizontal_m"] for r in rs),
            "runs_detail": [{k: r[k] for k in r if k != "case"} for r in rs],
        }
    return out


# -- faults in the node graph ----------------------------------------------------------
# The list: each fault file, and the controller kill + restart.
GRAPH_CASES = (
    "gps_dropout",
    "gyro_dropout",
    "gps_jump",
    "heading_spike",
    "wrong_frame",
    "gps_freeze",
    "thruster_aft_zero",
    "thruster_fwd_zero",
)


def _estimate_steps(bag: Path) -> tuple[np.ndarray, np.ndarray]:
    """Stamps (s) and position steps (m) between consecutive ``/dp/controller/estimate`` messages."""
    from rosbags.highlevel import AnyReader

    t, xy = [], []
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == "/dp/controller/estimate"]
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            t.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)
            xy.append((msg.pose.pose.position.x, msg.pose.pose.position.y))
    if not t:
        raise RuntimeError(f"{bag}: no /dp/controller/estimate messages")
    order = np.argsort(t)
    t_arr, xy_arr = np.asarray(t)[order], np.asarray(xy)[order]
    return t_arr, np.r_[0.0, np.hypot(*np.diff(xy_arr, axis=0).T)]


def _replace_run(out: Path) -> None:
    """Remove this tool's previous graph run in ``out`` (its ``bag`` and ``logs``; the
    recorder never overwrites a bag), so that a re-run replaces it; anything else there
    is left and refused."""
    import shutil

    if not out.exists():
        return
    other = sorted(p.name for p in out.iterdir() if p.name not in ("bag", "logs"))
    if other:
        raise RuntimeError(f"{out}: not a graph run of this tool (holds {', '.join(other)}); remove it")
    for name in ("bag", "logs"):
        if (out / name).exists():
            shutil.rmtree(out / name)


def _graph_series(path: Path, out: Path, rtf: float, duration: float | None = None, restart_at=None) -> dict:
    """One graph run as the series :func:`fault_row` takes (ground truth at the odometry rate)."""
    from dp_vessel_sim.graph import run_graph

    sc = Scenario.load(path)
    _replace_run(out)
    run = run_graph(path, out, duration=duration, rtf=rtf, progress=None, restart_controller_at=restart_at)
    bad = {exe: code for exe, code in run.exit_codes.items() if code != 0}
    if bad:
        raise RuntimeError(f"{path.name}: node(s) exited with {bad} (logs in {out / 'logs'})")
    e = np.array(run.errors)
    t_est, step = _estimate_steps(run.bag)
    faults = sc.faults
    if restart_at is not None:
        from dp_core.faults import Fault

        faults = (Fault("controller_restart (kill + takeover)", float(run.restarted_at), 0.0),)
    return {
        "name": sc.name,
        "faults": faults,
        "warmup": sc.warmup,
        "t": e[:, 0],
        "h": e[:, 1],
        "d": np.degrees(np.abs(e[:, 2])),
        # estimate steps on their own stamps, resampled onto the ground-truth times' range
        "step_t": t_est,
        "step": step,
        "achieved_rtf": run.achieved_rtf(),
        "command_outage_s": run.command_outage_s(),
        "wall_s": run.wall_seconds,
    }


def run_graph_faults(rtf: float, out_root: Path, cases: tuple[str, ...] | None = None) -> list[dict]:
    """The issue's fault cases and the controller restart in the node graph (one after
    another); ``cases`` a subset of GRAPH_CASES and/or ``controller_restart_takeover``."""
    cases = (*GRAPH_CASES, "controller_restart_takeover") if cases is None else cases
    ref_file = SCENARIOS / "exp6_full_environment_noise.yaml"
    duration = Scenario.load(FAULT_DIR / f"exp6_{GRAPH_CASES[0]}.yaml").duration
    ref = _graph_series(ref_file, out_root / "fault_free", rtf, duration=duration)
    rows = []
    for case in cases:
        print(f"graph: {case} ...", file=sys.stderr, flush=True)
        if case == "controller_restart_takeover":
            run = _graph_series(
                ref_file, out_root / "restart", rtf, duration=RESTART_DURATION, restart_at=RESTART_AT
            )
        else:
            run = _graph_series(FAULT_DIR / f"exp6_{case}.yaml", out_root / case, rtf)
        rows.append(_graph_row(case, run, ref))
    return rows


def _graph_row(case: str, run: dict, ref: dict) -> dict:
    f = run["faults"][0]
    # fault_row reads estimate steps on the ground truth's time grid: take the largest
    # step from the fault's start on the estimate's own stamps instead.
    sel = run["step_t"] >= f.start
    run = {**run, "step": np.where(run["t"] >= f.start, float(run["step"][sel].max()), 0.0)}
    row = fault_row(case, run, ref)
    row["mode"] = "graph"
    row["rtf"] = float(run["achieved_rtf"])
    row["wall_s"] = float(run["wall_s"])
    if case.startswith("controller_restart"):
        row["command_outage_s"] = float(run["command_outage_s"])
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=500, help="seeds per storm scenario")
    ap.add_argument("--first", type=int, default=1001, help="first seed (held out from tuning)")
    ap.add_argument("--duration", type=float, default=900.0, help="storm run length (s), warm-up included")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scenarios", nargs="+", default=list(STORMS), help="storm scenarios (names)")
    ap.add_argument("--storms-only", action="store_true")
    ap.add_argument("--faults-only", action="store_true")
    ap.add_argument(
        "--summarise-only", action="store_true", help="storm table from the campaign folders as they are"
    )
    ap.add_argument("--graph", action="store_true", help="also run the fault cases in the node graph")
    ap.add_argument("--no-sweep", action="store_true", help="skip the fault-timing sweep over held-out seeds")
    ap.add_argument("--graph-only", action="store_true", help="only the graph fault cases")
    ap.add_argument(
        "--graph-cases",
        nargs="+",
        choices=[*GRAPH_CASES, "controller_restart_takeover"],
        help="only these graph cases (their rows replaced, the others kept)",
    )
    ap.add_argument("--graph-rtf", type=float, default=10.0, help="real-time factor of the graph runs")
    ap.add_argument("--runs", type=Path, default=REPO / "runs" / "robustness", help="campaign folders")
    ap.add_argument("--out", type=Path, default=REPO / "results" / "robustness")
    a = ap.parse_args(argv)
    json_path, md_path = a.out.with_suffix(".json"), a.out.with_suffix(".md")
    data = json.loads(json_path.read_text()) if json_path.exists() else {}
    if not (a.faults_only or a.graph_only):
        data["storms"] = run_storms(
            a.scenarios, a.first, a.seeds, a.duration, a.workers, a.runs, run=not a.summarise_only
        )
    old = data.get("faults", [])
    batch_rows = [r for r in old if r.get("mode") != "graph"]
    graph_rows = [r for r in old if r.get("mode") == "graph"]
    if not (a.storms_only or a.graph_only):
        batch_rows = run_faults(a.workers)
        if not a.no_sweep:
            data["sweep"] = run_sweep(a.workers)
            data["startup"] = run_startup(a.workers)
    if a.graph or a.graph_only:
        cases = None if a.graph_cases is None else tuple(a.graph_cases)
        new = run_graph_faults(a.graph_rtf, a.runs / "graph", cases)
        if cases is None:
            graph_rows = new
        else:  # replace those cases' rows, keep the others
            done = {r["case"] for r in new}
            graph_rows = [r for r in graph_rows if r["case"] not in done] + new
    data["faults"] = batch_rows + graph_rows
    json_path.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(json.dumps(data, indent=2, default=float) + "\n")
    write_report(data, md_path, GOALS, SWEEP_AFTER, LOSS_M)
    print(f"wrote {json_path} and {md_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
