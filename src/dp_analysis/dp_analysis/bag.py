"""Read a rosbag2 bag (MCAP or SQLite) into NED time series, with rosbags (no rclpy).

Every standard topic of the graph is read into a
:class:`Series`: time (s, relative to the first ground-truth stamp) and a
value matrix in dp_core's conventions (NED, body FRD, FRD azimuth angles),
converted on the way in by :mod:`dp_interfaces.frames`, the project's one
place for frame conversions.

One time base everywhere: the messages' ``header.stamp`` (sim time in a
graph run).  A message stamped zero (``ros2 topic pub`` leaves stamps zero)
is placed at its log time mapped onto the stamps through the ground truth's
(log time, stamp) pairs, so it lands where it arrived whatever clock the
recorder used; rates are computed from the same times.  Topics the analysis
does not use are counted from the bag's metadata, never opened (a bag with
service events or unknown types reads), and a message that fails to
deserialize is dropped and counted, not fatal.

The set point is the controller's latched ``/dp/controller/setpoint`` (what
it held), else the user's ``/dp/setpoint``.  ``topic_map`` maps other names
onto the standard ones; a bag whose standard topics all sit under one
namespace (``/vessel2/dp/vessel/odom``) is mapped automatically.

The topic names and types below mirror ``dp_interfaces.topics.TOPICS``
(which imports rclpy, so it is not imported here); a test checks that the
two agree.  A bag written by ``ros2 bag record -s mcap`` on the same topics
has the same layout and reads the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag2 import Reader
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
        "/dp/controller/setpoint",
        "geometry_msgs/msg/PoseStamped",
        "setpoint",
        ("north", "east", "psi"),
        _pose_row,
        "no set point (nor the user's /dp/setpoint): errors are measured from the first ground-truth pose",
    ),
    TopicSpec(
        "/dp/setpoint",
        "geometry_msgs/msg/PoseStamped",
        "setpoint_user",
        ("north", "east", "psi"),
        _pose_row,
        "no user set point (the controller's /dp/controller/setpoint is what counts)",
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
#: Read only for their rate (no series): /clock on its own sim time.
_RATE_ONLY = {"/clock": "rosgraph_msgs/msg/Clock"}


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
    undecodable: int = 0


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


def _bag_path(path: Path) -> Path:
    """The path rosbags opens: a rosbag2 directory, or a single ``.mcap`` / ``.db3`` file."""
    if not path.exists():
        raise BagError(f"{path}: no such file or directory")
    if path.is_dir():
        if not (path / "metadata.yaml").exists():
            if any(path.glob("*.mcap")):
                raise BagError(
                    f"{path}: no metadata.yaml (a recording that was killed?): run `dp-bag recover {path}`"
                )
            raise BagError(f"{path}: not a rosbag2 bag (no metadata.yaml in the directory)")
        return path
    if path.suffix not in (".mcap", ".db3"):
        raise BagError(f"{path}: not a rosbag2 bag (give the bag directory or its .mcap or .db3 file)")
    # A bag's own storage file: open the directory, so metadata.yaml is read too.
    if (path.parent / "metadata.yaml").exists():
        return path.parent
    return path


def _stamp_ns(msg: Any) -> int:
    stamp = msg.header.stamp
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _namespace_map(names: set[str]) -> tuple[dict[str, str], str | None]:
    """Auto topic map for a bag whose standard topics all sit under one namespace."""
    if any(n in names for n in _SPEC_BY_NAME):
        return {}, None
    prefixes = {n[: -len(std)] for n in names for std in _SPEC_BY_NAME if n.endswith(std) and n != std}
    if len(prefixes) > 1:
        raise BagError(
            f"standard topics under several namespaces ({', '.join(sorted(prefixes))}): "
            "choose one with --namespace NS or --topic-map"
        )
    if not prefixes:
        return {}, None
    (prefix,) = prefixes
    return {prefix + std: std for std in (*_SPEC_BY_NAME, *_RATE_ONLY)}, prefix


def _read(
    path: Path, topic_map: Mapping[str, str]
) -> tuple[dict[str, _Raw], dict[str, tuple[str, int]], dict[str, list[int]], dict[str, str], list[str]]:
    """Iterate the needed connections once: rows of standard topics, stamps of the rate-only ones."""
    raws: dict[str, _Raw] = {}
    counts: dict[str, tuple[str, int]] = {}  # bag topic -> (type, count from the index)
    rate_stamps: dict[str, list[int]] = {}
    notes: list[str] = []
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Reader(path) as reader:
        names = {c.topic for c in reader.connections}
        mapping = dict(topic_map)
        if not mapping:
            mapping, prefix = _namespace_map(names)
            if prefix is not None:
                notes.append(f"standard topics found under the namespace {prefix}: read as the standard ones")
        wanted = []
        std_of: dict[int, str] = {}
        for conn in reader.connections:
            prev = counts.get(conn.topic, (conn.msgtype, 0))
            counts[conn.topic] = (conn.msgtype, prev[1] + int(conn.msgcount))
            std = mapping.get(conn.topic, conn.topic)
            spec = _SPEC_BY_NAME.get(std)
            if spec is None:
                if _RATE_ONLY.get(std) == conn.msgtype:
                    wanted.append(conn)
                    std_of[conn.id] = std
                    rate_stamps.setdefault(std, [])
                continue
            if conn.msgtype != spec.type:
                notes.append(f"topic {conn.topic} has type {conn.msgtype}, expected {spec.type}: ignored")
                continue
            raws.setdefault(std, _Raw(spec))
            wanted.append(conn)
            std_of[conn.id] = std
        for conn, received, rawdata in reader.messages(connections=wanted) if wanted else ():
            std = std_of[conn.id]
            try:
                msg = typestore.deserialize_cdr(rawdata, conn.msgtype)
            except Exception as exc:  # a damaged or foreign message: drop it, count it
                raw = raws.get(std)
                if raw is not None:
                    raw.undecodable += 1
                    raw.first_error = raw.first_error or _one_line(exc)
                continue
            if std in rate_stamps:
                c = msg.clock
                rate_stamps[std].append(int(c.sec) * 1_000_000_000 + int(c.nanosec))
                continue
            raw = raws[std]
            try:
                row = raw.spec.extract(msg)
            except (ValueError, AttributeError, TypeError) as exc:  # e.g. a JointState without the names
                raw.bad += 1
                raw.first_error = raw.first_error or _one_line(exc)
                continue
            raw.stamps.append(_stamp_ns(msg))
            raw.received.append(int(received))
            raw.rows.append([float(v) for v in row])
    return raws, counts, rate_stamps, mapping, notes


def _log_to_stamp(raws: dict[str, _Raw]) -> Callable[[np.ndarray], np.ndarray]:
    """Map log times onto the header-stamp time base through the ground truth's pairs."""
    odom = raws.get("/dp/vessel/odom")
    if odom is not None:
        st = np.asarray(odom.stamps, dtype=np.int64)
        rc = np.asarray(odom.received, dtype=np.int64)
        ok = st != 0
        if np.count_nonzero(ok) >= 2:
            order = np.argsort(rc[ok], kind="stable")
            x, y = rc[ok][order].astype(float), st[ok][order].astype(float)
            return lambda r: np.interp(np.asarray(r, dtype=float), x, y).astype(np.int64)
    return lambda r: np.asarray(r, dtype=np.int64)


def _series(raw: _Raw, t0_ns: int, base: np.ndarray) -> Series:
    values = np.asarray(raw.rows, dtype=float).reshape(len(raw.rows), len(raw.spec.columns))
    order = np.argsort(base, kind="stable")
    t = (base[order] - t0_ns).astype(float) * 1e-9
    return Series(t, values[order], raw.spec.columns)


#: Sim time that starts at 0 has its first non-zero ground-truth stamp within this.
_CLOCK_FROM_ZERO_NS = 1_000_000_000


def _first_stamped_log(raws: dict[str, _Raw]) -> int:
    """Log time before which a zero stamp is sim time's first instant, not a missing stamp.

    That is the log time of the ground truth's first non-zero stamp when sim time started
    at 0 (that stamp within a second), else -1 (every zero stamp is a missing one).
    """
    odom = raws.get("/dp/vessel/odom")
    if odom is None:
        return -1
    st = np.asarray(odom.stamps, dtype=np.int64)
    rc = np.asarray(odom.received, dtype=np.int64)
    stamped = st != 0
    if not np.any(stamped) or int(st[stamped].min()) > _CLOCK_FROM_ZERO_NS:
        return -1
    return int(rc[stamped].min())


def load_bag(path: str | Path, topic_map: Mapping[str, str] | None = None) -> BagData:
    """Read the standard topics of a rosbag2 bag into NED time series.

    Parameters
    ----------
    path : str or pathlib.Path
        A rosbag2 bag directory (``metadata.yaml`` + ``.mcap`` or ``.db3``),
        or one ``.mcap`` / ``.db3`` file.
    topic_map : mapping, optional
        Bag topic name -> standard name (``{"/v2/dp/vessel/odom": "/dp/vessel/odom"}``).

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
        raws, counts, rate_stamps, mapping, notes = _read(opened, topic_map or {})
    except BagError as exc:
        raise BagError(f"{path}: {exc}") from None
    except Exception as exc:  # rosbags raises many kinds on damaged files; all are "corrupt"
        raise BagError(f"{path}: cannot read bag (truncated or corrupt?): {_one_line(exc)}") from None

    for raw in raws.values():
        if raw.undecodable:
            notes.append(
                f"{raw.spec.name}: dropped {raw.undecodable} message(s) that could not be deserialized "
                f"({raw.first_error})"
            )
        if raw.bad:
            notes.append(
                f"{raw.spec.name}: dropped {raw.bad} message(s) that could not be used ({raw.first_error})"
            )
    # One time base: header stamps; zero stamps placed by their log time mapped onto it.
    to_stamp = _log_to_stamp(raws)
    first_stamped_log = _first_stamped_log(raws)
    bases: dict[str, np.ndarray] = {}
    for name, raw in raws.items():
        st = np.asarray(raw.stamps, dtype=np.int64)
        zero = st == 0
        if np.any(zero):
            received = np.asarray(raw.received, dtype=np.int64)
            # Sim time starts at 0: a zero stamp logged before the ground truth's first
            # non-zero stamp is the first instant, not a missing stamp.
            moved = zero & (received > first_stamped_log)
            if np.any(moved):
                st = np.where(moved, to_stamp(received), st)
                n = int(np.count_nonzero(moved))
                notes.append(f"{name}: {n} message(s) stamped zero, placed at their log time")
        bases[name] = st

    firsts = [int(b.min()) for b in bases.values() if b.size]
    if not firsts:
        have = ", ".join(sorted(counts)) or "none"
        raise BagError(f"{path}: no usable standard topic in the bag (topics: {have})")
    odom_base = bases.get("/dp/vessel/odom")
    t0_ns = int(odom_base.min()) if odom_base is not None and odom_base.size else min(firsts)

    series: dict[str, Series] = {}
    missing: list[str] = []
    for spec in STANDARD_TOPICS:
        raw = raws.get(spec.name)
        if raw is None or not raw.rows:
            if spec.key == "setpoint_user":
                continue  # optional: the controller's set point is the one that counts
            state = "absent" if raw is None else "no usable message"
            if spec.key == "setpoint" and raws.get("/dp/setpoint") is not None and raws["/dp/setpoint"].rows:
                continue  # the user's set point stands in (below)
            missing.append(f"missing topic {spec.name} ({spec.type}, {state}): {spec.used_for}")
            continue
        s = _series(raw, t0_ns, bases[spec.name])
        finite = np.all(np.isfinite(s.values), axis=1)
        if not np.all(finite):
            notes.append(f"{spec.name}: dropped {int(np.sum(~finite))} message(s) with non-finite values")
            s = Series(s.t[finite], s.values[finite], s.columns)
        if len(s) == 0:
            missing.append(f"missing topic {spec.name} ({spec.type}, no finite message): {spec.used_for}")
            continue
        series[spec.key] = s
    if "setpoint" not in series and "setpoint_user" in series:
        series["setpoint"] = series["setpoint_user"]
        notes.append("set point from the user's /dp/setpoint (no /dp/controller/setpoint in the bag)")

    topics = {}
    for name, (msgtype, count) in sorted(counts.items()):
        std = mapping.get(name, name)
        spec = _SPEC_BY_NAME.get(std)
        s = series.get(spec.key) if spec is not None else None
        if s is not None:
            rate = _rate(s.t)
        elif std in rate_stamps:
            rate = _rate(np.asarray(rate_stamps[std], dtype=float) * 1e-9)
        else:
            rate = None  # not opened: counted from the index only
        topics[name] = TopicInfo(msgtype, count, rate)
    return BagData(opened if opened.is_dir() else path, t0_ns, series, topics, missing, notes)


def _rate(t: np.ndarray) -> float | None:
    if len(t) < 2:
        return None
    span = float(np.max(t) - np.min(t))
    return (len(t) - 1) / span if span > 0 else None
