"""Faults in the node graph, from the same scenario file as the batch simulator.

One graph run of ``data/exp6_fault_sequence.yaml`` (exp6 seed 6, 540 s at rtf 5): a
one-sample 180 deg heading spike at 250 s, a 60 s gyro dropout from 300 s, the aft azimuth
failing at 420 s. The sensor nodes and the plant apply the faults from the file; the
controller sees only the topics. Bounds are the goals of issue 11: the spike rejected
(counted, no heading step), the control cycle running on sim time through the gyro outage
with a steady WARN then ERROR carrying the outage age and the position held within 10 m,
the failed azimuth detected from ``/dp/thrusters/state`` with ERROR on ``/diagnostics``
and the position held within 20 m. The figures of the full cases are ``make robustness
ROBUSTNESS_ARGS=--graph-only``'s (results/robustness.md).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from dp_core.simulate import Scenario, simulate
from dp_vessel_sim.graph import run_graph

pytestmark = pytest.mark.graph

SCENARIO = Path(__file__).resolve().parent / "data" / "exp6_fault_sequence.yaml"
# rtf 5, not 10: out of lock-step with the plant (a loaded machine) the controller
# re-anchors the allocation's prediction to the thruster state, which restarts the
# failure monitor's timer (docs/decisions.md, 2026-12-20); at rtf 5 the lock-step margin
# is 40 ms of wall time instead of 20.
RTF = 5.0
SPIKE, GYRO_START, GYRO_END, FAILURE = 250.0, 300.0, 360.0, 420.0
CONTROLLER = "lqg_controller"


def _stamp(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


@pytest.fixture(scope="module")
def fault_run(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("graph_faults")
    run = run_graph(SCENARIO, out, rtf=RTF, progress=None)
    assert all(code == 0 for code in run.exit_codes.values()), run.exit_codes
    return run


@pytest.fixture(scope="module")
def bag(fault_run) -> dict:
    """From the bag: gyro, command, estimate and thruster-state stamps and values, and the
    controller's diagnostics (stamp, level, message, values)."""
    got: dict = {"gyro": [], "command": [], "estimate": [], "state": [], "diag": []}
    topics = {
        "/dp/sensors/gyro/imu": "gyro",
        "/dp/thrusters/command": "command",
        "/dp/controller/estimate": "estimate",
        "/dp/thrusters/state": "state",
        "/diagnostics": "diag",
    }
    with AnyReader([fault_run.bag]) as reader:
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            key, t = topics[conn.topic], _stamp(msg)
            if key == "estimate":
                q = msg.pose.pose.orientation
                got[key].append((t, 2.0 * math.atan2(q.z, q.w)))
            elif key == "state":
                got[key].append((t, list(msg.name), list(msg.effort)))
            elif key == "diag":
                for st in msg.status:
                    if st.hardware_id == CONTROLLER:
                        values = {kv.key: kv.value for kv in st.values}
                        got[key].append((t, int(st.level), st.message, values))
            else:
                got[key].append(t)
    return got


@pytest.fixture(scope="module")
def batch() -> dict:
    """The batch simulator on the same file: max horizontal (m) per phase."""
    r = simulate(Scenario.load(SCENARIO))
    h = np.hypot(r.error_ned[:, 0], r.error_ned[:, 1])
    return {
        "gyro": float(h[(r.t >= GYRO_START) & (r.t < FAILURE)].max()),
        "failure": float(h[r.t >= FAILURE].max()),
    }


def _errors(run, t0: float, t1: float) -> tuple[float, float]:
    e = np.array(run.errors)
    sel = (e[:, 0] >= t0) & (e[:, 0] < t1)
    assert sel.sum() > 10 * (t1 - t0) * 0.5, f"too few ground-truth samples in [{t0}, {t1})"
    return float(e[sel, 1].max()), float(np.degrees(np.abs(e[sel, 2])).max())


def test_heading_spike_rejected(fault_run, bag) -> None:
    diag = [row for row in bag["diag"] if "heading_rejected" in row[3]]  # once the cycle runs
    before = [int(v["heading_rejected"]) for t, _, _, v in diag if t < SPIKE - 1.0]
    after = [int(v["heading_rejected"]) for t, _, _, v in diag if SPIKE + 2.0 <= t < GYRO_START]
    assert before and after, "no controller diagnostics around the spike"
    assert max(after) >= max(before) + 1, "the 180 deg heading spike was not counted as rejected"
    est = np.array(bag["estimate"])
    sel = (est[:, 0] >= SPIKE - 1.0) & (est[:, 0] < SPIKE + 5.0)
    step = np.degrees(np.abs(np.angle(np.exp(1j * np.diff(est[sel, 1])))))
    assert step.max() < 1.0, f"heading estimate stepped {step.max():.2f} deg at the spike"
    h, d = _errors(fault_run, SPIKE, GYRO_START)
    assert h < 10.0 and d < 10.0, (h, d)


def test_gyro_dropout_cycles_on_sim_time(fault_run, bag) -> None:
    gyro = np.array(bag["gyro"])
    assert not np.any((gyro > GYRO_START + 0.05) & (gyro < GYRO_END - 0.05)), "gyro samples in the outage"
    cmd = np.array(bag["command"])
    inside = cmd[(cmd >= GYRO_START + 1.0) & (cmd < GYRO_END - 1.0)]
    # the controller's 10 Hz cycle on sim time: no gap, every period there
    assert inside.size >= 0.95 * 10.0 * (GYRO_END - GYRO_START - 2.0), inside.size
    assert np.diff(inside).max() < 0.25, f"command gap {np.diff(inside).max():.2f} s in the outage"
    h, _ = _errors(fault_run, GYRO_START, FAILURE)
    assert h < 10.0, f"{h:.1f} m during/after the gyro dropout"


def test_gyro_dropout_status_is_steady_and_aged(bag) -> None:
    """WARN from the timeout, ERROR past sensor_error_s, never back to OK inside; age grows."""
    rows = [(t, lvl, v) for t, lvl, _, v in bag["diag"] if GYRO_START + 5.0 <= t < GYRO_END - 0.5]
    assert rows, "no controller diagnostics in the outage"
    levels = [lvl for _, lvl, _ in rows]
    assert min(levels) >= 1, "status went back to OK inside the gyro outage (flapping)"
    first_error = next(i for i, lvl in enumerate(levels) if lvl == 2)
    assert all(lvl == 2 for lvl in levels[first_error:]), "ERROR fell back inside the outage"
    ages = np.array([float(v["gyro_outage_s"]) for _, _, v in rows])
    ts = np.array([t for t, _, _ in rows])
    assert np.all(np.diff(ages) >= 0.0)
    np.testing.assert_allclose(ages, ts - GYRO_START, atol=1.5)
    ok_after = [lvl for t, lvl, _, _ in bag["diag"] if GYRO_END + 5.0 <= t < FAILURE]
    assert ok_after and ok_after[-1] == 0, "status not OK again after the gyro came back"


def test_thruster_failure_detected_and_held(fault_run, bag) -> None:
    state = [(t, dict(zip(n, e, strict=True))) for t, n, e in bag["state"] if t >= FAILURE + 1.0]
    assert state and all(abs(s["azimuth_aft"]) < 1.0 for _, s in state), "aft azimuth still thrusting"
    failed = [
        (t, m) for t, lvl, m, v in bag["diag"] if lvl == 2 and v.get("failed_thruster") == "azimuth_aft"
    ]
    assert failed, "no ERROR naming the failed azimuth on /diagnostics"
    t_detect, message = failed[0]
    assert FAILURE < t_detect < FAILURE + 10.0, t_detect
    assert "azimuth_aft failed" in message
    h, _ = _errors(fault_run, FAILURE, fault_run.duration)
    assert h < 20.0, f"{h:.1f} m after the aft azimuth failed"


def test_same_outcome_as_the_batch(fault_run, batch) -> None:
    """One file, one outcome: the graph's peaks within 25 % (or 1 m) of the batch's."""
    for phase, (t0, t1) in {"gyro": (GYRO_START, FAILURE), "failure": (FAILURE, fault_run.duration)}.items():
        h, _ = _errors(fault_run, t0, t1)
        assert abs(h - batch[phase]) <= max(1.0, 0.25 * batch[phase]), (phase, h, batch[phase])
