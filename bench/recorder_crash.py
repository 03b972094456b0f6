"""Benchmark: what a SIGKILLed recorder loses, and how long ``dp-bag recover`` takes.

For each real-time factor, runs the full exp6 graph (one process per node), SIGKILLs
the bag recorder's process group at ``--kill-at`` s of sim time, lets the graph run
on a little, then recovers the bag (``dp_interfaces.bagfile.recover``, what
``dp-bag recover`` runs) and reads it with rosbags. Lost sim time = the sim time at
the kill (the plant's newest odometry stamp seen by the graph monitor) minus the
newest log time in the recovered bag (the recorder logs on sim time).

Recovery of a 1 h bag: the recovered messages are replayed, log times shifted, until
3600 s of sim time are written with the recorder's own writer, which is then
abandoned open (what a kill leaves); ``recover`` is timed on it.

Writes bench/results/recorder_crash.json. Target: loss <= 1 s of sim time at rtf 10.

    .venv/bin/python bench/recorder_crash.py [--rtfs 10,30] [--kill-at 90]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for pkg in ("dp_core", "dp_interfaces", "dp_vessel_sim"):
    sys.path.insert(0, str(ROOT / "src" / pkg))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

import yaml  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.rosbag2.metadata import dump_qos_v9  # noqa: E402

from dp_interfaces.bagfile import BagWriter, recover  # noqa: E402
from dp_vessel_sim.graph import run_graph  # noqa: E402

SCENARIO = ROOT / "config" / "scenarios" / "exp6_full_environment_noise.yaml"


def _kill_run(rtf: float, kill_at: float, out: Path) -> dict:
    pids: dict[str, int] = {}
    state: dict[str, float] = {}

    def inject(node, t: float) -> None:
        if "killed_at" not in state and t >= kill_at and "bag_recorder" in pids:
            os.killpg(pids["bag_recorder"], signal.SIGKILL)
            state["killed_at"] = t  # newest ground-truth stamp seen by the monitor

    run = run_graph(
        SCENARIO, out, duration=kill_at + 15.0, rtf=rtf, progress=None, inject=inject, on_start=pids.update
    )
    t0 = time.perf_counter()
    res = recover(run.bag)
    recover_s = time.perf_counter() - t0
    with Reader(run.bag) as reader:
        last = max(t for _, t, _ in reader.messages())
        n = sum(1 for _ in reader.messages())
    return {
        "rtf": rtf,
        "killed_at_sim_s": state.get("killed_at"),
        "newest_log_time_in_bag_sim_s": last * 1e-9,
        "lost_sim_s": None if "killed_at" not in state else state["killed_at"] - last * 1e-9,
        "messages_recovered": n,
        "bytes_dropped": res.bytes_dropped,
        "recover_s": recover_s,
        "bag": str(run.bag),
    }


def _one_hour(bag: Path, work: Path) -> dict:
    """Replay ``bag``'s messages into a 3600 s recording left open (killed); time recover()."""
    with Reader(bag) as reader:
        conns = list(reader.connections)
        msgs = [(c.id, t, bytes(d)) for c, t, d in reader.messages()]
    t_first, t_last = msgs[0][1], msgs[-1][1]
    span = t_last - t_first + 100_000_000
    w = BagWriter(work / "hour", chunk_span_ns=500_000_000)
    ids = {}
    for c in conns:
        meta = c.ext.offered_qos_profiles

        ids[c.id] = w.add_topic(
            c.topic, c.msgtype, c.msgdef.data, c.digest, yaml.safe_dump(dump_qos_v9(meta))
        )
    shift = 0
    written = 0
    while shift < 3600 * 1_000_000_000:
        for cid, t, data in msgs:
            w.write(ids[cid], t - t_first + shift, data)
            written += 1
        shift += span
    w._f.flush()  # what the OS holds at a kill; the open chunk is lost
    killed = work / "hour_killed"
    killed.mkdir()
    shutil.copy(w.mcap_path, killed / "hour_killed.mcap")
    size = (killed / "hour_killed.mcap").stat().st_size
    t0 = time.perf_counter()
    res = recover(killed)
    return {
        "sim_s": shift * 1e-9,
        "messages_written": written,
        "messages_recovered": res.messages,
        "file_mb": size / 1e6,
        "recover_s": time.perf_counter() - t0,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtfs", default="10,30")
    ap.add_argument("--kill-at", type=float, default=90.0)
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "recorder_crash.json")
    a = ap.parse_args()
    results = {"scenario": SCENARIO.name, "kill_at_sim_s": a.kill_at, "runs": []}
    with tempfile.TemporaryDirectory(prefix="dp-crash-") as tmp:
        for rtf in (float(x) for x in a.rtfs.split(",")):
            r = _kill_run(rtf, a.kill_at, Path(tmp) / f"rtf{rtf:g}")
            print(
                f"rtf {rtf:g}: killed at {r['killed_at_sim_s']:.2f} s, newest in bag "
                f"{r['newest_log_time_in_bag_sim_s']:.2f} s: lost {r['lost_sim_s']:.2f} s of sim time; "
                f"recover {r['recover_s']:.3f} s",
                flush=True,
            )
            results["runs"].append(r)
        hour = _one_hour(Path(results["runs"][0]["bag"]), Path(tmp))
        print(
            f"1 h bag ({hour['file_mb']:.0f} MB, {hour['messages_recovered']} messages): "
            f"recover {hour['recover_s']:.1f} s",
            flush=True,
        )
        results["one_hour_bag"] = hour
    for r in results["runs"]:
        r.pop("bag")
    results["kill_time_reference"] = (
        "newest ground-truth stamp the graph monitor had received when it sent SIGKILL: a lower "
        "bound on the plant's sim time, so lost_sim_s is a lower bound too (the monitor itself "
        "lags the plant by its delivery latency, a few ms of wall time: up to ~0.1-0.3 s of sim "
        "time at rtf 30)"
    )
    results["target"] = "lost_sim_s <= 1.0 at rtf 10"
    results["pass"] = all(
        r["lost_sim_s"] is not None and r["lost_sim_s"] <= 1.0 for r in results["runs"] if r["rtf"] == 10.0
    )
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
