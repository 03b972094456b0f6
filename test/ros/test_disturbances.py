"""The disturbances node in process: loads on the low-frequency state, none without it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rclpy.parameter import Parameter

from dp_interfaces import convert
from dp_vessel_sim.disturbances import DisturbanceNode

pytestmark = pytest.mark.ros

SCENARIO = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp6_full_environment_noise.yaml"


@pytest.fixture
def node(context):
    n = DisturbanceNode(
        context=context,
        parameter_overrides=[
            Parameter("scenario_file", value=str(SCENARIO)),
            Parameter("use_sim_time", value=False),
        ],
    )
    sent: dict[str, list] = {name: [] for name in n.pubs}
    for name, pub in n.pubs.items():
        pub.publish = sent[name].append  # capture instead of publishing
    n.pub_air.publish = lambda msg: None
    n.sent = sent
    try:
        yield n
    finally:
        n.destroy_node()


def test_no_loads_without_the_low_frequency_state(node):
    for k in range(5):
        node._on_odom(convert.odometry_msg([1.0, 2.0, 0.1], [0.3, 0.0, 0.0], 0.1 * k))
    assert all(v == [] for v in node.sent.values())
    assert "odom_lf" in node.diagnostics._message


def test_waves_act_on_the_low_frequency_state_and_no_current_wrench(node):
    """Same total odometry, another low-frequency state: the wave loads follow the
    low-frequency pose (as in the batch simulator); the current is the plant's own."""
    assert "current" not in node.pubs
    assert node.environment.current is None  # built without it: the plant applies the current
    t = 200.0  # after the 120 s ramp
    eta, nu = [1.0, 2.0, 0.1], [0.6, -0.4, 0.01]  # total: low-frequency + wave-frequency
    eta_lf, nu_lf = [0.9, 2.1, 0.09], [0.1, 0.05, 0.0]
    node._on_odom_lf(convert.odometry_msg(eta_lf, nu_lf, t))
    node._on_odom(convert.odometry_msg(eta, nu, t))
    waves = convert.parse_wrench(node.sent["waves"][-1])
    f = node.environment.forces(t, np.array(eta), np.array(nu), wave_eta=np.array(eta_lf))
    np.testing.assert_allclose(waves, f.waves_first, rtol=1e-6, atol=1e-3)
    at_total = node.environment.forces(t, np.array(eta), np.array(nu)).waves_first
    assert not np.allclose(waves, at_total, rtol=1e-3)
    # a low-frequency state older than odom_timeout_s stops the output again
    n_before = len(node.sent["waves"])
    node._on_odom(convert.odometry_msg(eta, nu, t + 5.0))
    assert len(node.sent["waves"]) == n_before
