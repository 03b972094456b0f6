"""The one loop: dp_core.plant.Plant, dp_core.control_cycle.ControlCycle, sensor seeds."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from dp_core.allocation import Allocator
from dp_core.control_cycle import ControlCycle
from dp_core.environment import Environment
from dp_core.lqg import LQGController, load_lqg
from dp_core.plant import PlantLoads, make_plant
from dp_core.sensors import sensor_seed
from dp_core.simulate import Scenario, build
from dp_core.thrusters import load_thrusters
from dp_core.vessel import Vessel
from dp_core.vessel_params import load_vessel

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "config"
VP = load_vessel(CONFIG / "vessel" / "supply.yaml")
TP = load_thrusters(CONFIG / "thrusters" / "azimuths.yaml")


def test_plant_step_is_the_vessel_step_in_the_current():
    """The plant applies the current inside the step: the same as Vessel.step with it."""
    current = np.array([0.5, -0.3])
    plant = make_plant("nonlinear", VP, TP, 0.05, current_ned=lambda t: current)
    vessel = Vessel(VP)
    eta, nu = np.zeros(3), np.zeros(3)
    load = np.array([1e4, -2e4, 3e5])
    for _ in range(200):
        tau_thr = plant.step([0.2, 0.3], [0.1, -0.2], PlantLoads(load, np.zeros(3)))
        eta, nu = vessel.step(eta, nu, tau_thr + load, 0.05, current)
    np.testing.assert_allclose(plant.eta, eta, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(plant.nu, nu, rtol=1e-12, atol=1e-12)
    assert plant.t == pytest.approx(10.0)
    np.testing.assert_allclose(plant.current_load(), vessel.current_load(eta, nu, current))


def test_environment_current_is_ramped_as_the_forces():
    sc = Scenario.load(CONFIG / "scenarios" / "exp4_current_integral.yaml")
    full = Environment.from_section(sc.environment, VP, sc.seed)
    only = Environment.from_section(sc.environment, VP, sc.seed, parts=("current",))
    assert only.wind is None and only.waves is None and only.current is not None
    for t in (0.0, 30.0, 200.0):
        np.testing.assert_array_equal(
            only.current_ned(t), full.forces(t, np.zeros(3), np.zeros(3)).current_ned
        )
    with pytest.raises(ValueError, match="parts"):
        Environment.from_section(sc.environment, VP, sc.seed, parts=("tide",))


def _cycle(setpoint=None) -> ControlCycle:
    vessel = Vessel(VP)
    p = load_lqg(CONFIG / "controller" / "lqg.yaml")
    p = dataclasses.replace(p, estimator=dataclasses.replace(p.estimator, initial_fixes=1))
    return ControlCycle(LQGController(vessel.M, vessel.D, p, windage=VP), Allocator(TP), setpoint)


def test_no_command_before_the_estimator_starts_then_hold_the_first_estimate():
    cyc = _cycle()
    assert cyc.run(None, SimpleNamespace(psi=0.2)) is None  # heading only: not started
    assert cyc.setpoint is None
    out = cyc.run(SimpleNamespace(north=3.0, east=-4.0), None)
    assert out is not None
    np.testing.assert_allclose(cyc.setpoint, [3.0, -4.0, 0.2])
    # at its own set point the demand is small (only the feed-forward, none without wind)
    assert np.all(np.abs(out.tau_demand) < 1.0)
    cyc.set_setpoint([13.0, -4.0, 0.2])
    np.testing.assert_allclose(cyc.setpoint, [13.0, -4.0, 0.2])
    with pytest.raises(ValueError):
        cyc.set_setpoint([math.nan, 0.0, 0.0])


def test_given_setpoint_is_used_from_the_first_cycle():
    held, given = _cycle(), _cycle(setpoint=[10.0, 0.0, 0.0])
    gps, gyro = SimpleNamespace(north=0.0, east=0.0), SimpleNamespace(psi=0.0)
    for _ in range(20):  # the reference filter and command low-pass start at rest
        a, b = held.run(gps, gyro), given.run(gps, gyro)
    np.testing.assert_allclose(given.setpoint, [10.0, 0.0, 0.0])
    np.testing.assert_allclose(held.setpoint, [0.0, 0.0, 0.0])
    # Held: only what the thruster bias costs while the forward unit slews half a turn to its
    # biased angle (rate-aware allocation: the aft unit's 0.2 is reported honestly, unbalanced).
    assert np.all(np.abs(a.tau_demand) < 1e4)
    assert b.tau_demand[0] > a.tau_demand[0] + 100.0  # pulled north, towards the given set point


def test_allocation_holds_the_last_commanded_angle():
    """Inside the deadband a unit keeps its last commanded angle (no feedback involved)."""
    cyc = _cycle()
    alloc = cyc.allocator
    cyc.last_angle = np.array([0.7, -0.4])
    tiny = alloc.allocate(np.zeros(3), cyc.last_angle)
    if alloc.params.allocation_bias == 0.0:
        np.testing.assert_allclose(tiny.angle, [0.7, -0.4])
    out = cyc.run(SimpleNamespace(north=0.0, east=0.0), SimpleNamespace(psi=0.0))
    np.testing.assert_allclose(cyc.last_angle, out.angle)
    np.testing.assert_allclose(out.thrust, out.fraction * TP.max_thrust)


def test_batch_build_uses_the_scenario_setpoint_and_sensor_seeds():
    sc = Scenario.load(CONFIG / "scenarios" / "exp6_full_environment_noise.yaml")
    parts = build(sc)
    np.testing.assert_array_equal(parts["cycle"].setpoint, sc.setpoint)
    gps = parts["gps"]
    ref = type(gps)(gps.params, sensor_seed(sc.seed, "gps"))
    eta = np.array([1.0, 2.0, 0.0])
    assert gps.measure(0.0, eta, geodetic=False) == ref.measure(0.0, eta, geodetic=False)


def test_sensor_seed():
    assert sensor_seed(6, "gps") == 6011
    assert sensor_seed(6, "gyro") == 6012
    assert sensor_seed(0, "anemometer") == 13
    assert len({sensor_seed(s, k) for s in range(5) for k in ("gps", "gyro", "anemometer")}) == 15
    with pytest.raises(ValueError):
        sensor_seed(1, "compass")
    with pytest.raises(ValueError):
        sensor_seed(-1, "gps")


def test_scenario_load_designs_no_controller(monkeypatch):
    import dp_core.lqg

    def boom(*args, **kwargs):
        raise AssertionError("Scenario.load designed a controller")

    monkeypatch.setattr(dp_core.lqg, "design_gains", boom)
    sc = Scenario.load(CONFIG / "scenarios" / "exp6_full_environment_noise.yaml")
    assert set(sc.params) == {"vessel", "thrusters", "sensors", "controller"}


def test_recording_fewer_series_changes_nothing_the_run_computes():
    """``simulate(record=...)``: the series left out are None, the others and the metrics
    the same to the bit (a campaign keeps only what ``metrics.evaluate`` reads)."""
    from dp_core.metrics import EVALUATED, evaluate
    from dp_core.simulate import RECORDED, simulate

    sc = Scenario.load(CONFIG / "scenarios" / "faults" / "exp6_gps_jump.yaml")
    sc = dataclasses.replace(sc, warmup=0.0)  # the jump (500 s) is past this short run: moved
    sc = dataclasses.replace(sc, faults=tuple(dataclasses.replace(f, start=5.0) for f in sc.faults))
    full = simulate(sc, duration=30.0)
    few = simulate(sc, duration=30.0, record=EVALUATED)
    for k in RECORDED:
        if k in EVALUATED:
            np.testing.assert_array_equal(getattr(few, k), getattr(full, k), err_msg=k)
        else:
            assert getattr(few, k) is None, k
    np.testing.assert_array_equal(few.saturated, full.saturated)
    np.testing.assert_array_equal(few.setpoint, full.setpoint)
    a, b = evaluate(full), evaluate(few)
    for k in a.keys() - {"wall_seconds", "realtime_factor"}:
        assert a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])), k
    # t and eta always; an unknown name is refused, naming what is allowed
    only = simulate(sc, duration=1.0, record=())
    assert only.t.shape == (11,) and only.eta.shape == (11, 3) and only.nu is None
    with pytest.raises(ValueError, match=r"unknown series \['speed'\]; allowed: \['t', 'eta'"):
        simulate(sc, duration=1.0, record=("eta", "speed"))
    with pytest.raises(ValueError, match="collection of series names, got the string 'eta'"):
        simulate(sc, duration=1.0, record="eta")
