"""``tf2_msgs/msg/TFMessage`` for the vessel, serialized with rosbags (tf2_msgs has no PyPI wheel).

One implementation for the recorder (``/tf`` and ``/tf_static`` in bags) and the
Foxglove bridge (live): ``map`` -> ``base_link`` from a ground-truth odometry
message (its pose, already ENU/FLU) and ``base_link`` -> every sensor frame
(identities: the sensor models measure at the body origin).  In a namespace the
child frames carry it as a prefix (``vessel2/base_link``); ``map`` is shared.
No rclpy.
"""

from __future__ import annotations

from typing import Any

from rosbags.typesys import Stores, get_typestore

from dp_interfaces.frames import FRAME_ANEMOMETER, FRAME_BASE, FRAME_GPS, FRAME_IMU, FRAME_MAP

__all__ = ["SENSOR_FRAMES", "TF_TYPE", "TfBuilder"]

TF_TYPE = "tf2_msgs/msg/TFMessage"
#: Sensor frames under base_link in /tf_static.
SENSOR_FRAMES = (FRAME_GPS, FRAME_IMU, FRAME_ANEMOMETER)


class TfBuilder:
    """Serialized TFMessages for one vessel.

    Parameters
    ----------
    namespace : str
        The vessel's ROS namespace (``""`` or ``"/"``: no frame prefix).
    """

    def __init__(self, namespace: str = "") -> None:
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        ns = namespace.strip("/")
        self.prefix = f"{ns}/" if ns else ""
        self.base = self.prefix + FRAME_BASE
        t = self.typestore.types
        self._tfm, self._tr, self._tf = (
            t[TF_TYPE],
            t["geometry_msgs/msg/TransformStamped"],
            t["geometry_msgs/msg/Transform"],
        )
        self._vec, self._quat, self._hdr = (
            t["geometry_msgs/msg/Vector3"],
            t["geometry_msgs/msg/Quaternion"],
            t["std_msgs/msg/Header"],
        )
        self._time = t["builtin_interfaces/msg/Time"]

    @property
    def msgdef(self) -> str:
        """Full ros2msg definition of TFMessage (for a bag schema or a Foxglove channel)."""
        return self.typestore.generate_msgdef(TF_TYPE, ros_version=2)[0]

    @property
    def type_hash(self) -> str:
        """RIHS01 hash of TFMessage."""
        return self.typestore.hash_rihs01(TF_TYPE)

    def _serialize(self, transforms: list[Any]) -> bytes:
        return bytes(self.typestore.serialize_cdr(self._tfm(transforms=transforms), TF_TYPE))

    def from_odometry(self, odom_cdr: bytes) -> tuple[bytes, Any] | None:
        """``(map -> base_link TFMessage, its stamp)`` from a serialized odometry; None if it is garbage."""
        try:
            odom = self.typestore.deserialize_cdr(odom_cdr, "nav_msgs/msg/Odometry")
        except Exception:  # somebody else's garbage on the odometry topic: no transform from it
            return None
        p, q = odom.pose.pose.position, odom.pose.pose.orientation
        tr = self._tr(
            header=self._hdr(stamp=odom.header.stamp, frame_id=FRAME_MAP),
            child_frame_id=self.base,
            transform=self._tf(
                translation=self._vec(x=p.x, y=p.y, z=p.z), rotation=self._quat(x=q.x, y=q.y, z=q.z, w=q.w)
            ),
        )
        return self._serialize([tr]), odom.header.stamp

    def static(self, stamp: Any = None) -> bytes:
        """``base_link -> sensor frame`` identities, one TFMessage."""
        stamp = stamp if stamp is not None else self._time(sec=0, nanosec=0)
        return self._serialize(
            [
                self._tr(
                    header=self._hdr(stamp=stamp, frame_id=self.base),
                    child_frame_id=self.prefix + frame,
                    transform=self._tf(
                        translation=self._vec(x=0.0, y=0.0, z=0.0),
                        rotation=self._quat(x=0.0, y=0.0, z=0.0, w=1.0),
                    ),
                )
                for frame in SENSOR_FRAMES
            ]
        )
