"""Benchmark: dp-campaign wall time, local pool vs Dask LocalCluster, and scaling.

Each measurement runs ``python -m dp_core.campaign`` as a fresh process (start-up,
spec validation, pool start and the report included) into a fresh folder:

* 100 x 600 s of exp6 (seeds 1-100) on the local pool with 2 workers (``wall_s``),
  and the same through a Dask LocalCluster of 2 workers (``dask_wall_s``), in
  ``--rounds`` rounds of alternating order (pool then Dask, Dask then pool, ...: a
  machine whose speed drifts between runs favours neither backend); ``wall_s`` and
  ``dask_wall_s`` are the medians over the rounds, ``dask_over_local`` the median of the
  rounds' ratios, and ``*_tree_cpu_s`` the CPU seconds of each campaign's whole process
  tree (``RUSAGE_CHILDREN``), which the machine's drift moves much less than wall time;
* peak resident memory of each worker (from the journal, ``ru_maxrss``);
* scaling: 10 and 100 cases of 600 s, and 10, 100, 1000 cases of a shorter run
  (``--scaling-duration``, default 60 s) with wall time and per-case cost;
* per-case CPU seconds besides wall seconds: on a shared machine the wall time
  depends on what else runs, the CPU time much less (the load average is recorded).

Writes bench/results/campaign_speed.json (issue targets: wall_s <= 45 s, dask
within 15 % of it).

    .venv/bin/python bench/campaign_speed.py [--workers 2] [--cases 100] [--no-1000]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from _results import write_result  # noqa: E402

SCENARIO = ROOT / "config" / "scenarios" / "exp6_full_environment_noise.yaml"


def spec_text(n: int, duration: float, warmup: float | None) -> str:
    text = (
        "campaign:\n"
        f"  name: bench_{n}x{duration:g}s\n"
        f"  scenario: {SCENARIO}\n"
        f"  duration: {{value: {duration:g}, unit: s}}\n"
        f"  seeds: {{from: 1, to: {n}}}\n"
        "  metrics: [horizontal_max_m, heading_max_deg]\n"
    )
    if warmup is not None:
        text += f"  set:\n    evaluation.warmup: {{value: {warmup:g}, unit: s}}\n"
    return text


def run(
    tmp: Path, n: int, duration: float, workers: int, extra: list[str], warmup: float | None = None
) -> dict:
    """One campaign as a fresh process; wall time, per-case cost, worker memory."""
    tag = f"{n}x{duration:g}_{'_'.join(extra) or 'local'}"
    spec = tmp / f"{tag}.yaml"
    spec.write_text(spec_text(n, duration, warmup))
    out = tmp / tag
    shutil.rmtree(out, ignore_errors=True)
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src" / "dp_core"), env.get("PYTHONPATH", "")])
    env["MPLBACKEND"] = "Agg"
    cmd = [sys.executable, "-m", "dp_core.campaign", str(spec), "--out", str(out), "--workers", str(workers)]
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([*cmd, *extra], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    tree_cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    if proc.returncode != 0:
        raise SystemExit(f"campaign failed ({proc.returncode}): {proc.stderr[-2000:]}")
    recs = [json.loads(line) for line in (out / "journal.jsonl").read_text().splitlines() if line.strip()]
    per_worker: dict[int, float] = {}
    for r in recs:
        per_worker[r["worker"]] = max(per_worker.get(r["worker"], 0.0), r["maxrss_mb"])
    case_wall = [r["wall_s"] for r in recs]
    case_cpu = [r.get("cpu_s", float("nan")) for r in recs]
    res = {
        "cases": n,
        "duration_s": duration,
        "workers": workers,
        "backend": "dask LocalCluster" if extra else "local pool",
        "wall_s": round(wall, 2),
        "wall_per_case_s": round(wall / n, 4),
        "tree_cpu_s": round(tree_cpu, 2),
        "worker_seconds_per_case": round(sum(case_wall) / n, 4),
        "cpu_seconds_per_case": round(sum(case_cpu) / n, 4),
        "sim_realtime_factor_per_worker": round(duration / (sum(case_wall) / n), 1),
        "sim_realtime_factor_per_cpu_second": round(duration / (sum(case_cpu) / n), 1),
        "loadavg_1min_after": round(os.getloadavg()[0], 2),
        "peak_rss_mb_per_worker": sorted(round(v, 1) for v in per_worker.values()),
        "failed": sum(r["status"] != "ok" for r in recs),
    }
    print(json.dumps(res), flush=True)
    return res


def _median(rounds: list[dict], backend: str) -> float:
    return statistics.median(r[backend]["wall_s"] for r in rounds)


def _round_summary(r: dict) -> dict:
    loc, dsk = r["local"], r["dask"]
    return {
        "order": r["order"],
        "wall_s": loc["wall_s"],
        "dask_wall_s": dsk["wall_s"],
        "tree_cpu_s": loc["tree_cpu_s"],
        "dask_tree_cpu_s": dsk["tree_cpu_s"],
        "loadavg_1min_after": [loc["loadavg_1min_after"], dsk["loadavg_1min_after"]],
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--cases", type=int, default=100)
    p.add_argument("--duration", type=float, default=600.0)
    p.add_argument("--scaling-duration", type=float, default=60.0)
    p.add_argument("--no-1000", action="store_true", help="skip the 1000-case scaling point")
    p.add_argument("--rounds", type=int, default=2, help="pool/Dask rounds, alternating order (default 2)")
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "campaign_speed.json")
    a = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="dp-campaign-bench-") as d:
        tmp = Path(d)
        if a.rounds < 1:
            raise SystemExit("--rounds must be >= 1")
        extra = {"local": [], "dask": ["--cluster", "local"]}
        rounds = []
        for k in range(a.rounds):
            order = ("local", "dask") if k % 2 == 0 else ("dask", "local")
            r = {b: run(tmp, a.cases, a.duration, a.workers, extra[b]) for b in order}
            rounds.append({"order": list(order), "local": r["local"], "dask": r["dask"]})
        med = {b: _median(rounds, b) for b in extra}
        # the run nearest each median stands for its backend (memory, the scaling series)
        local, dask = (min((r[b] for r in rounds), key=lambda x: abs(x["wall_s"] - med[b])) for b in extra)
        scaling = [run(tmp, 10, a.duration, a.workers, []), local]
        short = [10, 100] + ([] if a.no_1000 else [1000])
        for n in short:
            scaling.append(run(tmp, n, a.scaling_duration, a.workers, [], warmup=10.0))
    summary = [_round_summary(r) for r in rounds]
    out = {
        "scenario": SCENARIO.stem,
        "cases": a.cases,
        "duration_s": a.duration,
        "workers": a.workers,
        "wall_s": round(med["local"], 2),
        "dask_wall_s": round(med["dask"], 2),
        "dask_over_local": round(statistics.median(x["dask_wall_s"] / x["wall_s"] for x in summary), 3),
        "tree_cpu_s": round(statistics.median(r["local"]["tree_cpu_s"] for r in rounds), 2),
        "dask_tree_cpu_s": round(statistics.median(r["dask"]["tree_cpu_s"] for r in rounds), 2),
        "rounds": summary,
        "target_wall_s": 45.0,
        "peak_rss_mb_per_worker": local["peak_rss_mb_per_worker"],
        "dask_peak_rss_mb_per_worker": dask["peak_rss_mb_per_worker"],
        "scaling": scaling,
        "note": (
            f"wall_s includes interpreter start-up, spec validation, pool start and the report; "
            f"the 10/100/1000-case series at {a.scaling_duration:g} s per case (warm-up 10 s) keeps the "
            "1000-case point affordable on 2 cores"
        ),
        "cpu_count": os.cpu_count(),
        "loadavg_at_end": [round(x, 2) for x in os.getloadavg()],
    }
    write_result(a.out, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
