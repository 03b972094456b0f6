"""Faults as scenario data (dp_core.faults): parsing, bad entries, and what they do to readings."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from dp_core.config import ConfigError
from dp_core.faults import Fault, SensorFaults, ThrusterFaults, load_faults
from dp_core.simulate import Scenario
from dp_core.thrusters import AzimuthThrusters, load_thrusters

REPO = Path(__file__).resolve().parents[2]
FAULTS = REPO / "config" / "scenarios" / "faults"
THRUSTERS = REPO / "config" / "thrusters" / "azimuths.yaml"


def _write(tmp_path: Path, entry: str) -> Path:
    p = tmp_path / "bad.yaml"
    p.write_text(
        "scenario:\n"
        f"  base: {REPO / 'config' / 'scenarios' / 'exp6_full_environment_noise.yaml'}\n"
        "  faults:\n"
        f"    - {entry}\n"
    )
    return p


@pytest.mark.parametrize(
    ("entry", "key", "allowed"),
    [
        ("{kind: gps_wobble, start: {value: 1, unit: s}}", "scenario.faults[0].kind", "must be one of"),
        ("{kind: gps_dropout, start: {value: 1, unit: s}}", "scenario.faults[0].duration", "missing"),
        ("{kind: gps_dropout, start: {value: 1, unit: m}, duration: {value: 1, unit: s}}",
         "scenario.faults[0].start", "unit"),
        ("{kind: gps_dropout, start: {value: -1, unit: s}, duration: {value: 1, unit: s}}",
         "scenario.faults[0].start", ">= 0"),
        ("{kind: thruster_failure, start: {value: 1, unit: s}, thruster: azimuth_mid, mode: zero_thrust}",
         "scenario.faults[0].thruster", "azimuth_aft, azimuth_fwd"),
        ("{kind: thruster_failure, start: {value: 1, unit: s}, thruster: azimuth_aft, mode: exploded}",
         "scenario.faults[0].mode", "zero_thrust, stuck_angle"),
        ("{kind: wrong_frame, start: {value: 1, unit: s}, duration: {value: 1, unit: s}, topic: /x}",
         "scenario.faults[0].topic", "/dp/sensors/gyro/imu"),
        ("{kind: gyro_dropout, start: {value: 1, unit: s}, duration: {value: 1, unit: s}, north: 3}",
         "scenario.faults[0]", "north"),
        ("{kind: gps_jump, start: {value: 1, unit: s}, duration: {value: 1, unit: s}}",
         "scenario.faults[0].north", "non-zero"),
        ("{kind: heading_spike, start: {value: 1, unit: s}}", "scenario.faults[0].value", "missing"),
        ("{kind: gyro_dropout, start: {value: 2100, unit: s}, duration: {value: 1, unit: s}}",
         "scenario.faults[0] (gyro_dropout)", "starts at 2100 s, at or after the end of the run (2100 s)"),
    ],
)  # fmt: skip
def test_bad_fault_entry_fails_at_load_with_one_line(tmp_path, entry, key, allowed):
    p = _write(tmp_path, entry)
    with pytest.raises(ConfigError) as exc:
        Scenario.load(p)
    msg = str(exc.value)
    assert "\n" not in msg
    assert str(p) in msg and key in msg and allowed in msg


def test_shipped_fault_scenarios_load_with_their_fault():
    files = sorted(FAULTS.glob("*.yaml"))
    assert len(files) >= 10
    kinds = set()
    for f in files:
        sc = Scenario.load(f)
        assert len(sc.faults) == 1 and sc.faults == load_faults(f)
        kinds.add(sc.faults[0].kind)
        assert sc.environment is not None and sc.duration == 900.0
    assert kinds == {
        "gps_dropout", "gps_freeze", "gps_jump", "gyro_dropout", "heading_spike", "wrong_frame",
        "thruster_failure",
    }  # fmt: skip


def test_gps_faults_drop_freeze_and_offset():
    faults = [
        Fault("gps_dropout", 10.0, 5.0),
        Fault("gps_freeze", 20.0, 5.0),
        Fault("gps_jump", 30.0, 5.0, north=50.0, east=-2.0),
        Fault("gyro_dropout", 0.0, 100.0),  # another sensor's: ignored
    ]
    sf = SensorFaults(faults, "gps")
    assert sf.position(9.0, 1.0, 2.0) == (1.0, 2.0)
    assert sf.position(10.0, 1.0, 2.0) is None and sf.position(14.9, 1.0, 2.0) is None
    assert sf.position(15.0, 3.0, 4.0) == (3.0, 4.0)
    assert sf.position(19.0, 5.0, 6.0) == (5.0, 6.0)
    assert sf.position(20.0, 7.0, 8.0) == (5.0, 6.0)  # the last fix before the freeze
    assert sf.position(24.0, 9.0, 9.0) == (5.0, 6.0)
    assert sf.position(25.0, 9.0, 9.0) == (9.0, 9.0)
    assert sf.position(30.0, 1.0, 1.0) == (51.0, -1.0)
    assert sf.position(35.0, 1.0, 1.0) == (1.0, 1.0)


def test_heading_faults_dropout_and_one_sample_spike():
    faults = [Fault("gyro_dropout", 10.0, 1.0), Fault("heading_spike", 20.0, 0.0, value=math.pi)]
    sf = SensorFaults(faults, "gyro")
    assert sf.heading(10.5, 0.1) is None
    assert sf.heading(19.9, 0.1) == 0.1
    assert sf.heading(20.05, 0.1) == pytest.approx(0.1 - math.pi)  # wrapped
    assert sf.heading(20.15, 0.1) == 0.1  # one sample only


def test_wrong_frame_only_for_its_topic():
    faults = [Fault("wrong_frame", 5.0, 2.0, topic="/dp/sensors/gyro/imu")]
    assert SensorFaults(faults, "gyro").wrong_frame(6.0)
    assert not SensorFaults(faults, "gyro").wrong_frame(7.0)
    assert not SensorFaults(faults, "gps").wrong_frame(6.0)


@pytest.mark.parametrize("mode", ["zero_thrust", "stuck_angle"])
def test_thruster_failure_in_the_plant(mode):
    th = AzimuthThrusters(load_thrusters(THRUSTERS))
    tf = ThrusterFaults([Fault("thruster_failure", 1.0, math.inf, thruster=1, mode=mode)])
    for k in range(100):
        t = 0.1 * k
        tf.update(t, th)
        th.step([0.5, 0.5], [0.3, 0.3 + 0.02 * k], 0.1)
    assert th.failure == (None, mode)
    if mode == "zero_thrust":
        assert th.fraction[1] == 0.0 and th.fraction[0] == pytest.approx(0.5)
    else:
        # stuck since t = 1 s: ten steps of slewing at the limit from 0
        assert th.angle[1] == pytest.approx(10 * th.params.max_slew_rate * 0.1, rel=1e-9)
        assert th.fraction[1] == pytest.approx(0.5)
