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

Timing: the plant steps at ``dt``; GPS and gyro sample at their own periods;
the controller runs every ``controller.dt`` with the newest readings that
arrived since its previous call, exactly as the ROS controller node does with
its subscriptions.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.allocation import Allocator
from dp_core.config import ConfigError, Section, load_yaml
from dp_core.environment import Environment, WaveParams
from dp_core.faults import Fault, SensorFaults, ThrusterFaults, parse_faults
from dp_core.sensors import Anemometer, Gps, Gyro, WindReading, load_sensors
from dp_core.thrusters import AzimuthThrusters, load_thrusters
from dp_core.vessel import LinearVessel, Vessel, load_vessel, wrap_angle
from dp_core.wave_motion import WaveFrequencyMotion

__all__ = ["Scenario", "SimResult", "evaluate", "high_frequency_rms", "simulate"]

CONFIG_DIR = Path(__file__).resolve().parents[3] / "config"


def _controller_table() -> dict[str, tuple[Any, Any]]:
    # Imported lazily: a scenario names one controller, the other may be absent.
    from dp_core import lqg, pid

    # (loader, factory(M, D, params, vessel_params)); the vessel's windage for the wind feed-forward
    return {
        "lqg": (lqg.load_lqg, lambda M, D, p, vp: lqg.LQGController(M, D, p, windage=vp)),
        "pid": (pid.load_pid, lambda M, D, p, vp: pid.PIDController(M, D, p, windage=vp)),
    }


PLANTS = {"nonlinear": Vessel, "linear": LinearVessel}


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
    parts: dict[str, Any] = field(default_factory=dict, repr=False)
    faults: tuple[Fault, ...] = ()

    @classmethod
    def load(cls, path: str | Path) -> Scenario:
        """Load and validate a scenario file (raises :class:`ConfigError`)."""
        path = Path(path)
        top = load_yaml(path)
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
        # Fail at load, not minutes into a run: every referenced file and the
        # environment section are parsed and validated now.
        sc.parts = build(sc)
        return sc

    @classmethod
    def _load_derived(cls, path: Path, sec: Section) -> Scenario:
        """A scenario written as ``base:`` (another scenario file, relative path) plus
        a new name, description, duration, seed and/or ``faults:`` list."""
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
            faults=parse_faults(sec),
        )
        sc.parts = build(sc)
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

    All arrays have the time axis first; NED/FRD, SI units.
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


def make_wave_motion(
    wave_params: WaveParams | None, vessel_params: Any, dt: float, vessel_file: Any = "vessel"
) -> WaveFrequencyMotion | None:
    """The first-order wave-motion model of a run, or None when it has no first-order waves.

    ``wave_params`` is the run's sea state (``Environment.wave_params`` of its scenario).

    Raises
    ------
    ConfigError
        If there are first-order waves but the vessel lacks ``wave_frequency``.
    """
    if wave_params is None or not wave_params.include_first_order:
        return None
    if vessel_params.wave_frequency is None:
        raise ConfigError(
            f"{vessel_file}: vessel.wave_frequency: missing; the scenario has first-order waves, "
            "whose motion needs the added mass and damping at a wave frequency"
        )
    return WaveFrequencyMotion(vessel_params.M_RB, vessel_params.wave_frequency, dt)


def build(scenario: Scenario) -> dict[str, Any]:
    """Construct every piece of the loop for ``scenario`` (used by nodes' tests too)."""
    vp = load_vessel(scenario.files["vessel"])
    tp = load_thrusters(scenario.files["thrusters"])
    sp = load_sensors(scenario.files["sensors"])
    load_ctrl, ctrl_cls = _controller_table()[scenario.controller_type]
    cp = load_ctrl(scenario.files["controller"])
    if scenario.integral is not None and hasattr(cp, "integral"):
        cp = dataclasses.replace(cp, integral=scenario.integral)
    if not scenario.sensor_noise:
        sp = sp.without_noise()
    vessel = PLANTS[scenario.plant](vp)
    seed = scenario.seed
    environment = Environment.from_section(scenario.environment, vp, seed)
    waves = environment.waves
    wave_motion = make_wave_motion(
        None if waves is None else waves.params, vp, scenario.dt, scenario.files["vessel"]
    )
    return {
        "vessel_params": vp,
        "vessel": vessel,
        "thrusters": AzimuthThrusters(tp),
        "allocator": Allocator(tp),
        "environment": environment,
        "wave_motion": wave_motion,
        "gps": Gps(sp.gps, seed * 1000 + 11),
        "gyro": Gyro(sp.gyro, seed * 1000 + 12),
        "anemometer": Anemometer(sp.anemometer, seed * 1000 + 13),
        "controller": ctrl_cls(vessel.M, vessel.D, cp, vp),
        "controller_params": cp,
    }


def simulate(scenario: Scenario, duration: float | None = None) -> SimResult:
    """Run ``scenario`` in process and return its time series.

    Parameters
    ----------
    scenario : Scenario
        The experiment.
    duration : float, optional
        Override the scenario's duration (s).
    """
    import time as _time

    # Fresh objects for every run (controller, thruster and sensor state).
    parts = build(scenario)
    vessel, thr, alloc = parts["vessel"], parts["thrusters"], parts["allocator"]
    env, gps, gyro, ctrl = parts["environment"], parts["gps"], parts["gyro"], parts["controller"]
    dt = scenario.dt
    T = scenario.duration if duration is None else float(duration)
    n_steps = round(T / dt)
    ctrl_dt = parts["controller_params"].dt
    every = max(1, round(ctrl_dt / dt))
    if abs(every * dt - ctrl_dt) > 1e-9:
        raise ConfigError(
            f"{scenario.path}: scenario.dt: controller period {ctrl_dt:g} s must be a multiple of dt {dt:g} s"
        )
    gps_every = max(1, round(gps.period / dt))
    gyro_every = max(1, round(gyro.period / dt))
    anemometer = parts["anemometer"]
    # the anemometer is read only by a controller with a wind feed-forward, and needs wind
    use_wind = getattr(ctrl, "wind_feedforward", None) is not None and env.wind is not None
    wind_every = max(1, round(anemometer.period / dt))
    n_rec = n_steps // every + 1

    rec = {
        k: np.full(shape, np.nan)
        for k, shape in {
            "t": (n_rec,),
            "eta": (n_rec, 3),
            "nu": (n_rec, 3),
            "eta_hat": (n_rec, 3),
            "gps": (n_rec, 2),
            "gyro": (n_rec,),
            "tau_demand": (n_rec, 3),
            "tau_thrusters": (n_rec, 3),
            "cmd_fraction": (n_rec, 2),
            "cmd_angle": (n_rec, 2),
            "fraction": (n_rec, 2),
            "angle": (n_rec, 2),
            "tau_wind": (n_rec, 3),
            "tau_waves": (n_rec, 3),
            "tau_wave_drift": (n_rec, 3),
            "eta_wave": (n_rec, 3),
            "tau_current": (n_rec, 3),
        }.items()
    }
    saturated = np.zeros(n_rec, dtype=bool)

    wf = parts["wave_motion"]
    # Low-frequency state (eq. 20); the true pose adds the wave-frequency motion.
    eta_lf = scenario.initial_eta.astype(float).copy()
    nu_lf = scenario.initial_nu.astype(float).copy()
    eta, nu = eta_lf.copy(), nu_lf.copy()
    setpoint = scenario.setpoint.astype(float).copy()
    cmd_f = [0.0, 0.0]
    cmd_a = [float(a) for a in thr.angle]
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
    tau_d = np.zeros(3)
    sat = False
    j = 0
    wall0 = _time.perf_counter()
    for k in range(n_steps + 1):
        t = k * dt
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
        env_f = env.forces(t, eta, nu, wave_eta=eta_lf)
        if use_wind and k % wind_every == 0:
            speed, angle = env.apparent_wind(t, eta, nu)
            r = anemometer.measure(t, speed, angle)
            if r is not None and wind_faults and wind_faults.wrong_frame(t):
                r = None
            if r is not None:
                wind_new = r
        if k % every == 0:
            tau_d = ctrl.step(gps_new, gyro_new, setpoint, wind_new)
            gps_new = gyro_new = wind_new = None
            # rate-aware: the units' actual state, so a slewing unit is not counted on
            a = alloc.allocate(tau_d, thr.angle, thr.fraction, ctrl_dt)
            ctrl.report_applied(a.tau, a.saturated)
            cmd_f, cmd_a, sat = a.fraction, a.angle, a.saturated
            rec_t = rec["t"]
            rec_t[j] = t
            rec["eta"][j] = eta
            rec["nu"][j] = nu
            rec["eta_hat"][j] = ctrl.estimate[0]
            rec["gps"][j] = last_gps
            rec["gyro"][j] = last_gyro
            rec["tau_demand"][j] = tau_d
            rec["cmd_fraction"][j] = cmd_f
            rec["cmd_angle"][j] = cmd_a
            rec["fraction"][j] = thr.fraction
            rec["angle"][j] = thr.angle
            rec["tau_wind"][j] = env_f.wind
            rec["tau_waves"][j] = env_f.waves_first
            rec["tau_wave_drift"][j] = env_f.waves_second
            rec["eta_wave"][j] = (eta[0] - eta_lf[0], eta[1] - eta_lf[1], wrap_angle(eta[2] - eta_lf[2]))
            saturated[j] = sat
        if k == n_steps:
            break
        if thr_faults:
            thr_faults.update(t, thr)
        tau_thr = thr.step(cmd_f, cmd_a, dt)
        if k % every == 0:
            rec["tau_thrusters"][j] = tau_thr
            rec["tau_current"][j] = vessel.current_load(eta_lf, nu_lf, env_f.current_ned)
            j += 1
        w2 = env_f.waves_second
        tau = (
            tau_thr[0] + env_f.wind[0] + w2[0],
            tau_thr[1] + env_f.wind[1] + w2[1],
            tau_thr[2] + env_f.wind[2] + w2[2],
        )
        eta_lf, nu_lf = vessel.step(eta_lf, nu_lf, tau, dt, env_f.current_ned)
        if wf is None:
            eta, nu = eta_lf, nu_lf
        else:
            wf.step(env_f.waves_first)
            eta, nu = wf.total(eta_lf, nu_lf)
    wall = _time.perf_counter() - wall0
    m = j if j < n_rec and not np.isfinite(rec["t"][j]) else n_rec
    out = {k: v[:m] for k, v in rec.items()}
    return SimResult(
        scenario=scenario,
        setpoint=np.tile(setpoint, (m, 1)),
        saturated=saturated[:m],
        wall_seconds=wall,
        **out,
    )


def high_frequency_rms(x: np.ndarray, fs: float, f_cut: float) -> float:
    """RMS of the part of ``x`` above ``f_cut`` Hz (ideal FFT high-pass).

    Parameters
    ----------
    x : (n,) array
        Uniformly sampled signal.
    fs : float
        Sampling rate (Hz).
    f_cut : float
        Cut-off frequency (Hz).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 4:
        raise ValueError(f"x must be a 1-D signal of at least 4 samples, got shape {x.shape}")
    X = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    X[f <= f_cut] = 0.0
    return float(np.sqrt(np.mean(np.fft.irfft(X, n=x.size) ** 2)))


def evaluate(result: SimResult, warmup: float | None = None) -> dict[str, float]:
    """Hold-performance figures of a run (after ``warmup`` s).

    Returns horizontal/heading error RMS, 95th percentile and maximum, overshoot
    figures, final offsets, thrust utilisation and high-frequency command content.
    """
    sc = result.scenario
    w = sc.warmup if warmup is None else warmup
    t = result.t
    e = result.error_ned
    horiz = np.hypot(e[:, 0], e[:, 1])
    head = np.abs(e[:, 2])
    sel = t >= w
    fs = 1.0 / float(np.median(np.diff(t)))
    out: dict[str, float] = {
        "duration_s": float(t[-1]),
        "horizontal_rms_m": float(np.sqrt(np.mean(horiz[sel] ** 2))),
        "horizontal_p95_m": float(np.percentile(horiz[sel], 95)),
        "horizontal_max_m": float(horiz[sel].max()),
        "heading_rms_deg": float(np.degrees(np.sqrt(np.mean(head[sel] ** 2)))),
        "heading_p95_deg": float(np.degrees(np.percentile(head[sel], 95))),
        "heading_max_deg": float(np.degrees(head[sel].max())),
        "final_horizontal_m": float(horiz[-1]),
        "final_heading_deg": float(np.degrees(head[-1])),
        "mean_fraction": float(result.fraction[sel].mean()),
        "peak_fraction": float(result.cmd_fraction[sel].max()),
        "saturated_fraction_of_time": float(result.saturated[sel].mean()),
        "wall_seconds": result.wall_seconds,
        "realtime_factor": float(t[-1] / result.wall_seconds) if result.wall_seconds > 0 else math.nan,
    }
    # Overshoot past the set point along the initial offset direction (exp. 1-2).
    e0 = e[0]
    d0 = math.hypot(e0[0], e0[1])
    if d0 > 1e-6:
        along = (e[:, 0] * e0[0] + e[:, 1] * e0[1]) / d0
        out["overshoot_m"] = float(max(0.0, -along.min()))
    if abs(e0[2]) > 1e-6:
        out["overshoot_deg"] = float(np.degrees(max(0.0, -(e[:, 2] * math.copysign(1.0, e0[2])).min())))
    # Mean offset over the last 10 % of the run (steady state).
    last = t >= t[-1] - 0.1 * t[-1]
    out["steady_offset_m"] = float(np.hypot(e[last, 0].mean(), e[last, 1].mean()))
    out["steady_offset_deg"] = float(np.degrees(abs(e[last, 2].mean())))
    # Time after which the vessel stays within 1 m and 1 deg.
    inside = (horiz < 1.0) & (head < math.radians(1.0))
    outside_idx = np.flatnonzero(~inside)
    if outside_idx.size == 0:
        out["settle_time_s"] = 0.0
    elif outside_idx[-1] < len(t) - 1:
        out["settle_time_s"] = float(t[outside_idx[-1] + 1])
    else:
        out["settle_time_s"] = math.inf
    cf = result.cmd_fraction[sel]
    ca = np.unwrap(result.cmd_angle[sel], axis=0)
    if cf.shape[0] >= 16:
        out["hf_fraction_rms"] = max(high_frequency_rms(cf[:, i], fs, 0.2) for i in range(2))
        out["hf_angle_rms_deg"] = max(math.degrees(high_frequency_rms(ca[:, i], fs, 0.2)) for i in range(2))
        out["fraction_rate_rms_per_s"] = float(np.sqrt(np.mean((np.diff(cf, axis=0) * fs) ** 2)))
        out["angle_rate_rms_deg_s"] = float(np.degrees(np.sqrt(np.mean((np.diff(ca, axis=0) * fs) ** 2))))
    return out
