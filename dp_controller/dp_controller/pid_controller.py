"""``pid_controller`` node: nonlinear MIMO PID baseline (Fossen), drop-in for ``lqg_controller``.

A thin wrapper of :class:`dp_core.pid.PIDController` with the same topics,
timing and parameter style as the LQG node (:mod:`dp_controller.controller_node`).
Tunable at run time (the gains are re-derived): closed-loop bandwidth and
relative damping per DOF, integral time per DOF, reference-filter natural
frequency, and the shared estimator's wave model as on the LQG node; defaults from
``controller_file`` (``config/controller/pid.yaml``).

Run::

    ros2 run dp_controller pid_controller --ros-args --params-file config/nodes/pid_controller.yaml
"""

from __future__ import annotations

import dataclasses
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
from dp_core.pid import PIDController, PIDParams, load_pid
from dp_runtime.node import run_node
from dp_runtime.params import ParamSpec

__all__ = ["PidControllerNode", "main"]

# (dataclass field, parameter stem, unit suffix, range)
_FIELDS = (
    ("bandwidth", "bandwidth", "rad_s", (1e-4, 10.0)),
    ("zeta", "zeta", "", (0.05, 5.0)),
    ("integral_time", "integral_time", "s", (0.1, 1e5)),
    ("ref_omega", "ref_omega", "rad_s", (1e-4, 10.0)),
)


def _name(stem: str, dof: str, unit: str) -> str:
    return f"{stem}_{dof}_{unit}" if unit else f"{stem}_{dof}"


class PidControllerNode(ControllerNode):
    """PID controller node (name ``pid_controller``)."""

    NODE_NAME = "pid_controller"
    CONTROLLER_FILE = "controller/pid.yaml"

    def load_file(self, path: str) -> PIDParams:
        return load_pid(path)

    def weight_specs(self, p: PIDParams) -> list[ParamSpec]:
        specs = []
        for field, stem, unit, rng in _FIELDS:
            for dof, value in zip(DOF, np.asarray(getattr(p, field), dtype=float)):
                specs.append(
                    ParamSpec(_name(stem, dof, unit), float(value), f"PID {field} ({dof})", range=rng)
                )
        specs.append(ParamSpec("integral", bool(p.integral), "integral action"))
        specs.append(ParamSpec("anti_windup", bool(p.anti_windup), "conditional integration when saturated"))
        specs += wind_feedforward_specs(p.wind_feedforward)
        specs += wave_model_specs(p.estimator)
        return specs

    def params_from_values(self, v: dict[str, Any]) -> PIDParams:
        arrays = {
            field: np.array([v[_name(stem, dof, unit)] for dof in DOF]) for field, stem, unit, _ in _FIELDS
        }
        return dataclasses.replace(
            self.file_params,
            **arrays,
            wind_feedforward=wind_feedforward_from_values(self.file_params.wind_feedforward, v),
            estimator=estimator_from_values(self.file_params.estimator, v),
            integral=v["integral"],
            anti_windup=v["anti_windup"],
            dt=v["control_period_s"],
        )

    def make_controller(self, M: np.ndarray, D: np.ndarray, params: PIDParams) -> PIDController:
        return PIDController(M, D, params, windage=self.vessel_params)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run dp_controller pid_controller``."""
    return run_node(PidControllerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
