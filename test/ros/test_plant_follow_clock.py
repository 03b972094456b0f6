"""vessel_plant with follow_clock (a second vessel): no /clock of its own, steps to another plant's."""

from __future__ import annotations

from pathlib import Path

import pytest
from rclpy.parameter import Parameter

from dp_interfaces import convert
from dp_vessel_sim.vessel_plant import VesselPlant

pytestmark = pytest.mark.ros

SCENARIO = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp2_nonlinear_offset.yaml"


def test_follower_joins_the_clock_where_it_is_and_steps_to_it(context):
    node = VesselPlant(
        context=context,
        parameter_overrides=[
            Parameter("scenario_file", value=str(SCENARIO)),
            Parameter("follow_clock", value=True),
            Parameter("rtf", value=1000.0),  # pacing must play no part
        ],
    )
    try:
        stamps = []

        class _Rec:
            def publish(self, msg) -> None:
                stamps.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)

        node.pub_odom = _Rec()
        assert node.pub_clock is None  # publishes no /clock
        assert node.count_publishers("/clock") == 0
        node._on_tick()
        assert node.k == 0, "no /clock yet: no step"
        node._on_clock(convert.clock_msg(12.3))
        node._on_tick()
        assert node.t == pytest.approx(12.3)  # joined the other vessel's sim time, not from 0
        node._on_tick()
        assert node.t == pytest.approx(12.3)  # the clock has not moved: nor has the plant
        node._on_clock(convert.clock_msg(12.5))
        node._on_tick()
        assert node.t == pytest.approx(12.5)
        # nothing published at t = 0 (sensors would answer it with zero stamps)
        assert stamps and min(stamps) >= 12.3 - 1e-9, stamps
    finally:
        node.destroy_node()


def test_follower_exits_when_the_followed_clock_stops_and_its_source_is_gone(context, monkeypatch):
    """The leader's last /clock (best effort) may be lost: the follower must not wait for ever."""
    import dp_vessel_sim.vessel_plant as vp

    node = VesselPlant(
        context=context,
        parameter_overrides=[
            Parameter("scenario_file", value=str(SCENARIO)),
            Parameter("follow_clock", value=True),
            Parameter("duration_s", value=20.0),
        ],
    )
    publishers = [1]
    monkeypatch.setattr(node, "count_publishers", lambda topic: publishers[0])
    shutdowns = []
    monkeypatch.setattr(vp.rclpy, "try_shutdown", lambda context=None: shutdowns.append(context))
    try:
        node._on_clock(convert.clock_msg(10.0))
        node._on_tick()
        node._on_clock(convert.clock_msg(19.8))  # the leader's 20 s message never comes
        for _ in range(10):  # a bounded catch-up per tick
            node._on_tick()
        assert node.t == pytest.approx(19.8)
        node._clock_wall -= vp.CLOCK_GONE_AFTER_S + 1.0  # the clock has been quiet long enough
        node._on_tick()
        assert not node.finished and not shutdowns, "a publisher is still there: only a pause"
        publishers[0] = 0
        node._on_tick()
        assert node.finished and shutdowns
        assert node.t == pytest.approx(19.8)
    finally:
        node.destroy_node()
