"""The whole graph end to end: thesis experiment 6 with every node its own OS process.

Started as a user would (the executables ``ros2 run`` runs, on a random
ROS_DOMAIN_ID with discovery on localhost), 600 s of sim time at rtf 5,
recorded by our MCAP recorder.  Asserts the batch experiment's hold bounds,
every topic at its configured rate within 10 %, the same loop as the batch
simulator on the same scenario and seed (RMS horizontal error within 5 %,
maximum horizontal and heading errors within 10 %: the plant step and control
cycle are the same code, what remains is the 2 Hz zero-order hold of the wind and
wave-drift wrenches and the GPS fix that loses the race to its gyro sample), and
that no process of the test is left running.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from dp_core.metrics import evaluate
from dp_core.simulate import Scenario, simulate
from dp_runtime.process import group_members
from dp_vessel_sim.disturbances import DEFAULT_RATES_HZ
from dp_vessel_sim.graph import run_graph
from dp_vessel_sim.vessel_plant import DEFAULT_CLOCK_RATE_HZ

pytestmark = pytest.mark.graph

SCENARIO = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp6_full_environment_noise.yaml"
DURATION = 600.0
# rtf 5, not the demo's 10: on a machine with other load the rtf-10 graph drifts from the
# batch run (RMS +5-30 %, docs/decisions.md 2026-12-21, stop 23: open); at 5 it held
# within 1 % beside a busy loop. What this file checks is the one loop, not the load.
RTF = 5.0
# Configured rates (sim Hz): the nodes' defaults (the graph runner passes no rate
# parameters), GPS 1 Hz, gyro 10 Hz and anemometer 2 Hz from config/sensors/pb200.yaml,
# the wind field with the wind wrench, controller 10 Hz.
RATES = {
    "/clock": DEFAULT_CLOCK_RATE_HZ,
    "/dp/vessel/odom": 10.0,
    "/dp/vessel/odom_lf": 10.0,
    "/dp/thrusters/state": 10.0,
    **{f"/dp/disturbance/{name}": rate for name, rate in DEFAULT_RATES_HZ.items()},
    "/dp/sensors/gps/fix": 1.0,
    "/dp/sensors/gyro/imu": 10.0,
    "/dp/environment/wind": DEFAULT_RATES_HZ["wind"],
    "/dp/sensors/anemometer/wind": 2.0,
    "/dp/thrusters/command": 10.0,
    "/dp/controller/estimate": 10.0,
    "/dp/controller/tau": 10.0,
}


@pytest.fixture(scope="module")
def graph_run(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("graph_exp6")
    run = run_graph(SCENARIO, out, duration=DURATION, rtf=RTF, progress=None)
    return run


@pytest.fixture(scope="module")
def bag_stamps(graph_run) -> dict[str, np.ndarray]:
    stamps: dict[str, list[float]] = {}
    with AnyReader([graph_run.bag]) as reader:
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            st = msg.clock if conn.topic == "/clock" else getattr(msg, "header", None)
            st = st.stamp if hasattr(st, "stamp") else st
            t = math.nan if st is None else st.sec + 1e-9 * st.nanosec
            stamps.setdefault(conn.topic, []).append(t)
    return {k: np.asarray(v) for k, v in stamps.items()}


def test_no_process_left_running(graph_run) -> None:
    assert set(graph_run.pids) >= {
        "vessel_plant",
        "disturbances",
        "gps",
        "gyro",
        "anemometer",
        "lqg_controller",
        "bag_recorder",
    }
    for exe, pid in graph_run.pids.items():
        assert group_members(pid) == [], f"{exe} (pid {pid}) left processes behind"
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    assert graph_run.exit_codes["vessel_plant"] == 0
    # 0 = closed its bag on SIGINT (a negative status would mean it had to be killed)
    assert graph_run.exit_codes["bag_recorder"] == 0, graph_run.exit_codes


def test_plant_reached_the_duration(graph_run) -> None:
    assert graph_run.final_sim_time >= DURATION - 0.1


def test_every_topic_at_its_rate(bag_stamps) -> None:
    for topic, rate in RATES.items():
        assert topic in bag_stamps, f"{topic} missing from the bag"
        t = bag_stamps[topic]
        window = (t >= 10.0) & (t <= DURATION - 10.0)  # away from start-up and shutdown
        measured = window.sum() / (DURATION - 20.0)
        assert measured == pytest.approx(rate, rel=0.10), f"{topic}: {measured:.2f} Hz, configured {rate} Hz"
    assert "/dp/controller/setpoint" in bag_stamps  # the set point the controller held, latched
    assert "/diagnostics" in bag_stamps


@pytest.fixture(scope="module")
def batch_metrics() -> dict[str, float]:
    return evaluate(simulate(Scenario.load(SCENARIO), duration=DURATION))


def _graph_errors(graph_run) -> tuple[np.ndarray, np.ndarray]:
    sc = Scenario.load(SCENARIO)
    err = np.array([e for e in graph_run.errors if e[0] >= sc.warmup])
    assert err.shape[0] > 0.9 * 10.0 * (DURATION - sc.warmup)
    assert np.all(np.isfinite(err))
    return err[:, 1], np.degrees(np.abs(err[:, 2]))


def test_holds_like_the_batch_experiment(graph_run, batch_metrics) -> None:
    horiz, head = _graph_errors(graph_run)
    graph_rms = float(np.sqrt(np.mean(horiz**2)))
    b = batch_metrics
    print(
        f"graph: RMS {graph_rms:.2f} m, max {horiz.max():.2f} m, heading max {head.max():.2f} deg; "
        f"batch: RMS {b['horizontal_rms_m']:.2f} m, max {b['horizontal_max_m']:.2f} m, "
        f"heading max {b['heading_max_deg']:.2f} deg"
    )
    assert graph_rms == pytest.approx(b["horizontal_rms_m"], rel=0.05)
    assert horiz.max() == pytest.approx(b["horizontal_max_m"], rel=0.10)
    assert head.max() == pytest.approx(b["heading_max_deg"], rel=0.10)


def test_holds_within_the_issue_bounds(graph_run) -> None:
    horiz, head = _graph_errors(graph_run)
    assert horiz.max() < 10.0
    assert head.max() < 5.0


def test_controller_ran_every_cycle(graph_run, bag_stamps) -> None:
    # Every 10 Hz instant from the first command to the end has its command in the bag
    # (the recorder subscribes reliably, so a gap is a cycle the controller missed).
    k = np.unique(np.rint(bag_stamps["/dp/thrusters/command"] / 0.1).astype(int))
    assert k[-1] >= round(DURATION / 0.1) - 1
    assert k.size == k[-1] - k[0] + 1, f"{k[-1] - k[0] + 1 - k.size} control instants without a command"
    # How many cycles came late (without the gyro sample of their instant) depends on the
    # machine's load: bench/graph_rtf.py reports it; the loop's fidelity is asserted above.
