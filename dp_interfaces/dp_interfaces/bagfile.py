"""rosbag2 MCAP bags that survive a crash: the recorder's writer and ``dp-bag recover``.

No rclpy: the recorder writes with it and the analysis recovers with it.

Layout: a bag directory with ``metadata.yaml`` (rosbag2 version 9,
``ros_distro: jazzy``) and one ``<dir>.mcap`` (profile ``ros2``): ``ros2msg``
schemas with the full message definitions, channels carrying
``offered_qos_profiles`` and ``topic_type_hash`` (RIHS01) metadata as rosbag2's
MCAP plugin writes them, uncompressed chunks each followed by its message
indexes, and at close the summary (schemas, channels, statistics, chunk
indexes, summary offsets) and footer.

Crash safety: a chunk is closed and handed to the operating system
(``flush``) as soon as it spans ``chunk_span_ns`` of log time or holds
``chunk_bytes``, and :meth:`BagWriter.flush` closes it on demand (the recorder
calls it every wall-clock second), so a SIGKILL loses only the open chunk.
What it leaves (a data section without summary, no ``metadata.yaml``) is put
right by :func:`recover`, which scans the records, cuts the file after the
last complete chunk and its indexes, and appends the summary in place (no
message is rewritten).  On a write error (full disk) :meth:`BagWriter.fail`
does the same to what is on disk, using a small space reserve file created
at open, so the bag stays readable.
"""

from __future__ import annotations

import os
import struct
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import IO, Any

import yaml
from mcap.data_stream import ReadDataStream, RecordBuilder
from mcap.exceptions import EndOfFile
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Message,
    MessageIndex,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

__all__ = [
    "MAGIC",
    "BagFileError",
    "BagWriter",
    "RecoverResult",
    "mcap_of",
    "recover",
]

MAGIC = b"\x89MCAP0\r\n"
ROS_DISTRO = "jazzy"
LIBRARY = "dp_interfaces.bagfile"
RESERVE_NAME = ".space-reserve"


class BagFileError(OSError):
    """The bag cannot be written or recovered; one line naming the path and the reason."""


@dataclass
class _Index:
    """What the summary and ``metadata.yaml`` are made of."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    chunk_indexes: list[ChunkIndex] = field(default_factory=list)
    counts: dict[int, int] = field(default_factory=dict)
    start: int | None = None
    end: int | None = None

    def count(self, channel_id: int, log_time: int) -> None:
        self.counts[channel_id] = self.counts.get(channel_id, 0) + 1
        self.start = log_time if self.start is None else min(self.start, log_time)
        self.end = log_time if self.end is None else max(self.end, log_time)


def _record(rec: Any) -> bytes:
    b = RecordBuilder()
    rec.write(b)
    return b.end()


def _yaml_metadata(index: _Index, mcap_name: str) -> dict[str, Any]:
    start = index.start or 0
    duration = 0 if index.start is None else index.end - index.start
    total = sum(index.counts.values())
    topics = []
    for cid, ch in index.channels.items():
        qos = yaml.safe_load(ch.metadata.get("offered_qos_profiles", "") or "[]") or []
        topics.append(
            {
                "topic_metadata": {
                    "name": ch.topic,
                    "type": index.schemas[ch.schema_id].name if ch.schema_id in index.schemas else "",
                    "serialization_format": ch.message_encoding,
                    "offered_qos_profiles": qos,
                    "type_description_hash": ch.metadata.get("topic_type_hash", ""),
                },
                "message_count": index.counts.get(cid, 0),
            }
        )
    return {
        "version": 9,
        "storage_identifier": "mcap",
        "relative_file_paths": [mcap_name],
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": total,
        "topics_with_message_count": topics,
        "compression_format": "",
        "compression_mode": "",
        "files": [
            {
                "path": mcap_name,
                "starting_time": {"nanoseconds_since_epoch": start},
                "duration": {"nanoseconds": duration},
                "message_count": total,
            }
        ],
        "custom_data": None,
        "ros_distro": ROS_DISTRO,
    }


def _write_metadata_yaml(bag_dir: Path, info: dict[str, Any]) -> None:
    tmp = bag_dir / "metadata.yaml.tmp"
    tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False))
    tmp.replace(bag_dir / "metadata.yaml")


def _summary_bytes(index: _Index, summary_start: int, metadata_index: MetadataIndex | None) -> bytes:
    """Summary section, summary offsets and footer (with magic) for a file whose summary starts there."""
    b = RecordBuilder()
    offsets = []

    def group(opcode: int, records: list[Any]) -> None:
        if not records:
            return
        start = b.count
        for r in records:
            r.write(b)
        offsets.append(SummaryOffset(opcode, summary_start + start, b.count - start))

    group(Opcode.SCHEMA, list(index.schemas.values()))
    group(Opcode.CHANNEL, list(index.channels.values()))
    stats = Statistics(
        attachment_count=0,
        channel_count=len(index.channels),
        channel_message_counts=dict(index.counts),
        chunk_count=len(index.chunk_indexes),
        message_count=sum(index.counts.values()),
        message_end_time=index.end or 0,
        message_start_time=index.start or 0,
        metadata_count=int(metadata_index is not None),
        schema_count=len(index.schemas),
    )
    group(Opcode.STATISTICS, [stats])
    group(Opcode.CHUNK_INDEX, index.chunk_indexes)
    if metadata_index is not None:
        group(Opcode.METADATA_INDEX, [metadata_index])
    offset_start = summary_start + b.count
    for o in offsets:
        o.write(b)
    Footer(summary_start=summary_start, summary_offset_start=offset_start, summary_crc=0).write(b)
    return b.end() + MAGIC


def _finish(f: IO[bytes], index: _Index, data_end_at: int, bag_dir: Path, mcap_name: str) -> None:
    """Write rosbag2 metadata record, DataEnd, summary and footer at ``data_end_at``; then metadata.yaml."""
    info = _yaml_metadata(index, mcap_name)
    f.seek(data_end_at)
    f.truncate()
    meta = Metadata(name="rosbag2", metadata={"serialized_metadata": yaml.safe_dump(info, sort_keys=False)})
    meta_bytes = _record(meta)
    f.write(meta_bytes)
    f.write(_record(DataEnd(0)))
    summary_start = data_end_at + len(meta_bytes) + 13
    f.write(_summary_bytes(index, summary_start, MetadataIndex(data_end_at, len(meta_bytes), "rosbag2")))
    f.flush()
    os.fsync(f.fileno())
    _write_metadata_yaml(bag_dir, info)


class BagWriter:
    """Write a rosbag2 MCAP bag chunk by chunk, each chunk on disk once closed.

    Parameters
    ----------
    path : path
        Bag directory to create (must not exist).
    chunk_span_ns : int
        Close the open chunk once it spans this much log time (ns).
    chunk_bytes : int
        ... or holds this many bytes.
    reserve_bytes : int
        Size of the space reserve file, released on a write error so that the
        summary of what was written still fits on a full disk.

    Raises
    ------
    BagFileError
        The directory exists or cannot be created.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        chunk_span_ns: int = 500_000_000,
        chunk_bytes: int = 1 << 20,
        reserve_bytes: int = 256 * 1024,
    ) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise BagFileError(f"{self.path} exists already; a bag is never overwritten")
        try:
            self.path.mkdir(parents=True)
            self.mcap_path = self.path / f"{self.path.name}.mcap"
            self._f: IO[bytes] | None = open(self.mcap_path, "xb")
            self._reserve = self.path / RESERVE_NAME
            with open(self._reserve, "wb") as r:
                r.write(b"\0" * reserve_bytes)
            self._f.write(MAGIC + _record(Header(profile="ros2", library=LIBRARY)))
            self._f.flush()
        except OSError as exc:
            raise BagFileError(f"cannot create bag {self.path}: {exc.strerror or exc}") from None
        self.chunk_span_ns = int(chunk_span_ns)
        self.chunk_bytes = int(chunk_bytes)
        self.index = _Index()
        self._schema_ids: dict[str, int] = {}
        self._good = self._f.tell()  # end of the last complete chunk and its indexes, on disk
        self._new_chunk()
        self.failed: str | None = None

    # -- set-up ---------------------------------------------------------------------
    def add_topic(self, topic: str, msgtype: str, msgdef: str, type_hash: str, qos_yaml: str) -> int:
        """Register a channel (and its type's schema once); returns the channel id."""
        sid = self._schema_ids.get(msgtype)
        if sid is None:
            sid = self._schema_ids[msgtype] = len(self.index.schemas) + 1
            schema = Schema(id=sid, name=msgtype, encoding="ros2msg", data=msgdef.encode())
            self.index.schemas[sid] = schema
            schema.write(self._chunk)
        cid = len(self.index.channels) + 1
        channel = Channel(
            id=cid,
            topic=topic,
            message_encoding="cdr",
            metadata={"offered_qos_profiles": qos_yaml, "topic_type_hash": type_hash},
            schema_id=sid,
        )
        self.index.channels[cid] = channel
        channel.write(self._chunk)
        return cid

    # -- writing --------------------------------------------------------------------
    def _new_chunk(self) -> None:
        self._chunk = RecordBuilder()
        self._chunk_msgs: dict[int, list[tuple[int, int]]] = {}
        self._chunk_start: int | None = None
        self._chunk_end = 0
        self._chunk_counts: list[tuple[int, int]] = []

    def write(self, channel_id: int, log_time: int, data: bytes, publish_time: int | None = None) -> None:
        """Append one serialized message; may close and flush the chunk (raises OSError on a write error)."""
        if self._f is None:
            raise BagFileError(f"{self.path}: bag is closed")
        offset = self._chunk.count
        Message(
            channel_id=channel_id,
            sequence=0,
            log_time=log_time,
            publish_time=log_time if publish_time is None else publish_time,
            data=bytes(data),
        ).write(self._chunk)
        self._chunk_msgs.setdefault(channel_id, []).append((log_time, offset))
        self._chunk_counts.append((channel_id, log_time))
        if self._chunk_start is None:
            self._chunk_start = log_time
        self._chunk_start = min(self._chunk_start, log_time)
        self._chunk_end = max(self._chunk_end, log_time)
        if self._chunk.count >= self.chunk_bytes or self._chunk_end - self._chunk_start >= self.chunk_span_ns:
            self.flush()

    def flush(self) -> None:
        """Close the open chunk (if it holds a message) and hand it to the operating system."""
        if self._f is None or self._chunk.count == 0:
            return
        if self._chunk_start is None:  # schemas and channels only
            self._chunk_start = 0
        data = self._chunk.end()
        start = self._f.tell()
        chunk = Chunk(
            compression="",
            data=data,
            message_end_time=self._chunk_end,
            message_start_time=self._chunk_start,
            uncompressed_crc=0,
            uncompressed_size=len(data),
        )
        buf = BytesIO()
        chunk_rec = _record(chunk)
        buf.write(chunk_rec)
        offsets = {}
        for cid, entries in self._chunk_msgs.items():
            offsets[cid] = start + buf.tell()
            buf.write(_record(MessageIndex(channel_id=cid, records=entries)))
        blob = buf.getvalue()
        self._f.write(blob)
        self._f.flush()
        self.index.chunk_indexes.append(
            ChunkIndex(
                chunk_length=len(chunk_rec),
                chunk_start_offset=start,
                compression="",
                compressed_size=len(data),
                message_end_time=self._chunk_end,
                message_index_length=len(blob) - len(chunk_rec),
                message_index_offsets=offsets,
                message_start_time=self._chunk_start,
                uncompressed_size=len(data),
            )
        )
        for cid, t in self._chunk_counts:
            self.index.count(cid, t)
        self._good = start + len(blob)
        self._new_chunk()

    def close(self) -> None:
        """Flush, write the summary and ``metadata.yaml``; idempotent. Raises OSError on a write error."""
        if self._f is None:
            return
        self.flush()
        f, self._f = self._f, None
        try:
            _finish(f, self.index, self._good, self.path, self.mcap_path.name)
        finally:
            f.close()
        self._reserve.unlink(missing_ok=True)

    def fail(self, reason: str) -> str:
        """After a write error: keep what is complete on disk, readable; stop writing. Idempotent.

        Drops the open chunk, releases the space reserve, cuts the file after the
        last complete chunk and writes the summary and ``metadata.yaml`` there.

        Returns
        -------
        str
            One line saying what was kept, or why even that failed (then
            :func:`recover` can finish the job once there is space).
        """
        self.failed = self.failed or reason
        f, self._f = self._f, None
        self._new_chunk()
        if f is None:
            return f"{self.path}: already closed"
        self._reserve.unlink(missing_ok=True)
        try:
            _finish(f, self.index, self._good, self.path, self.mcap_path.name)
            kept = f"{sum(self.index.counts.values())} messages kept readable in {self.path}"
        except OSError as exc:
            kept = f"could not even close {self.path} ({exc.strerror or exc}): run dp-bag recover on it"
        finally:
            try:
                f.close()
            except OSError:
                pass
        return kept


# -- recovery ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class RecoverResult:
    """What :func:`recover` did."""

    path: Path
    messages: int
    chunks: int
    bytes_dropped: int  # incomplete tail cut off
    already_complete: bool


def mcap_of(path: str | os.PathLike[str]) -> Path:
    """The ``.mcap`` file of a bag directory (or the file itself)."""
    p = Path(path)
    if p.is_file():
        return p
    if not p.is_dir():
        raise BagFileError(f"{p}: no such file or directory")
    files = sorted(p.glob("*.mcap"))
    if len(files) != 1:
        raise BagFileError(f"{p}: expected one .mcap file in the bag directory, found {len(files)}")
    return files[0]


def _read_record(f: IO[bytes]) -> tuple[int, bytes, int] | None:
    """(opcode, content, start offset) of the next complete record, or None at a truncated end."""
    start = f.tell()
    head = f.read(9)
    if len(head) < 9:
        return None
    opcode, length = struct.unpack("<BQ", head)
    content = f.read(length)
    if len(content) < length:
        return None
    return opcode, content, start


def _chunk_records(data: bytes, index: _Index) -> list[tuple[int, int]]:
    """Register the schemas and channels of a chunk; (channel, log time) of each message."""
    msgs = []
    s = ReadDataStream(BytesIO(data))
    while s.count < len(data):
        opcode = s.read1()
        length = s.read8()
        end = s.count + length
        if opcode == Opcode.SCHEMA:
            sch = Schema.read(s)
            index.schemas[sch.id] = sch
        elif opcode == Opcode.CHANNEL:
            ch = Channel.read(s)
            index.channels[ch.id] = ch
        elif opcode == Opcode.MESSAGE:
            m = Message.read(s, length)
            msgs.append((m.channel_id, m.log_time))
        if s.count < end:
            s.read(end - s.count)
    return msgs


def recover(path: str | os.PathLike[str]) -> RecoverResult:
    """Make a killed recording readable again, in place: summary, footer and ``metadata.yaml``.

    Scans the MCAP records from the start; keeps every complete chunk whose
    message indexes are complete too, cuts off the rest, and appends the
    summary.  A file that already has its footer only gets its
    ``metadata.yaml`` (re)written.

    Raises
    ------
    BagFileError
        Not an MCAP file, or not one written chunked (no chunk at all is fine).
    """
    mcap = mcap_of(path)
    bag_dir = mcap.parent
    index = _Index()
    size = mcap.stat().st_size
    try:
        f = open(mcap, "r+b")
    except OSError as exc:
        raise BagFileError(f"{mcap}: cannot open: {exc.strerror or exc}") from None
    with f:
        if f.read(8) != MAGIC:
            raise BagFileError(f"{mcap}: not an MCAP file (bad magic)")
        good = f.tell()
        complete = False
        pending: tuple[ChunkIndex, list[tuple[int, int]]] | None = None
        try:
            while True:
                rec = _read_record(f)
                if rec is None:
                    break
                opcode, content, start = rec
                if opcode == Opcode.MESSAGE_INDEX and pending is not None:
                    mi = MessageIndex.read(ReadDataStream(BytesIO(content)))
                    pending[0].message_index_offsets[mi.channel_id] = start
                    pending[0].message_index_length += 9 + len(content)
                    good = f.tell()
                    continue
                if pending is not None:
                    index.chunk_indexes.append(pending[0])
                    for cid, t in pending[1]:
                        index.count(cid, t)
                    pending = None
                if opcode == Opcode.CHUNK:
                    ch = Chunk.read(ReadDataStream(BytesIO(content)))
                    if ch.compression:
                        raise BagFileError(f"{mcap}: compressed chunks ({ch.compression}) are not recovered")
                    msgs = _chunk_records(ch.data, index)
                    pending = (
                        ChunkIndex(
                            chunk_length=9 + len(content),
                            chunk_start_offset=start,
                            compression="",
                            compressed_size=len(ch.data),
                            message_end_time=ch.message_end_time,
                            message_index_length=0,
                            message_index_offsets={},
                            message_start_time=ch.message_start_time,
                            uncompressed_size=ch.uncompressed_size,
                        ),
                        msgs,
                    )
                    good = f.tell()
                elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
                    _chunk_records(bytes([opcode]) + struct.pack("<Q", len(content)) + content, index)
                    good = f.tell()
                elif opcode in (Opcode.HEADER, Opcode.METADATA):
                    good = f.tell()
                elif opcode == Opcode.DATA_END:
                    f.seek(-len(MAGIC), os.SEEK_END)
                    complete = f.read(len(MAGIC)) == MAGIC and f.tell() > start + len(MAGIC)
                    if not complete:  # cut inside the summary: rebuild it from here
                        good = start
                    break
                else:  # an attachment or something unknown in the data section: keep it
                    good = f.tell()
            if pending is not None:
                # message indexes may be incomplete: only keep the chunk if every channel of it has one
                chunk_channels = {cid for cid, _ in pending[1]}
                if chunk_channels <= set(pending[0].message_index_offsets):
                    index.chunk_indexes.append(pending[0])
                    for cid, t in pending[1]:
                        index.count(cid, t)
                else:
                    good = pending[0].chunk_start_offset
        except (EndOfFile, struct.error, UnicodeDecodeError, ValueError) as exc:
            raise BagFileError(f"{mcap}: damaged record in the data section: {exc}") from None
        if complete:
            _write_metadata_yaml(bag_dir, _yaml_metadata(index, mcap.name))
            return RecoverResult(bag_dir, sum(index.counts.values()), len(index.chunk_indexes), 0, True)
        try:
            _finish(f, index, good, bag_dir, mcap.name)
        except OSError as exc:
            raise BagFileError(f"{mcap}: cannot write the summary: {exc.strerror or exc}") from None
    (bag_dir / RESERVE_NAME).unlink(missing_ok=True)
    return RecoverResult(bag_dir, sum(index.counts.values()), len(index.chunk_indexes), size - good, False)
