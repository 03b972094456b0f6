"""Two complete vessels side by side in one ROS domain, one sim time, no crosstalk.

Vessel A runs in namespace /va and owns /clock; vessel B runs in /vb and its plant
follows A's /clock (``follow_clock``). Both start from the calm exp2 scenario's offset
pose (10 m, 10 m, 10 deg) and hold different set points 25 m and 30 deg apart: with
any crosstalk (B's controller fed A's GPS, A's plant driven by B's commands, two
/clock sources) at least one of them would not hold its own. Each bag holds only its
own vessel's topics (plus the global ones) and dp-analyze reads it by its namespace.
"""

from __future__ import annotations

import math
import threading
from pathlib import Path

import numpy as np
import pytest
import yaml

from dp_analysis import load_bag
from dp_core.frames import wrap_angle
from dp_vessel_sim.graph import run_graph

pytestmark = pytest.mark.graph

SCENARIO = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp2_nonlinear_offset.yaml"
SP_A = np.array([0.0, 0.0, 0.0])
SP_B = np.array([25.0, 0.0, math.radians(30.0)])
# In the batch simulator each vessel is within 1 m / 1 deg of its set point from 121 s (A)
# and 132 s (B), 0.08 m off at most over the last minute of 300 s.
DURATION = 300.0
# Calm water: both vessels hold their set points to centimetres, far inside the bounds,
# so the loop's timing margins (the storm tests run at rtf 5) matter little here; not as
# fast as the single-vessel calm tests, since the follower steps to the leader's /clock
# and never holds sim time for its own late commands.
RTF = 10.0


def test_two_namespaced_vessels_each_hold_their_own_setpoint(tmp_path: Path, graph_domain: int) -> None:
    runs: dict[str, object] = {}

    def vessel(name: str, sp: np.ndarray, follow: bool) -> None:
        try:
            runs[name] = run_graph(
                SCENARIO,
                tmp_path / name,
                duration=DURATION,
                rtf=RTF,
                domain_id=graph_domain,
                progress=None,
                namespace=name,
                follow_clock=follow,
                setpoint=sp,
            )
        except BaseException as exc:  # reported by the main thread
            runs[name] = exc

    threads = [
        threading.Thread(target=vessel, args=("vb", SP_B, True)),  # B first: it waits for A's /clock
        threading.Thread(target=vessel, args=("va", SP_A, False)),
    ]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=60.0 + 4.0 * DURATION / RTF)
    for name in ("va", "vb"):
        assert not isinstance(runs.get(name), BaseException), f"{name}: {runs.get(name)!r}"
        assert name in runs, f"{name} did not finish"

    for name, sp in (("va", SP_A), ("vb", SP_B)):
        run = runs[name]
        poses = np.array(run.poses)
        tail = poses[poses[:, 0] > DURATION - 60.0]
        assert tail.size, name
        dist = np.hypot(tail[:, 1] - sp[0], tail[:, 2] - sp[1])
        assert np.all(dist < 1.0), (name, dist.max())
        assert np.all(np.abs(wrap_angle(tail[:, 3] - sp[2])) < math.radians(1.0)), name
        # the bag holds this vessel's topics and the global ones only
        meta = yaml.safe_load((run.bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        topics = {t["topic_metadata"]["name"] for t in meta["topics_with_message_count"]}
        assert all(
            t.startswith(f"/{name}/") or t in ("/clock", "/diagnostics", "/tf", "/tf_static") for t in topics
        )
        data = load_bag(run.bag)  # found under its namespace
        held = data.get("setpoint").values[-1]
        assert np.allclose(held[:2], sp[:2], atol=1e-6), (name, held)
    # one sim time: B's ground truth is stamped on A's clock grid and ends with it
    ta, tb = np.array(runs["va"].poses)[:, 0], np.array(runs["vb"].poses)[:, 0]
    assert abs(ta[-1] - tb[-1]) < 0.25  # one /clock period (5 Hz): the last may be lost
