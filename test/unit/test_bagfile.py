"""dp_interfaces.bagfile: bags every reader opens, kept readable after a kill or a full disk.

Messages are the synthetic run of test_analysis (sim time from 1000 s). A "kill" is
a copy of the .mcap taken while the writer is still open: exactly what the operating
system holds when the process dies (the writer hands each closed chunk to it).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import uuid
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2.metadata import dump_qos_v9
from test_analysis import TS, run_messages

from dp_analysis import BagError, load_bag
from dp_analysis.bag_tool import main as bag_main
from dp_interfaces.bagfile import BagFileError, BagWriter, recover

QOS = yaml.safe_dump(
    dump_qos_v9(
        [
            Qos(
                QosHistory.KEEP_LAST,
                10,
                QosReliability.RELIABLE,
                QosDurability.VOLATILE,
                QosTime(0, 0),
                QosTime(0, 0),
                QosLiveliness.AUTOMATIC,
                QosTime(0, 0),
                False,
            )
        ]
    )
)
T0_NS = 1_000_000_000_000


def _write(path: Path, messages, close: bool = True, **kw) -> tuple[BagWriter, list[int]]:
    w = BagWriter(path, **kw)
    cids: dict[str, int] = {}
    times = []
    for topic, typ, t, msg in messages:
        if topic not in cids:
            cids[topic] = w.add_topic(
                topic, typ, TS.generate_msgdef(typ, ros_version=2)[0], TS.hash_rihs01(typ), QOS
            )
        stamp = T0_NS + round(t * 1e9) + 2_000_000_000
        w.write(cids[topic], stamp, bytes(TS.serialize_cdr(msg, typ)))
        times.append(stamp)
    if close:
        w.close()
    return w, times


def _read_all(bag: Path) -> list[tuple[str, int]]:
    """(topic, log time) of every message, read with rosbags and checked against the mcap seeking reader."""
    with AnyReader([bag], default_typestore=TS) as reader:
        out = []
        for conn, t, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            out.append((conn.topic, t))
    with open(next(bag.glob("*.mcap")), "rb") as fh:
        r = make_reader(fh)
        summary = r.get_summary()
        assert summary is not None and summary.statistics.message_count == len(out)
        assert sum(1 for _ in r.iter_messages()) == len(out)
    return out


def test_closed_bag_reads_everywhere_with_jazzy_metadata(tmp_path):
    msgs = sorted(run_messages(), key=lambda m: m[2])
    _write(tmp_path / "bag", msgs)
    got = _read_all(tmp_path / "bag")
    assert len(got) == len(msgs)
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["ros_distro"] == "jazzy" and meta["version"] == 9
    hashes = {
        t["topic_metadata"]["name"]: t["topic_metadata"]["type_description_hash"]
        for t in meta["topics_with_message_count"]
    }
    assert hashes["/dp/vessel/odom"] == TS.hash_rihs01("nav_msgs/msg/Odometry")
    assert not (tmp_path / "bag" / ".space-reserve").exists()
    data = load_bag(tmp_path / "bag")
    assert data.get("odom") is not None and len(data.get("odom")) == 1201


def test_installed_type_description_hashes_match(tmp_path):
    """The hashes written are the message packages' own (their type-description JSON, when installed)."""
    share = Path(sys.prefix) / "share"
    checked = 0
    for typ in ("nav_msgs/msg/Odometry", "sensor_msgs/msg/JointState", "geometry_msgs/msg/PoseStamped"):
        pkg, _, name = typ.split("/")
        f = share / pkg / "msg" / f"{name}.json"
        if not f.exists():
            continue
        import json

        entry = json.loads(f.read_text())["type_hashes"][0]
        assert entry["type_name"] == typ
        assert entry["hash_string"] == TS.hash_rihs01(typ)
        checked += 1
    if checked == 0:
        pytest.skip("no type-description JSON installed with the message packages")


def test_killed_recording_recovers_all_but_the_open_chunk(tmp_path):
    msgs = sorted(run_messages(), key=lambda m: m[2])
    w, times = _write(tmp_path / "live", msgs, close=False, chunk_span_ns=500_000_000)
    killed = tmp_path / "killed"
    killed.mkdir()
    shutil.copy(w.mcap_path, killed / "killed.mcap")  # what the OS has: closed chunks only
    assert not (killed / "metadata.yaml").exists()
    with pytest.raises(BagError, match="dp-bag recover"):  # one line saying what to do
        load_bag(killed)
    res = recover(killed)
    assert not res.already_complete and res.messages > 0
    got = _read_all(killed)
    assert len(got) == res.messages
    lost_s = (max(times) - max(t for _, t in got)) * 1e-9
    assert 0.0 <= lost_s <= 0.5 + 0.1, lost_s  # the open chunk spans at most 0.5 s of log time
    assert load_bag(killed).get("odom") is not None
    # a second recover finds it complete
    assert recover(killed).already_complete


@pytest.mark.parametrize("fraction", [0.13, 0.5, 0.77, 0.999])
def test_truncated_anywhere_recovers_a_readable_prefix(tmp_path, fraction):
    msgs = sorted(run_messages(), key=lambda m: m[2])
    _write(tmp_path / "full", msgs)
    cut = tmp_path / "cut"
    cut.mkdir()
    data = (tmp_path / "full" / "full.mcap").read_bytes()
    (cut / "cut.mcap").write_bytes(data[: int(len(data) * fraction)])
    res = recover(cut)
    got = _read_all(cut)
    assert 0 < len(got) == res.messages <= len(msgs)


def test_cli_recover_one_line_and_exit_2_on_garbage(tmp_path, capsys):
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "junk.mcap").write_bytes(b"not an mcap at all")
    assert bag_main(["recover", str(tmp_path / "junk")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not an MCAP file" in err[0]
    assert bag_main(["recover", str(tmp_path / "nothing")]) == 2


def test_existing_directory_is_never_overwritten(tmp_path):
    (tmp_path / "b").mkdir()
    with pytest.raises(BagFileError, match="exists already"):
        BagWriter(tmp_path / "b")


@pytest.fixture
def small_tmpfs(tmp_path):
    """A 2 MiB tmpfs (root only); skipped where mounting is not permitted."""
    mnt = tmp_path / f"tmpfs-{uuid.uuid4().hex[:6]}"
    mnt.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    res = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mnt)], capture_output=True, text=True
    )
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {res.stderr.strip()}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", str(mnt)], check=False)


def test_full_disk_keeps_what_was_written_readable(small_tmpfs):
    msgs = sorted(run_messages(), key=lambda m: m[2]) * 20  # ~ 8 MB: four times the disk
    w = BagWriter(small_tmpfs / "bag", chunk_span_ns=500_000_000)
    cids: dict[str, int] = {}
    error = None
    for k, (topic, typ, _, msg) in enumerate(msgs):
        if topic not in cids:
            cids[topic] = w.add_topic(
                topic, typ, TS.generate_msgdef(typ, ros_version=2)[0], TS.hash_rihs01(typ), QOS
            )
        try:
            w.write(cids[topic], T0_NS + k * 10_000_000, bytes(TS.serialize_cdr(msg, typ)))
        except OSError as exc:
            error = exc
            break
    assert error is not None, "the disk never filled"
    kept = w.fail(str(error))
    assert "kept readable" in kept, kept
    got = _read_all(small_tmpfs / "bag")
    assert 0 < len(got) < len(msgs)
    assert load_bag(small_tmpfs / "bag").get("odom") is not None
