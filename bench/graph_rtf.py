"""Benchmark: how fast the node graph can run, and its sensor-to-command latency.

For each real-time factor of a ladder, runs the full graph (one OS process per
node, loopback DDS) on thesis experiment 6 for ``--duration`` sim seconds and
checks, from the controller's /diagnostics and the monitor's receive times:

- no missed cycle: the controller's first command comes once its estimator has
  averaged its first ``initial_fixes`` GPS fixes (the first due at t = 0; one more
  fix is allowed, since the fix at t = 0 may be lost to discovery), the bag holds a
  command for every control instant from there to the end of the run (the
  recorder subscribes reliably), and the controller's /diagnostics count none
  of them late, i.e. computed without the gyro sample of its own instant;
- every command came from a measurement less than one control period old
  (``max_measurement_age_s`` < period: the gyro sample of the instant);
- the plant achieved at least 90 % of the requested rtf.

Reported, not a criterion: ``max_gps_fix_age_s``, the largest delay from a GPS
fix's stamp to the cycle that first uses it. The 1 Hz fix and the gyro sample of
the same instant race to the controller, which waits at a GPS instant for both
(``wait_for_gps_fix``) until the next gyro sample; a fix later than that is used
a cycle or more after its stamp, and its instant is computed late
(``late_cycles_gps_wait_timeout``).

``max_rtf`` is the highest rung that passes.  Latency: wall-clock time from a
gyro sample's arrival at a monitor node to the arrival of the command stamped
with the same instant (both over DDS at the monitor: one controller hop plus
its computation), median and 95th percentile at the rtf of 10.

Writes bench/results/graph_rtf.json.  Target: max_rtf >= 20, latency_ms_p50 < 2.

    .venv/bin/python bench/graph_rtf.py [--ladder 5,10,20,30,40] [--duration 120]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for pkg in ("dp_core", "dp_interfaces", "dp_vessel_sim"):
    sys.path.insert(0, str(ROOT / "src" / pkg))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

import numpy as np  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402

from dp_core.lqg import load_lqg  # noqa: E402
from dp_core.sensors import load_sensors  # noqa: E402
from dp_core.simulate import Scenario  # noqa: E402
from dp_vessel_sim.graph import run_graph  # noqa: E402

SCENARIO = ROOT / "config" / "scenarios" / "exp6_full_environment_noise.yaml"
PERIOD = 0.1
# The controller starts once its estimator has averaged `initial_fixes` GPS fixes (the
# first at t = 0); a fix published before the controller has matched the GPS publisher
# is lost (best effort), so allow one fix more.
_SC = Scenario.load(SCENARIO)
FIRST_COMMAND_BY_S = (load_lqg(_SC.files["controller"]).estimator.initial_fixes + 1) / load_sensors(
    _SC.files["sensors"]
).gps.rate_hz


def command_instants(bag: Path) -> np.ndarray:
    """Control instants (header.stamp, in periods) of every command in the bag."""
    with AnyReader([bag]) as reader:
        cons = [c for c in reader.connections if c.topic == "/dp/thrusters/command"]
        stamps = [
            (m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec) / PERIOD
            for m in (reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=cons))
        ]
    return np.rint(np.array(sorted(stamps))).astype(int)


def rung(rtf: float, duration: float, **graph_kwargs) -> dict:
    """One rung of the ladder; ``graph_kwargs`` go to ``run_graph`` (bench/foxglove_cost.py)."""
    with tempfile.TemporaryDirectory() as tmp:
        run = run_graph(
            SCENARIO, tmp, duration=duration, rtf=rtf, progress=None, measure_latency=True, **graph_kwargs
        )
        # Missed cycles from the bag (the recorder subscribes reliably): every instant
        # from the controller's first command to the end of the run has its command.
        k = command_instants(run.bag)
    last = round(duration / PERIOD)
    missed = int(last - k[0] + 1 - np.unique(k).size) if k.size else last
    diag = next(v for k, v in run.diagnostics.items() if k.startswith("lqg_controller"))
    # From the controller's own /diagnostics (last report, up to a wall second before
    # the end): instants computed without their own gyro sample (late, or caught up
    # after it was lost) and the age of the newest measurement used. The monitor's
    # receive log is used for the latency only.
    late = int(diag["late_cycles"])
    lat = run.latencies_ms()
    achieved = run.achieved_rtf()
    age = float(diag["max_measurement_age_s"])
    gps_age = float(diag.get("max_gps_fix_age_s", "nan"))
    first = float(k[0]) * PERIOD if k.size else math.inf
    # Control from the start (the first GPS fix and gyro sample are at t = 0), every
    # instant to the end, none late, each computed with the gyro sample of its instant.
    ok = first <= FIRST_COMMAND_BY_S and missed == 0 and k[-1] >= last - 1 and late == 0
    ok = ok and age < PERIOD and achieved >= 0.9 * rtf
    out = {
        "rtf": rtf,
        "achieved_rtf": round(achieved, 2),
        "first_command_s": round(first, 2),
        "cycles": int(np.unique(k).size),
        "missed_cycles": missed,
        "last_command_s": round(float(k[-1]) * PERIOD, 2) if k.size else None,
        "late_cycles": late,
        "late_cycles_sample_lost": int(diag.get("late_cycles_sample_lost", -1)),
        "late_cycles_fallback": int(diag.get("late_cycles_fallback", -1)),
        "late_cycles_gps_wait_timeout": int(diag.get("gps_wait_timeouts", -1)),
        "max_measurement_age_s": age,
        "max_gps_fix_age_s": gps_age,
        "latency_ms_p50": float(np.percentile(lat, 50)) if lat.size else None,
        "latency_ms_p95": float(np.percentile(lat, 95)) if lat.size else None,
        "pass": bool(ok),
    }
    print(json.dumps(out), flush=True)
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ladder", default="5,10,20,30,40,60")
    p.add_argument("--duration", type=float, default=120.0, help="sim seconds per rung")
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "graph_rtf.json")
    a = p.parse_args()
    rungs = []
    for rtf in (float(x) for x in a.ladder.split(",")):
        r = rung(rtf, a.duration)
        rungs.append(r)
        if not r["pass"]:
            break
    passed = [r["rtf"] for r in rungs if r["pass"]]
    ref = next((r for r in rungs if r["rtf"] == 10.0), rungs[0])
    result = {
        "scenario": SCENARIO.stem,
        "duration_s_per_rung": a.duration,
        "max_rtf": max(passed) if passed else 0.0,
        "latency_ms_p50": ref["latency_ms_p50"],
        "latency_ms_p95": ref["latency_ms_p95"],
        "latency_at_rtf": ref["rtf"],
        "targets": {"max_rtf": 20.0, "latency_ms_p50": 2.0},
        "rungs": rungs,
    }
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps({k: v for k, v in result.items() if k != "rungs"}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
