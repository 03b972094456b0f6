"""Common body of the sensor nodes: sample the ground truth on sim time, publish a reading.

A sensor node subscribes to the plant's ground truth ``/dp/vessel/odom``,
keeps the newest valid sample, and at its own rate (a timer on the node's
clock, sim time by default) hands the truth to a ``dp_core.sensors`` model
and publishes the reading stamped with the sim time of the measurement.
A sample is taken when an odometry message reaches the next instant of the
sensor's sampling grid (k / rate_hz of sim time), from that message's state
and stamped with its time, so the rate is exact and the reading is of the
state at its stamp (the sensor rate must not exceed the plant's odometry
rate).  A sim-time watchdog reports missing or stale odometry
(``odom_timeout_s``) as WARN on ``/diagnostics``.  Invalid odometry (non-finite,
wrong frame, ...) is dropped, counted and reported; it never reaches the
model.

Parameters common to all sensors: ``sensors_file`` (read-only; default the
installed ``share/dp_config/sensors/pb200.yaml``), ``rate_hz``,
``noise_enabled`` (defaults read from that file), ``seed`` and ``frame_id``
(read-only), ``odom_timeout_s``; subclasses add their noise level
(``sigma_m``, ``sigma_deg``).  ``rate_hz``, the noise level,
``noise_enabled`` and ``odom_timeout_s`` may be changed at run time; a
change of the noise model restarts its random stream from ``seed``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.node import Node

from dp_core.config import ConfigError
from dp_core.faults import WRONG_FRAME_ID, SensorFaults, load_faults
from dp_core.sensors import SensorParams, load_sensors
from dp_interfaces import convert, frames, validate
from dp_interfaces.topics import TOPICS, Topic
from dp_runtime.diagnostics import Diagnostics
from dp_runtime.node import next_grid_instant, prefer_sim_time, sim_now, validated_subscription
from dp_runtime.params import (
    ParamSpec,
    StartupError,
    check_file,
    declare_parameters,
    installed_config,
    register_update_checks,
)

__all__ = ["PACKAGE", "SensorNode"]

PACKAGE = "dp_sensors"
ODOM_TOPIC = TOPICS.odom.name
DEFAULT_SENSORS_FILE = "sensors/pb200.yaml"
_SEED_MAX = 2**31 - 1


class SensorNode(Node, ABC):
    """Base class of ``gps``, ``gyro`` and ``anemometer``; see the module docstring.

    Subclasses set :attr:`NODE_NAME`, :attr:`TOPIC`, :attr:`MSG_TYPE`,
    :attr:`DEFAULT_SEED`, :attr:`DEFAULT_FRAME`, and implement
    :meth:`model_specs`, :meth:`build_model` and :meth:`sample`.

    Parameters
    ----------
    **node_kwargs
        Passed to ``rclpy.node.Node`` (e.g. ``parameter_overrides``, ``context``).
    """

    NODE_NAME: str
    TOPIC: Topic
    MSG_TYPE: type
    DEFAULT_SEED: int
    DEFAULT_FRAME: str
    ODOM_TIMEOUT_S = 1.0

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__(self.NODE_NAME, **node_kwargs)
        prefer_sim_time(self)
        file_spec = ParamSpec(
            "sensors_file",
            installed_config(DEFAULT_SENSORS_FILE),
            "sensor noise model YAML (dp_core.sensors.load_sensors); default: the installed pb200.yaml",
            read_only=True,
            check=check_file,
        )
        values = declare_parameters(self, [file_spec])
        try:
            file_params = load_sensors(values["sensors_file"])
        except ConfigError as exc:
            raise StartupError(f"{self.get_name()}: {exc}") from None
        try:
            specs = [*self.model_specs(file_params), *self._common_specs()]
        except ValueError as exc:  # a file value outside the parameter's range
            raise StartupError(f"{self.get_name()}: {values['sensors_file']}: {exc}") from None
        values.update(declare_parameters(self, specs))
        # Faults of a scenario file (dp_core.faults), applied to this sensor's messages
        # exactly as the batch simulator applies them to its readings.
        try:
            faults = load_faults(values["faults_file"]) if values["faults_file"] else ()
        except ConfigError as exc:
            raise StartupError(f"{self.get_name()}: {exc}") from None
        self.faults = SensorFaults(faults, self.NODE_NAME)
        self.file_params = file_params
        self.values = values
        self.model = self._build(values)

        self.diagnostics = Diagnostics(self, "sensor")
        self.published = 0
        self.dropouts = 0
        self._truth: tuple[float, np.ndarray] | None = None  # (stamp s, eta)
        validated_subscription(
            self,
            TOPICS.odom,
            validate.validate_odometry,
            self._on_odometry,
            self.diagnostics,
        )
        self.publisher = self.TOPIC.publisher(self)
        self._next_t = -math.inf
        self._timer = self.create_timer(0.25, self._on_timer)  # sim-time watchdog
        register_update_checks(self, [file_spec, *specs], self._on_update)
        self.diagnostics.warn(f"no odometry yet on {ODOM_TOPIC}")

    # -- to implement ------------------------------------------------------------
    @abstractmethod
    def model_specs(self, file_params: SensorParams) -> list[ParamSpec]:
        """``rate_hz``, the noise level and ``noise_enabled``, defaults from the sensors file."""

    @abstractmethod
    def build_model(self, values: dict[str, Any]) -> Any:
        """The dp_core sensor model for the parameter ``values``."""

    @abstractmethod
    def sample(self, t: float, eta: np.ndarray, nu: np.ndarray) -> Any | None:
        """Measure the state ``eta, nu`` at sim time ``t``: the message to publish, or None (dropout)."""

    # -- machinery ---------------------------------------------------------------
    def _common_specs(self) -> list[ParamSpec]:
        return [
            ParamSpec(
                "seed",
                self.DEFAULT_SEED,
                "seed of the noise and dropout streams (default = dp_core.simulate's for scenario seed 0)",
                range=(0, _SEED_MAX),
                read_only=True,
            ),
            ParamSpec(
                "odom_timeout_s",
                self.ODOM_TIMEOUT_S,
                "no output when the newest ground-truth odometry is older than this (sim s)",
                range=(0.001, 3600.0),
            ),
            ParamSpec("frame_id", self.DEFAULT_FRAME, "frame_id of the published messages", read_only=True),
            ParamSpec(
                "faults_file",
                "",
                "scenario YAML whose faults: list (dp_core.faults) this sensor applies to its "
                "messages ('' = none)",
                read_only=True,
            ),
        ]

    def frame_id(self, t: float) -> str:
        """frame_id of a message stamped ``t``: the configured one, or a wrong one during a
        ``wrong_frame`` fault of this sensor's topic."""
        return WRONG_FRAME_ID if self.faults.wrong_frame(t) else self.values["frame_id"]

    def _build(self, values: dict[str, Any]) -> Any:
        try:
            return self.build_model(values)
        except ValueError as exc:
            raise StartupError(f"{self.get_name()}: {exc}") from None

    def _on_update(self, changed: dict[str, Any]) -> None:
        self.values.update(changed)
        if "rate_hz" in changed:
            self._next_t = -math.inf  # restart the sampling grid at the next odometry
        if set(changed) - {"odom_timeout_s"}:
            self.model = self.build_model(self.values)
        self.get_logger().info(f"parameters updated: {changed}")

    def _on_odometry(self, msg: Odometry) -> None:
        eta, nu = convert.parse_odometry(msg)
        t = frames.stamp_to_sec(msg.header.stamp)
        self._truth = (t, eta)
        # Sample when the ground truth reaches the next instant of the sensor's grid
        # (k / rate_hz of sim time): the reading is of the state at its own stamp, the
        # rate is exact whatever the wall-clock load, and no timer races the plant.
        if t + 1e-6 >= self._next_t:
            period = 1.0 / self.values["rate_hz"]
            self._next_t = next_grid_instant(t, period)
            self._publish_sample(t, eta, nu)

    def not_ready(self, t: float) -> str | None:
        """Why no sample can be taken at ``t`` (reported as WARN), or None; default: ready."""
        return None

    def _publish_sample(self, t: float, eta: np.ndarray, nu: np.ndarray) -> None:
        reason = self.not_ready(t)
        if reason is not None:
            self.diagnostics.warn(reason)
            return
        msg = self.sample(t, eta, nu)
        if msg is None:
            self.dropouts += 1
            self.diagnostics.set_value("dropouts", self.dropouts)
        else:
            self.publisher.publish(msg)
            self.published += 1
            self.diagnostics.set_value("published", self.published)
        self.diagnostics.ok(f"sampling at {self.values['rate_hz']:g} Hz")

    def _on_timer(self) -> None:
        """Sim-time watchdog: report missing or stale ground truth."""
        now = sim_now(self)
        if self._truth is None:
            self.diagnostics.warn(f"no odometry yet on {ODOM_TOPIC}")
            return
        age = now - self._truth[0]
        timeout = self.values["odom_timeout_s"]
        if abs(age) > timeout:
            self.diagnostics.warn(f"odometry stale: {age:.3g} s old (odom_timeout_s {timeout:g})")
