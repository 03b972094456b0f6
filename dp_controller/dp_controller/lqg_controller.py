"""``lqg_controller`` node: the thesis' LQG DP controller (chapter 3) on ROS.

A thin wrapper of :class:`dp_core.lqg.LQGController` (see
:mod:`dp_controller.controller_node` for topics and timing).  The LQR weights
are exposed as Bryson limits (Q = 1/max^2, R = 1/max_force^2,
Qi = 1/(max_error * integral_time)^2), defaults from ``controller_file``;
changing any of them at run time re-designs the controller (an update whose
design fails is rejected with the reason).  If the estimator has a wave model (wave
filtering), its peak frequency, damping and WF motion standard deviations are
parameters too, as on the PID node (:func:`dp_controller.node_params.wave_model_specs`).
With a ``reference_filter`` in the file, its natural frequencies are parameters
``ref_omega_{dof}_rad_s`` (as the PID node's); the damping comes from the file.
The wind feed-forward (:mod:`dp_core.feedforward`) is set by
``wind_feedforward_gain`` (0 = off) and ``wind_feedforward_filter_s``; its wind-load
model (Blendermann row, centroid) comes from the controller file.

Run::

    ros2 run dp_controller lqg_controller --ros-args --params-file config/nodes/lqg_controller.yaml
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from dp_controller.controller_node import ControllerNode
from dp_controller.node_params import (
    DOF,
    estimator_from_values,
    wave_model_specs,
    wind_feedforward_from_values,
    wind_feedforward_specs,
)
from dp_core.lqg import LQGController, LQGParams, bryson, load_lqg
from dp_runtime.node import run_node
from dp_runtime.params import ParamSpec

__all__ = ["LqgControllerNode", "main"]

# (parameter stem, unit suffix per DOF, SI -> parameter unit factor per DOF, range)
_LIMITS = (
    ("max_error", ("m", "m", "deg"), (1.0, 1.0, 180.0 / math.pi), (1e-3, 1e3)),
    ("max_velocity", ("m_s", "m_s", "deg_s"), (1.0, 1.0, 180.0 / math.pi), (1e-4, 1e2)),
    ("max_force", ("n", "n", "nm"), (1.0, 1.0, 1.0), (1.0, 1e10)),
)


def _names(stem: str, units: tuple[str, ...]) -> list[str]:
    return [f"{stem}_{dof}_{u}" for dof, u in zip(DOF, units)]


class LqgControllerNode(ControllerNode):
    """LQG controller node (name ``lqg_controller``)."""

    NODE_NAME = "lqg_controller"
    CONTROLLER_FILE = "controller/lqg.yaml"

    def load_file(self, path: str) -> LQGParams:
        return load_lqg(path)

    def weight_specs(self, p: LQGParams) -> list[ParamSpec]:
        # Bryson limits back from the weights: max = 1/sqrt(weight).
        limits = {
            "max_error": 1.0 / np.sqrt(p.Q[:3]),
            "max_velocity": 1.0 / np.sqrt(p.Q[3:]),
            "max_force": 1.0 / np.sqrt(p.R),
        }
        specs = []
        for stem, units, factors, rng in _LIMITS:
            for name, value, f in zip(_names(stem, units), limits[stem], factors):
                specs.append(
                    ParamSpec(
                        name, float(value * f), f"LQR Bryson limit {name} (Q or R = 1/limit^2)", range=rng
                    )
                )
        t_int = 1.0 / (np.sqrt(p.Qi) * limits["max_error"])
        for dof, value in zip(DOF, t_int):
            specs.append(
                ParamSpec(
                    f"integral_time_{dof}_s",
                    float(value),
                    "integral weight Qi = 1/(max_error * integral_time)^2 (eq. 36)",
                    range=(0.1, 1e5),
                )
            )
        specs.append(ParamSpec("integral", bool(p.integral), "integral action (eq. 35-38)"))
        specs.append(ParamSpec("anti_windup", bool(p.anti_windup), "conditional integration when saturated"))
        specs += wind_feedforward_specs(p.wind_feedforward)
        if p.reference_omega is not None:
            for dof, value in zip(DOF, p.reference_omega):
                specs.append(
                    ParamSpec(
                        f"ref_omega_{dof}_rad_s",
                        float(value),
                        "natural frequency of the set-point reference filter (dp_core.reference)",
                        range=(1e-4, 10.0),
                    )
                )
        specs += wave_model_specs(p.estimator)
        return specs

    def params_from_values(self, v: dict[str, Any]) -> LQGParams:
        lim = {}
        for stem, units, factors, _ in _LIMITS:
            lim[stem] = np.array([v[n] / f for n, f in zip(_names(stem, units), factors)])
        t_int = np.array([v[f"integral_time_{dof}_s"] for dof in DOF])
        estimator = estimator_from_values(self.file_params.estimator, v)
        ref_omega = self.file_params.reference_omega
        if ref_omega is not None:
            ref_omega = np.array([v[f"ref_omega_{dof}_rad_s"] for dof in DOF])
        return dataclasses.replace(
            self.file_params,
            reference_omega=ref_omega,
            wind_feedforward=wind_feedforward_from_values(self.file_params.wind_feedforward, v),
            estimator=estimator,
            Q=bryson(np.concatenate([lim["max_error"], lim["max_velocity"]])),
            R=bryson(lim["max_force"]),
            Qi=bryson(lim["max_error"] * t_int),
            integral=v["integral"],
            anti_windup=v["anti_windup"],
            dt=v["control_period_s"],
        )

    def make_controller(self, M: np.ndarray, D: np.ndarray, params: LQGParams) -> LQGController:
        return LQGController(M, D, params, windage=self.vessel_params)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run dp_controller lqg_controller``."""
    return run_node(LqgControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
