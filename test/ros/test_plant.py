"""vessel_plant in process: command timeout (thrusters ramp to zero) and waiting for a late controller."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest
from rclpy.parameter import Parameter

from dp_core.plant import make_plant
from dp_core.simulate import Scenario, build
from dp_interfaces import convert
from dp_interfaces.frames import THRUSTER_NAMES
from dp_vessel_sim.vessel_plant import VesselPlant

pytestmark = pytest.mark.ros

SCENARIO = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "exp2_nonlinear_offset.yaml"
EXP4 = SCENARIO.with_name("exp4_current_integral.yaml")  # a 2 kn current, no wind or waves


@pytest.fixture
def plant(context):
    node = VesselPlant(
        context=context,
        parameter_overrides=[
            Parameter("scenario_file", value=str(SCENARIO)),
            Parameter("command_wait_timeout_s", value=0.2),
        ],
    )
    try:
        yield node
    finally:
        node.destroy_node()


def _command(plant: VesselPlant, fraction: float, stamp: float):
    thrust = [fraction * float(m) for m in plant.max_thrust]
    plant._on_command(convert.joint_state_msg(THRUSTER_NAMES, [0.0, 0.0], thrust, stamp))


def _run(plant: VesselPlant, seconds: float) -> None:
    for _ in range(round(seconds / plant.dt)):
        plant._step()


def test_stale_command_ramps_the_thrusters_to_zero(plant):
    for _ in range(50):  # 5 s of commands at 10 Hz, 0.4 of full thrust
        _command(plant, 0.4, plant.t)
        _run(plant, 0.1)
    assert plant.thrusters.fraction == pytest.approx([0.4, 0.4], abs=1e-6)
    _run(plant, 1.0)  # the command timeout (1 s): still held
    assert min(plant.thrusters.fraction) > 0.35
    _run(plant, 2.0)  # then ramped at the thrust-rate limit (0.1 / s), with a WARN
    assert max(plant.thrusters.fraction) < 0.25
    assert "timed out" in plant.diagnostics._message
    _run(plant, 3.0)
    assert plant.thrusters.fraction == pytest.approx([0.0, 0.0], abs=1e-9)


def test_holds_sim_time_for_a_late_controller_then_gives_up(plant):
    assert not plant._wait_for_command()  # no command yet: nothing to wait for
    assert plant.max_command_lag == pytest.approx(0.15)
    _command(plant, 0.2, plant.t)
    _run(plant, 0.1)
    assert not plant._wait_for_command()  # within max_command_lag_s (0.15 s)
    _run(plant, 0.1)
    assert plant._wait_for_command()  # 0.2 s behind: wait
    assert plant.command_waits == 1
    time.sleep(0.25)  # longer than command_wait_timeout_s
    assert not plant._wait_for_command()  # the controller seems gone: run on
    _command(plant, 0.2, plant.t)  # a fresh command ends the episode
    assert not plant._wait_for_command()
    _run(plant, 1.0)
    assert plant._wait_for_command() and plant.command_waits == 2


def test_holds_sim_time_for_a_late_disturbance_wrench_then_gives_up(plant):
    assert not plant._wait_for_disturbances()  # none received yet: nothing to wait for
    assert plant.max_disturbance_lag == pytest.approx(0.75)
    plant._on_wrench("wind", convert.wrench_msg([1e3, 0.0, 0.0], plant.t))
    _run(plant, 0.5)
    assert not plant._wait_for_disturbances()  # within max_disturbance_lag_s
    _run(plant, 0.5)
    assert plant._wait_for_disturbances()  # 1.0 s behind: wait
    assert plant.disturbance_waits == 1
    time.sleep(0.25)  # longer than command_wait_timeout_s
    assert not plant._wait_for_disturbances()  # the node seems gone: run on, zeroed with a WARN
    _run(plant, 0.5)
    assert "disturbance wrench stale" in plant.diagnostics._message
    plant._on_wrench("wind", convert.wrench_msg([1e3, 0.0, 0.0], plant.t))  # a fresh one ends it
    assert not plant._wait_for_disturbances()
    res = plant.set_parameters([Parameter("max_disturbance_lag_s", value=0.0)])[0]
    assert res.successful
    _run(plant, 2.0)
    assert not plant._wait_for_disturbances()


def test_a_wrenchs_age_is_its_stamps_and_bad_stamps_are_dropped(plant):
    sub = plant.sub_wrench["wind"].callback
    _run(plant, 5.0)
    sub(convert.wrench_msg([2e3, 0.0, 0.0], plant.t - 0.6))  # computed 0.6 s ago, arriving now
    assert plant.wrench["wind"][0] == 2e3
    assert not plant._wait_for_disturbances()
    _run(plant, 0.2)
    assert plant._wait_for_disturbances()  # 0.8 s old by its stamp, though it arrived 0.2 s ago
    sub(convert.wrench_msg([3e3, 0.0, 0.0], plant.t - 1.0))  # older than the one held: dropped
    assert plant.wrench["wind"][0] == 2e3
    assert plant.diagnostics.dropped["/dp/disturbance/wind: stamped before the wrench held"] == 1
    sub(convert.wrench_msg([4e3, 0.0, 0.0], plant.t + 10.0))  # in the future: dropped, counted
    sub(convert.wrench_msg([4e3, 0.0, 0.0], plant.t - 3.0))  # beyond max_stamp_age_s: dropped
    assert plant.wrench["wind"][0] == 2e3
    assert plant.stamp_check.future == 1 and plant.stamp_check.stale == 1
    _run(plant, 0.3)  # 1.1 s by its stamp: past disturbance_timeout_s, zeroed with a WARN
    assert "disturbance wrench stale, replaced by zero: wind 1.0" in plant.diagnostics._message  # at 1.05 s


def test_waiting_can_be_switched_off(plant):
    res = plant.set_parameters([Parameter("max_command_lag_s", value=0.0)])[0]
    assert res.successful
    _command(plant, 0.2, plant.t)
    _run(plant, 5.0)
    assert not plant._wait_for_command()
    res = plant.set_parameters([Parameter("max_command_lag_s", value=-1.0)])[0]
    assert not res.successful and "max_command_lag_s" in res.reason


def test_node_steps_the_core_plant_with_the_current_inside(context):
    """The node's step is dp_core.plant.Plant.step with the scenario's current applied
    through the relative velocity, and its published current load is the plant's."""
    node = VesselPlant(context=context, parameter_overrides=[Parameter("scenario_file", value=str(EXP4))])
    try:
        sent = []
        node.pub_current.publish = sent.append
        sc = Scenario.load(EXP4)
        parts = build(sc)
        core = parts["plant"]
        for _ in range(1500):  # 150 s of commands at 10 Hz: past the 120 s ramp of the current
            _command(node, 0.1, node.t)
            for _ in range(round(0.1 / node.dt)):
                node._step()
                core.step([0.1, 0.1], [0.0, 0.0])
        assert node.t == pytest.approx(150.0)
        np.testing.assert_array_equal(node.plant.eta, core.eta)
        np.testing.assert_array_equal(node.plant.nu, core.nu)
        # the current moves the vessel: without it the same thrust gives another velocity
        still = make_plant(sc.plant, sc.params["vessel"], sc.params["thrusters"], sc.dt)
        for _ in range(node.k):
            still.step([0.1, 0.1], [0.0, 0.0])
        assert np.hypot(*(still.eta[:2] - core.eta[:2])) > 10.0
        load = convert.parse_wrench(sent[-1])
        np.testing.assert_allclose(load, core.current_load(), rtol=1e-6, atol=1e-3)
        assert np.linalg.norm(load) > 1e3
    finally:
        node.destroy_node()


def _command_msg(plant: VesselPlant, thrust, angle, stamp: float):
    msg = convert.joint_state_msg(THRUSTER_NAMES, [0.0, 0.0], [0.0, 0.0], stamp)
    msg.effort = [float(x) for x in thrust]
    msg.position = [-float(a) for a in angle]  # FLU on the wire, as sent, unwrapped
    return msg


def test_commands_outside_the_physical_limits_are_rejected_whole(plant):
    sub = plant.sub_command.callback  # the subscription's own path: validator, stamps, handler
    k = [float(m) for m in plant.max_thrust]
    sub(_command_msg(plant, [0.4 * k[0], 0.3 * k[1]], [0.1, -0.2], plant.t))
    assert plant.cmd_fraction == pytest.approx([0.4, 0.3])
    good_time = plant.cmd_time
    _run(plant, 0.5)
    bad = {
        "thrust above the unit's maximum": ([1e30, 0.3 * k[1]], [0.0, 0.0]),
        "negative thrust": ([0.2 * k[0], -1e5], [0.0, 0.0]),
        "angle beyond one turn": ([0.2 * k[0], 0.2 * k[1]], [100.0, 0.0]),
        "non-finite effort": ([math.nan, 0.2 * k[1]], [0.0, 0.0]),
        "non-finite position": ([0.2 * k[0], 0.2 * k[1]], [0.0, math.inf]),
    }
    for reason, (thrust, angle) in bad.items():
        sub(_command_msg(plant, thrust, angle, plant.t))
        assert plant.diagnostics.dropped[f"/dp/thrusters/command: {reason}"] == 1, reason
    assert plant.commands_rejected == len(bad)
    # the previous command stays in force, its timeout running from when it came
    assert plant.cmd_fraction == pytest.approx([0.4, 0.3])
    assert plant.cmd_angle == pytest.approx([0.1, -0.2])
    assert plant.cmd_time == good_time
    values = {kv.key: kv.value for kv in plant.diagnostics.status().values}
    assert values["commands_rejected"] == str(len(bad))
    # rounding above the maximum is clipped, not rejected
    sub(_command_msg(plant, [k[0] * (1.0 + 1e-9), 0.5 * k[1]], [0.0, 0.0], plant.t))
    assert plant.cmd_fraction == [1.0, pytest.approx(0.5)]
    assert plant.clipped == 1 and plant.commands_rejected == len(bad)


def test_commands_stamped_in_the_future_or_too_old_are_dropped(plant):
    sub = plant.sub_command.callback
    k = [float(m) for m in plant.max_thrust]
    sub(_command_msg(plant, [0.0, 0.0], [0.0, 0.0], 0.0))  # at sim time 0 a stamp of 0 is real
    assert plant.cmd_stamp == 0.0
    _run(plant, 5.0)
    sub(_command_msg(plant, [0.2 * k[0], 0.2 * k[1]], [0.0, 0.0], plant.t - 0.15))  # a late one: normal
    assert plant.cmd_fraction == pytest.approx([0.2, 0.2])
    sub(_command_msg(plant, [0.5 * k[0], 0.5 * k[1]], [0.0, 0.0], plant.t + 10.0))
    sub(_command_msg(plant, [0.5 * k[0], 0.5 * k[1]], [0.0, 0.0], plant.t - 3.0))
    assert plant.cmd_fraction == pytest.approx([0.2, 0.2])
    assert plant.stamp_check.future == 1 and plant.stamp_check.stale == 1
    dropped = plant.diagnostics.dropped
    assert dropped["/dp/thrusters/command: stamp in the future"] == 1
    assert dropped["/dp/thrusters/command: stamp too old"] == 1
    assert plant.set_parameters([Parameter("max_stamp_age_s", value=5.0)])[0].successful
    sub(_command_msg(plant, [0.5 * k[0], 0.5 * k[1]], [0.0, 0.0], plant.t - 3.0))
    assert plant.cmd_fraction == pytest.approx([0.5, 0.5])


def test_motion_from_raos_is_the_batch_plants_and_ignores_the_wave_load(context, tmp_path):
    """first_order_motion: rao: the node's plant makes the wave-frequency motion from the
    ShipX motion RAOs of the same sea as the batch plant, and a first-order wave load
    from the disturbances node moves nothing (no diagnostics either)."""
    cfg = SCENARIO.parents[1]
    text = (
        (cfg / "scenarios" / "exp6_full_environment_noise_shipx.yaml").read_text().replace("../", f"{cfg}/")
    )
    path = tmp_path / "exp6_shipx.yaml"
    path.write_text(text)
    node = VesselPlant(context=context, parameter_overrides=[Parameter("scenario_file", value=str(path))])
    try:
        assert not node.plant.wave_load_driven
        ref = build(Scenario.load(path))["plant"]
        big = convert.wrench_msg(np.array([1e7, 1e7, 1e9]), 0.0)
        for _ in range(200):  # 10 s, with an absurd first-order load every step
            node._on_wrench("waves", big)
            node._step()
            ref.step([0.0, 0.0], ref.thrusters.angle)
        np.testing.assert_allclose(node.plant.eta, ref.eta, atol=1e-9)
        assert "no waves" not in node.diagnostics._message
    finally:
        node.destroy_node()
