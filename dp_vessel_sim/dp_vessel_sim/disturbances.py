"""``disturbances`` node: wind, wave and current loads on the vessel (thesis 2.2).

Builds the scenario's environment with dp_core (same seed, same realisation as
the batch simulator) and publishes four body-frame wrenches computed from the
newest ground-truth odometry, each at its own rate of sim time (the current is
not among them: the plant applies it inside every step through the relative
velocity, :mod:`dp_core.plant`):

- ``/dp/disturbance/waves`` (``waves_rate_hz``, default 10 Hz): first-order wave
  force, which the plant turns into the wave-frequency motion
  (:mod:`dp_core.wave_motion`); it has periods down to 3-4 s, so it needs the
  plant's full odometry rate;
- ``/dp/disturbance/wave_drift`` (``wave_drift_rate_hz``, default 2 Hz): the
  second-order mean and slowly varying wave drift, which acts on the
  low-frequency model with the wind and current; its energy is at the
  wave-group periods of tens of seconds to minutes;
- ``/dp/disturbance/wind`` (``wind_rate_hz``, default 2 Hz): eq. 23-25 with the
  relative wind (gusts, slowly varying mean and direction); the gust spectrum's
  energy is at periods of tens of seconds;
  the wind field itself goes out with it on ``/dp/environment/wind`` (air velocity
  over ground, map ENU, ground truth for the ``anemometer`` sensor node; scaled by
  the square root of the start-up ramp, so that a load computed from it ramps
  like the wind load);
The plant holds each wrench until the next (zero-order hold).

The slower wind and drift streams are a choice for the graph's speed: every
message costs each of its subscribers a DDS delivery, and those, not the
physics, bound the real-time factor on a small machine. Set all three to the
odometry rate to come closest to the batch simulator, which evaluates the
environment at every plant step.

Where the waves are evaluated: force RAOs and drift coefficients belong to the
vessel's mean position and heading, not to the pose including the wave-frequency
motion (evaluating the wave field at the moving pose adds a spurious second-order
force, about 0.3 m of mean surge offset in exp5), so the wave loads are evaluated at
the low-frequency pose of ``/dp/vessel/odom_lf``, as in the batch simulator.  The
wind acts on the total motion (``/dp/vessel/odom``), as there.

Timing: a wrench is computed when a ground-truth odometry sample arrives whose
stamp reaches the next instant of its grid (with the newest low-frequency state,
which the plant publishes just before it) (every 1/rate of sim time), and is
stamped with that sample's time, so the loads are exactly as fresh as the
plant's state and the rates are exact whatever the wall-clock load.  A sim-time
watchdog reports stale or missing odometry (``odom_timeout_s``) on ``/diagnostics``.

Run::

    ros2 run dp_vessel_sim disturbances --ros-args --params-file config/nodes/disturbances.yaml
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.node import Node

from dp_core.config import ConfigError
from dp_core.environment import Environment
from dp_core.simulate import Scenario
from dp_interfaces import convert, validate
from dp_interfaces.frames import stamp_to_sec
from dp_interfaces.topics import TOPICS
from dp_runtime.diagnostics import Diagnostics
from dp_runtime.node import next_grid_instant, prefer_sim_time, run_node, sim_now, validated_subscription
from dp_runtime.params import (
    ParamSpec,
    StartupError,
    check_file,
    declare_parameters,
    installed_config,
    register_update_checks,
)

__all__ = ["DisturbanceNode", "main"]

PACKAGE = "dp_vessel_sim"
DEFAULT_SCENARIO = "scenarios/exp6_full_environment_noise.yaml"


def _specs() -> list[ParamSpec]:
    return [
        ParamSpec(
            "scenario_file",
            installed_config(DEFAULT_SCENARIO),
            "scenario YAML whose environment: section (current, wind, waves) is simulated",
            read_only=True,
            check=check_file,
        ),
        ParamSpec(
            "seed",
            -1,
            "seed of the wind and wave realisation (-1 = the scenario's seed)",
            range=(-1, 2**31 - 1),
            read_only=True,
        ),
        *(
            ParamSpec(
                f"{name}_rate_hz",
                rate,
                f"/dp/disturbance/{name} rate (sim Hz); at most the plant's odometry rate, which triggers it",
                range=(0.1, 200.0),
            )
            for name, rate in DEFAULT_RATES_HZ.items()
        ),
        ParamSpec(
            "odom_timeout_s",
            1.0,
            "no output when the newest odometry is older than this (sim s)",
            range=(0.001, 3600.0),
        ),
    ]


#: Default publishing rate of each wrench (sim Hz); see the module docstring.
DEFAULT_RATES_HZ = {"waves": 10.0, "wave_drift": 2.0, "wind": 2.0}


class DisturbanceNode(Node):
    """The environment node (name ``disturbances``); see the module docstring."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("disturbances", **node_kwargs)
        prefer_sim_time(self)
        self._specs = _specs()
        p = declare_parameters(self, self._specs)
        try:
            sc = Scenario.load(p["scenario_file"])
            seed = sc.seed if p["seed"] < 0 else p["seed"]
            self.environment = Environment.from_section(
                sc.environment, sc.params["vessel"], seed, parts=("wind", "waves")
            )
        except ConfigError as exc:
            raise StartupError(f"{self.get_name()}: {exc}") from None
        self.odom_timeout = p["odom_timeout_s"]
        self._truth: tuple[float, np.ndarray, np.ndarray] | None = None
        self._lf: tuple[float, np.ndarray, np.ndarray] | None = None  # newest low-frequency state
        self.published = 0

        self.diagnostics = Diagnostics(self, "environment")
        self.pubs = {name: getattr(TOPICS, name).publisher(self) for name in DEFAULT_RATES_HZ}
        self.pub_air = TOPICS.environment_wind.publisher(self)
        validated_subscription(self, TOPICS.odom, validate.validate_odometry, self._on_odom, self.diagnostics)
        validated_subscription(
            self,
            TOPICS.odom_lf,
            validate.validate_odometry,
            self._on_odom_lf,
            self.diagnostics,
        )
        self.period = {name: 1.0 / p[f"{name}_rate_hz"] for name in DEFAULT_RATES_HZ}
        self._next_t = dict.fromkeys(DEFAULT_RATES_HZ, -math.inf)
        self._timer = self.create_timer(0.5, self._on_timer)  # sim-time watchdog
        register_update_checks(self, self._specs, self._on_update)
        self.diagnostics.warn(f"no odometry yet on {TOPICS.odom.name}")

    def _on_odom_lf(self, msg: Odometry) -> None:
        eta, nu = convert.parse_odometry(msg)
        self._lf = (stamp_to_sec(msg.header.stamp), eta, nu)

    def _on_odom(self, msg: Odometry) -> None:
        eta, nu = convert.parse_odometry(msg)
        t = stamp_to_sec(msg.header.stamp)
        self._truth = (t, eta, nu)
        lf = self._lf
        if lf is None or t - lf[0] > self.odom_timeout:
            self.diagnostics.warn("no fresh low-frequency state on /dp/vessel/odom_lf: not publishing")
            return
        due = [name for name, t_next in self._next_t.items() if t + 1e-6 >= t_next]
        if due:
            self._publish(t, eta, nu, lf[1], lf[2], due)
            for name in due:
                # Next instant on the grid of the period (no drift, no double publication).
                period = self.period[name]
                self._next_t[name] = next_grid_instant(t, period)

    def _on_update(self, changed: dict[str, Any]) -> None:
        for name in DEFAULT_RATES_HZ:
            if f"{name}_rate_hz" in changed:
                self.period[name] = 1.0 / changed[f"{name}_rate_hz"]
        if "odom_timeout_s" in changed:
            self.odom_timeout = changed["odom_timeout_s"]

    def _on_timer(self) -> None:
        t = sim_now(self)
        if self._truth is None:
            return
        t_odom = self._truth[0]
        if t - t_odom > self.odom_timeout:
            self.diagnostics.warn(f"odometry is {t - t_odom:.2f} s old: not publishing")

    def _publish(
        self, t: float, eta: np.ndarray, nu: np.ndarray, eta_lf: np.ndarray, nu_lf: np.ndarray, due: list[str]
    ) -> None:
        f = self.environment.forces(t, eta, nu, wave_eta=eta_lf)
        loads = {"wind": f.wind, "waves": f.waves_first, "wave_drift": f.waves_second}
        for name in due:
            if not np.all(np.isfinite(loads[name])):
                self.diagnostics.error(f"non-finite {name} load at t = {t:.2f} s: not published")
                return
        for name in due:
            self.pubs[name].publish(convert.wrench_msg(loads[name], t))
        if "wind" in due:
            self.pub_air.publish(convert.air_velocity_msg(self.environment.air_velocity_ned(t), t))
        self.published += 1
        self.diagnostics.ok("publishing")
        self.diagnostics.set_value("published", self.published)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run dp_vessel_sim disturbances``."""
    return run_node(DisturbanceNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
