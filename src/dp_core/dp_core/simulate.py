"""In-process closed loop: the same vessel, environment, sensors, allocation and
controller code the ROS nodes use, stepped synchronously for batch runs.

A scenario file (``config/scenarios/*.yaml``) names the parameter files it uses
(paths relative to the scenario file) and the experiment's own settings::

    scenario:
      name: exp5_full_environment
      thesis: "fig. 21-22: holds position, thrusters near maximum"
      duration: {value: 2100.0, unit: s}
      dt: {value: 0.05, unit: s}
      seed: 5
      plant: nonlinear            # nonlinear | linear (eq. 28-29)
      controller_type: lqg        # lqg | pid
      files: {vessel: ../vessel/supply.yaml, thrusters: ../thrusters/azimuths.yaml,
              sensors: ../sensors/pb200.yaml, controller: ../controller/lqg.yaml}
      sensor_noise: true
      integral: true
      initial: {north: {value: 0.0, unit: m}, east: ..., heading: {value: 0.0, unit: deg}}
      setpoint: {north: ..., east: ..., heading: ...}
      environment: {current: ..., wind: ..., waves: ...}
      evaluation: {warmup: {value: 300.0, unit: s}}
      faults: [...]               # optional, dp_core.faults (sensor and thruster faults)

A scenario may also be written as another one plus changes (``base:``, see
:meth:`Scenario.load`), e.g. the exp6 fault cases under ``config/scenarios/faults/``.

This module only schedules: the plant step is :class:`dp_core.plant.Plant`
and the control cycle :class:`dp_core.control_cycle.ControlCycle`, the same
objects the ``vessel_plant`` and controller nodes call.  Timing: the plant
steps at ``dt`` with the environment evaluated at every step; GPS, gyro and
anemometer sample at their own periods; the control cycle runs every
``controller.dt`` with the newest readings that arrived since its previous
call, as the controller node does with its subscriptions.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.allocation import Allocator
from dp_core.config import ConfigError, Section, load_yaml
from dp_core.control_cycle import ControlCycle
from dp_core.environment import Environment
from dp_core.faults import Fault, SensorFaults, ThrusterFaults, parse_faults
from dp_core.frames import wrap_angle
from dp_core.gating import GateParams, ReferenceGate, freeze_samples_for
from dp_core.plant import PLANTS, PlantLoads, make_plant, make_wave_motion
from dp_core.sensors import Anemometer, Gps, Gyro, WindReading, load_sensors, sensor_seed
from dp_core.thrusters import load_thrusters
from dp_core.vessel_params import load_vessel

__all__ = [
    "PLANTS",
    "Scenario",
    "SimResult",
    "build",
    "make_wave_motion",
    "simulate",
]


def controller_table() -> dict[str, tuple[Any, Any]]:
    # Imported lazily: a scenario names one controller, the other may be absent.
    from dp_core import lqg, pid

    """``{type: (loader, factory(M, D, params, vessel_params))}``: the vessel's windage for the wind
    feed-forward."""
    return {
        "lqg": (lqg.load_lqg, lambda M, D, p, vp: lqg.LQGController(M, D, p, windage=vp)),
        "pid": (pid.load_pid, lambda M, D, p, vp: pid.PIDController(M, D, p, windage=vp)),
    }


@dataclass
class Scenario:
    """A batch experiment: parameter files plus the experiment's own settings."""

    name: str
    path: Path
    description: str
    thesis: str
    duration: float
    dt: float
    seed: int
    plant: str
    controller_type: str
    files: dict[str, Path]
    sensor_noise: bool
    integral: bool | None
    initial_eta: np.ndarray
    initial_nu: np.ndarray
    setpoint: np.ndarray
    environment: Section
    warmup: float
    checks: dict[str, float] = field(default_factory=dict)
    #: Validated parameters of the referenced files ("vessel", "thrusters", "sensors",
    #: "controller"): parsed at load, nothing designed or built (:func:`build` does that).
    params: dict[str, Any] = field(default_factory=dict, repr=False)
    #: Sensor and thruster faults (:mod:`dp_core.faults`), from the ``faults:`` list.
    faults: tuple[Fault, ...] = ()

    @classmethod
    def load(cls, path: str | Path, data: Any = None) -> Scenario:
        """Load and validate a scenario file (raises :class:`ConfigError`).

        ``data``, when given, is the file's parsed mapping to use instead of reading
        ``path`` (e.g. with campaign overrides applied); relative file names still
        resolve against ``path``.
        """
        path = Path(path)
        top = load_yaml(path) if data is None else Section(data, str(path))
        top.reject_unknown({"scenario"})
        sec = top.section("scenario")
        if "base" in sec:
            return cls._load_derived(path, sec)
        sec.reject_unknown(
            {
                "name",
                "description",
                "thesis",
                "duration",
                "dt",
                "seed",
                "plant",
                "controller_type",
                "files",
                "sensor_noise",
                "integral",
                "initial",
                "setpoint",
                "environment",
                "evaluation",
                "faults",
            }
        )
        files_sec = sec.section("files")
        files_sec.reject_unknown({"vessel", "thrusters", "sensors", "controller"})
        files = {}
        for key in ("vessel", "thrusters", "sensors", "controller"):
            rel = files_sec.string(key)
            p = (path.parent / rel).resolve()
            if not p.is_file():
                raise files_sec.error(key, f"file not found: {rel}")
            files[key] = p
        duration = sec.quantity("duration", "time", gt=0.0)
        dt = sec.quantity("dt", "time", gt=0.0, le=1.0)
        if duration < 10 * dt:
            raise sec.error("duration", "must be at least 10 time steps")
        ev = sec.section("evaluation", optional=True)
        ev.reject_unknown({"warmup", "checks"})
        warmup = ev.quantity("warmup", "time", 0.0, ge=0.0)
        if warmup >= duration:
            raise ev.error("warmup", f"must be shorter than the duration ({duration:g} s)")
        checks_sec = ev.section("checks", optional=True)
        checks = {k: checks_sec.number(k) for k in checks_sec.keys()}
        sc = cls(
            name=sec.string("name"),
            path=path,
            description=sec.string("description", ""),
            thesis=sec.string("thesis", ""),
            duration=duration,
            dt=dt,
            seed=sec.integer("seed", 0, min=0),
            plant=sec.string("plant", "nonlinear", choices=list(PLANTS)),
            controller_type=sec.string("controller_type", "lqg", choices=["lqg", "pid"]),
            files=files,
            sensor_noise=sec.boolean("sensor_noise", True),
            integral=sec.boolean("integral") if "integral" in sec else None,
            initial_eta=_pose(sec.section("initial", optional=True)),
            initial_nu=np.zeros(3),
            setpoint=_pose(sec.section("setpoint", optional=True)),
            environment=sec.section("environment", optional=True),
            warmup=warmup,
            checks=checks,
            faults=parse_faults(sec),
        )
        late = faults_after(sc, duration)
        if late is not None:
            raise ConfigError(f"{path}: scenario.{late}")
        # Fail at load, not minutes into a run: every referenced file and the environment
        # section are parsed and validated now; nothing is designed (a node that needs only
        # the plant or the environment does not pay for a controller design).
        sc.params = _load_params(sc)
        steps_per_period(sc, sc.params["controller"].dt)
        Environment.from_section(sc.environment, sc.params["vessel"], sc.seed, parts=())
        return sc

    @classmethod
    def _load_derived(cls, path: Path, sec: Section) -> Scenario:
        """A scenario written as ``base:`` (another scenario file, path relative to this
        one) plus a new ``name``, ``description``, ``duration``, ``seed`` and/or ``faults:``
        (added to the base's)."""
        sec.reject_unknown({"base", "name", "description", "duration", "seed", "faults"})
        rel = sec.string("base")
        base_path = (path.parent / rel).resolve()
        if not base_path.is_file():
            raise sec.error("base", f"file not found: {rel}")
        base = cls.load(base_path)
        duration = sec.quantity("duration", "time", base.duration, gt=0.0)
        if duration <= base.warmup:
            raise sec.error("duration", f"must be longer than the warm-up ({base.warmup:g} s)")
        sc = dataclasses.replace(
            base,
            path=path,
            name=sec.string("name", base.name),
            description=sec.string("description", base.description),
            duration=duration,
            seed=sec.integer("seed", base.seed, min=0),
            faults=base.faults + parse_faults(sec),
        )
        late = faults_after(sc, duration)
        if late is not None:
            raise ConfigError(f"{path}: scenario.{late}")
        return sc


def _pose(sec: Section) -> np.ndarray:
    sec.reject_unknown({"north", "east", "heading"})
    return np.array(
        [
            sec.quantity("north", "length", 0.0),
            sec.quantity("east", "length", 0.0),
            wrap_angle(sec.quantity("heading", "angle", 0.0)),
        ]
    )


@dataclass
class SimResult:
    """Time series of one batch run, sampled at the controller period.

    All arrays have the time axis first; NED/FRD, SI units.  A series that
    :func:`simulate`'s ``record`` left out is None.
    """

    scenario: Scenario
    t: np.ndarray  # (n,) s
    eta: np.ndarray  # (n, 3) true pose (low-frequency + wave-frequency motion)
    nu: np.ndarray  # (n, 3) true velocity
    eta_wave: np.ndarray  # (n, 3) wave-frequency part of eta (north, east, heading)
    eta_hat: np.ndarray  # (n, 3) estimate
    gps: np.ndarray  # (n, 2) newest GPS north/east (NaN before the first fix)
    gyro: np.ndarray  # (n,) newest gyro heading
    setpoint: np.ndarray  # (n, 3)
    tau_demand: np.ndarray  # (n, 3) controller output
    tau_thrusters: np.ndarray  # (n, 3) force the thrusters actually produce
    cmd_fraction: np.ndarray  # (n, 2)
    cmd_angle: np.ndarray  # (n, 2)
    fraction: np.ndarray  # (n, 2) actual after rate limits
    angle: np.ndarray  # (n, 2)
    saturated: np.ndarray  # (n,) bool
    tau_wind: np.ndarray  # (n, 3)
    tau_waves: np.ndarray  # (n, 3) first-order wave load (drives the wave-frequency motion)
    tau_wave_drift: np.ndarray  # (n, 3) second-order wave load (acts on the low-frequency model)
    tau_current: np.ndarray  # (n, 3) load due to the current (for plots)
    wall_seconds: float = 0.0

    @property
    def error_ned(self) -> np.ndarray:
        """Pose error eta - eta_d with the heading wrapped, (n, 3)."""
        e = self.eta - self.setpoint
        e[:, 2] = wrap_angle(e[:, 2])
        return e


def _load_params(scenario: Scenario) -> dict[str, Any]:
    table = controller_table()
    path = scenario.files["controller"]
    try:
        cp = table[scenario.controller_type][0](path)
    except ConfigError:
        # a file of the other controller type: say so instead of its first unknown key
        for kind, (load_other, _) in table.items():
            if kind == scenario.controller_type:
                continue
            try:
                load_other(path)
            except ConfigError:
                continue
            raise ConfigError(
                f"{scenario.path}: scenario.files.controller: {path.name} is a controller file of "
                f"type {kind!r}, but controller_type is {scenario.controller_type!r}; give one of type "
                f"{scenario.controller_type!r} (in a campaign grid, pair files.controller with "
                "controller_type: `with: controller_type`)"
            ) from None
        raise
    if scenario.integral is not None and hasattr(cp, "integral"):
        cp = dataclasses.replace(cp, integral=scenario.integral)
    return {
        "vessel": load_vessel(scenario.files["vessel"]),
        "thrusters": load_thrusters(scenario.files["thrusters"]),
        "sensors": load_sensors(scenario.files["sensors"]),
        "controller": cp,
    }


def build(scenario: Scenario, controller_params: Any = None) -> dict[str, Any]:
    """Construct every piece of the loop for ``scenario``, fresh (used by nodes' tests too).

    Keys: ``plant`` (:class:`dp_core.plant.Plant`), ``environment``, ``gps``, ``gyro``,
    ``anemometer``, ``controller``, ``cycle`` (:class:`dp_core.control_cycle.ControlCycle`
    holding the scenario's set point) and the parameters ``vessel_params``,
    ``controller_params``.  ``controller_params`` replaces the controller file's (for
    tuning sweeps; a :class:`dp_core.lqg.LQGParams` or :class:`dp_core.pid.PIDParams`
    matching ``scenario.controller_type``).
    """
    # from the files again: a scenario changed with dataclasses.replace (files, controller
    # type, integral) must not run on the parameters it was loaded with
    params = _load_params(scenario)
    vp, tp, sp, cp = params["vessel"], params["thrusters"], params["sensors"], params["controller"]
    if controller_params is not None:
        cp = controller_params
    if not scenario.sensor_noise:
        sp = sp.without_noise()
    seed = scenario.seed
    environment = Environment.from_section(scenario.environment, vp, seed)
    waves = environment.waves
    plant = make_plant(
        scenario.plant,
        vp,
        tp,
        scenario.dt,
        wave_params=None if waves is None else waves.params,
        current_ned=environment.current_ned,
        eta0=scenario.initial_eta,
        nu0=scenario.initial_nu,
        vessel_file=scenario.files["vessel"],
        environment=environment,
    )
    _, make_controller = controller_table()[scenario.controller_type]
    controller = make_controller(plant.vessel.M, plant.vessel.D, cp, vp)
    if controller.estimator.gate is not None:  # the graph's controllers apply the same rule
        gate = GateParams(freeze_samples=freeze_samples_for(scenario.sensor_noise))
        controller.estimator.gate = ReferenceGate(gate)
    return {
        "vessel_params": vp,
        "plant": plant,
        "environment": environment,
        "gps": Gps(sp.gps, sensor_seed(seed, "gps")),
        "gyro": Gyro(sp.gyro, sensor_seed(seed, "gyro")),
        "anemometer": Anemometer(sp.anemometer, sensor_seed(seed, "anemometer")),
        "controller": controller,
        "controller_params": cp,
        "cycle": ControlCycle(controller, Allocator(tp), setpoint=scenario.setpoint),
    }


#: The series :func:`simulate` records at every control period, and their widths.
RECORDED = {
    "t": 1,
    "eta": 3,
    "nu": 3,
    "eta_hat": 3,
    "gps": 2,
    "gyro": 1,
    "tau_demand": 3,
    "tau_thrusters": 3,
    "cmd_fraction": 2,
    "cmd_angle": 2,
    "fraction": 2,
    "angle": 2,
    "tau_wind": 3,
    "tau_waves": 3,
    "tau_wave_drift": 3,
    "eta_wave": 3,
    "tau_current": 3,
}
# The series recorded from values the loop has at hand every period, in the order of its row.
_AT_HAND = (
    "nu", "gps", "gyro", "tau_demand", "cmd_fraction", "cmd_angle", "fraction", "angle", "tau_wind",
    "tau_waves", "tau_wave_drift",
)  # fmt: skip
# float64 series plus the result's set point (3) and saturation flag (1 byte), per period
_RECORD_BYTES = 8 * (sum(RECORDED.values()) + 3) + 1


def _physical_memory() -> int | None:
    """Bytes of physical memory, None where the OS does not say."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return None


def run_length(scenario: Scenario, duration: float | None = None) -> float:
    """The length (s) of ``simulate(scenario, duration)``: ``duration``, else the scenario's.

    Raises
    ------
    ValueError
        ``duration`` not a finite number of at least 10 time steps, or a run whose recorded
        series (:data:`RECORDED`, every control period) would not fit in this machine's
        memory.
    """
    if duration is None:
        T = scenario.duration
    else:
        if isinstance(duration, bool) or not isinstance(duration, int | float | np.floating | np.integer):
            raise ValueError(f"duration must be a number of seconds, got {duration!r}")
        T = float(duration)
        if not math.isfinite(T) or T < 10 * scenario.dt:
            raise ValueError(
                f"duration must be finite and at least 10 time steps ({10 * scenario.dt:g} s), got {T:g} s"
            )
    ctrl = scenario.params.get("controller")
    every = steps_per_period(scenario, ctrl.dt) if ctrl is not None else 1
    need = (round(T / scenario.dt) // every + 1) * _RECORD_BYTES
    have = _physical_memory()
    if have is not None and need > have:
        raise ValueError(
            f"duration {T:g} s: the recorded series would take {need / 2**30:.1f} GiB, more than "
            f"this machine's {have / 2**30:.1f} GiB"
        )
    return T


def steps_per_period(scenario: Scenario, ctrl_dt: float) -> int:
    """Plant steps per control period ``ctrl_dt`` (s).

    Raises
    ------
    ConfigError
        The period is not a whole number of the scenario's ``dt``.
    """
    every = max(1, round(ctrl_dt / scenario.dt))
    if abs(every * scenario.dt - ctrl_dt) > 1e-9:
        raise ConfigError(
            f"{scenario.path}: scenario.dt: controller period {ctrl_dt:g} s must be a multiple of "
            f"dt {scenario.dt:g} s"
        )
    return every


def faults_after(scenario: Scenario, duration: float) -> str | None:
    """Why a run of ``duration`` s would miss one of the scenario's faults (it starts at or
    after the end), or None: a fault that never acts gives a fault-free result under the
    fault's name."""
    for i, f in enumerate(scenario.faults):
        if f.start >= duration:
            return (
                f"faults[{i}] ({f.kind}) starts at {f.start:g} s, at or after the end of the run "
                f"({duration:g} s): it would never act"
            )
    return None


def simulate(
    scenario: Scenario,
    duration: float | None = None,
    controller_params: Any = None,
    restart_at: float | None = None,
    takeover: bool = True,
    stop: Callable[[float, np.ndarray], bool] | None = None,
    record: Collection[str] | None = None,
) -> SimResult:
    """Run ``scenario`` in process and return its time series.

    ``restart_at`` (s): replace the controller and its control cycle by fresh ones at
    that time, as a controller restarted after a crash (issue 11); with ``takeover`` the
    new one starts from the thrusters' actual force
    (:meth:`dp_core.control_cycle.ControlCycle.start_from_thrusters`, as the controller
    node), else from zero.

    ``stop(t, eta)``: called at every controller period after the sample is recorded;
    when it returns True the run ends there (the result holds the samples up to ``t``),
    e.g. a capability run that has left its footprint.

    ``record``: the series of :data:`RECORDED` to keep (default all; ``t`` and ``eta``
    always), the others None in the result.  Nothing the run computes depends on it;
    leaving out the series kept for plots only saves their work every period (the
    current's load, the wave offset), e.g. :data:`dp_core.metrics.EVALUATED`, what
    :func:`dp_core.metrics.evaluate` reads, for a campaign.

    Parameters
    ----------
    scenario : Scenario
        The experiment.
    duration : float, optional
        Override the scenario's duration (s).
    controller_params : optional
        Replace the controller file's parameters (see :func:`build`).
    """
    import time as _time

    T = run_length(scenario, duration)
    # Fresh objects for every run (controller, thruster and sensor state).
    parts = build(scenario, controller_params)
    plant, cycle, ctrl = parts["plant"], parts["cycle"], parts["controller"]
    env, gps, gyro = parts["environment"], parts["gps"], parts["gyro"]
    thr = plant.thrusters
    dt = scenario.dt
    n_steps = round(T / dt)
    every = steps_per_period(scenario, parts["controller_params"].dt)
    gps_every = max(1, round(gps.period / dt))
    gyro_every = max(1, round(gyro.period / dt))
    anemometer = parts["anemometer"]
    # the anemometer is read only by a controller with a wind feed-forward, and needs wind
    use_wind = getattr(ctrl, "wind_feedforward", None) is not None and env.wind is not None
    wind_every = max(1, round(anemometer.period / dt))
    n_rec = n_steps // every + 1

    if isinstance(record, str):
        raise ValueError(f"record must be a collection of series names, got the string {record!r}")
    keep = set(RECORDED) if record is None else {"t", "eta", *record}
    if not keep <= RECORDED.keys():
        raise ValueError(
            f"record: unknown series {sorted(keep - RECORDED.keys())}; allowed: {list(RECORDED)}"
        )
    rec = {
        k: np.full((n_rec, width) if width > 1 else (n_rec,), np.nan)
        for k, width in RECORDED.items()
        if k in keep
    }
    # the kept series of values at hand every period: (array, position in the loop's row)
    at_hand = [(rec[k], i) for i, k in enumerate(_AT_HAND) if k in rec]
    r_t, r_eta = rec["t"], rec["eta"]
    r_eta_hat, r_wave_eta, r_current, r_thr = (
        rec.get(k) for k in ("eta_hat", "eta_wave", "tau_current", "tau_thrusters")
    )
    saturated = np.zeros(n_rec, dtype=bool)

    setpoint = scenario.setpoint.astype(float).copy()
    # no command before the estimator has started: thrusters at zero, as in the graph
    cmd_f = np.zeros(2)
    cmd_a = thr.angle
    zero3 = np.zeros(3)
    gps_new = gyro_new = None
    wind_new: WindReading | None = None
    last_gps = (math.nan, math.nan)
    last_gyro = math.nan
    # Faults (dp_core.faults): readings changed or dropped as the sensor nodes send them; a
    # reading in a wrong frame is dropped here, standing for the controller node's frame check.
    gps_faults = SensorFaults(scenario.faults, "gps")
    gyro_faults = SensorFaults(scenario.faults, "gyro")
    wind_faults = SensorFaults(scenario.faults, "anemometer")
    thr_faults = ThrusterFaults(scenario.faults)
    j = 0
    stopped = False
    k_restart = -1 if restart_at is None else round(restart_at / dt)
    wall0 = _time.perf_counter()
    for k in range(n_steps + 1):
        t = k * dt
        if k == k_restart:  # a fresh controller process: nothing carried over but the files
            fresh = build(scenario, controller_params)
            cycle, ctrl = fresh["cycle"], fresh["controller"]
            cycle.start_from_thrusters(thr.fraction, thr.angle, plant.tau_thrusters, take_over=takeover)
        eta, nu = plant.eta, plant.nu
        if k % gps_every == 0:
            r = gps.measure(t, eta, geodetic=False)
            if r is not None and gps_faults:
                if gps_faults.wrong_frame(t):
                    r = None
                else:
                    p = gps_faults.position(t, r.north, r.east)
                    r = None if p is None else r._replace(north=p[0], east=p[1])
            if r is not None:
                gps_new = r
                last_gps = (r.north, r.east)
        if k % gyro_every == 0:
            r = gyro.measure(t, eta[2], nu[2])
            if r is not None and gyro_faults:
                if gyro_faults.wrong_frame(t):
                    r = None
                else:
                    psi_sent = gyro_faults.heading(t, r.psi)
                    r = None if psi_sent is None else r._replace(psi=psi_sent)
            if r is not None:
                gyro_new = r
                last_gyro = r.psi
        # Waves at the low-frequency pose: RAOs are about the mean position, and evaluating the
        # field at the moving one would add a spurious second-order force (k . xi ~ 0.02 rad).
        env_f = env.forces(t, eta, nu, wave_eta=plant.eta_lf)
        if use_wind and k % wind_every == 0:
            speed, angle = env.apparent_wind(t, eta, nu)
            r = anemometer.measure(t, speed, angle)
            if r is not None and wind_faults and wind_faults.wrong_frame(t):
                r = None
            if r is not None:
                wind_new = r
        if k % every == 0:
            out = cycle.run(gps_new, gyro_new, wind_new, (thr.fraction, thr.angle))
            gps_new = gyro_new = wind_new = None
            r_t[j] = t
            r_eta[j] = eta
            if out is not None:
                cmd_f, cmd_a = out.fraction, out.angle
                saturated[j] = out.saturated
            row = (
                nu, last_gps, last_gyro, zero3 if out is None else out.tau_demand, cmd_f, cmd_a,
                thr.fraction, thr.angle, env_f.wind, env_f.waves_first, env_f.waves_second,
            )  # fmt: skip
            for arr, i in at_hand:
                arr[j] = row[i]
            if r_eta_hat is not None:
                r_eta_hat[j] = ctrl.estimate[0]
            if r_wave_eta is not None:
                r_wave_eta[j] = plant.wave_offset
        if k == n_steps or (stop is not None and k % every == 0 and stop(t, eta)):
            stopped = k < n_steps
            break
        if r_current is not None and k % every == 0:
            r_current[j] = plant.current_load()
        if thr_faults:
            thr_faults.update(t, thr)
        tau_thr = plant.step(cmd_f, cmd_a, PlantLoads(env_f.wind + env_f.waves_second, env_f.waves_first))
        if k % every == 0:
            if r_thr is not None:
                r_thr[j] = tau_thr
            j += 1
    wall = _time.perf_counter() - wall0
    m = j + 1 if stopped else (j if j < n_rec and not np.isfinite(r_t[j]) else n_rec)
    out_rec = {k: (rec[k][:m] if k in rec else None) for k in RECORDED}
    return SimResult(
        scenario=scenario,
        setpoint=np.tile(setpoint, (m, 1)),
        saturated=saturated[:m],
        wall_seconds=wall,
        **out_rec,
    )
