"""The anemometer node in process: apparent wind from the wind field and the vessel's motion."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rclpy.parameter import Parameter

from dp_core.environment.wind import Wind
from dp_interfaces import convert
from dp_sensors.anemometer import AnemometerNode

pytestmark = pytest.mark.ros

SENSORS = Path(__file__).resolve().parents[2] / "config" / "sensors" / "pb200.yaml"


@pytest.fixture
def node(context):
    n = AnemometerNode(
        context=context,
        parameter_overrides=[
            Parameter("sensors_file", value=str(SENSORS)),
            Parameter("noise_enabled", value=False),
            Parameter("use_sim_time", value=False),
        ],
    )
    sent: list = []
    n.publisher.publish = sent.append  # capture instead of publishing
    n.sent = sent
    try:
        yield n
    finally:
        n.destroy_node()


def _odom(t: float, psi: float, nu=(0.5, -0.2, 0.0)):
    return convert.odometry_msg([10.0, -5.0, psi], list(nu), t)


def test_no_sample_before_the_wind_field_then_the_apparent_wind_at_its_rate(node):
    node._on_odometry(_odom(0.0, 0.3))
    assert node.sent == []  # no wind field yet: nothing, not a dropout
    assert node.dropouts == 0
    air = np.array([-12.0, -9.0])  # 15 m/s from 037 deg (north-east)
    for k in range(1, 41):  # 4 s of 10 Hz odometry, the wind field at 2 Hz
        if k % 5 == 1:
            node._on_wind(convert.air_velocity_msg(air, 0.1 * (k - 1)))
        node._on_odometry(_odom(0.1 * k, 0.3))
    assert len(node.sent) == 8  # 2 Hz
    msg = node.sent[-1]
    assert msg.header.frame_id == "anemometer_link"
    speed, angle = convert.parse_apparent_wind(msg)
    want = Wind.relative_wind_from_air(air, 0.3, (0.5, -0.2, 0.0))
    assert (speed, angle) == pytest.approx(want, abs=1e-9)
    # a wind from about 37 deg on a vessel heading 17 deg: from the starboard bow
    assert -math.pi / 2 < angle < 0.0 and speed > 15.0


def test_stale_wind_field_is_not_sampled(node):
    node._on_wind(convert.air_velocity_msg([5.0, 0.0], 0.0))
    node._on_odometry(_odom(0.5, 0.0))
    assert len(node.sent) == 1
    node._on_odometry(_odom(3.0, 0.0))  # wind field 3 s old > wind_timeout_s 2 s
    assert len(node.sent) == 1 and node.dropouts == 0


def test_rejects_bad_parameters(node):
    res = node.set_parameters([Parameter("sigma_speed_percent", value=150.0)])[0]
    assert not res.successful and "sigma_speed_percent" in res.reason
    res = node.set_parameters([Parameter("sigma_direction_deg", value=5.0)])[0]
    assert res.successful
