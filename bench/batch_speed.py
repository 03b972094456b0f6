"""Benchmark: a 3-hour full-environment closed loop in the batch simulator.

Writes bench/results/batch_speed.json with sim_seconds, wall_seconds and
realtime_factor (issue 12 target: >= 2000x real time on one core of the project's
2-core machine), and the same on CPU seconds (``cpu_seconds``,
``realtime_factor_cpu``) with the load average: on a shared machine the wall time
depends on what else runs.  The numba kernels are compiled (or loaded from their
cache) by a short run before the timed one.

    .venv/bin/python bench/batch_speed.py [--duration 10800] [--scenario FILE]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "dp_core"))
sys.path.insert(0, str(ROOT / "bench"))

from _results import write_result  # noqa: E402

from dp_core.metrics import evaluate  # noqa: E402
from dp_core.simulate import Scenario, simulate  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=3 * 3600.0, help="sim seconds (default 3 h)")
    p.add_argument(
        "--scenario",
        type=Path,
        default=ROOT / "config" / "scenarios" / "exp6_full_environment_noise.yaml",
    )
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "batch_speed.json")
    a = p.parse_args()
    sc = Scenario.load(a.scenario)
    simulate(sc, duration=1.0)  # compile / load the kernels outside the timed run
    t0, c0 = time.perf_counter(), time.process_time()
    res = simulate(sc, duration=a.duration)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    m = evaluate(res)
    out = {
        "scenario": sc.name,
        "dt_s": sc.dt,
        "sim_seconds": float(res.t[-1]),
        "wall_seconds": wall,
        "loop_wall_seconds": res.wall_seconds,
        "realtime_factor": float(res.t[-1]) / wall,
        "cpu_seconds": cpu,
        "realtime_factor_cpu": float(res.t[-1]) / cpu,
        "target_realtime_factor": 2000.0,
        "loadavg_1min_after": round(os.getloadavg()[0], 2),
        "horizontal_rms_m": m["horizontal_rms_m"],
        "heading_rms_deg": m["heading_rms_deg"],
    }
    write_result(a.out, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
