"""A new set point on /dp/setpoint moves the vessel there (node graph, one process per node).

Calm water (thesis experiment 2's scenario: nonlinear model, no disturbances, no
noise). After the vessel has settled on the scenario's set point, the test
publishes a new one 15 m north, 10 m west and 20 deg to starboard (transient-local,
as a user would with ``ros2 topic pub``); by the end of the run the vessel holds it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped

from dp_core.frames import wrap_angle
from dp_interfaces import convert
from dp_interfaces.topics import TOPICS
from dp_vessel_sim.graph import run_graph

pytestmark = pytest.mark.graph

SCENARIO = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp2_nonlinear_offset.yaml"
NEW = np.array([15.0, -10.0, math.radians(20.0)])
# In the batch simulator the vessel is within 1 m / 1 deg of the scenario's set point from
# 121 s and of the new one 125 s after the switch (0.03 m off 250-300 s after it).
SWITCH_AT = 200.0
DURATION = 500.0
# Calm water: nothing here depends on the loop's timing margins (the storm tests run at
# rtf 5), so the graph runs as fast as the machine lets it; the plant holds sim time for
# a late command, so the loop stays in step whatever rtf it achieves.
RTF = 25.0


def test_new_setpoint_moves_the_vessel(tmp_path: Path) -> None:
    state: dict[str, object] = {}

    def inject(node, t: float) -> None:
        if t >= SWITCH_AT and "pub" not in state:
            pub = node.create_publisher(PoseStamped, "/dp/setpoint", TOPICS["/dp/setpoint"].qos)
            pub.publish(convert.pose_msg(NEW, t))
            state["pub"] = pub  # kept alive: transient-local keeps the latest for late joiners

    run = run_graph(SCENARIO, tmp_path, duration=DURATION, rtf=RTF, progress=None, inject=inject)
    assert "pub" in state
    samples = np.array(run.errors)  # (t, horizontal error to the scenario's set point, heading error)
    before = samples[(samples[:, 0] > SWITCH_AT - 20.0) & (samples[:, 0] < SWITCH_AT)]
    assert before.size and before[:, 1].max() < 1.0, "settled on the first set point before the switch"
    poses = np.array(run.poses)
    tail = poses[poses[:, 0] > DURATION - 50.0]
    assert tail.size
    assert np.all(np.hypot(tail[:, 1] - NEW[0], tail[:, 2] - NEW[1]) < 1.0)
    assert np.all(np.abs(wrap_angle(tail[:, 3] - NEW[2])) < math.radians(1.0))
