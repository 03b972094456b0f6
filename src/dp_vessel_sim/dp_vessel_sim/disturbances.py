"""``disturbances`` node: wind, wave and current loads on the vessel (thesis 2.2).

Builds the scenario's environment with dp_core (same seed, same realisation as
the batch simulator) and, at ``rate_hz`` of sim time, publishes three body-frame
wrenches computed from the newest ground-truth odometry:

- ``/dp/disturbance/wind``: eq. 23-25 with the relative wind (gusts, slowly
  varying mean and direction);
- ``/dp/disturbance/waves``: first-order wave force plus second-order drift;
- ``/dp/disturbance/current``: the extra damping and cross-flow drag due to the
  relative current (eq. 21), ``Vessel.current_load``; the plant itself runs in
  still water.

Timing: the wrenches are computed when a ground-truth odometry sample
arrives whose stamp reaches the next publishing instant (every 1/``rate_hz``
of sim time), and are stamped with that sample's time, so the loads are
exactly as fresh as the plant's state and the rate is exact whatever the
wall-clock load.  A sim-time watchdog reports stale or missing odometry
(``odom_timeout_s``) on ``/diagnostics``.

Run::

    ros2 run dp_vessel_sim disturbances --ros-args --params-file config/nodes/disturbances.yaml
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node

from dp_core.config import ConfigError
from dp_core.environment import Environment
from dp_core.simulate import PLANTS, Scenario
from dp_core.vessel import load_vessel
from dp_interfaces import convert, validate
from dp_interfaces.frames import stamp_to_sec
from dp_interfaces.node_util import (
    Diagnostics,
    ParamSpec,
    StartupError,
    check_file,
    declare_parameters,
    installed_config,
    prefer_sim_time,
    register_update_checks,
    run_node,
    sim_now,
    validated_subscription,
)
from dp_interfaces.topics import TOPICS

__all__ = ["DisturbanceNode", "main"]

PACKAGE = "dp_vessel_sim"
DEFAULT_SCENARIO = "scenarios/exp6_full_environment_noise.yaml"


def _specs() -> list[ParamSpec]:
    return [
        ParamSpec(
            "scenario_file",
            installed_config(PACKAGE, DEFAULT_SCENARIO),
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
        ParamSpec(
            "rate_hz",
            10.0,
            "wrench rate (sim Hz); at most the plant's odometry rate, which triggers it",
            range=(0.1, 200.0),
        ),
        ParamSpec(
            "odom_timeout_s",
            1.0,
            "no output when the newest odometry is older than this (sim s)",
            range=(0.001, 3600.0),
        ),
    ]


class DisturbanceNode(Node):
    """The environment node (name ``disturbances``); see the module docstring."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("disturbances", **node_kwargs)
        prefer_sim_time(self)
        self._specs = _specs()
        p = declare_parameters(self, self._specs)
        try:
            sc = Scenario.load(p["scenario_file"])
            vp = load_vessel(sc.files["vessel"])
            seed = sc.seed if p["seed"] < 0 else p["seed"]
            self.environment = Environment.from_section(sc.environment, vp, seed)
        except ConfigError as exc:
            raise StartupError(f"{self.get_name()}: {exc}") from None
        self.vessel = PLANTS[sc.plant](vp)
        self.odom_timeout = p["odom_timeout_s"]
        self._truth: tuple[float, np.ndarray, np.ndarray] | None = None
        self.published = 0

        self.diagnostics = Diagnostics(self, "environment")
        self.pubs = {
            name: self.create_publisher(
                WrenchStamped, f"/dp/disturbance/{name}", TOPICS[f"/dp/disturbance/{name}"].qos
            )
            for name in ("wind", "waves", "current")
        }
        validated_subscription(
            self, Odometry, "/dp/vessel/odom", validate.validate_odometry, self._on_odom, self.diagnostics
        )
        self.period = 1.0 / p["rate_hz"]
        self._next_t = -math.inf
        self._timer = self.create_timer(0.5, self._on_timer)  # sim-time watchdog
        register_update_checks(self, self._specs, self._on_update)
        self.diagnostics.warn("no odometry yet on /dp/vessel/odom")

    def _on_odom(self, msg: Odometry) -> None:
        eta, nu = convert.parse_odometry(msg)
        t = stamp_to_sec(msg.header.stamp)
        self._truth = (t, eta, nu)
        if t + 1e-6 >= self._next_t:
            self._publish(t, eta, nu)
            # Next instant on the grid of the period (no drift, no double publication).
            self._next_t = (math.floor(t / self.period + 1e-6) + 1) * self.period

    def _on_update(self, changed: dict[str, Any]) -> None:
        if "rate_hz" in changed:
            self.period = 1.0 / changed["rate_hz"]
        if "odom_timeout_s" in changed:
            self.odom_timeout = changed["odom_timeout_s"]

    def _on_timer(self) -> None:
        t = sim_now(self)
        if self._truth is None:
            return
        t_odom = self._truth[0]
        if t - t_odom > self.odom_timeout:
            self.diagnostics.warn(f"odometry is {t - t_odom:.2f} s old: not publishing")

    def _publish(self, t: float, eta: np.ndarray, nu: np.ndarray) -> None:
        f = self.environment.forces(t, eta, nu)
        current = self.vessel.current_load(eta, nu, f.current_ned)
        for name, tau in (("wind", f.wind), ("waves", f.waves), ("current", current)):
            if not np.all(np.isfinite(tau)):
                self.diagnostics.error(f"non-finite {name} load at t = {t:.2f} s: not published")
                return
        self.pubs["wind"].publish(convert.wrench_msg(f.wind, t))
        self.pubs["waves"].publish(convert.wrench_msg(f.waves, t))
        self.pubs["current"].publish(convert.wrench_msg(current, t))
        self.published += 1
        self.diagnostics.ok("publishing")
        self.diagnostics.set_value("published", self.published)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run dp_vessel_sim disturbances``."""
    return run_node(DisturbanceNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
