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
instant and the wall-clock latency is one message hop), or, if that sample
does not come, two periods late in sim time and at least 0.1 s of wall time
later (so a busy CPU delaying delivery is not mistaken for a dropout), from a
sim-time timer (counted as a late cycle, /diagnostics).  With
``wait_for_gps_fix`` an instant of the GPS grid also waits for the fix of that
instant, at most until the next gyro sample.  Each cycle is
:meth:`dp_core.control_cycle.ControlCycle.run` (controller step with the newest
GPS and gyro readings since the previous cycle, thrust allocation, anti-windup
report), the batch simulator's cycle; the node publishes its result, stamped
with the control instant.

Invalid inputs (NaN, wrong frame, no fix, bad quaternion) are dropped, counted
and reported; the controller never publishes a non-finite command.
"""

from __future__ import annotations

import dataclasses
import math
import time
from abc import ABC, abstractmethod
from typing import Any, NamedTuple

import numpy as np
from geometry_msgs.msg import PoseStamped, Vector3Stamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import Imu, NavSatFix

from dp_core.allocation import Allocator
from dp_core.config import ConfigError
from dp_core.control_cycle import ControlCycle
from dp_core.feedforward import WindFeedForwardParams
from dp_core.sensors import WindReading, load_sensors
from dp_core.thrusters import load_thrusters
from dp_core.vessel import Vessel, load_vessel
from dp_interfaces import convert, validate
from dp_interfaces.frames import FRAME_ANEMOMETER, FRAME_GPS, FRAME_IMU, THRUSTER_NAMES, stamp_to_sec
from dp_interfaces.topics import TOPICS
from dp_runtime.node import (
    Diagnostics,
    ParamSpec,
    StartupError,
    check_file,
    declare_parameters,
    installed_config,
    prefer_sim_time,
    register_update_checks,
    sim_now,
    validated_subscription,
)

__all__ = ["PACKAGE", "ControllerNode"]

PACKAGE = "dp_controller"
# Wall-clock grace before an overdue control instant is computed without its gyro sample.
FALLBACK_WALL_S = 0.1


class _Gps(NamedTuple):
    north: float
    east: float


class _Gyro(NamedTuple):
    psi: float
    rate: float | None = None  # rate of turn (rad/s, NED), None when the Imu has none


def wind_feedforward_specs(ff: WindFeedForwardParams | None) -> list[ParamSpec]:
    """Run-time parameters of the wind feed-forward, defaults from the controller file."""
    default = WindFeedForwardParams()
    return [
        ParamSpec(
            "wind_feedforward_gain",
            float(ff.gain) if ff is not None else 0.0,
            "fraction of the wind load estimated from the apparent wind that the thrusters oppose "
            "(0 = no wind feed-forward)",
            range=(0.0, 1.0),
        ),
        ParamSpec(
            "wind_feedforward_filter_s",
            float(ff.filter_time if ff is not None else default.filter_time),
            "time constant of the low-pass on the estimated wind load (s)",
            range=(0.0, 60.0),
        ),
    ]


def wind_feedforward_from_values(
    file_ff: WindFeedForwardParams | None, values: dict[str, Any]
) -> WindFeedForwardParams | None:
    """The feed-forward for the parameter values (None when the gain is 0); model from the file."""
    gain = values["wind_feedforward_gain"]
    if gain <= 0.0:
        return None
    model = file_ff if file_ff is not None else WindFeedForwardParams()
    return dataclasses.replace(model, gain=gain, filter_time=values["wind_feedforward_filter_s"])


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
        file_specs = [
            ParamSpec(
                "vessel_file",
                installed_config("vessel/supply.yaml"),
                "vessel YAML (M, D for the controller model)",
                read_only=True,
                check=check_file,
            ),
            ParamSpec(
                "thrusters_file",
                installed_config("thrusters/azimuths.yaml"),
                "thruster YAML (allocation: positions, max thrust)",
                read_only=True,
                check=check_file,
            ),
            ParamSpec(
                "sensors_file",
                installed_config("sensors/pb200.yaml"),
                "sensors YAML (GPS datum of the local NED frame)",
                read_only=True,
                check=check_file,
            ),
            ParamSpec(
                "controller_file",
                installed_config(self.CONTROLLER_FILE),
                "controller YAML: defaults of the weights/gains below",
                read_only=True,
                check=check_file,
            ),
        ]
        files = declare_parameters(self, file_specs)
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

        common = [
            ParamSpec(
                "control_period_s",
                float(self.file_params.dt),
                "control period (sim s); default from controller_file",
                range=(0.01, 10.0),
                read_only=True,
            ),
            # Off by default: a fix that loses the race to the gyro sample of its instant is
            # then fused a cycle later (0.1 s of GPS latency, harmless to a DP loop); on, the
            # fix is fused at its own instant as in the batch simulator, but a fix later than
            # the next gyro sample delays that instant's command by a period (once in 1200
            # cycles at rtf 20 in bench/graph_rtf.py).
            ParamSpec(
                "wait_for_gps_fix",
                False,
                "at an instant of the GPS grid (sensors_file rate), compute the cycle when the fix "
                "of that instant has arrived too, not only the gyro sample (at most until the next "
                "gyro sample), so the fix is fused at its own instant as in the batch simulator",
            ),
            ParamSpec(
                "sensor_timeout_s",
                2.0,
                "WARN on /diagnostics when the newest GPS or gyro reading is older than this (sim s)",
                range=(0.01, 3600.0),
            ),
            ParamSpec(
                "anemometer_frame_id",
                FRAME_ANEMOMETER,
                "frame of the apparent wind (axes aligned with base_link, FLU); wind in another "
                "frame is dropped, since it cannot be rotated into the body frame without tf",
                read_only=True,
            ),
        ]
        try:
            self._weight_specs = self.weight_specs(self.file_params)
        except ValueError as exc:
            raise StartupError(f"{self.get_name()}: {files['controller_file']}: {exc}") from None
        self.values = declare_parameters(self, [*common, *self._weight_specs])
        self.dt = self.values["control_period_s"]
        try:
            params = self.params_from_values(self.values)
            self.controller = self.make_controller(self._M, self._D, params)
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

        # frame_id checked on every sensor topic (issue 11): a heading in another frame is dropped
        gps_check, imu_check = (
            lambda m: validate.validate_navsatfix(m, FRAME_GPS),
            lambda m: validate.validate_imu(m, FRAME_IMU),
        )
        validated_subscription(self, TOPICS.gps, gps_check, self._on_gps, self.diagnostics)
        validated_subscription(self, TOPICS.imu, imu_check, self._on_gyro, self.diagnostics)
        validated_subscription(
            self,
            TOPICS.apparent_wind,
            lambda msg: validate.validate_vector3(msg, self.values["anemometer_frame_id"]),
            self._on_wind,
            self.diagnostics,
        )
        validated_subscription(
            self, TOPICS.setpoint, validate.validate_pose, self._on_setpoint, self.diagnostics
        )
        self.pub_cmd = TOPICS.command.publisher(self)
        self.pub_est = TOPICS.estimate.publisher(self)
        self.pub_tau = TOPICS.tau.publisher(self)
        self.pub_setpoint = TOPICS.active_setpoint.publisher(self)
        self._published_setpoint: np.ndarray | None = None
        self._timer = self.create_timer(self.dt / 4.0, self._on_timer)
        register_update_checks(self, [*file_specs, *common, *self._weight_specs], self._on_update)
        self.add_on_set_parameters_callback(self._check_design)
        self.sensor_timeout = self.values["sensor_timeout_s"]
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
        if self._waiting_gps:  # the instant waiting for this fix has its gyro sample: go
            self._run_due(self._gyro_time)

    def _on_gyro(self, msg: Imu) -> None:
        psi, _ = convert.parse_imu(msg)
        t = stamp_to_sec(msg.header.stamp)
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
        now = sim_now(self)
        # The gyro sample of an instant normally triggers it; only when it is two periods
        # overdue in sim time AND has not come for FALLBACK_WALL_S of wall time (a gyro
        # dropout or failure, not a busy CPU delaying its delivery) is the instant
        # computed without it.
        if self.next_tick is not None and now >= self.next_tick + 2.0 * self.dt:
            wall = time.monotonic()
            if self._overdue_since is None:
                self._overdue_since = wall
            elif wall - self._overdue_since >= FALLBACK_WALL_S:
                self.fallback_cycles += 1
                self._cycle(self.next_tick, late=True)
        else:
            self._overdue_since = None
        stale = [
            n
            for n, t in (("GPS", self._gps_time), ("gyro", self._gyro_time))
            if now - t > self.sensor_timeout
        ]
        if stale and self.next_tick is not None:
            self.diagnostics.warn(f"no recent {' and '.join(stale)} reading: dead reckoning")

    # -- control cycle ------------------------------------------------------------------
    def _cycle(self, t: float, late: bool) -> None:
        self.next_tick = t + self.dt
        self._overdue_since = None
        w0 = time.perf_counter()
        gps, gyro, wind = self._gps_new, self._gyro_new, self._wind_new
        self._gps_new = self._gyro_new = self._wind_new = None
        try:
            out = self.cycle.run(gps, gyro, wind)
        except (ValueError, FloatingPointError) as exc:
            self.diagnostics.error(f"controller step failed: {exc}")
            return
        if out is None:  # the estimator has not started: no command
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
        if not late:
            d.ok("holding" if not out.saturated else "holding, thrusters saturated")
