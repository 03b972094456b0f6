"""The graph's contract: topic names, message types, QoS profiles and frame ids.

Every node takes its topic names and QoS from here, so publisher and
subscriber of a topic always agree.  The table is
also the recorder's default topic list and README's topic table.
"""

from __future__ import annotations

from dataclasses import dataclass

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
    "THRUSTER_NAMES",
    "TOPICS",
    "Topic",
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
    """One row of the topic table."""

    name: str
    type: str  # ROS type name, e.g. "nav_msgs/msg/Odometry"
    qos: QoSProfile
    publisher: str
    subscribers: tuple[str, ...]
    notes: str


TOPICS: dict[str, Topic] = {
    t.name: t
    for t in (
        Topic("/clock", "rosgraph_msgs/msg/Clock", QOS_CLOCK, "vessel_plant", ("all",), "sim time"),
        Topic(
            "/dp/vessel/odom",
            "nav_msgs/msg/Odometry",
            QOS_STATE,
            "vessel_plant",
            ("gps", "gyro", "anemometer", "disturbances", "bag_recorder"),
            "ground truth, map (ENU) / base_link (FLU)",
        ),
        Topic(
            "/dp/vessel/odom_lf",
            "nav_msgs/msg/Odometry",
            QOS_STATE,
            "vessel_plant",
            ("disturbances", "bag_recorder"),
            "ground truth of the low-frequency motion alone (eq. 20 state, odom minus the "
            "wave-frequency motion), map (ENU) / base_link (FLU): where the wave loads act",
        ),
        Topic(
            "/dp/thrusters/state",
            "sensor_msgs/msg/JointState",
            QOS_STATE,
            "vessel_plant",
            ("bag_recorder",),
            "actual azimuth angle (position, rad, FLU) and thrust (effort, N) after rate limits",
        ),
        Topic(
            "/dp/disturbance/wind",
            "geometry_msgs/msg/WrenchStamped",
            QOS_COMMAND,
            "disturbances",
            ("vessel_plant",),
            "base_link (FLU)",
        ),
        Topic(
            "/dp/disturbance/waves",
            "geometry_msgs/msg/WrenchStamped",
            QOS_COMMAND,
            "disturbances",
            ("vessel_plant",),
            "base_link (FLU), first-order wave load (drives the wave-frequency motion)",
        ),
        Topic(
            "/dp/disturbance/wave_drift",
            "geometry_msgs/msg/WrenchStamped",
            QOS_COMMAND,
            "disturbances",
            ("vessel_plant",),
            "base_link (FLU), second-order mean and slowly varying wave drift",
        ),
        Topic(
            "/dp/disturbance/current",
            "geometry_msgs/msg/WrenchStamped",
            QOS_STATE,
            "vessel_plant",
            ("bag_recorder",),
            "base_link (FLU), load the current causes (the plant applies the current itself, "
            "through the relative velocity; published at the odometry rate for the record)",
        ),
        Topic(
            "/dp/environment/wind",
            "geometry_msgs/msg/Vector3Stamped",
            QOS_STATE,
            "disturbances",
            ("anemometer",),
            "ground truth: air velocity over ground (m/s), map (ENU)",
        ),
        Topic(
            "/dp/sensors/anemometer/wind",
            "geometry_msgs/msg/Vector3Stamped",
            QOS_SENSOR,
            "anemometer",
            ("lqg_controller",),
            "apparent wind: air velocity relative to the vessel (m/s), anemometer_link (FLU)",
        ),
        Topic(
            "/dp/sensors/gps/fix",
            "sensor_msgs/msg/NavSatFix",
            QOS_SENSOR,
            "gps",
            ("lqg_controller",),
            "geodetic, covariance from the noise model",
        ),
        Topic(
            "/dp/sensors/gyro/imu",
            "sensor_msgs/msg/Imu",
            QOS_SENSOR,
            "gyro",
            ("lqg_controller",),
            "orientation (ENU) + covariance; angular velocity and acceleration unknown (-1)",
        ),
        Topic(
            "/dp/setpoint",
            "geometry_msgs/msg/PoseStamped",
            QOS_LATCHED,
            "user",
            ("lqg_controller",),
            "transient-local; desired position/heading in map",
        ),
        Topic(
            "/dp/thrusters/command",
            "sensor_msgs/msg/JointState",
            QOS_COMMAND,
            "lqg_controller",
            ("vessel_plant",),
            "names azimuth_aft, azimuth_fwd; position = angle (rad, FLU), effort = thrust (N)",
        ),
        Topic(
            "/dp/controller/estimate",
            "nav_msgs/msg/Odometry",
            QOS_STATE,
            "lqg_controller",
            ("bag_recorder",),
            "Kalman estimate, map/base_link",
        ),
        Topic(
            "/dp/controller/tau",
            "geometry_msgs/msg/WrenchStamped",
            QOS_COMMAND,
            "lqg_controller",
            ("bag_recorder",),
            "demanded generalized force, base_link (FLU)",
        ),
        Topic(
            "/diagnostics",
            "diagnostic_msgs/msg/DiagnosticArray",
            QOS_COMMAND,
            "all",
            ("bag_recorder",),
            "sensor timeouts, saturation, dropped inputs",
        ),
    )
}
