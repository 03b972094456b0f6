"""Record the graph's topics into a rosbag2 MCAP bag.

The ``bag_recorder`` node subscribes to the topics of
:data:`dp_interfaces.topics.TOPICS` (all but the user's ``dp/setpoint``, whose
latched value the controller republishes on ``dp/controller/setpoint``; or
the list in its ``topics`` parameter) in its own namespace, with raw
subscriptions, so each message is stored as the serialized CDR bytes that
arrived, untouched, under its resolved name (``/vessel2/dp/vessel/odom``).
The bag is written by :class:`dp_interfaces.bagfile.BagWriter`: a rosbag2
directory with ``metadata.yaml`` version 9 (``ros_distro: jazzy``) and one
``.mcap`` file whose schemas carry the full ``ros2msg`` definitions of
ROS 2 Jazzy and whose channels carry the offered QoS profiles and the
RIHS01 ``topic_type_hash`` (from rosbags' Jazzy typestore: the hashes the
message packages advertise on DDS).

Besides the topics it writes ``/tf`` (``map`` -> ``base_link`` from each
ground-truth odometry message) and ``/tf_static`` (``base_link`` -> every
sensor frame; the sensors are modelled at the body origin, so these are
identities) as ``tf2_msgs/msg/TFMessage`` serialized with rosbags, so rviz
and Foxglove place the vessel on playback.  In a namespace the child frames
carry it as a prefix (``vessel2/base_link``).

Log time is the node clock: sim time by default (``use_sim_time`` true, like
the other nodes and ``ros2 bag record --use-sim-time``), so log times and
header stamps share one time base.  Crash safety: the open chunk is closed
and handed to the operating system every 0.5 s of log time and every wall
second, so SIGKILL loses at most that (``dp-bag recover`` then rebuilds the
summary and ``metadata.yaml``).  SIGINT and SIGTERM close the bag cleanly.
On a write error (full disk) the recorder logs one ERROR, stops writing and
closes what it had written readably, counting what it drops.

Parameters
----------
output : str
    Bag directory to create (must not exist); empty (the default) means
    ``runs/<UTC time>/bag`` relative to the working directory.
topics : string array
    Topic names to record (as in ``TOPICS``, relative; ``/dp/...`` accepted).
tf : bool
    Write ``/tf`` and ``/tf_static``.
use_sim_time : bool
    Standard ROS parameter (default true here).

Run with ``ros2 run dp_vessel_sim bag_recorder`` (or the project's own
starter); on a full ROS 2 install ``ros2 bag record -s mcap --use-sim-time
<topics>`` produces a bag of the same layout.
"""

from __future__ import annotations

import datetime as _dt
import sys
from functools import partial
from pathlib import Path

import rclpy
import yaml
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.typesys import Stores, get_typestore

from dp_interfaces.bagfile import BagFileError, BagWriter
from dp_interfaces.tf import TF_TYPE, TfBuilder
from dp_interfaces.topics import QOS_LATCHED, QOS_STATE, TF, TF_STATIC, TOPICS, Topic
from dp_runtime.diagnostics import Diagnostics
from dp_runtime.node import prefer_sim_time, run_node
from dp_runtime.params import ParamSpec, StartupError, declare_parameters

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
    if len({TOPICS[n].name for n in names}) != len(names):
        return "each topic may be listed once"
    return None


#: Recorded by default: every topic but the user's set point, which the controller
#: republishes latched (dp/controller/setpoint). Not subscribing to it leaves the
#: controller its only subscriber, so ``ros2 topic pub -w 1`` waits for the controller.
DEFAULT_TOPICS = [name for name, t in TOPICS.items() if t.key != "setpoint"]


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
        DEFAULT_TOPICS,
        f"topics to record, any of: {', '.join(TOPICS)} (relative to the node namespace)",
        read_only=True,
        check=_check_topics,
    ),
    ParamSpec("tf", True, "also write /tf (map -> base_link) and /tf_static (sensor frames)", read_only=True),
)
#: Open chunk closed at least this often (log time, ns) and every wall second.
CHUNK_SPAN_NS = 500_000_000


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


class BagRecorder(Node):
    """Node that writes raw messages of the chosen topics (and /tf) into an MCAP bag.

    Parameters
    ----------
    **kwargs
        Passed to :class:`rclpy.node.Node` (e.g. ``parameter_overrides``).

    Raises
    ------
    dp_runtime.params.ParameterError
        If ``topics`` is empty, repeats or names a topic not in ``TOPICS``.
    RecorderError
        If ``output`` exists already or cannot be created.
    """

    def __init__(self, **kwargs) -> None:
        super().__init__(NODE_NAME, **kwargs)
        prefer_sim_time(self)
        values = declare_parameters(self, PARAMS)
        output = values["output"] or default_output()
        reason = _check_output(output)
        if reason is not None:
            raise RecorderError(f"{NODE_NAME}: parameter 'output': {reason}")
        self.path = Path(output)
        self._topics: list[Topic] = [TOPICS[n] for n in values["topics"]]
        try:
            self._writer: BagWriter | None = BagWriter(self.path, chunk_span_ns=CHUNK_SPAN_NS)
        except BagFileError as exc:
            raise RecorderError(f"{NODE_NAME}: parameter 'output': {exc}") from None
        self._channels: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        self.write_errors = 0
        self.dropped_after_error = 0
        self._diag = Diagnostics(self, str(self.path))
        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        self._tfb = TfBuilder(self.get_namespace())
        self._tf = bool(values["tf"])
        self._tf_static_written = False
        try:
            for topic in self._topics:
                self._add_topic(topic)
            if self._tf:
                self._tf_channel = self._add_channel(TF, TF_TYPE, QOS_STATE)
                self._tf_static_channel = self._add_channel(TF_STATIC, TF_TYPE, QOS_LATCHED)
                self._odom_name = TOPICS.odom.resolved(self.get_namespace())
            self._writer.flush()  # schemas and channels on disk before the first message
        except BaseException:
            self.close()  # leave a valid (empty) bag, not a half-written one
            raise
        # Wall-clock flush: the open chunk reaches the disk even while sim time stands still.
        self._flush_timer = self.create_timer(1.0, self._flush, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._diag.ok("recording")
        self.get_logger().info(f"recording {len(self._topics)} topics into {self.path}")

    # -- set-up -------------------------------------------------------------
    def _add_channel(self, name: str, msgtype: str, qos: QoSProfile) -> int:
        # msgdef and RIHS01 hash from the Jazzy typestore: the schema embeds the full
        # ros2msg definition, the hash is the one the message package advertises.
        msgdef, _ = self._typestore.generate_msgdef(msgtype, ros_version=2)
        qos_yaml = yaml.safe_dump(dump_qos_v9([to_rosbags_qos(qos)]), sort_keys=False).strip()
        cid = self._writer.add_topic(name, msgtype, msgdef, self._typestore.hash_rihs01(msgtype), qos_yaml)
        self._channels[name] = cid
        self.counts[name] = 0
        return cid

    def _add_topic(self, topic: Topic) -> None:
        resolved = topic.resolved(self.get_namespace())
        self._add_channel(resolved, topic.type, topic.qos)
        self._diag.set_value(resolved, 0)
        topic.subscription(self, partial(self._on_message, resolved), _subscription_qos(topic.qos), raw=True)

    # -- recording ----------------------------------------------------------
    def _on_message(self, name: str, data: bytes) -> None:
        if self._writer is None:
            self.dropped_after_error += 1
            return
        stamp = self.get_clock().now().nanoseconds
        try:
            if self._tf and name == self._odom_name:
                self._write_tf(stamp, data)
            self._writer.write(self._channels[name], stamp, data)
        except OSError as exc:
            self._write_failed(exc)
            return
        self.counts[name] += 1
        self._diag.set_value(name, self.counts[name])

    def _write_tf(self, stamp: int, odom_cdr: bytes) -> None:
        tf = self._tfb.from_odometry(odom_cdr)
        if tf is None:
            return
        data, header_stamp = tf
        if not self._tf_static_written:
            self._writer.write(self._tf_static_channel, stamp, self._tfb.static(header_stamp))
            self.counts[TF_STATIC] += 1
            self._tf_static_written = True
        self._writer.write(self._tf_channel, stamp, data)
        self.counts[TF] += 1

    def _flush(self) -> None:
        if self._writer is None:
            return
        try:
            self._writer.flush()
        except OSError as exc:
            self._write_failed(exc)

    def _write_failed(self, exc: OSError) -> None:
        """Full disk or another write error: one ERROR, stop writing, keep the rest readable."""
        writer, self._writer = self._writer, None
        self.write_errors += 1
        reason = exc.strerror or str(exc)
        kept = writer.fail(reason) if writer is not None else ""
        if writer is not None:  # what is on disk, not what arrived (the open chunk is lost)
            by_id = {cid: name for name, cid in self._channels.items()}
            self.counts = {name: 0 for name in self._channels}
            for cid, n in writer.index.counts.items():
                self.counts[by_id[cid]] = n
        # One ERROR line (the diagnostics state change logs it).
        self._diag.error(f"cannot write {self.path}: {reason}; recording stopped, {kept}")

    def destroy_node(self) -> None:
        """Close the bag first, then destroy the node (``run_node`` calls this on shutdown)."""
        self.close()
        super().destroy_node()

    def close(self) -> None:
        """Close the bag (summary, ``metadata.yaml``) and log the counts; idempotent."""
        writer, self._writer = self._writer, None
        # After a signal the context is shut down and /rosout is gone: log locally.
        logger = self.get_logger() if self.context.ok() else rclpy.logging.get_logger(f"{NODE_NAME}.close")
        if writer is not None:
            try:
                writer.close()
            except OSError as exc:
                self.write_errors += 1
                kept = writer.fail(exc.strerror or str(exc))
                logger.error(f"cannot close {self.path}: {exc.strerror or exc}; {kept}")
                return
        elif not self.write_errors:
            return
        per_topic = ", ".join(f"{name} {n}" for name, n in self.counts.items())
        logger.info(
            f"closed {self.path}: {sum(self.counts.values())} messages ({per_topic}); "
            f"{self.write_errors} write errors, {self.dropped_after_error} messages dropped after it"
        )


def main(args: list[str] | None = None) -> int:
    """Entry point: record until SIGINT/SIGTERM, then close the bag (exit 2 on a bad parameter)."""
    return run_node(BagRecorder, args)


if __name__ == "__main__":
    sys.exit(main())
