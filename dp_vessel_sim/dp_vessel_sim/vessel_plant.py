"""``vessel_plant`` node: the simulated supply vessel, owner of sim time.

Steps :class:`dp_core.plant.Plant` (the vessel model of thesis eq. 20, the two
azimuths of eq. 26-27 with their rate limits, the first-order wave-frequency
motion driven by ``/dp/disturbance/waves``), the same plant step the batch
simulator calls, at a fixed ``dt`` of sim time, paced against the wall clock
by ``rtf`` (1.0 = real time).  The current acts inside every step through the
relative velocity, from the scenario's ``environment.current`` (realisation
``seed``, as the disturbances node's), because its load depends on the plant's
own velocity; the plant publishes the load it causes on
``/dp/disturbance/current`` for the record.  It
publishes ``/clock`` at ``clock_rate_hz`` of sim time (default 5 Hz: every
sim-time node takes every clock message, and those deliveries, not the physics,
bound the graph's real-time factor on a small machine; no node needs finer sim
time, since sensors, disturbances and controller stamp their outputs with the
stamps of the messages that trigger them).  Inputs are held between messages
(zero-order hold): the newest thruster command and the newest wind, wave-drift
and first-order wave wrenches.  A command older than ``command_timeout_s`` ramps the
thrusters to zero (at their rate limit) and raises a diagnostic; a stale
disturbance wrench is replaced by zero, with a WARN on /diagnostics naming it and its age.

Commands outside the units' physical limits (a non-finite value, a negative thrust or
one above the unit's maximum by more than rounding, :data:`dp_interfaces.validate.THRUST_ROUNDING`
of it, an angle beyond one turn) are rejected whole and counted (``commands_rejected``):
the previous command stays in force, and its timeout runs on.  Only rounding is clipped
(``commands_clipped_rounding``).  A command or disturbance wrench stamped more than
``max_stamp_lead_s`` ahead of the plant's sim time or ``max_stamp_age_s`` behind it is dropped too
(``stamps_future``, ``stamps_stale``).

Waiting for the controller: at a high ``rtf`` a second of sim time is a few tens of
milliseconds of wall time, so a controller descheduled by other load on the machine
would see its commands time out while it is only late.  The plant therefore holds
sim time while the newest command's stamp lags it by more
than ``max_command_lag_s`` (the achieved rtf drops instead, and ``/diagnostics``
counts the waits); after ``command_wait_timeout_s`` of wall time without a fresh
command it stops waiting, sim time runs on and the command timeout applies, as for
a controller that is gone.  Until the first command there is
nothing to wait for.  The default, 0.15 s (one and a half control periods), keeps
the loop the batch simulator's; the price is the achieved rtf under load
(``docs/decisions.md``).  A disturbance wrench received before and now older than
``max_disturbance_lag_s`` holds sim time the same way (a starved disturbances node),
bounded by the same wall timeout; past ``disturbance_timeout_s`` the stale wrench is
zeroed with a WARN.  A wrench's age is its stamp's (the time of the odometry it was
computed from), not its arrival's; wrenches go through the same stamp window as
commands, and one stamped before the wrench already held is dropped.

A second vessel in the same ROS domain (its own namespace) runs with
``follow_clock``: its plant publishes no ``/clock`` but steps to the first plant's,
joining it at the time it finds it, so both vessels share one sim time; it never
paces sim time itself.  It exits at its duration, or once the followed ``/clock`` has
stopped and has no publisher left (the leader's last message may be lost).

Publishes ``/dp/vessel/odom`` (ground truth, map ENU / base_link FLU) at
``odom_rate_hz``, ``/dp/vessel/odom_lf`` (the low-frequency state alone, without
the wave-frequency motion: the disturbances node evaluates the wave loads on it,
as the batch simulator does) and ``/dp/thrusters/state`` (actual
angle and thrust) at the same rate.  Vessel, thruster files, plant type, ``dt`` and the initial pose
come from ``scenario_file`` (a ``config/scenarios/*.yaml``).

Run::

    ros2 run dp_vessel_sim vessel_plant --ros-args --params-file config/nodes/vessel_plant.yaml
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState

from dp_core.config import ConfigError
from dp_core.environment import Environment
from dp_core.faults import ThrusterFaults
from dp_core.plant import PlantLoads, make_plant
from dp_core.simulate import Scenario
from dp_interfaces import convert, validate
from dp_interfaces.frames import THRUSTER_NAMES, stamp_to_sec
from dp_interfaces.topics import TOPICS
from dp_runtime.diagnostics import Diagnostics
from dp_runtime.node import StampCheck, quiet_after_shutdown, run_node, stamp_specs, validated_subscription
from dp_runtime.params import (
    ParamSpec,
    StartupError,
    check_file,
    declare_parameters,
    installed_config,
    register_update_checks,
)

__all__ = ["VesselPlant", "main"]

PACKAGE = "dp_vessel_sim"
DEFAULT_SCENARIO = "scenarios/exp6_full_environment_noise.yaml"
#: Wrenches on the low-frequency model (eq. 20); the current acts inside the plant step.
DISTURBANCES = ("wind", "wave_drift")
#: Wrench driving the wave-frequency motion.
WAVES = "waves"
DEFAULT_CLOCK_RATE_HZ = 5.0
#: Allowed real-time factors (sim seconds per wall second).
RTF_RANGE = (0.01, 1000.0)
# Steps run in one wall tick at most when the plant falls behind its rtf; beyond that
# the plant re-anchors (the achieved rtf drops).
MAX_CATCH_UP_STEPS = 50
# wall seconds without a new /clock before a follower asks whether its source has gone
CLOCK_GONE_AFTER_S = 2.0
_ZERO3 = np.zeros(3)


def _specs() -> list[ParamSpec]:
    return [
        ParamSpec(
            "scenario_file",
            installed_config(DEFAULT_SCENARIO),
            "scenario YAML: vessel and thruster files, plant model, dt, initial pose",
            read_only=True,
            check=check_file,
        ),
        ParamSpec(
            "seed",
            -1,
            "seed of the current's realisation (-1 = the scenario's seed; give the disturbances node's)",
            range=(-1, 2**31 - 1),
            read_only=True,
        ),
        ParamSpec("rtf", 1.0, "real-time factor: sim seconds per wall second", range=RTF_RANGE),
        ParamSpec(
            "clock_rate_hz",
            DEFAULT_CLOCK_RATE_HZ,
            "/clock publishing rate (sim Hz): the resolution of every node's sim time; at most 1/dt",
            range=(0.1, 1000.0),
            read_only=True,
        ),
        ParamSpec(
            "odom_rate_hz", 10.0, "ground-truth odometry and thruster state rate (sim Hz)", range=(0.1, 200.0)
        ),
        ParamSpec(
            "command_timeout_s",
            1.0,
            "thrusters ramp to zero when the newest command is older than this (sim s)",
            range=(0.05, 3600.0),
        ),
        ParamSpec(
            "max_command_lag_s",
            0.15,
            "hold sim time while the newest command's stamp is older than this (sim s; 0 = never "
            "wait): a controller slowed by the machine's load is waited for, not timed out; keep it "
            "below command_timeout_s minus the loop's latency (about 0.1 s)",
            range=(0.0, 3600.0),
        ),
        ParamSpec(
            "command_wait_timeout_s",
            2.0,
            "longest such wait (wall s); then sim time runs on and command_timeout_s applies",
            range=(0.0, 3600.0),
        ),
        ParamSpec(
            "max_disturbance_lag_s",
            0.75,
            "hold sim time, as for a late command, while a wind or wave wrench received before is "
            "stamped more than this before sim time (sim s; 0 = never wait): a disturbances node "
            "slowed by the machine's load is waited for; the same command_wait_timeout_s bounds each wait",
            range=(0.0, 3600.0),
        ),
        ParamSpec(
            "disturbance_timeout_s",
            1.0,
            "a wind or wave wrench stamped more than this before sim time (s) is replaced by zero",
            range=(0.05, 3600.0),
        ),
        ParamSpec(
            "wait_for_odom_subscribers",
            0,
            "before the first step, wait (up to start_timeout_s of wall time) until /dp/vessel/odom "
            "has this many matched subscriptions and the command and wrench topics a publisher each",
            range=(0, 1000),
            read_only=True,
        ),
        ParamSpec(
            "start_timeout_s",
            30.0,
            "longest wait for wait_for_odom_subscribers (wall s); then start anyway, with a warning",
            range=(0.0, 3600.0),
            read_only=True,
        ),
        ParamSpec(
            "follow_clock",
            False,
            "take sim time from an existing /clock (another vessel's plant in the same domain) "
            "instead of publishing it: step to each clock message, never pace or hold sim time",
            read_only=True,
        ),
        ParamSpec(
            "duration_s",
            0.0,
            "stop after this much sim time and exit (0 = run until shut down)",
            range=(0.0, 1.0e7),
            read_only=True,
        ),
        *stamp_specs("thruster command or disturbance wrench"),
    ]


class _LateInputWait:
    """One kind of late input the plant holds sim time for: from the first late step, for
    up to a wall-clock timeout per episode (counted on ``/diagnostics`` under ``label``)."""

    def __init__(self, diagnostics: Any, label: str) -> None:
        self._diagnostics, self._label = diagnostics, label
        self._since: float | None = None  # wall time the current episode began
        self.count = 0

    def hold(self, late: bool, timeout: float) -> bool:
        """True while sim time must be held (``late``, and the episode not yet timed out)."""
        if not late:
            self._since = None
            return False
        now = time.monotonic()
        if self._since is None:
            self._since = now
            self.count += 1
            self._diagnostics.set_value(self._label, self.count)
        return now - self._since <= timeout


class VesselPlant(Node):
    """The plant node (name ``vessel_plant``); see the module docstring."""

    def __init__(self, **node_kwargs: Any) -> None:
        # The plant generates sim time; it never listens to /clock itself.
        overrides = list(node_kwargs.pop("parameter_overrides", []))
        overrides.append(Parameter("use_sim_time", value=False))
        super().__init__("vessel_plant", parameter_overrides=overrides, **node_kwargs)
        self._specs = _specs()
        p = declare_parameters(self, self._specs)
        try:
            sc = Scenario.load(p["scenario_file"])
            vp, tp = sc.params["vessel"], sc.params["thrusters"]
            seed = sc.seed if p["seed"] < 0 else p["seed"]
            # the sea too when the plant makes the first-order motion from the motion RAOs
            rao = Environment.motion_from_raos(sc.environment, vp)
            env = Environment.from_section(
                sc.environment, vp, seed, parts=("current", "waves") if rao else ("current",)
            )
            self.plant = make_plant(
                sc.plant,
                vp,
                tp,
                sc.dt,
                wave_params=Environment.wave_params(sc.environment),
                current_ned=env.current_ned,
                eta0=sc.initial_eta,
                nu0=sc.initial_nu,
                vessel_file=sc.files["vessel"],
                environment=env,
            )
        except ConfigError as exc:
            raise StartupError(f"{self.get_name()}: {exc}") from None
        self.scenario = sc
        self.thrusters = self.plant.thrusters
        # thruster failures of the scenario's faults: list (dp_core.faults), as in the batch
        self.thruster_faults = ThrusterFaults(sc.faults)
        self.stale_wrenches = 0  # plant steps with a stale disturbance wrench replaced by zero
        self.max_thrust = np.asarray(tp.max_thrust, dtype=float)
        self.dt = sc.dt
        self.rtf = p["rtf"]
        self.command_timeout = p["command_timeout_s"]
        self.disturbance_timeout = p["disturbance_timeout_s"]
        self.duration = p["duration_s"]
        self.wait_for_subscribers = p["wait_for_odom_subscribers"]
        self.start_timeout = p["start_timeout_s"]
        self.started = self.wait_for_subscribers == 0
        self.odom_every = max(1, round(1.0 / (p["odom_rate_hz"] * self.dt)))
        # Every node processes every /clock message: publish it no faster than needed.
        self.clock_every = max(1, round(1.0 / (p["clock_rate_hz"] * self.dt)))

        self.cmd_fraction = [0.0, 0.0]
        self.cmd_angle = [float(a) for a in self.thrusters.angle]
        self.cmd_time = -math.inf
        self.cmd_stamp = -math.inf  # header stamp of the newest command (sim s)
        self.max_command_lag = p["max_command_lag_s"]
        self.command_wait_timeout = p["command_wait_timeout_s"]
        self.max_disturbance_lag = p["max_disturbance_lag_s"]
        self.clipped = 0  # commands with a thrust above the maximum by rounding only, clipped
        self.commands_rejected = 0  # outside the physical limits: dropped, previous one kept
        self.wrench = {name: np.zeros(3) for name in (*DISTURBANCES, WAVES)}
        self.wrench_time = dict.fromkeys((*DISTURBANCES, WAVES), -math.inf)

        self.diagnostics = Diagnostics(self, "plant")
        self._command_wait = _LateInputWait(self.diagnostics, "waits for a late command")
        self._disturbance_wait = _LateInputWait(self.diagnostics, "waits for a late disturbance wrench")
        self.follow_clock = p["follow_clock"]
        self._clock_k: int | None = None  # step of the newest /clock followed
        self._clock_wall = 0.0  # wall time it arrived
        self._joined = False  # the follower has jumped to the clock's time
        if self.follow_clock:
            self.pub_clock = None
            TOPICS.clock.subscription(self, self._on_clock)
        else:
            self.pub_clock = TOPICS.clock.publisher(self)
        self.pub_odom = TOPICS.odom.publisher(self)
        self.pub_odom_lf = TOPICS.odom_lf.publisher(self)
        self.pub_state = TOPICS.thruster_state.publisher(self)
        self.pub_current = TOPICS.current.publisher(self)
        # the plant's own sim time is always defined (0 at the start is real)
        self.stamp_check = StampCheck(
            lambda: self.t, p["max_stamp_lead_s"], p["max_stamp_age_s"], self.diagnostics
        )
        self.sub_command = validated_subscription(
            self,
            TOPICS.command,
            self._check_command,
            self._on_command,
            self.diagnostics,
            stamps=self.stamp_check,
        )
        self.sub_wrench = {}
        for name in (*DISTURBANCES, WAVES):
            self.sub_wrench[name] = validated_subscription(
                self,
                getattr(TOPICS, name),
                validate.validate_wrench,
                lambda msg, name=name: self._on_wrench(name, msg),
                self.diagnostics,
                stamps=self.stamp_check,
            )
        register_update_checks(self, self._specs, self._on_update)

        self._wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._anchor_wall = time.monotonic()
        self._anchor_k = 0
        self._tick_period = max(0.001, min(0.02, self.dt / self.rtf))
        self._timer = self.create_timer(
            self._tick_period, quiet_after_shutdown(self, self._on_tick), clock=self._wall
        )
        if self.started and not self.follow_clock:  # a follower publishes once it joined the clock
            self._publish_clock()
            self._publish_state()
        self.finished = False
        self.get_logger().info(
            f"plant '{sc.plant}' from {p['scenario_file']}: dt {self.dt:g} s, rtf {self.rtf:g}"
        )

    # -- inputs ------------------------------------------------------------------
    @property
    def t(self) -> float:
        """Sim time (s)."""
        return self.plant.t

    @property
    def k(self) -> int:
        """Plant steps done."""
        return self.plant.k

    @property
    def eta(self) -> np.ndarray:
        """True pose (low-frequency + wave-frequency), NED."""
        return self.plant.eta

    @property
    def nu(self) -> np.ndarray:
        """True velocity, body."""
        return self.plant.nu

    def _check_command(self, msg: JointState) -> str | None:
        """Reason to reject a command whole (counted), or None; see the module docstring."""
        reason = validate.validate_thruster_command(msg, self.max_thrust, THRUSTER_NAMES)
        if reason is not None:
            self.commands_rejected += 1
            self.diagnostics.set_value("commands_rejected", self.commands_rejected)
        return reason

    def _on_command(self, msg: JointState) -> None:
        """A command that passed :meth:`_check_command`: held until the next one."""
        angle, thrust = convert.parse_joint_state(msg, THRUSTER_NAMES)
        fraction = thrust / self.max_thrust
        if np.any(fraction > 1.0) or np.any(fraction < 0.0):  # rounding only (checked)
            self.clipped += 1
            self.diagnostics.set_value("commands_clipped_rounding", self.clipped)
        self.cmd_fraction = [min(1.0, max(0.0, float(f))) for f in fraction]
        self.cmd_angle = [float(a) for a in angle]
        self.cmd_time = self.t
        self.cmd_stamp = stamp_to_sec(msg.header.stamp)

    def _on_clock(self, msg: ClockMsg) -> None:
        self._clock_k = math.floor(stamp_to_sec(msg.clock) / self.dt + 1e-6)
        self._clock_wall = time.monotonic()

    def _clock_source_gone(self) -> bool:
        """A follower caught up with a /clock that stopped and has no publisher left.

        The leading plant exits at its duration; its last /clock (best effort) may never
        arrive, so a follower one clock period short would otherwise wait for ever.
        """
        return (
            self.k >= self._clock_k
            and time.monotonic() - self._clock_wall > CLOCK_GONE_AFTER_S
            and self.count_publishers(TOPICS.clock.name) == 0
        )

    def _finish(self, why: str) -> None:
        self.finished = True
        self.get_logger().info(f"{why}: exiting")
        self._publish_state()
        # spin() then leaves with ExternalShutdownException; run_node cleans up.
        rclpy.try_shutdown(context=self.context)

    def _on_wrench(self, name: str, msg: WrenchStamped) -> None:
        w = convert.parse_wrench(msg)
        if name == WAVES and not self.plant.wave_load_driven:
            if self.plant.wave_motion is not None:  # motion from RAOs: the load moves nothing
                return
            if np.any(w != 0.0):  # the disturbances node sends zeros in a calm scenario
                self.diagnostics.drop(
                    "first-order wave load, but the scenario has no waves", f"/dp/disturbance/{name}"
                )
            return
        # the wrench's age is its data's: the stamp of the odometry it was computed from
        stamp = stamp_to_sec(msg.header.stamp)
        if stamp < self.wrench_time[name]:
            self.diagnostics.drop("stamped before the wrench held", f"/dp/disturbance/{name}")
            return
        self.wrench[name] = w
        self.wrench_time[name] = stamp

    def _on_update(self, changed: dict[str, Any]) -> None:
        if "rtf" in changed:
            self.rtf = changed["rtf"]
            self._anchor_wall, self._anchor_k = time.monotonic(), self.k
        if "command_timeout_s" in changed:
            self.command_timeout = changed["command_timeout_s"]
        if "disturbance_timeout_s" in changed:
            self.disturbance_timeout = changed["disturbance_timeout_s"]
        if "max_command_lag_s" in changed:
            self.max_command_lag = changed["max_command_lag_s"]
        if "max_disturbance_lag_s" in changed:
            self.max_disturbance_lag = changed["max_disturbance_lag_s"]
        if "command_wait_timeout_s" in changed:
            self.command_wait_timeout = changed["command_wait_timeout_s"]
        self.stamp_check.update(changed)
        if "odom_rate_hz" in changed:
            self.odom_every = max(1, round(1.0 / (changed["odom_rate_hz"] * self.dt)))

    # -- stepping ----------------------------------------------------------------
    def _graph_ready(self) -> bool:
        inputs = [TOPICS.command.name, *(getattr(TOPICS, name).name for name in (*DISTURBANCES, WAVES))]
        return self.pub_odom.get_subscription_count() >= self.wait_for_subscribers and all(
            self.count_publishers(topic) > 0 for topic in inputs
        )

    def _wait_for_command(self) -> bool:
        """True while sim time must be held for a late controller (see the module docstring)."""
        late = (
            self.max_command_lag > 0.0
            and self.cmd_stamp > -math.inf
            and self.t - self.cmd_stamp > self.max_command_lag + 1e-9
        )
        return self._command_wait.hold(late, self.command_wait_timeout)

    def _wait_for_disturbances(self) -> bool:
        """True while sim time must be held for a late disturbance wrench (as for commands)."""
        received = [t for t in self.wrench_time.values() if t > -math.inf]
        late = (
            self.max_disturbance_lag > 0.0
            and bool(received)
            and self.t - min(received) > self.max_disturbance_lag + 1e-9
        )
        return self._disturbance_wait.hold(late, self.command_wait_timeout)

    @property
    def command_waits(self) -> int:
        """Waits for a late command so far."""
        return self._command_wait.count

    @property
    def disturbance_waits(self) -> int:
        """Waits for a late disturbance wrench so far."""
        return self._disturbance_wait.count

    def _on_tick(self) -> None:
        if self.finished:
            return
        if self.follow_clock and self._clock_k is None:
            return  # no /clock to follow yet
        if self.follow_clock and not self.started:
            self.plant.start_at(max(self.k, self._clock_k))  # waiting for its graph: at the clock's time
        if not self.started:
            # Discovery of a new publisher takes a while (about a second of wall time on a
            # loaded machine); stepping before the subscribers have matched would run the
            # first seconds of sim time unobserved and uncontrolled.
            waited = time.monotonic() - self._anchor_wall
            if not self._graph_ready() and waited < self.start_timeout:
                return
            if waited >= self.start_timeout:
                self.get_logger().warning(
                    f"starting after {waited:.1f} s although the graph is incomplete: "
                    f"{self.pub_odom.get_subscription_count()} of {self.wait_for_subscribers} odometry "
                    "subscribers, or no publisher on a command or wrench topic"
                )
            self.started = True
            self._anchor_wall, self._anchor_k = time.monotonic(), self.k
            self._publish_clock()  # the initial t = 0, held back until the subscribers hear it
            self._publish_state()
        if self.follow_clock:
            if not self._joined:  # join the other vessel's sim time where it is, not from 0
                self.plant.start_at(max(self.k, self._clock_k))
                self._joined = True
            elif self._clock_source_gone():
                self._finish(f"the followed /clock stopped at {self._clock_k * self.dt:g} s")
                return
            due = self._clock_k
        else:
            due = self._anchor_k + int((time.monotonic() - self._anchor_wall) * self.rtf / self.dt)
        n = due - self.k
        if n > MAX_CATCH_UP_STEPS:
            # Cannot keep up: run what we can and re-anchor (achieved rtf is reported).
            n = MAX_CATCH_UP_STEPS
            self._anchor_wall, self._anchor_k = time.monotonic(), self.k + n
            self.diagnostics.set_value("behind rtf (re-anchored)", "yes")
        for _ in range(max(0, n)):
            if self._wait_for_command() or self._wait_for_disturbances():
                # Hold sim time; pace from here once the command is in (the achieved rtf drops).
                self._anchor_wall, self._anchor_k = time.monotonic(), self.k
                break
            self._step()
            if self.duration > 0.0 and self.t >= self.duration - 1e-9:
                self._finish(f"duration {self.duration:g} s reached")
                break

    def _step(self) -> None:
        t = self.t
        if self.thruster_faults:
            for unit, mode in self.thruster_faults.update(t, self.thrusters):
                self.get_logger().warning(
                    f"fault: {('azimuth_aft', 'azimuth_fwd')[unit]} {mode or 'repaired'} at {t:.1f} s"
                )
        lf = [0.0, 0.0, 0.0]
        stale = []
        for name in DISTURBANCES:  # a stale wrench is replaced by zero, with a WARN
            if t - self.wrench_time[name] <= self.disturbance_timeout:
                w = self.wrench[name]
                lf[0] += w[0]
                lf[1] += w[1]
                lf[2] += w[2]
            elif self.wrench_time[name] > -math.inf:  # had one: the disturbances node went quiet
                stale.append(name)
        fresh = t - self.wrench_time[WAVES] <= self.disturbance_timeout
        if not fresh and self.wrench_time[WAVES] > -math.inf:
            stale.append(WAVES)
        warnings = []
        if t - self.cmd_time > self.command_timeout:
            cmd_f = (0.0, 0.0)
            warnings.append(
                "no thruster command"
                if self.cmd_time == -math.inf
                else "thruster command timed out: ramping to zero"
            )
        else:
            cmd_f = self.cmd_fraction
        if stale:  # never zeroed silently, whatever else is wrong
            self.stale_wrenches += 1
            ages = ", ".join(f"{n} {t - self.wrench_time[n]:.1f} s" for n in stale)
            warnings.append(f"disturbance wrench stale, replaced by zero: {ages}")
            self.diagnostics.set_value("stale_wrench_steps", self.stale_wrenches)
        if warnings:
            self.diagnostics.warn("; ".join(warnings))
        else:
            self.diagnostics.ok("running")
        self.plant.step(cmd_f, self.cmd_angle, PlantLoads(lf, self.wrench[WAVES] if fresh else _ZERO3))
        if self.k % self.clock_every == 0:
            self._publish_clock()
        if self.k % self.odom_every == 0:
            self._publish_state()

    def _publish_clock(self) -> None:
        if self.pub_clock is None:
            return  # following another plant's /clock
        msg = ClockMsg()
        msg.clock = convert.time_msg(self.t)
        self.pub_clock.publish(msg)

    def _publish_state(self) -> None:
        t = self.t
        plant = self.plant
        # low-frequency state first: the disturbances node computes on the odometry's arrival
        self.pub_odom_lf.publish(convert.odometry_msg(plant.eta_lf, plant.nu_lf, t))
        self.pub_odom.publish(convert.odometry_msg(plant.eta, plant.nu, t))
        self.pub_current.publish(convert.wrench_msg(plant.current_load(), t))
        thrust = np.asarray(self.thrusters.fraction) * self.max_thrust
        self.pub_state.publish(convert.joint_state_msg(THRUSTER_NAMES, self.thrusters.angle, thrust, t))
        self.diagnostics.set_value("sim_time_s", f"{t:.2f}")
        self.diagnostics.set_value(
            "achieved_rtf",
            f"{(self.k - self._anchor_k) * self.dt / max(1e-9, time.monotonic() - self._anchor_wall):.2f}",
        )


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run dp_vessel_sim vessel_plant``."""
    return run_node(VesselPlant, args)


if __name__ == "__main__":
    raise SystemExit(main())
