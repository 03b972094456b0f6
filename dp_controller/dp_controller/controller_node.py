"""Common body of the DP controller nodes (``lqg_controller``, ``pid_controller``).

Subscribes GPS (``/dp/sensors/gps/fix``, converted to local NED around the
sensors file's datum), gyrocompass (``/dp/sensors/gyro/imu``), anemometer
(``/dp/sensors/anemometer/wind``, apparent wind for a controller with a wind
feed-forward; its newest reading goes into the next cycle) and the set point
(``/dp/setpoint``, transient-local; until one arrives the vessel holds the
pose of its first estimate, the rule of :mod:`dp_core.control_cycle`).  Publishes the azimuth commands
(``/dp/thrusters/command``: angle and thrust in N), the Kalman estimate
(``/dp/controller/estimate``) and the demanded force (``/dp/controller/tau``).

Timing: control instants are fixed on sim time, every ``control_period_s``,
aligned with the gyro samples.  An instant is computed as soon as the gyro
sample stamped at it arrives (so the command uses a measurement of its own
instant and the wall-clock latency is one message hop).  If that sample does not
come while sim time (the newest of the node's clock and the stamps it has
received, the thrusters' state included) is a period past the instant, for 0.1 s of
wall time (so a busy CPU delaying delivery is not mistaken for a dropout), the gyro
is out: the overdue instants are computed without it, and from then on every
instant as soon as sim time reaches it (the plant's ``/dp/thrusters/state`` of that
instant, or the wall-clock check that also watches for the outage), one per
period on sim time, until a gyro sample comes again (counted as late cycles,
/diagnostics).  With
``wait_for_gps_fix`` an instant of the GPS grid also waits for the fix of that
instant, at most until the next gyro sample.  Each cycle is
:meth:`dp_core.control_cycle.ControlCycle.run` (controller step with the newest
GPS and gyro readings since the previous cycle, thrust allocation, anti-windup
report), the batch simulator's cycle; the node publishes its result, stamped
with the control instant.

Thrusters (issue 11): the newest actual state (``/dp/thrusters/state``, fraction of
maximum thrust and angle) goes into every cycle, as in the batch simulator, so a failed
azimuth is detected (:mod:`dp_core.thruster_monitor`): then a steady ERROR on
/diagnostics with the cycle's failure message, ``failed_thruster`` naming the unit.  A
controller started while the thrusters already push (a restart after a crash) starts
from their actual state with ``takeover`` (bumpless,
:meth:`dp_core.control_cycle.ControlCycle.start_from_thrusters`, as the batch restart).

Status on /diagnostics, one rule for cycles and timer alike (no flapping): ERROR on a
failed azimuth or a failed controller step; while the GPS or the gyro is missing
(newest reading older than ``sensor_timeout_s``) WARN with the outage's age
(``gps_outage_s``, ``gyro_outage_s``), ERROR once older than ``sensor_error_s``; OK
(holding) when the readings are back.  Also the reference gate's counters
(``gps_rejected``, ``heading_frozen``, ...) and the estimate's 1-sigma
(``sigma_north_m``, ``sigma_east_m``, ``sigma_heading_deg``).

Invalid inputs (NaN, wrong frame, no fix, bad quaternion, a set point in another frame
than ``map``) are dropped, counted and reported; so are sensor readings and thruster
states stamped more than ``max_stamp_lead_s`` ahead of the node's sim time or
``max_stamp_age_s`` behind it.  The controller never publishes a non-finite command.
"""

from __future__ import annotations

import functools
import math
import time
from abc import ABC, abstractmethod
from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import PoseStamped, Vector3Stamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu, JointState, NavSatFix

from dp_controller.node_params import common_specs, file_specs
from dp_core.allocation import Allocator
from dp_core.config import ConfigError
from dp_core.control_cycle import ControlCycle
from dp_core.gating import GateParams, ReferenceGate
from dp_core.sensors import WindReading, load_sensors
from dp_core.thrusters import load_thrusters
from dp_core.vessel import Vessel
from dp_core.vessel_params import load_vessel
from dp_interfaces import convert, validate
from dp_interfaces.frames import FRAME_GPS, FRAME_IMU, THRUSTER_NAMES, stamp_to_sec
from dp_interfaces.topics import TOPICS
from dp_runtime.diagnostics import Diagnostics
from dp_runtime.node import (
    StampCheck,
    node_time_or_none,
    prefer_sim_time,
    sim_now,
    validated_subscription,
)
from dp_runtime.params import (
    ParamSpec,
    StartupError,
    declare_parameters,
    register_update_checks,
)

__all__ = ["PACKAGE", "ControllerNode"]

PACKAGE = "dp_controller"
# Wall-clock grace before an overdue control instant is computed without its gyro sample.
FALLBACK_WALL_S = 0.1
# Period (wall s) of the check for a gyro outage and of the status update between cycles.
WATCH_PERIOD_S = 0.025
# A start with a unit above this fraction of its maximum thrust is a restart on station.
TAKEOVER_MIN_FRACTION = 0.01
# An instant computed when sim time is more than this many periods past it is out of
# lock-step with the plant (its command arrives late, the units lag the allocation's
# prediction by that much): the prediction is re-anchored to the units' actual state and
# the failure monitor skips the instant. The plant holds sim time for a command lagging
# more than max_command_lag_s (0.15 s), so in lock-step the lag is at most two periods.
LOCKSTEP_PERIODS = 2.0
# Instants in lock-step after a start or a re-anchoring before the failure monitor compares
# again (the prediction is re-anchored to the units' state until then): 2 s at 10 Hz.
MONITOR_ARM_INSTANTS = 20


class _Gps(NamedTuple):
    north: float
    east: float


class _Gyro(NamedTuple):
    psi: float
    rate: float | None = None  # rate of turn (rad/s, NED), None when the Imu has none


class ControllerNode(Node, ABC):
    """Base class of the controller nodes; see the module docstring.

    Subclasses set :attr:`NODE_NAME`, :attr:`CONTROLLER_FILE` and implement
    :meth:`load_file`, :meth:`weight_specs`, :meth:`params_from_values` and
    :meth:`make_controller`.
    """

    NODE_NAME: str
    CONTROLLER_FILE: str

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__(self.NODE_NAME, **node_kwargs)
        prefer_sim_time(self)
        specs = file_specs(self.CONTROLLER_FILE)
        files = declare_parameters(self, specs)
        try:
            vp = load_vessel(files["vessel_file"])
            tp = load_thrusters(files["thrusters_file"])
            sp = load_sensors(files["sensors_file"])
            self.file_params = self.load_file(files["controller_file"])
        except ConfigError as exc:
            raise StartupError(f"{self.get_name()}: {exc}") from None
        vessel = Vessel(vp)
        self.vessel_params = vp  # windage for a wind feed-forward
        self._M, self._D = vessel.M, vessel.D
        self.frame = sp.gps.frame()
        self._gps_period = 1.0 / sp.gps.rate_hz
        self.allocator = Allocator(tp)
        self.max_thrust = np.asarray(tp.max_thrust, dtype=float)

        common = common_specs(self.file_params.dt)
        try:
            self._weight_specs = self.weight_specs(self.file_params)
        except ValueError as exc:
            raise StartupError(f"{self.get_name()}: {files['controller_file']}: {exc}") from None
        self.values = declare_parameters(self, [*common, *self._weight_specs])
        self.dt = self.values["control_period_s"]
        try:
            params = self.params_from_values(self.values)
            self.controller = self.make_controller(self._M, self._D, params)
            if self.controller.estimator.gate is not None:
                gate = GateParams(freeze_samples=int(self.values["freeze_samples"]))
                self.controller.estimator.gate = ReferenceGate(gate)
        except (ValueError, ArithmeticError) as exc:
            raise StartupError(f"{self.get_name()}: controller design failed: {exc}") from None
        self.params = params
        self.cycle = ControlCycle(self.controller, self.allocator)

        self.diagnostics = Diagnostics(self, "controller")
        self._gps_new: _Gps | None = None
        self._gyro_new: _Gyro | None = None
        self._wind_new: WindReading | None = None
        self.wind_readings = 0
        self._gps_time = -math.inf
        self._gyro_time = -math.inf
        self.next_tick: float | None = None
        self._overdue_since: float | None = None
        self.cycles = 0
        self.late_cycles = 0
        self.skipped_cycles = 0  # computed when a later gyro sample came first (one lost)
        self.fallback_cycles = 0  # computed by the timer: no gyro sample for a while
        self.gps_waits = 0  # cycles that waited for the GPS fix of their instant
        self._waiting_gps = False
        self.gps_wait_timeouts = 0  # ... which then came after the next gyro sample, or never
        self.saturated_cycles = 0
        self.max_age = 0.0
        self.max_gps_age = 0.0  # sim time from a GPS fix's stamp to the cycle that first uses it
        self.compute_s = 0.0
        self.redesigns = 0
        self._latest = -math.inf  # newest sim time known: clock, cycle instants, stamps received
        self._gyro_outage = False  # computing instants without the gyro, on sim time
        self.gyro_outages = 0
        self._thr_state: tuple[np.ndarray, np.ndarray] | None = None  # (fraction, angle FRD)
        self._thr_time = -math.inf
        self.takeover: bool | None = None  # decided on the first thruster state before the start
        self.resyncs = 0  # cycles out of lock-step with the plant: prediction re-anchored
        self._in_lockstep = 0  # instants in lock-step since the last re-anchoring
        self._saturated = False
        self._step_error = ""
        self.setpoints_rejected = 0

        # frame_id checked on every sensor topic (issue 11): a heading in another frame is dropped
        gps_check, imu_check = (
            lambda m: validate.validate_navsatfix(m, FRAME_GPS),
            lambda m: validate.validate_imu(m, FRAME_IMU),
        )
        self.stamp_check = StampCheck(
            lambda: node_time_or_none(self),
            self.values["max_stamp_lead_s"],
            self.values["max_stamp_age_s"],
            self.diagnostics,
        )
        stamps = self.stamp_check
        sub = functools.partial(validated_subscription, self, diagnostics=self.diagnostics, stamps=stamps)
        self.subs = {
            "gps": sub(TOPICS.gps, gps_check, self._on_gps),
            "imu": sub(TOPICS.imu, imu_check, self._on_gyro),
            "wind": sub(
                TOPICS.apparent_wind,
                lambda msg: validate.validate_vector3(msg, self.values["anemometer_frame_id"]),
                self._on_wind,
            ),
            "thruster_state": sub(
                TOPICS.thruster_state,
                lambda msg: validate.validate_thruster_command(msg, self.max_thrust, THRUSTER_NAMES),
                self._on_thruster_state,
            ),
            # a set point is the user's, stamped as the user's tool does (0 from ros2 topic pub)
            "setpoint": validated_subscription(
                self, TOPICS.setpoint, self._check_setpoint, self._on_setpoint, self.diagnostics
            ),
        }
        self.pub_cmd = TOPICS.command.publisher(self)
        self.pub_est = TOPICS.estimate.publisher(self)
        self.pub_tau = TOPICS.tau.publisher(self)
        self.pub_setpoint = TOPICS.active_setpoint.publisher(self)
        self._published_setpoint: np.ndarray | None = None
        # Wall clock: it must run while sim time is held (the plant waits for a late command).
        self._timer = self.create_timer(
            WATCH_PERIOD_S, self._on_timer, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        register_update_checks(self, [*specs, *common, *self._weight_specs], self._on_update)
        self.add_on_set_parameters_callback(self._check_design)
        self.sensor_timeout = self.values["sensor_timeout_s"]
        self.sensor_error = self.values["sensor_error_s"]
        self.diagnostics.warn("waiting for the first GPS and gyro fixes")

    # -- active set point, republished latched; estimate covariance ------------------
    def _publish_setpoint(self) -> None:
        """Republish the set point in force on ``dp/controller/setpoint`` when it changed.

        Transient-local, so a recorder or viewer started at any time, or after the
        user's publisher has gone, knows what the vessel is holding.
        """
        sp = self.cycle.setpoint
        if sp is None or (
            self._published_setpoint is not None and np.array_equal(sp, self._published_setpoint)
        ):
            return
        self._published_setpoint = np.array(sp, dtype=float)
        self.pub_setpoint.publish(convert.pose_msg(sp, self.get_clock().now()))

    def estimate_covariance(self) -> tuple[np.ndarray, np.ndarray]:
        """Covariance of the estimate ``(pose 3x3 of [north, east, psi], twist 3x3 of [u, v, r])``.

        From the Kalman filter's error covariance, whose position axes are aligned
        with the estimated heading: rotated into NED here.
        """
        P = self.controller.estimator.covariance
        psi = float(self.controller.estimate[0][2])
        c, s = math.cos(psi), math.sin(psi)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return R @ P[0:3, 0:3] @ R.T, P[3:6, 3:6].copy()

    # -- to implement ----------------------------------------------------------------
    @abstractmethod
    def load_file(self, path: str) -> Any:
        """Controller parameters from ``controller_file`` (raises ConfigError)."""

    @abstractmethod
    def weight_specs(self, file_params: Any) -> list[ParamSpec]:
        """Run-time tunable parameters with defaults from the file."""

    @abstractmethod
    def params_from_values(self, values: dict[str, Any]) -> Any:
        """dp_core parameter object for the current parameter values."""

    @abstractmethod
    def make_controller(self, M: np.ndarray, D: np.ndarray, params: Any) -> Any:
        """The dp_core controller."""

    # -- parameters ----------------------------------------------------------------------
    def _check_design(self, params: list[Parameter]) -> SetParametersResult:
        """Reject weight updates for which the design fails (e.g. not stabilising)."""
        names = {s.name for s in self._weight_specs}
        changed = {p.name: p.value for p in params if p.name in names}
        if not changed:
            return SetParametersResult(successful=True)
        try:
            trial = self.params_from_values({**self.values, **changed})
            self.make_controller(self._M, self._D, trial)
        except Exception as exc:  # any design failure is a reason to refuse the update
            return SetParametersResult(successful=False, reason=f"controller design failed: {exc}")
        return SetParametersResult(successful=True)

    def _on_update(self, changed: dict[str, Any]) -> None:
        self.values.update(changed)
        if "sensor_timeout_s" in changed:
            self.sensor_timeout = changed["sensor_timeout_s"]
        if "sensor_error_s" in changed:
            self.sensor_error = changed["sensor_error_s"]
        self.stamp_check.update(changed)
        if any(s.name in changed for s in self._weight_specs):
            self.params = self.params_from_values(self.values)
            self.controller.redesign(self.params)
            self.get_logger().info(f"controller redesigned: {', '.join(sorted(changed))}")
            self.redesigns += 1
            self.diagnostics.set_value("redesigns", self.redesigns)

    # -- inputs ----------------------------------------------------------------------------
    def _on_gps(self, msg: NavSatFix) -> None:
        lat, lon, alt, _, _ = convert.parse_navsatfix(msg)
        north, east, _ = self.frame.to_ned(lat, lon, alt)
        if not (math.isfinite(north) and math.isfinite(east)):
            self.diagnostics.drop("fix outside the local frame", "/dp/sensors/gps/fix")
            return
        self._gps_new = _Gps(north, east)
        self._gps_time = stamp_to_sec(msg.header.stamp)
        self._latest = max(self._latest, self._gps_time)
        if self._waiting_gps:  # the instant waiting for this fix has its gyro sample: go
            self._run_due(self._gyro_time)

    def _on_gyro(self, msg: Imu) -> None:
        psi, _ = convert.parse_imu(msg)
        t = stamp_to_sec(msg.header.stamp)
        self._latest = max(self._latest, t)
        if self._gyro_outage:  # back: its samples trigger the instants again
            self._gyro_outage = False
            self.get_logger().info(f"gyro back at {t:.2f} s: cycles on its samples again")
        if self._waiting_gps and self.next_tick is not None and t > self.next_tick + 1e-6:
            # The fix of the waiting instant did not come before the next gyro sample:
            # compute that instant now, a period late, with its own gyro sample.
            self.gps_wait_timeouts += 1
            self._waiting_gps = False
            self._cycle(self.next_tick, late=True)
        self._gyro_new = _Gyro(psi, convert.parse_imu_rate(msg))
        self._gyro_time = t
        if self.next_tick is None:
            self.next_tick = t
        self._run_due(t)

    def _on_wind(self, msg: Vector3Stamped) -> None:
        self._wind_new = WindReading(*convert.parse_apparent_wind(msg))
        self.wind_readings += 1

    def _on_thruster_state(self, msg: JointState) -> None:
        """The units' actual state: for the failure monitor, the takeover, and as sim time."""
        angle, thrust = convert.parse_joint_state(msg, THRUSTER_NAMES)
        self._thr_state = (np.clip(thrust / self.max_thrust, 0.0, 1.0), angle)
        self._thr_time = stamp_to_sec(msg.header.stamp)
        self._latest = max(self._latest, self._thr_time)
        if self._gyro_outage:
            self._run_outage()

    def _check_setpoint(self, msg: PoseStamped) -> str | None:
        """Reason to drop a set point (non-finite, not in ``map``, bad quaternion), counted."""
        reason = validate.validate_pose(msg)
        if reason is not None:
            self.setpoints_rejected += 1
            self.diagnostics.set_value("setpoints_rejected", self.setpoints_rejected)
        return reason

    def _awaits_gps(self, tk: float) -> bool:
        """True if instant ``tk`` is on the GPS grid and its fix has not arrived yet."""
        if not self.values["wait_for_gps_fix"] or self._gps_time >= tk - 1e-6:
            return False
        k = tk / self._gps_period
        return abs(k - round(k)) * self._gps_period < 1e-6

    def _run_due(self, t: float) -> None:
        """Compute every instant up to ``t``, the stamp of the newest gyro sample.

        Normally exactly one. An earlier instant whose own gyro sample never came is
        computed late, without it. The instant ``t`` itself waits if it is a GPS
        instant whose fix is still on its way (the fix and the gyro sample of the same
        instant race to this node); the next gyro sample ends the wait.
        """
        while self.next_tick is not None and self.next_tick <= t + 1e-6:
            tk = self.next_tick
            if tk >= t - 1e-6 and self._awaits_gps(tk):
                if not self._waiting_gps:
                    self._waiting_gps = True
                    self.gps_waits += 1
                return
            skipped = tk < t - 1e-6  # its gyro sample never came
            self.skipped_cycles += int(skipped)
            self._waiting_gps = False
            self._cycle(tk, late=skipped)

    @property
    def setpoint(self) -> np.ndarray | None:
        """The set point in force (None before the first estimate when none was given)."""
        return self.cycle.setpoint

    def _on_setpoint(self, msg: PoseStamped) -> None:
        self.cycle.set_setpoint(convert.parse_pose(msg))
        self._publish_setpoint()
        self.get_logger().info(
            f"new set point: north {self.setpoint[0]:.2f} m, east {self.setpoint[1]:.2f} m, "
            f"heading {math.degrees(self.setpoint[2]) % 360.0:.1f} deg"
        )

    def _on_timer(self) -> None:
        """Wall-clock watch: a gyro outage (see the module docstring) and the status."""
        self._latest = max(self._latest, sim_now(self))
        if self.next_tick is not None:
            if self._gyro_outage:
                self._run_outage()
            elif self._latest >= self.next_tick + self.dt - 1e-6:
                # A period past the instant without its gyro sample; the plant holds sim time
                # for a late command just past that point, so waiting longer in sim time
                # would wait for its own timeout. FALLBACK_WALL_S tells a dropout from a busy CPU.
                wall = time.monotonic()
                if self._overdue_since is None:
                    self._overdue_since = wall
                elif wall - self._overdue_since >= FALLBACK_WALL_S:
                    self._gyro_outage = True
                    self.gyro_outages += 1
                    self.diagnostics.set_value("gyro_outages", self.gyro_outages)
                    self.get_logger().warning(
                        f"no gyro sample for instant {self.next_tick:.2f} s: cycles on sim time"
                    )
                    self._run_outage()
            else:
                self._overdue_since = None
        self._update_status()

    def _run_outage(self) -> None:
        """In a gyro outage: compute every instant sim time has reached, one per period."""
        while self.next_tick is not None and self.next_tick <= self._latest + 1e-6:
            self.fallback_cycles += 1
            self._cycle(self.next_tick, late=True)

    def _update_status(self) -> None:
        """The node's /diagnostics level and message: one rule, from the newest sim time known."""
        d = self.diagnostics
        now = self._latest
        ages = {"GPS": now - self._gps_time, "gyro": now - self._gyro_time}
        for name, key in (("GPS", "gps_outage_s"), ("gyro", "gyro_outage_s")):
            age = ages[name]
            d.set_value(key, f"{age:.1f}" if math.isfinite(age) and age > self.sensor_timeout else "0.0")
        if self.cycle.failure_message:
            d.error(self.cycle.failure_message)
            return
        if self._step_error:
            d.error(self._step_error)
            return
        never = [n for n, a in ages.items() if not math.isfinite(a)]
        if never:
            d.warn(f"waiting for the first {' and '.join(never)} reading")
            return
        out = [(n, a) for n, a in ages.items() if a > self.sensor_timeout]
        if out:
            text = ", ".join(f"no {n} reading for {a:.1f} s" for n, a in out)
            if any(a > self.sensor_error for _, a in out):
                d.error(f"{text}: dead reckoning past sensor_error_s ({self.sensor_error:g} s)")
            else:
                d.warn(f"{text}: dead reckoning")
            return
        if not self.controller.initialised:
            d.warn("waiting for the estimate to start (first GPS and gyro fixes)")
            return
        d.ok("holding" if not self._saturated else "holding, thrusters saturated")

    # -- control cycle ------------------------------------------------------------------
    def _thruster_state_at(self, t: float) -> tuple[np.ndarray, np.ndarray] | None:
        """The newest actual state if it is of this instant or one or two periods before."""
        if self._thr_state is None or t - self._thr_time > 2.5 * self.dt:
            return None
        return self._thr_state

    def _start_from_thrusters(self, state: tuple[np.ndarray, np.ndarray]) -> None:
        """Before the estimate starts: the allocation state from the units' newest state and,
        if they pushed when the node first heard of them (a restart on station), a bumpless
        takeover of their force (the newest: the plant ramps them down while no command comes)."""
        fraction, angle = state
        if self.takeover is None:
            self.takeover = bool(self.values["takeover"]) and float(np.max(fraction)) > TAKEOVER_MIN_FRACTION
            self.diagnostics.set_value("takeover", "yes" if self.takeover else "no")
            if self.takeover:
                self.get_logger().info(
                    f"thrusters already pushing ({', '.join(f'{f:.2f}' for f in fraction)} of maximum): "
                    "taking over bumplessly"
                )
        self.cycle.start_from_thrusters(fraction, angle, take_over=self.takeover)

    def _cycle(self, t: float, late: bool) -> None:
        self.next_tick = t + self.dt
        self._overdue_since = None
        lag = self._latest - t  # sim time already past this instant
        self._latest = max(self._latest, t)
        w0 = time.perf_counter()
        gps, gyro, wind = self._gps_new, self._gyro_new, self._wind_new
        self._gps_new = self._gyro_new = self._wind_new = None
        state = self._thruster_state_at(t)
        if state is not None and not self.controller.initialised:
            self._start_from_thrusters(state)
        elif self._thr_state is not None and lag > LOCKSTEP_PERIODS * self.dt + 1e-6:
            # e.g. the graph's start: the plant does not wait for a first command, and the
            # controller's first cycles come in a burst, their commands applied seconds late
            self.cycle.allocator.reset_state(*self._thr_state)
            self.resyncs += 1
            self.diagnostics.set_value("resyncs_to_thruster_state", self.resyncs)
            self._in_lockstep = 0
            state = None
        elif state is not None and self._in_lockstep < MONITOR_ARM_INSTANTS:
            # the failure monitor compares only after a run of instants in lock-step: the
            # prediction is re-anchored until then (a start-up whose commands were applied
            # late leaves the units behind a prediction that assumed them on time)
            self._in_lockstep += 1
            self.cycle.allocator.reset_state(*state)
            state = None
        try:
            out = self.cycle.run(gps, gyro, wind, state)
        except (ValueError, FloatingPointError) as exc:
            self._step_error = f"controller step failed: {exc}"
            self._update_status()
            return
        self._step_error = ""
        if out is None:  # the estimator has not started: no command
            self._update_status()
            return
        self._publish_setpoint()  # the first estimate's pose, until a set point is given
        # The command first: it is what the plant waits for; the rest is for recording.
        self.pub_cmd.publish(convert.joint_state_msg(THRUSTER_NAMES, out.angle, out.thrust, t))
        self.compute_s = 0.9 * self.compute_s + 0.1 * (time.perf_counter() - w0)
        eta_hat, nu_hat = self.controller.estimate
        pose_cov, twist_cov = self.estimate_covariance()
        self.pub_est.publish(convert.odometry_msg(eta_hat, nu_hat, t, pose_cov=pose_cov, twist_cov=twist_cov))
        self.pub_tau.publish(convert.wrench_msg(out.tau_demand, t))
        self.cycles += 1
        self.late_cycles += int(late)
        self.saturated_cycles += int(out.saturated)
        age = t - max(self._gyro_time, -1e9)
        self.max_age = max(self.max_age, age)
        if gps is not None:
            self.max_gps_age = max(self.max_gps_age, t - self._gps_time)
        d = self.diagnostics
        d.set_value("cycles", self.cycles)
        d.set_value("late_cycles", self.late_cycles)
        d.set_value("late_cycles_sample_lost", self.skipped_cycles)
        d.set_value("late_cycles_fallback", self.fallback_cycles)
        d.set_value("gps_waits", self.gps_waits)
        d.set_value("gps_wait_timeouts", self.gps_wait_timeouts)
        d.set_value("saturated_cycles", self.saturated_cycles)
        d.set_value("max_measurement_age_s", f"{self.max_age:.3f}")
        d.set_value("max_gps_fix_age_s", f"{self.max_gps_age:.3f}")
        d.set_value("compute_ms", f"{1e3 * self.compute_s:.3f}")
        d.set_value("wind_readings", self.wind_readings)
        gate = self.controller.estimator.gate
        if gate is not None:
            for key, n in gate.counters().items():
                d.set_value(key, n)
        sd = np.sqrt(np.maximum(np.diag(pose_cov), 0.0))
        d.set_value("sigma_north_m", f"{sd[0]:.3f}")
        d.set_value("sigma_east_m", f"{sd[1]:.3f}")
        d.set_value("sigma_heading_deg", f"{math.degrees(sd[2]):.3f}")
        failed = self.cycle.allocator.failed
        d.set_value("failed_thruster", "none" if failed is None else THRUSTER_NAMES[failed])
        self._saturated = bool(out.saturated)
        self._update_status()
