"""Node parameters: start-up validation, run-time rejection, LQG re-design; QoS compatibility.

In-process nodes on a private rclpy context and a random domain (nothing is
spun against other processes), plus start-up failures of the real executables.
"""

from __future__ import annotations

import functools
import math
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.qos import QoSCompatibility, qos_check_compatible

from dp_controller.lqg_controller import LqgControllerNode
from dp_controller.pid_controller import PidControllerNode
from dp_interfaces.topics import TOPICS
from dp_runtime.params import StartupError
from dp_runtime.process import ExecutableNotFound, ros_env, start_node
from dp_sensors.anemometer import AnemometerNode
from dp_vessel_sim.disturbances import DisturbanceNode
from dp_vessel_sim.vessel_plant import VesselPlant

pytestmark = pytest.mark.ros

CONFIG = Path(__file__).resolve().parents[2] / "config"
SCENARIO = CONFIG / "scenarios" / "exp6_full_environment_noise.yaml"


def _files() -> list[Parameter]:
    return [
        Parameter("vessel_file", value=str(CONFIG / "vessel" / "supply.yaml")),
        Parameter("thrusters_file", value=str(CONFIG / "thrusters" / "azimuths.yaml")),
        Parameter("sensors_file", value=str(CONFIG / "sensors" / "pb200.yaml")),
    ]


@functools.cache
def _lqg_one_fix() -> str:
    """The shipped lqg.yaml with the estimate starting at the first fix (the file averages
    10; these tests step the node fix by fix)."""
    text = (CONFIG / "controller" / "lqg.yaml").read_text()
    path = Path(tempfile.mkdtemp()) / "lqg.yaml"
    shared = (CONFIG / "controller" / "estimator.yaml").read_text()
    assert "initial_fixes: 10" in shared
    path.with_name("estimator.yaml").write_text(shared.replace("initial_fixes: 10", "initial_fixes: 1"))
    path.write_text(text)
    return str(path)


def _lqg(context, extra: list[Parameter] = ()) -> LqgControllerNode:
    # the tests feed exact, noise-free readings: freeze detection off unless a test sets it
    freeze = [] if any(p.name == "freeze_samples" for p in extra) else [Parameter("freeze_samples", value=0)]
    params = [*_files(), Parameter("controller_file", value=_lqg_one_fix()), *freeze, *extra]
    return LqgControllerNode(context=context, parameter_overrides=params)


def test_invalid_startup_value_raises_one_line(context) -> None:
    with pytest.raises(StartupError) as info:
        _lqg(context, [Parameter("max_error_surge_m", value=-1.0)])
    msg = str(info.value)
    assert "\n" not in msg
    assert "max_error_surge_m" in msg
    assert "[0.001, 1000.0]" in msg


def test_invalid_runtime_update_rejected_with_reason(context) -> None:
    node = VesselPlant(context=context, parameter_overrides=[Parameter("scenario_file", value=str(SCENARIO))])
    try:
        res = node.set_parameters([Parameter("rtf", value=-2.0)])[0]
        assert not res.successful
        assert "rtf" in res.reason and "0.01" in res.reason
        assert node.get_parameter("rtf").value == 1.0
        res = node.set_parameters([Parameter("rtf", value=20.0)])[0]
        assert res.successful
        assert node.rtf == 20.0
        res = node.set_parameters([Parameter("duration_s", value=5.0)])[0]
        assert not res.successful and "read-only" in res.reason
    finally:
        node.destroy_node()


def test_changing_lqg_weights_redesigns(context) -> None:
    node = _lqg(context)
    try:
        k_before = np.array(node.controller.gains.K_x)
        res = node.set_parameters([Parameter("max_error_sway_m", value=1.0)])[0]
        assert res.successful, res.reason
        k_after = np.array(node.controller.gains.K_x)
        assert node.redesigns == 1
        # Tighter sway error limit: larger sway-position gain, surge untouched.
        assert abs(k_after[1, 1]) > 1.2 * abs(k_before[1, 1])
        assert k_after[0, 0] == pytest.approx(k_before[0, 0], rel=1e-6)
        res = node.set_parameters([Parameter("integral", value="yes")])[0]
        assert not res.successful
    finally:
        node.destroy_node()


def test_lqg_wind_feedforward_parameters(context) -> None:
    node = _lqg(context)
    try:
        ff = node.controller.wind_feedforward
        assert ff is not None and ff.params.gain == 1.0 and ff.params.filter_time == 2.0
        res = node.set_parameters([Parameter("wind_feedforward_gain", value=0.0)])[0]
        assert res.successful, res.reason
        assert node.controller.wind_feedforward is None  # off
        res = node.set_parameters([Parameter("wind_feedforward_gain", value=1.5)])[0]
        assert not res.successful and "wind_feedforward_gain" in res.reason
        res = node.set_parameters(
            [Parameter("wind_feedforward_gain", value=0.8), Parameter("wind_feedforward_filter_s", value=5.0)]
        )[0]
        assert res.successful, res.reason
        ff = node.controller.wind_feedforward
        assert ff.params.gain == 0.8 and ff.params.filter_time == 5.0
    finally:
        node.destroy_node()


def test_lqg_reference_filter_parameter(context) -> None:
    node = _lqg(context)
    try:
        ref = node.controller._reference
        assert ref is not None and ref.omega[1] == pytest.approx(0.05)
        res = node.set_parameters([Parameter("ref_omega_sway_rad_s", value=0.1)])[0]
        assert res.successful, res.reason
        assert node.controller._reference is ref and ref.omega[1] == pytest.approx(0.1)  # state kept
        res = node.set_parameters([Parameter("ref_omega_sway_rad_s", value=0.0)])[0]
        assert not res.successful and "ref_omega_sway_rad_s" in res.reason
    finally:
        node.destroy_node()


def test_pid_node_is_a_drop_in(context) -> None:
    params = [*_files(), Parameter("controller_file", value=str(CONFIG / "controller" / "pid.yaml"))]
    node = PidControllerNode(context=context, parameter_overrides=params)
    try:
        res = node.set_parameters([Parameter("bandwidth_sway_rad_s", value=0.05)])[0]
        assert res.successful, res.reason
        assert node.redesigns == 1
        # the shared estimator's wave model, as on the LQG node
        wm = node.controller.estimator.params.wave_model
        assert node.get_parameter("wave_peak_frequency_rad_s").value == wm.peak_frequency
        res = node.set_parameters([Parameter("wave_peak_frequency_rad_s", value=0.8)])[0]
        assert res.successful, res.reason
        assert node.controller.estimator.params.wave_model.peak_frequency == 0.8
        res = node.set_parameters([Parameter("wave_damping", value=0.0)])[0]
        assert not res.successful and "wave_damping" in res.reason
    finally:
        node.destroy_node()


def test_publishers_and_subscribers_are_qos_compatible(context) -> None:
    nodes = [
        VesselPlant(context=context, parameter_overrides=[Parameter("scenario_file", value=str(SCENARIO))]),
        DisturbanceNode(
            context=context, parameter_overrides=[Parameter("scenario_file", value=str(SCENARIO))]
        ),
        _lqg(context),
        AnemometerNode(
            context=context,
            parameter_overrides=[Parameter("sensors_file", value=str(CONFIG / "sensors" / "pb200.yaml"))],
        ),
    ]
    probe = rclpy.create_node("qos_probe", context=context)
    # The two ends the graph leaves to users: a set-point publisher and a /diagnostics listener.
    TOPICS.setpoint.publisher(probe)
    TOPICS.diagnostics.subscription(probe, lambda _: None)
    try:
        deadline = time.monotonic() + 5.0
        checked = 0
        wanted = {"/dp/environment/wind", "/dp/sensors/anemometer/wind", "/dp/disturbance/wave_drift"}
        while time.monotonic() < deadline:
            checked = 0
            seen = set()
            for name in (t.resolved() for t in TOPICS.values()):
                pubs = probe.get_publishers_info_by_topic(name)
                subs = probe.get_subscriptions_info_by_topic(name)
                for p in pubs:
                    for s in subs:
                        compat, reason = qos_check_compatible(p.qos_profile, s.qos_profile)
                        assert compat != QoSCompatibility.ERROR, (
                            f"{name}: {p.node_name} -> {s.node_name}: {reason}"
                        )
                        checked += 1
                        seen.add(name)
            if checked >= 11 and wanted <= seen:
                break
            time.sleep(0.2)
        # clock x2, odometry, command, three wrenches, set point, diagnostics x3
        assert checked >= 11
        assert wanted <= seen, wanted - seen
    finally:
        probe.destroy_node()
        for n in nodes:
            n.destroy_node()


@pytest.mark.parametrize(
    ("pkg", "exe", "arg", "name"),
    [
        ("dp_vessel_sim", "vessel_plant", "rtf:=0.0", "rtf"),
        ("dp_controller", "lqg_controller", "max_force_yaw_nm:=-5.0", "max_force_yaw_nm"),
        ("dp_vessel_sim", "disturbances", "wind_rate_hz:=5000.0", "wind_rate_hz"),
    ],
)
def test_executable_exits_nonzero_on_bad_parameter(
    tmp_path: Path, pkg: str, exe: str, arg: str, name: str, domain_picker
) -> None:
    env = ros_env(domain_id=domain_picker())
    log = tmp_path / f"{exe}.log"
    try:
        proc = start_node(pkg, exe, ros_args=["-p", arg], env=env, log_path=log)
    except ExecutableNotFound as exc:
        pytest.fail(f"not built: {exc}")
    try:
        code = proc.wait(timeout=30.0)
    finally:
        proc.stop(5.0)
    text = log.read_text()
    errors = [line for line in text.splitlines() if line.startswith("error:")]
    assert code == 2, text
    assert len(errors) == 1 and name in errors[0], text
    assert "Traceback" not in text


def test_unknown_parameter_is_reported_not_silently_ignored(tmp_path: Path, domain_picker) -> None:
    # rclpy drops values for undeclared parameters without a word; a renamed or
    # misspelt parameter (e.g. the old disturbances 'rate_hz') must be visible.
    env = ros_env(domain_id=domain_picker())
    log = tmp_path / "gyro.log"
    proc = start_node("dp_sensors", "gyro", ros_args=["-p", "rate_hz_typo:=5.0"], env=env, log_path=log)
    try:
        deadline = time.monotonic() + 30.0
        while "ignoring unknown parameter" not in log.read_text() and time.monotonic() < deadline:
            assert proc.alive, log.read_text()
            time.sleep(0.2)
        text = log.read_text()
        assert "ignoring unknown parameter 'rate_hz_typo'" in text, text
        assert proc.alive, "an unknown parameter is a warning, not a reason to stop"
    finally:
        proc.stop(5.0)


class _Recorder:
    def __init__(self) -> None:
        self.stamps: list[float] = []

    def publish(self, msg) -> None:
        self.stamps.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)


def _fix(node, t: float):
    from dp_interfaces import convert

    lat, lon, alt = node.frame.to_geodetic(0.0, 0.0, 0.0)
    return convert.navsatfix_msg(lat, lon, alt, 3.0, 3.0, t)


def _heading(t: float):
    from dp_interfaces import convert

    return convert.imu_msg(0.0, math.radians(2.0), t)


def test_gps_instant_waits_for_its_fix(context) -> None:
    # The 1 Hz fix and the gyro sample of the same instant race to the controller: with
    # wait_for_gps_fix the instant is computed when both are in (fused at its instant).
    node = _lqg(context, [Parameter("wait_for_gps_fix", value=True)])
    try:
        cmd = node.pub_cmd = _Recorder()
        node.pub_est = node.pub_tau = _Recorder()
        node._on_gyro(_heading(0.0))  # gyro first: t = 0 is a GPS instant, wait
        assert cmd.stamps == []
        node._on_gps(_fix(node, 0.0))  # the fix completes it
        assert cmd.stamps == [0.0]
        for k in range(1, 10):  # not GPS instants: the gyro alone triggers them
            node._on_gyro(_heading(0.1 * k))
        assert len(cmd.stamps) == 10
        node._on_gps(_fix(node, 1.0))  # fix first this time
        node._on_gyro(_heading(1.0))
        assert len(cmd.stamps) == 11 and cmd.stamps[-1] == pytest.approx(1.0)
        assert node.max_gps_age == pytest.approx(0.0, abs=1e-9)
        assert node.late_cycles == 0 and node.gps_waits == 1
        # A fix that never comes: the next gyro sample ends the wait (a period late).
        for k in range(11, 20):
            node._on_gyro(_heading(0.1 * k))
        node._on_gyro(_heading(2.0))
        assert cmd.stamps[-1] == pytest.approx(1.9)
        node._on_gyro(_heading(2.1))
        assert [round(x, 1) for x in cmd.stamps[-2:]] == [2.0, 2.1]
        assert node.gps_wait_timeouts == 1 and node.late_cycles == 1 and node.skipped_cycles == 0
    finally:
        node.destroy_node()


def test_gps_wait_is_off_by_default(context) -> None:
    node = _lqg(context)
    try:
        cmd = node.pub_cmd = _Recorder()
        node.pub_est = node.pub_tau = _Recorder()
        node._on_gps(_fix(node, 0.0))
        node._on_gyro(_heading(0.0))
        node._on_gyro(_heading(0.1))
        node._on_gyro(_heading(1.0))  # skips 0.2..0.9: computed late, without their samples
        node._on_gyro(_heading(1.1))
        assert cmd.stamps[-1] == pytest.approx(1.1)  # 1.0 did not wait for its fix
        assert node.gps_waits == 0
    finally:
        node.destroy_node()


def test_next_grid_instant() -> None:
    from dp_runtime.node import next_grid_instant

    assert next_grid_instant(0.0, 0.5) == 0.5
    assert next_grid_instant(0.3, 0.5) == 0.5
    assert next_grid_instant(1.0, 0.5) == 1.5  # on the grid: the next one
    assert next_grid_instant(0.1 * 3, 0.1) == pytest.approx(0.4)  # 0.30000000000000004 is on it
    assert next_grid_instant(0.5 - 1e-9, 0.5) == 1.0  # within 1e-6 periods counts as reached
    with pytest.raises(ValueError):
        next_grid_instant(1.0, 0.0)
    with pytest.raises(ValueError):
        next_grid_instant(math.nan, 0.1)


class _Keep:
    def __init__(self) -> None:
        self.msgs: list = []

    def publish(self, msg) -> None:
        self.msgs.append(msg)


def test_estimate_carries_its_covariance_and_the_setpoint_is_republished(context) -> None:
    from dp_interfaces import convert

    node = _lqg(context)
    try:
        node.pub_cmd = node.pub_tau = _Recorder()
        est, sp = _Keep(), _Keep()
        node.pub_est, node.pub_setpoint = est, sp
        for k in range(20):
            if k % 10 == 0:
                node._on_gps(_fix(node, 0.1 * k))
            node._on_gyro(_heading(0.1 * k))
        assert est.msgs, "no estimate published"
        m = est.msgs[-1]
        assert m.header.frame_id == "map" and m.child_frame_id == "base_link"
        pose = np.asarray(m.pose.covariance).reshape(6, 6)
        twist = np.asarray(m.twist.covariance).reshape(6, 6)
        for cov in (pose, twist):
            block = cov[np.ix_((0, 1, 5), (0, 1, 5))]
            assert np.all(np.diag(block) > 0.0), block  # was all zeros
            assert np.allclose(block, block.T)
            assert np.all(np.linalg.eigvalsh(block) > 0.0)
        # GPS noise 3 m: the position variance after a few fixes is of that order, not 1e6
        assert 1e-4 < pose[0, 0] < 100.0 and 1e-4 < pose[1, 1] < 100.0
        # The first set point (held where the first fix put the vessel) went out latched ...
        assert len(sp.msgs) == 1
        # ... and a user's new one is republished as it is taken
        node._on_setpoint(convert.pose_msg([5.0, -3.0, 0.2], 0.0))
        assert len(sp.msgs) == 2
        assert np.allclose(convert.parse_pose(sp.msgs[-1]), [5.0, -3.0, 0.2])
    finally:
        node.destroy_node()
