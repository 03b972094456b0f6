"""The topic table's from -> to columns are the nodes' real publishers and subscriptions.

Every node of the graph is built in process (a private context, nothing spun) and its
``publishers`` / ``subscriptions`` are compared with ``dp_interfaces.topics.TOPICS``
(which the graph runner also waits on before it starts the plant); README's from -> to
column is checked against the same table in ``test_readme_topics.py``.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from rclpy.parameter import Parameter

from dp_controller.lqg_controller import LqgControllerNode
from dp_controller.pid_controller import PidControllerNode
from dp_interfaces.topics import TOPICS
from dp_sensors.anemometer import AnemometerNode
from dp_sensors.gps import GpsNode
from dp_sensors.gyro import GyroNode
from dp_vessel_sim.bag_recorder import BagRecorder
from dp_vessel_sim.disturbances import DisturbanceNode
from dp_vessel_sim.vessel_plant import VesselPlant

pytestmark = pytest.mark.ros

REPO = Path(__file__).resolve().parents[2]
SCENARIO = str(REPO / "config" / "scenarios" / "exp6_full_environment_noise.yaml")
# Topics every node has from rclpy itself, not from the table.
RCLPY_OWN = {"/parameter_events", "/rosout"}


@pytest.fixture(scope="module")
def endpoints(tmp_path_factory: pytest.TempPathFactory, ros_domain: int):
    """{node name: (published topic names, subscribed topic names)} of the graph's nodes, the
    controller built once as LQG and once as PID."""
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx, domain_id=ros_domain)
    scenario = [Parameter("scenario_file", value=SCENARIO)]
    bag = str(tmp_path_factory.mktemp("endpoints") / "bag")
    makers = {
        "vessel_plant": lambda: VesselPlant(context=ctx, parameter_overrides=scenario),
        "disturbances": lambda: DisturbanceNode(context=ctx, parameter_overrides=scenario),
        "lqg_controller": lambda: LqgControllerNode(context=ctx),
        "pid_controller": lambda: PidControllerNode(context=ctx),
        "gps": lambda: GpsNode(context=ctx),
        "gyro": lambda: GyroNode(context=ctx),
        "anemometer": lambda: AnemometerNode(context=ctx),
        "bag_recorder": lambda: BagRecorder(
            context=ctx, parameter_overrides=[Parameter("output", value=bag)]
        ),
    }
    found = {}
    try:
        for name, make in makers.items():
            node = make()
            try:
                pubs = {p.topic_name for p in node.publishers} - RCLPY_OWN
                subs = {s.topic_name for s in node.subscriptions} - RCLPY_OWN
                found[name] = (pubs, subs)
            finally:
                node.destroy_node()
        yield found
    finally:
        rclpy.try_shutdown(context=ctx)


def _table_name(node: str) -> str:
    return "lqg_controller" if node == "pid_controller" else node


def test_every_publisher_is_the_tables_sender(endpoints) -> None:
    for node, (pubs, _) in endpoints.items():
        for name in pubs:
            topic = TOPICS[name]
            assert topic.sender in (_table_name(node), "all"), (
                f"{node} publishes {name}; table: {topic.sender}"
            )
    for name, topic in TOPICS.items():
        if topic.sender in ("user", "all"):
            continue
        senders = {_table_name(n) for n, (pubs, _) in endpoints.items() if topic.resolved() in pubs}
        assert senders == {topic.sender}, f"{name}: published by {sorted(senders)}, table: {topic.sender}"
    diag = TOPICS.diagnostics.resolved()
    assert all(diag in pubs for pubs, _ in endpoints.values()), "every node reports on /diagnostics"


def test_every_subscription_is_in_the_tables_receivers(endpoints) -> None:
    for name, topic in TOPICS.items():
        subs = {_table_name(n) for n, (_, s) in endpoints.items() if topic.resolved() in s}
        if topic.receivers == ("all",):  # /clock: every node but its publisher
            assert subs == {_table_name(n) for n in endpoints} - {topic.sender}, (name, sorted(subs))
            continue
        assert subs == set(topic.receivers), f"{name}: subscribed by {sorted(subs)}, table: {topic.receivers}"
