"""Read a rosbag2 bag (MCAP) into NED time series, with rosbags (no rclpy).

Every standard topic of the graph is read into a
:class:`Series`: time (s, from each message's ``header.stamp``, relative to
the first ground-truth stamp) and a value matrix in dp_core's conventions
(NED, body FRD, FRD azimuth angles), converted on the way in by
:mod:`dp_interfaces.frames`, the project's one place for frame conversions.
The bag's receive timestamps are used only for a topic whose stamps are all
zero, and that is said in :attr:`BagData.notes`.

The topic names and types below mirror ``dp_interfaces.topics.TOPICS``
(which imports rclpy, so it is not imported here); a test checks that the
two agree.  A bag written by ``ros2 bag record -s mcap`` on the same topics
has the same layout and reads the same way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from dp_core.frames import quaternion_to_yaw, yaw_enu_to_ned
from dp_interfaces.frames import (
    THRUSTER_NAMES,
    eta_from_pose,
    eta_nu_from_odometry,
    tau_from_wrench,
    thrusters_from_joint_state,
)

__all__ = [
    "STANDARD_TOPICS",
    "BagData",
    "BagError",
    "Series",
    "TopicInfo",
    "TopicSpec",
    "load_bag",
]


class BagError(ValueError):
    """The bag cannot be analysed; the message is one line naming the path and the reason."""


@dataclass(frozen=True)
class Series:
    """Samples of one topic, sorted by time.

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Time (s) relative to :attr:`BagData.t0_ns`.
    values : numpy.ndarray, shape (n, k)
        One row per message; ``columns`` names the k columns.
    columns : tuple of str
    """

    t: np.ndarray
    values: np.ndarray
    columns: tuple[str, ...]

    def __post_init__(self) -> None:
        if self.t.ndim != 1 or self.values.shape != (self.t.size, len(self.columns)):
            raise ValueError(
                f"series shapes do not match: t {self.t.shape}, values {self.values.shape}, "
                f"{len(self.columns)} columns"
            )

    def __len__(self) -> int:
        return int(self.t.size)

    def col(self, name: str) -> np.ndarray:
        """The column called ``name`` (shape (n,))."""
        return self.values[:, self.columns.index(name)]

    def cols(self, *names: str) -> np.ndarray:
        """Several columns as an (n, len(names)) array."""
        return self.values[:, [self.columns.index(n) for n in names]]


@dataclass(frozen=True)
class TopicInfo:
    """Count and rate of one topic in the bag (every topic, standard or not)."""

    type: str
    count: int
    rate_hz: float | None  # (count - 1) / time span; None below two messages


# -- per-topic extractors: message -> one row ------------------------------------


def _odom_row(msg: Any) -> list[float]:
    eta, nu = eta_nu_from_odometry(msg)
    return [*eta, *nu]


def _pose_row(msg: Any) -> list[float]:
    return list(eta_from_pose(msg.pose))


def _fix_row(msg: Any) -> list[float]:
    return [msg.latitude, msg.longitude, msg.altitude, float(msg.status.status)]


def _imu_row(msg: Any) -> list[float]:
    q = msg.orientation
    return [yaw_enu_to_ned(quaternion_to_yaw(q.x, q.y, q.z, q.w))]


def _joint_row(msg: Any) -> list[float]:
    angle, thrust = thrusters_from_joint_state(msg, THRUSTER_NAMES)
    return [*angle, *thrust]


def _wrench_row(msg: Any) -> list[float]:
    return list(tau_from_wrench(msg.wrench))


_ODOM_COLS = ("north", "east", "psi", "u", "v", "r")
_JOINT_COLS = tuple(f"angle_{n}" for n in THRUSTER_NAMES) + tuple(f"thrust_{n}" for n in THRUSTER_NAMES)
_WRENCH_COLS = ("X", "Y", "N")


@dataclass(frozen=True)
class TopicSpec:
    """A standard topic the analysis reads: where it goes and what it is for."""

    name: str
    type: str
    key: str  # attribute of BagData.series
    columns: tuple[str, ...]
    extract: Callable[[Any], list[float]]
    used_for: str  # what is lost when the topic is missing


STANDARD_TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec(
        "/dp/vessel/odom",
        "nav_msgs/msg/Odometry",
        "odom",
        _ODOM_COLS,
        _odom_row,
        "no ground truth: no pose, error or track figures, no error metrics",
    ),
    TopicSpec(
        "/dp/setpoint",
        "geometry_msgs/msg/PoseStamped",
        "setpoint",
        ("north", "east", "psi"),
        _pose_row,
        "no set point: the first ground-truth pose is used as the set point",
    ),
    TopicSpec(
        "/dp/controller/estimate",
        "nav_msgs/msg/Odometry",
        "estimate",
        _ODOM_COLS,
        _odom_row,
        "no Kalman estimate curve",
    ),
    TopicSpec(
        "/dp/sensors/gps/fix",
        "sensor_msgs/msg/NavSatFix",
        "gps",
        ("lat_deg", "lon_deg", "alt", "status"),
        _fix_row,
        "no position error with sensor noise",
    ),
    TopicSpec(
        "/dp/sensors/gyro/imu",
        "sensor_msgs/msg/Imu",
        "gyro",
        ("psi",),
        _imu_row,
        "no heading error with sensor noise",
    ),
    TopicSpec(
        "/dp/thrusters/command",
        "sensor_msgs/msg/JointState",
        "command",
        _JOINT_COLS,
        _joint_row,
        "no thrust command curves or metrics (utilisation, rate, saturation)",
    ),
    TopicSpec(
        "/dp/thrusters/state",
        "sensor_msgs/msg/JointState",
        "state",
        _JOINT_COLS,
        _joint_row,
        "no actual thrust and angle curves",
    ),
    TopicSpec(
        "/dp/disturbance/wind",
        "geometry_msgs/msg/WrenchStamped",
        "wind",
        _WRENCH_COLS,
        _wrench_row,
        "no wind force curve",
    ),
    TopicSpec(
        "/dp/disturbance/waves",
        "geometry_msgs/msg/WrenchStamped",
        "waves",
        _WRENCH_COLS,
        _wrench_row,
        "no first-order wave force curve",
    ),
    TopicSpec(
        "/dp/disturbance/wave_drift",
        "geometry_msgs/msg/WrenchStamped",
        "wave_drift",
        _WRENCH_COLS,
        _wrench_row,
        "no wave-drift force curve",
    ),
    TopicSpec(
        "/dp/disturbance/current",
        "geometry_msgs/msg/WrenchStamped",
        "current",
        _WRENCH_COLS,
        _wrench_row,
        "no current force curve",
    ),
)
_SPEC_BY_NAME = {s.name: s for s in STANDARD_TOPICS}


@dataclass
class BagData:
    """Everything the analysis reads from one bag.

    Attributes
    ----------
    path : pathlib.Path
        The bag as given.
    t0_ns : int
        Absolute stamp (ns) of time zero: the first ground-truth stamp, or the
        first stamp of any standard topic when there is no ground truth.
    series : dict
        :class:`Series` per :attr:`TopicSpec.key`, only for topics present
        with at least one usable message.
    topics : dict
        :class:`TopicInfo` per topic name, for every topic in the bag.
    missing : list of str
        One line per standard topic that is absent or empty.
    notes : list of str
        Other things the reader had to decide (dropped messages, time base).
    """

    path: Path
    t0_ns: int
    series: dict[str, Series]
    topics: dict[str, TopicInfo]
    missing: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def get(self, key: str) -> Series | None:
        """The series for ``key`` (``"odom"``, ``"gps"``, ...), or None if absent."""
        return self.series.get(key)

    @property
    def duration(self) -> float:
        """Time span (s) of the ground truth (of all series if there is none)."""
        odom = self.get("odom")
        spans = [odom] if odom is not None else list(self.series.values())
        return max(float(s.t[-1] - s.t[0]) for s in spans)


# -- reading ------------------------------------------------------------------------


@dataclass
class _Raw:
    """Rows collected for one standard topic while iterating the bag."""

    spec: TopicSpec
    stamps: list[int] = field(default_factory=list)
    received: list[int] = field(default_factory=list)
    rows: list[list[float]] = field(default_factory=list)
    bad: int = 0
    first_error: str = ""


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


def _bag_path(path: Path) -> Path:
    """The path rosbags opens: a rosbag2 directory or a single ``.mcap`` file."""
    if not path.exists():
        raise BagError(f"{path}: no such file or directory")
    if path.is_dir():
        if not (path / "metadata.yaml").exists():
            raise BagError(f"{path}: not a rosbag2 bag (no metadata.yaml in the directory)")
        return path
    if path.suffix != ".mcap":
        raise BagError(f"{path}: not a rosbag2 bag (give the bag directory or its .mcap file)")
    # A bag's own .mcap: open the directory, so metadata.yaml is read too.
    if (path.parent / "metadata.yaml").exists():
        return path.parent
    return path


def _stamp_ns(msg: Any) -> int:
    stamp = msg.header.stamp
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _read(path: Path) -> tuple[dict[str, _Raw], dict[str, tuple[str, list[int]]], list[str]]:
    """Iterate the bag once: rows of standard topics, receive times of every topic."""
    raws: dict[str, _Raw] = {}
    stamps: dict[str, tuple[str, list[int]]] = {}
    notes: list[str] = []
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        wanted: set[int] = set()
        for conn in reader.connections:
            stamps.setdefault(conn.topic, (conn.msgtype, []))
            spec = _SPEC_BY_NAME.get(conn.topic)
            if spec is None:
                continue
            if conn.msgtype != spec.type:
                notes.append(f"topic {conn.topic} has type {conn.msgtype}, expected {spec.type}: ignored")
                continue
            raws.setdefault(conn.topic, _Raw(spec))
            wanted.add(conn.id)
        for conn, received, rawdata in reader.messages():
            stamps[conn.topic][1].append(received)
            raw = raws.get(conn.topic)
            if raw is None or conn.id not in wanted:
                continue
            msg = reader.deserialize(rawdata, conn.msgtype)
            try:
                row = raw.spec.extract(msg)
            except ValueError as exc:  # e.g. a JointState without the azimuth names
                raw.bad += 1
                raw.first_error = raw.first_error or _one_line(exc)
                continue
            raw.stamps.append(_stamp_ns(msg))
            raw.received.append(int(received))
            raw.rows.append([float(v) for v in row])
    return raws, stamps, notes


def _series(raw: _Raw, t0_ns: int, use_received: bool) -> Series:
    base = np.asarray(raw.received if use_received else raw.stamps, dtype=np.int64)
    values = np.asarray(raw.rows, dtype=float).reshape(len(raw.rows), len(raw.spec.columns))
    order = np.argsort(base, kind="stable")
    t = (base[order] - t0_ns).astype(float) * 1e-9
    return Series(t, values[order], raw.spec.columns)


def load_bag(path: str | Path) -> BagData:
    """Read the standard topics of a rosbag2 bag into NED time series.

    Parameters
    ----------
    path : str or pathlib.Path
        A rosbag2 bag directory (``metadata.yaml`` + ``.mcap``) or one
        ``.mcap`` file.

    Returns
    -------
    BagData

    Raises
    ------
    BagError
        One line: missing path, not a bag, truncated or corrupt file, or no
        usable standard topic.
    """
    path = Path(path)
    opened = _bag_path(path)
    try:
        raws, received, notes = _read(opened)
    except BagError:
        raise
    except Exception as exc:  # rosbags raises many kinds on damaged files; all are "corrupt"
        raise BagError(f"{path}: cannot read bag (truncated or corrupt?): {_one_line(exc)}") from None

    for raw in raws.values():
        if raw.bad:
            notes.append(
                f"{raw.spec.name}: dropped {raw.bad} message(s) that could not be used ({raw.first_error})"
            )
    # Time base: header stamps, unless a topic's stamps are all zero (never set).
    use_received = {}
    for name, raw in raws.items():
        use_received[name] = bool(raw.rows) and not any(raw.stamps)
        if use_received[name]:
            notes.append(f"{name}: header stamps are all zero; the bag receive time is used instead")

    def first(name: str) -> int | None:
        raw = raws.get(name)
        if raw is None or not raw.rows:
            return None
        return min(raw.received if use_received[name] else raw.stamps)

    firsts = [f for f in (first(n) for n in raws) if f is not None]
    if not firsts:
        have = ", ".join(sorted(received)) or "none"
        raise BagError(f"{path}: no usable standard topic in the bag (topics: {have})")
    odom_first = first("/dp/vessel/odom")
    t0_ns = odom_first if odom_first is not None else min(firsts)

    series: dict[str, Series] = {}
    missing: list[str] = []
    for spec in STANDARD_TOPICS:
        raw = raws.get(spec.name)
        if raw is None or not raw.rows:
            state = "absent" if spec.name not in received else "no usable message"
            missing.append(f"missing topic {spec.name} ({spec.type}, {state}): {spec.used_for}")
            continue
        s = _series(raw, t0_ns, use_received[spec.name])
        finite = np.all(np.isfinite(s.values), axis=1)
        if not np.all(finite):
            notes.append(f"{spec.name}: dropped {int(np.sum(~finite))} message(s) with non-finite values")
            s = Series(s.t[finite], s.values[finite], s.columns)
        if len(s) == 0:
            missing.append(f"missing topic {spec.name} ({spec.type}, no finite message): {spec.used_for}")
            continue
        series[spec.key] = s

    topics = {}
    for name, (msgtype, times) in sorted(received.items()):
        spec = _SPEC_BY_NAME.get(name)
        s = series.get(spec.key) if spec is not None else None
        t = s.t if s is not None else np.asarray(times, dtype=float) * 1e-9
        topics[name] = TopicInfo(msgtype, len(times), _rate(t))
    return BagData(opened if opened.is_dir() else path, t0_ns, series, topics, missing, notes)


def _rate(t: np.ndarray) -> float | None:
    if len(t) < 2:
        return None
    span = float(np.max(t) - np.min(t))
    return (len(t) - 1) / span if span > 0 else None
