"""Record the graph's topics into a rosbag2 MCAP bag.

The ``bag_recorder`` node subscribes to every topic of
:data:`dp_interfaces.topics.TOPICS` (or the list in its ``topics`` parameter)
with raw subscriptions, so each message is stored as the serialized CDR bytes
that arrived, untouched.  The bag is written with ``rosbags``: a rosbag2
directory with ``metadata.yaml`` version 9 and one ``.mcap`` file whose
schemas carry the full ``ros2msg`` message definitions of ROS 2 Jazzy (so
MCAP tools such as Foxglove and PlotJuggler, and ``dp-analyze``, decode it
without the message packages; the tests check it with mcap-ros2-support) and
whose channels carry the offered QoS profiles (the topic table's).

Each message is stamped with its receive time on the node clock: wall time by
default (as ``ros2 bag record`` does), simulated time when ``use_sim_time`` is
true.  SIGINT and SIGTERM close the bag cleanly (MCAP footer and
``metadata.yaml`` written) and the per-topic message counts are logged.

Parameters
----------
output : str
    Bag directory to create (must not exist); empty (the default) means
    ``runs/<UTC time>/bag`` relative to the working directory.
topics : string array
    Topic names to record, each a key of ``TOPICS``; default all of them.
use_sim_time : bool
    Standard ROS parameter.

Run with ``ros2 run dp_vessel_sim bag_recorder`` (or the project's own
starter); on a full ROS 2 install ``ros2 bag record -s mcap <topics>``
produces a bag of the same layout.
"""

from __future__ import annotations

import datetime as _dt
import importlib
import sys
from functools import partial
from pathlib import Path

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from rosbags.interfaces import (
    Connection,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_typestore

from dp_interfaces.topics import TOPICS, Topic
from dp_runtime.node import Diagnostics, ParamSpec, StartupError, declare_parameters, run_node

__all__ = ["PARAMS", "BagRecorder", "RecorderError", "default_output", "main", "to_rosbags_qos"]

NODE_NAME = "bag_recorder"
# The recorder keeps more samples queued than the publishers do, so that a short
# stall of its callback (disk flush) does not drop reliable messages.
_MIN_DEPTH = 100


class RecorderError(StartupError):
    """The bag cannot be created; one line, exit status 2 (via ``run_node``)."""


def default_output(now: _dt.datetime | None = None) -> str:
    """Default bag directory ``runs/<UTC time>/bag`` (e.g. ``runs/20250101T120000Z/bag``)."""
    now = now or _dt.datetime.now(_dt.UTC)
    return str(Path("runs") / now.strftime("%Y%m%dT%H%M%SZ") / "bag")


def _check_topics(names: list) -> str | None:
    """Reason why ``names`` is not a valid ``topics`` value, or None."""
    if not names:
        return "must name at least one topic"
    unknown = [n for n in names if n not in TOPICS]
    if unknown:
        return f"unknown topic {unknown[0]!r}; allowed: {', '.join(TOPICS)}"
    if len(set(names)) != len(names):
        return "each topic may be listed once"
    return None


def _check_output(path: str) -> str | None:
    if not path:
        return "must name a bag directory"
    if Path(path).exists():
        return f"{path} exists already; a bag is never overwritten"
    return None


#: The node's parameters (``use_sim_time`` is rclpy's own).
PARAMS = (
    ParamSpec(
        "output",
        "",
        "bag directory to create (must not exist); empty: runs/<UTC time>/bag",
        read_only=True,
    ),
    ParamSpec(
        "topics",
        list(TOPICS),
        f"topics to record, any of: {', '.join(TOPICS)}",
        read_only=True,
        check=_check_topics,
    ),
)


def _qos_time(duration) -> QosTime:  # rclpy.duration.Duration
    sec, nsec = divmod(int(duration.nanoseconds), 1_000_000_000)
    return QosTime(sec, nsec)


def to_rosbags_qos(qos: QoSProfile) -> Qos:
    """The rosbags description of an rclpy QoS profile (same rmw enum values)."""
    return Qos(
        history=QosHistory(int(qos.history)),
        depth=int(qos.depth),
        reliability=QosReliability(int(qos.reliability)),
        durability=QosDurability(int(qos.durability)),
        deadline=_qos_time(qos.deadline),
        lifespan=_qos_time(qos.lifespan),
        liveliness=QosLiveliness(int(qos.liveliness)),
        liveliness_lease_duration=_qos_time(qos.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions),
    )


def _subscription_qos(qos: QoSProfile) -> QoSProfile:
    """The table's QoS with a deeper queue (a latched topic keeps its depth)."""
    if qos.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        return qos
    return QoSProfile(
        history=qos.history,
        depth=max(int(qos.depth), _MIN_DEPTH),
        reliability=qos.reliability,
        durability=qos.durability,
    )


def _message_class(type_name: str) -> type:
    """Python message class of ``pkg/msg/Type`` (no rosidl_runtime_py wheel exists)."""
    pkg, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


class BagRecorder(Node):
    """Node that writes raw messages of the chosen topics into an MCAP bag.

    Parameters
    ----------
    **kwargs
        Passed to :class:`rclpy.node.Node` (e.g. ``parameter_overrides``).

    Raises
    ------
    dp_runtime.node.ParameterError
        If ``topics`` is empty, repeats or names a topic not in ``TOPICS``.
    RecorderError
        If ``output`` exists already or cannot be created.
    """

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        values = declare_parameters(self, PARAMS)
        output = values["output"] or default_output()
        reason = _check_output(output)
        if reason is not None:
            raise RecorderError(f"{NODE_NAME}: parameter 'output': {reason}")
        self.path = Path(output)
        self._topics = [TOPICS[n] for n in values["topics"]]
        self._writer: Writer | None = self._open_writer(self.path)
        self._connections: dict[str, Connection] = {}
        self.counts: dict[str, int] = {}
        self.write_errors = 0
        self._diag = Diagnostics(self, str(self.path))
        typestore = get_typestore(Stores.ROS2_JAZZY)
        try:
            for topic in self._topics:
                self._add_topic(topic, typestore)
        except BaseException:
            self.close()  # leave a valid (empty) bag, not a half-written one
            raise
        self._diag.ok("recording")
        self.get_logger().info(f"recording {len(self._topics)} topics into {self.path}")

    # -- set-up -------------------------------------------------------------
    @staticmethod
    def _open_writer(path: Path) -> Writer:
        try:
            writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
            writer.open()
        except (WriterError, OSError) as exc:
            raise RecorderError(f"{NODE_NAME}: parameter 'output': cannot create bag {path}: {exc}") from None
        return writer

    def _add_topic(self, topic: Topic, typestore) -> None:
        # msgdef and RIHS01 hash come from the Jazzy typestore (add_connection
        # generates them): the schema embeds the full ros2msg definition.
        self._connections[topic.name] = self._writer.add_connection(
            topic.name,
            topic.type,
            typestore=typestore,
            offered_qos_profiles=[to_rosbags_qos(topic.qos)],
        )
        self.counts[topic.name] = 0
        self._diag.set_value(topic.name, 0)
        self.create_subscription(
            _message_class(topic.type),
            topic.name,
            partial(self._on_message, topic.name),
            _subscription_qos(topic.qos),
            raw=True,
        )

    # -- recording ----------------------------------------------------------
    def _on_message(self, name: str, data: bytes) -> None:
        if self._writer is None:
            return
        stamp = self.get_clock().now().nanoseconds
        try:
            self._writer.write(self._connections[name], stamp, data)
        except (WriterError, OSError) as exc:
            self.write_errors += 1
            self._diag.drop(f"write failed: {exc}", name)
            self._diag.error("messages could not be written (see the dropped counts)")
            return
        self.counts[name] += 1
        self._diag.set_value(name, self.counts[name])

    def destroy_node(self) -> None:
        """Close the bag first, then destroy the node (``run_node`` calls this on shutdown)."""
        self.close()
        super().destroy_node()

    def close(self) -> None:
        """Close the bag (MCAP footer, ``metadata.yaml``) and log the counts; idempotent."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        writer.close()
        per_topic = ", ".join(f"{name} {n}" for name, n in self.counts.items())
        # After a signal the context is shut down and /rosout is gone: log locally.
        logger = self.get_logger() if self.context.ok() else rclpy.logging.get_logger(f"{NODE_NAME}.close")
        logger.info(
            f"closed {self.path}: {sum(self.counts.values())} messages ({per_topic}); "
            f"{self.write_errors} write errors"
        )


def main(args: list[str] | None = None) -> int:
    """Entry point: record until SIGINT/SIGTERM, then close the bag (exit 2 on a bad parameter)."""
    return run_node(BagRecorder, args)


if __name__ == "__main__":
    sys.exit(main())
