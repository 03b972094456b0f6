"""The graph's contract: topic names, message types, QoS profiles and frame ids.

Every node makes its publishers and subscriptions through the :class:`Topic`
objects of :data:`TOPICS` (``TOPICS.odom.publisher(node)``,
``TOPICS.command.subscription(node, callback)``), so publisher and subscriber
of a topic always agree on name, type and QoS.  The table is also the
recorder's default topic list and README's topic table.

Names are relative (``dp/vessel/odom``): they resolve in the node's namespace,
so ``--ros-args -r __ns:=/vessel2`` moves a whole vessel's graph to
``/vessel2/dp/vessel/odom`` and two vessels can share one ROS domain.  Only
``/clock`` (one sim time for everybody), ``/diagnostics`` and the tf topics
are global, as in every ROS 2 system.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)

from dp_interfaces.frames import FRAME_ANEMOMETER, FRAME_BASE, FRAME_GPS, FRAME_IMU, FRAME_MAP, THRUSTER_NAMES

__all__ = [
    "FRAME_ANEMOMETER",
    "FRAME_BASE",
    "FRAME_GPS",
    "FRAME_IMU",
    "FRAME_MAP",
    "QOS_CLOCK",
    "QOS_COMMAND",
    "QOS_LATCHED",
    "QOS_SENSOR",
    "QOS_STATE",
    "TF",
    "TF_STATIC",
    "THRUSTER_NAMES",
    "TOPICS",
    "Topic",
    "TopicTable",
    "resolve",
]

# Frame ids and joint names live in the rclpy-free frames module (dp_core's bag
# analysis needs them too); re-exported here as part of the graph's contract.

# Queue depth of the streaming profiles. A node on a loaded two-core machine can be
# descheduled for tens of milliseconds; at rtf 20 the 10 Hz streams arrive every 5 ms
# of wall time, so a depth of 5 or 10 (rclpy's defaults) overwrites samples the node
# would have processed a moment later. 50 holds 250 ms of wall time at rtf 20.
STREAM_DEPTH = 50
# Sensor streams: best effort (rclpy's sensor-data profile), with a deeper queue.
QOS_SENSOR = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=STREAM_DEPTH,
    reliability=qos_profile_sensor_data.reliability,
    durability=qos_profile_sensor_data.durability,
)
# Commands, wrenches, odometry, diagnostics: reliable keep-last.
QOS_COMMAND = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=STREAM_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
QOS_STATE = QOS_COMMAND
# Set point: the latest one reaches late joiners.
QOS_LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
# /clock: rclpy's TimeSource subscribes best effort depth 1; a reliable publisher
# is compatible with it and with reliable recorders.
QOS_CLOCK = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)


@dataclass(frozen=True)
class Topic:
    """One row of the topic table, and the one way to publish or subscribe to it.

    Attributes
    ----------
    key : str
        Attribute name in :data:`TOPICS` (``odom``, ``command``, ...).
    name : str
        Relative name (``dp/vessel/odom``), or absolute for the global topics (``/clock``).
    type : str
        ROS type name, e.g. ``nav_msgs/msg/Odometry``.
    qos : rclpy.qos.QoSProfile
    sender : str
        Node that publishes it (``user`` or ``all`` for the special cases);
        ``lqg_controller`` stands for the controller node, LQG or PID.
    receivers : tuple of str
        Every node of the graph that subscribes (``all`` for ``/clock``), the
        bag recorder included where it records the topic by default; the
        optional Foxglove bridge, which subscribes to every topic, is left out.
        The graph runner waits for these endpoints before it starts the plant.
    notes : str
    """

    key: str
    name: str
    type: str
    qos: QoSProfile
    sender: str
    receivers: tuple[str, ...]
    notes: str

    @property
    def is_global(self) -> bool:
        """True for the topics that ignore the node namespace (``/clock``, ``/diagnostics``)."""
        return self.name.startswith("/")

    def resolved(self, namespace: str = "/") -> str:
        """The absolute name in ``namespace`` (``/vessel2/dp/vessel/odom``; default ``/dp/vessel/odom``)."""
        return resolve(self.name, namespace)

    @property
    def msg_class(self) -> type:
        """The rclpy message class of :attr:`type` (imported on first use)."""
        pkg, kind, name = self.type.split("/")
        return getattr(importlib.import_module(f"{pkg}.{kind}"), name)

    def publisher(self, node: Any, qos: QoSProfile | None = None) -> Any:
        """``node.create_publisher`` for this topic (QoS from the table unless given)."""
        return node.create_publisher(self.msg_class, self.name, self.qos if qos is None else qos)

    def subscription(
        self, node: Any, callback: Callable[[Any], None], qos: QoSProfile | None = None, raw: bool = False
    ) -> Any:
        """``node.create_subscription`` for this topic; ``raw=True`` delivers the serialized CDR bytes."""
        return node.create_subscription(
            self.msg_class, self.name, callback, self.qos if qos is None else qos, raw=raw
        )


def resolve(name: str, namespace: str = "/") -> str:
    """Absolute topic name of ``name`` in ``namespace`` (a name starting with ``/`` is returned as is)."""
    if name.startswith("/"):
        return name
    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    return f"{ns}/{name}"


class TopicTable(Mapping[str, Topic]):
    """The topics by name (``TOPICS["dp/vessel/odom"]``) and by key (``TOPICS.odom``).

    Iterating gives the names as written in the table (relative ones relative).
    Lookup also takes a name's absolute form in the root namespace
    (``TOPICS["/dp/vessel/odom"]``), which is how it appears in a bag of a
    graph run without a namespace.
    """

    def __init__(self, topics: tuple[Topic, ...]) -> None:
        self._by_name = {t.name: t for t in topics}
        self._by_key = {t.key: t for t in topics}
        if len(self._by_name) != len(topics) or len(self._by_key) != len(topics):
            raise ValueError("topic names and keys must be unique")

    def __getitem__(self, name: str) -> Topic:
        topic = self._by_name.get(name)
        if topic is None and name.startswith("/"):
            topic = self._by_name.get(name[1:])
        if topic is None:
            raise KeyError(name)
        return topic

    def __iter__(self) -> Iterator[str]:
        return iter(self._by_name)

    def __len__(self) -> int:
        return len(self._by_name)

    def __getattr__(self, key: str) -> Topic:
        try:
            return self.__dict__["_by_key"][key]
        except KeyError:
            raise AttributeError(key) from None


#: tf topics (global). tf2_msgs has no PyPI wheel, so no node publishes them over DDS;
#: the recorder writes them into the bag and the Foxglove bridge serves them.
TF = "/tf"
TF_STATIC = "/tf_static"

#: The graph's topics.
TOPICS = TopicTable(
    (
        Topic("clock", "/clock", "rosgraph_msgs/msg/Clock", QOS_CLOCK, "vessel_plant", ("all",), "sim time"),
        Topic(
            "odom",
            "dp/vessel/odom",
            "nav_msgs/msg/Odometry",
            QOS_STATE,
            "vessel_plant",
            ("gps", "gyro", "anemometer", "disturbances", "bag_recorder"),
            "ground truth, map (ENU) / base_link (FLU)",
        ),
        Topic(
            "odom_lf",
            "dp/vessel/odom_lf",
            "nav_msgs/msg/Odometry",
            QOS_STATE,
            "vessel_plant",
            ("disturbances", "bag_recorder"),
            "ground truth of the low-frequency motion alone (eq. 20 state, odom minus the "
            "wave-frequency motion), map (ENU) / base_link (FLU): where the wave loads act",
        ),
        Topic(
            "thruster_state",
            "dp/thrusters/state",
            "sensor_msgs/msg/JointState",
            QOS_STATE,
            "vessel_plant",
            ("lqg_controller", "bag_recorder"),
            "actual azimuth angle (position, rad, FLU) and thrust (effort, N) after rate limits",
        ),
        Topic(
            "wind",
            "dp/disturbance/wind",
            "geometry_msgs/msg/WrenchStamped",
            QOS_COMMAND,
            "disturbances",
            ("vessel_plant", "bag_recorder"),
            "base_link (FLU)",
        ),
        Topic(
            "waves",
            "dp/disturbance/waves",
            "geometry_msgs/msg/WrenchStamped",
            QOS_COMMAND,
            "disturbances",
            ("vessel_plant", "bag_recorder"),
            "base_link (FLU), first-order wave load (drives the wave-frequency motion)",
        ),
        Topic(
            "wave_drift",
            "dp/disturbance/wave_drift",
            "geometry_msgs/msg/WrenchStamped",
            QOS_COMMAND,
            "disturbances",
            ("vessel_plant", "bag_recorder"),
            "base_link (FLU), second-order mean and slowly varying wave drift",
        ),
        Topic(
            "current",
            "dp/disturbance/current",
            "geometry_msgs/msg/WrenchStamped",
            QOS_STATE,
            "vessel_plant",
            ("bag_recorder",),
            "base_link (FLU), load the current causes (the plant applies the current itself, "
            "through the relative velocity; published at the odometry rate for the record)",
        ),
        Topic(
            "environment_wind",
            "dp/environment/wind",
            "geometry_msgs/msg/Vector3Stamped",
            QOS_STATE,
            "disturbances",
            ("anemometer", "bag_recorder"),
            "ground truth: air velocity over ground (m/s), map (ENU)",
        ),
        Topic(
            "apparent_wind",
            "dp/sensors/anemometer/wind",
            "geometry_msgs/msg/Vector3Stamped",
            QOS_SENSOR,
            "anemometer",
            ("lqg_controller", "bag_recorder"),
            "apparent wind: air velocity relative to the vessel (m/s), anemometer_link (FLU)",
        ),
        Topic(
            "gps",
            "dp/sensors/gps/fix",
            "sensor_msgs/msg/NavSatFix",
            QOS_SENSOR,
            "gps",
            ("lqg_controller", "bag_recorder"),
            "geodetic, covariance from the noise model",
        ),
        Topic(
            "imu",
            "dp/sensors/gyro/imu",
            "sensor_msgs/msg/Imu",
            QOS_SENSOR,
            "gyro",
            ("lqg_controller", "bag_recorder"),
            "orientation (ENU) + covariance; angular velocity and acceleration unknown (-1)",
        ),
        Topic(
            "setpoint",
            "dp/setpoint",
            "geometry_msgs/msg/PoseStamped",
            QOS_LATCHED,
            "user",
            ("lqg_controller",),
            "transient-local; desired position/heading in map",
        ),
        Topic(
            "active_setpoint",
            "dp/controller/setpoint",
            "geometry_msgs/msg/PoseStamped",
            QOS_LATCHED,
            "lqg_controller",
            ("bag_recorder",),
            "transient-local; the set point the controller holds (the user's, or its first estimate "
            "until one comes), republished on every change: recorders and viewers started at any "
            "time get it",
        ),
        Topic(
            "command",
            "dp/thrusters/command",
            "sensor_msgs/msg/JointState",
            QOS_COMMAND,
            "lqg_controller",
            ("vessel_plant", "bag_recorder"),
            "names azimuth_aft, azimuth_fwd; position = angle (rad, FLU), effort = thrust (N)",
        ),
        Topic(
            "estimate",
            "dp/controller/estimate",
            "nav_msgs/msg/Odometry",
            QOS_STATE,
            "lqg_controller",
            ("bag_recorder",),
            "Kalman estimate, map/base_link",
        ),
        Topic(
            "tau",
            "dp/controller/tau",
            "geometry_msgs/msg/WrenchStamped",
            QOS_COMMAND,
            "lqg_controller",
            ("bag_recorder",),
            "demanded generalized force, base_link (FLU)",
        ),
        Topic(
            "diagnostics",
            "/diagnostics",
            "diagnostic_msgs/msg/DiagnosticArray",
            QOS_COMMAND,
            "all",
            ("bag_recorder",),
            "sensor timeouts, saturation, dropped inputs",
        ),
    )
)
