"""``foxglove_bridge`` node: a live view of the graph in the Foxglove app (foxglove-sdk WebSocket).

Serves every topic of :data:`dp_interfaces.topics.TOPICS` in the node's namespace
(but the user's ``dp/setpoint``: the controller's latched ``dp/controller/setpoint``
says what is held, and ``ros2 topic pub -w 1`` keeps the controller as its only
subscriber) as the raw CDR bytes that arrive, each channel with its full
``ros2msg`` schema (rosbags' Jazzy typestore), so the app decodes them like a
ROS 2 bag; plus ``/tf`` (``map`` -> ``base_link`` from the ground truth) and
``/tf_static`` (sensor frames, re-sent every second for clients that join late),
built by :mod:`dp_interfaces.tf`.  The server advertises the Time capability and
broadcasts sim time from ``/clock``.  Bound to 127.0.0.1 unless ``host`` says
otherwise.  Messages flow only to subscribed clients (nothing is serialized
twice; the SDK drops the oldest for a slow client).

Open ``foxglove/dp_layout.json`` in the app (Layouts -> Import) and connect to
``ws://127.0.0.1:8765``.

Run::

    ros2 run dp_vessel_sim foxglove_bridge --ros-args -p port:=8765
"""

from __future__ import annotations

import sys
from functools import partial
from typing import Any

from foxglove.websocket import Capability
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosbags.typesys import Stores, get_typestore

import foxglove
from dp_interfaces.tf import TF_TYPE, TfBuilder
from dp_interfaces.topics import TF, TF_STATIC, TOPICS, Topic
from dp_runtime.diagnostics import Diagnostics
from dp_runtime.node import prefer_sim_time, quiet_after_shutdown, run_node
from dp_runtime.params import ParamSpec, StartupError, declare_parameters

__all__ = ["PARAMS", "FoxgloveBridge", "main"]

NODE_NAME = "foxglove_bridge"
PARAMS = (
    ParamSpec("port", 8765, "WebSocket port (0: any free port)", range=(0, 65535), read_only=True),
    ParamSpec(
        "host", "127.0.0.1", "address to bind; 127.0.0.1 keeps the view on this machine", read_only=True
    ),
)
#: Served topics: all but the user's set point.
SERVED = [t for t in TOPICS.values() if t.key != "setpoint"]


class FoxgloveBridge(Node):
    """The bridge node; see the module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        prefer_sim_time(self)
        values = declare_parameters(self, PARAMS)
        self._ctx = foxglove.Context()
        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        self._channels: dict[str, foxglove.Channel] = {}
        self.counts: dict[str, int] = {}
        self._diag = Diagnostics(self, "foxglove")
        self._tfb = TfBuilder(self.get_namespace())
        for topic in SERVED:
            self._serve(topic)
        self._tf = self._channel(TF, TF_TYPE)
        self._tf_static = self._channel(TF_STATIC, TF_TYPE)
        self._odom = TOPICS.odom.resolved(self.get_namespace())
        try:
            self.server = foxglove.start_server(
                name=f"dp-simulator{self.get_namespace() if self.get_namespace() != '/' else ''}",
                host=values["host"],
                port=values["port"],
                capabilities=[Capability.Time],
                supported_encodings=["cdr"],
                context=self._ctx,
            )
        except Exception as exc:  # port in use, bad address: one line, exit 2
            raise StartupError(
                f"{NODE_NAME}: cannot serve on {values['host']}:{values['port']}: {exc}"
            ) from None
        self.port = self.server.port
        self._static_timer = self.create_timer(
            1.0, quiet_after_shutdown(self, self._send_static), clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        self._diag.ok(f"serving ws://{values['host']}:{self.port}")
        self.get_logger().info(f"serving {len(self._channels)} channels on ws://{values['host']}:{self.port}")

    def _channel(self, name: str, msgtype: str) -> foxglove.Channel:
        msgdef, _ = self._typestore.generate_msgdef(msgtype, ros_version=2)
        ch = foxglove.Channel(
            name,
            message_encoding="cdr",
            schema=foxglove.Schema(name=msgtype, encoding="ros2msg", data=msgdef.encode()),
            context=self._ctx,
        )
        self._channels[name] = ch
        self.counts[name] = 0
        return ch

    def _serve(self, topic: Topic) -> None:
        name = topic.resolved(self.get_namespace())
        ch = self._channel(name, topic.type)
        topic.subscription(self, partial(self._on_message, name, ch), topic.qos, raw=True)

    def _on_message(self, name: str, ch: foxglove.Channel, data: bytes) -> None:
        now = self.get_clock().now().nanoseconds
        if name == "/clock":
            self.server.broadcast_time(now)
        if ch.has_sinks():
            ch.log(bytes(data), log_time=now)
        self.counts[name] += 1
        if name == self._odom and self._tf.has_sinks():
            tf = self._tfb.from_odometry(bytes(data))
            if tf is not None:
                self._tf.log(tf[0], log_time=now)

    def _send_static(self) -> None:
        if self._tf_static.has_sinks():
            self._tf_static.log(self._tfb.static(), log_time=self.get_clock().now().nanoseconds)

    def destroy_node(self) -> None:
        """Stop the server, then destroy the node."""
        server = getattr(self, "server", None)
        if server is not None:
            server.stop()
            self.server = None
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run dp_vessel_sim foxglove_bridge``."""
    return run_node(FoxgloveBridge, args)


if __name__ == "__main__":
    sys.exit(main())
