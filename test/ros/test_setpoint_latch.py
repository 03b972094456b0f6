"""The README's set-point line works published before or after the controller and recorder start.

``ros2 topic pub --once -w 1 /dp/setpoint ...`` waits for one matched subscription (the
controller is the only subscriber of dp/setpoint: the recorder and the live view take
the controller's latched dp/controller/setpoint), publishes once and exits. Here a
publisher does exactly that in process, once before the controller exists and once
after; a late subscriber (a recorder started last) still gets what the controller holds.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from test_node_params import _files, _lqg_one_fix

from dp_controller.lqg_controller import LqgControllerNode
from dp_interfaces import convert
from dp_interfaces.topics import TOPICS

pytestmark = pytest.mark.ros


def _spin_until(executor, predicate, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, f"timed out waiting for {what}"
        executor.spin_once(timeout_sec=0.05)


def _pub_once_when_matched(executor, node, eta) -> None:
    """``ros2 topic pub --once -w 1``: wait for one subscription, publish, go away."""
    pub = TOPICS.setpoint.publisher(node)
    _spin_until(executor, lambda: pub.get_subscription_count() >= 1, 20.0, "a set-point subscriber")
    pub.publish(convert.pose_msg(eta, 0.0))  # stamp zero, as ros2 topic pub leaves it
    executor.spin_once(timeout_sec=0.2)
    node.destroy_publisher(pub)


@pytest.mark.parametrize("before", [True, False], ids=["published-before", "published-after"])
def test_setpoint_reaches_the_controller_and_late_recorders(context, before):
    executor = SingleThreadedExecutor(context=context)
    user = rclpy.create_node("user_cli", context=context)
    executor.add_node(user)
    eta = np.array([5.0, -3.0, 0.4])
    ctrl = None
    late = None
    try:
        th = None
        if before:  # the CLI waits (-w 1) for the controller that is not there yet
            th = threading.Thread(target=_pub_once_when_matched, args=(executor, user, eta))
            th.start()
            time.sleep(0.5)
        ctrl = LqgControllerNode(
            context=context,
            parameter_overrides=[*_files(), Parameter("controller_file", value=_lqg_one_fix())],
        )
        if before:
            th.join(30.0)
            assert not th.is_alive()
        executor.add_node(ctrl)
        if not before:
            _pub_once_when_matched(executor, user, eta)
        _spin_until(executor, lambda: ctrl.setpoint is not None, 10.0, "the controller's set point")
        assert np.allclose(ctrl.setpoint, eta)
        # a recorder that starts now, after the user's publisher is gone
        late = rclpy.create_node("late_recorder", context=context)
        got = []
        TOPICS.active_setpoint.subscription(late, got.append)
        executor.add_node(late)
        _spin_until(executor, lambda: bool(got), 10.0, "the latched active set point")
        assert np.allclose(convert.parse_pose(got[-1]), eta)
    finally:
        executor.shutdown(timeout_sec=1.0)
        for n in (late, ctrl, user):
            if n is not None:
                n.destroy_node()
