"""dp-analyze on bags written by others: one time base, set point rules, foreign channels, names.

Bags are the synthetic run of test_analysis (sim-time stamps from 1000 s); its
answers (horizontal error 3 m after the warm-up) are what every variant must give.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from test_analysis import MAX_THRUST, R_CIRCLE, SP0, TS, pose_stamped, run_messages, write_bag

from dp_analysis import compute_metrics, load_bag, main

WARM = 10.0


def _rms(data) -> float:
    return compute_metrics(data, WARM, max_thrust=MAX_THRUST)["position_error_m"]["rms"]


def _write(path, messages, received, extra=(), storage=StoragePlugin.MCAP):
    """Bag with log time ``received(t)`` (ns) per message; ``extra`` = (topic, type, msgdef, hash, raw)."""
    with Writer(path, version=9, storage_plugin=storage) as w:
        conns = {}
        for topic, typ, t, msg in messages:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, typ, typestore=TS)
            w.write(conns[topic], received(t), bytes(TS.serialize_cdr(msg, typ)))
        for topic, typ, msgdef, rihs, raw in extra:
            c = w.add_connection(topic, typ, msgdef=msgdef, rihs01=rihs)
            w.write(c, received(0.0), raw)
    return path


def _wall(t: float) -> int:
    return int(1.7e18 + (t + 5.0) * 1e9)


def test_controller_setpoint_is_preferred_and_zero_stamps_use_log_time(tmp_path):
    msgs = [m for m in run_messages() if m[0] != "/dp/setpoint"]
    # The controller's republished set points (the user's were stamped zero by `ros2 topic pub`).
    for _, typ, t, msg in run_messages({"/dp/setpoint"}):
        msg.header.stamp.sec, msg.header.stamp.nanosec = 0, 0
        msgs.append(("/dp/controller/setpoint", typ, t, msg))
    data = load_bag(_write(tmp_path / "zero", msgs, _wall))
    assert any("stamped zero, placed at their log time" in n for n in data.notes)
    # both set points land where they were received: the 20 m move at 60 s is found
    assert _rms(data) == pytest.approx(R_CIRCLE, rel=1e-3)


def test_user_setpoint_when_the_controllers_is_absent(tmp_path):
    data = load_bag(write_bag(tmp_path / "user", run_messages()))
    assert any("user's /dp/setpoint" in n for n in data.notes)
    assert _rms(data) == pytest.approx(R_CIRCLE, rel=1e-3)


def test_no_setpoint_warns_loudly(tmp_path, capsys):
    msgs = [m for m in run_messages() if m[0] != "/dp/setpoint"]
    bag = write_bag(tmp_path / "nosp", msgs)
    code = main([str(bag), "--out", str(tmp_path / "out"), "--datum", "58,2"])
    err = capsys.readouterr().err
    assert code == 0
    assert "WARNING: no set point" in err
    report = (tmp_path / "out" / "report.md").read_text().splitlines()
    assert any("WARNING: no set point" in line for line in report[:4])
    assert json.loads((tmp_path / "out" / "metrics.json").read_text())["warnings"]


def test_rates_share_the_stamp_time_base(tmp_path):
    # log times at half speed of sim time (a recorder on the wall clock at rtf 2)
    data = load_bag(_write(tmp_path / "rtf", run_messages(), lambda t: int(1.7e18 + 2.0 * t * 1e9)))
    assert data.topics["/dp/vessel/odom"].rate_hz == pytest.approx(10.0, rel=1e-3)
    assert data.topics["/dp/sensors/gps/fix"].rate_hz == pytest.approx(1.0, rel=1e-3)


def test_service_events_and_undecodable_messages_do_not_stop_the_analysis(tmp_path):
    event_def = "uint8 REQUEST_SENT=0\nuint8 info\nint64 value\n"
    bad_hash = "RIHS01_" + "0" * 64
    extra = [
        (
            "/vessel_plant/set_parameters/_service_event",
            "my_pkg/srv/SetThing_Event",
            event_def,
            bad_hash,
            b"\0" * 8,
        ),
    ]
    msgs = run_messages()
    bag = _write(tmp_path / "svc", msgs, _wall, extra)
    # one garbage odometry message in a second bag file written the same way
    data = load_bag(bag)
    assert _rms(data) == pytest.approx(R_CIRCLE, rel=1e-3)
    assert data.topics["/vessel_plant/set_parameters/_service_event"].count == 1

    with Writer(tmp_path / "garbage", version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {}
        for topic, typ, t, msg in msgs:
            if topic not in conns:
                conns[topic] = w.add_connection(topic, typ, typestore=TS)
            w.write(conns[topic], _wall(t), bytes(TS.serialize_cdr(msg, typ)))
        w.write(conns["/dp/vessel/odom"], _wall(50.05), b"\x00\x01\x00\x00\xff")
    data = load_bag(tmp_path / "garbage")
    assert any("could not be deserialized" in n for n in data.notes)
    assert len(data.get("odom")) == 1201


def test_db3_path_opens_its_folder(tmp_path):
    bag = _write(tmp_path / "sqlite", run_messages(), _wall, storage=StoragePlugin.SQLITE3)
    db3 = next(bag.glob("*.db3"))
    data = load_bag(db3)
    assert data.path == bag
    assert _rms(data) == pytest.approx(R_CIRCLE, rel=1e-3)


def test_namespaced_bag_is_mapped_automatically_or_by_topic_map(tmp_path, capsys):
    msgs = [("/vessel2" + t, typ, tt, m) for t, typ, tt, m in run_messages()]
    bag = _write(tmp_path / "ns", msgs, _wall)
    data = load_bag(bag)
    assert any("namespace /vessel2" in n for n in data.notes)
    assert _rms(data) == pytest.approx(R_CIRCLE, rel=1e-3)
    explicit = {"/vessel2" + n: n for n in ("/dp/vessel/odom", "/dp/setpoint")}
    data = load_bag(bag, explicit)
    assert data.get("gps") is None and _rms(data) == pytest.approx(R_CIRCLE, rel=1e-3)
    # two namespaces: the user chooses
    both = msgs + [("/vessel3" + t, typ, tt, m) for t, typ, tt, m in run_messages({"/dp/vessel/odom"})]
    bag2 = _write(tmp_path / "two", both, _wall)
    assert main([str(bag2), "--out", str(tmp_path / "o2")]) == 2
    assert "several namespaces" in capsys.readouterr().err
    assert main([str(bag2), "--namespace", "vessel2", "--out", str(tmp_path / "o3"), "--datum", "58,2"]) == 0
    assert main([str(bag2), "--topic-map", "nonsense", "--out", str(tmp_path / "o4")]) == 2


def test_setpoint_before_the_first_pose_applies_from_the_start(tmp_path):
    # a zero-stamped set point logged before any ground truth is in force from t = 0
    msgs = [m for m in run_messages() if m[0] != "/dp/setpoint"]
    sp = pose_stamped(0.0, *SP0)
    sp.header.stamp.sec = 0
    msgs.append(("/dp/setpoint", "geometry_msgs/msg/PoseStamped", -3.0, sp))
    data = load_bag(_write(tmp_path / "early", msgs, _wall))
    assert data.get("setpoint").t[0] == pytest.approx(0.0, abs=1e-9)
    assert np.allclose(data.get("setpoint").values[0], [SP0[0], SP0[1], math.remainder(SP0[2], 2 * math.pi)])


def test_sim_time_from_zero_keeps_the_first_instant(tmp_path, monkeypatch):
    # A graph's bag: sim time starts at 0 and the log time is sim time, so the messages of
    # t = 0 carry a real zero stamp: kept at 0, no note (the user's set point at -1 s drops out).
    import test_analysis

    monkeypatch.setattr(test_analysis, "T0", 0.0)
    msgs = [m for m in run_messages() if m[2] >= 0.0]
    data = load_bag(_write(tmp_path / "sim0", msgs, lambda t: round(t * 1e9)))
    assert not any("stamped zero" in n for n in data.notes)
    assert data.t0_ns == 0
    assert data.get("odom").t[0] == 0.0
