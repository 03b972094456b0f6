"""Run-time parameters of the controller nodes (``lqg_controller``, ``pid_controller``).

The tables the common body (:mod:`dp_controller.controller_node`) declares: the files
it reads, the timing and status settings every controller has, the wind feed-forward's
and the shared estimator's wave model; the weights and gains of each controller are its
own module's.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from dp_core.estimator_params import DOF, EstimatorParams, WaveModelParams
from dp_core.feedforward import WindFeedForwardParams
from dp_core.gating import FREEZE_SAMPLES_NOISY
from dp_interfaces.frames import FRAME_ANEMOMETER
from dp_runtime.node import stamp_specs
from dp_runtime.params import ParamSpec, check_file, installed_config

__all__ = [
    "DOF",
    "common_specs",
    "estimator_from_values",
    "file_specs",
    "wave_model_specs",
    "wind_feedforward_from_values",
    "wind_feedforward_specs",
]

# wave model of the estimator: WF motion standard deviation per DOF (unit suffix, SI -> unit)
_WAVE_STD = (("m", 1.0), ("m", 1.0), ("deg", 180.0 / math.pi))


def file_specs(controller_file: str) -> list[ParamSpec]:
    """The files a controller node reads; ``controller_file`` (relative to the installed
    config) is the default of its controller YAML."""
    return [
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
            installed_config(controller_file),
            "controller YAML: defaults of the weights/gains below",
            read_only=True,
            check=check_file,
        ),
    ]


def common_specs(control_period_s: float) -> list[ParamSpec]:
    """Timing, outage and gating parameters of every controller node;
    ``control_period_s`` (s) is the controller file's period."""
    return [
        ParamSpec(
            "control_period_s",
            float(control_period_s),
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
            "sensor_error_s",
            30.0,
            "ERROR on /diagnostics when the newest GPS or gyro reading is older than this (sim s): "
            "dead reckoning for that long no longer holds the position",
            range=(0.01, 3600.0),
        ),
        ParamSpec(
            "takeover",
            True,
            "started while the thrusters push (a restart on station): start from their actual "
            "state (/dp/thrusters/state), bumplessly, instead of from zero thrust",
            read_only=True,
        ),
        ParamSpec(
            "freeze_samples",
            FREEZE_SAMPLES_NOISY,
            "identical consecutive GPS fixes (or headings) taken as a frozen sensor output and "
            "rejected until the reading changes (0 = off, for noise-free sensors that repeat "
            "readings legitimately; else >= 2); dp_core.gating",
            range=(0, 1000),
            read_only=True,
        ),
        *stamp_specs("sensor reading or thruster state"),
        ParamSpec(
            "anemometer_frame_id",
            FRAME_ANEMOMETER,
            "frame of the apparent wind (axes aligned with base_link, FLU); wind in another "
            "frame is dropped, since it cannot be rotated into the body frame without tf",
            read_only=True,
        ),
    ]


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


def wave_model_specs(estimator: EstimatorParams) -> list[ParamSpec]:
    """Parameters of the estimator's linear wave model (wave filtering), defaults from the
    file; none when the file has no ``wave_model`` (switching it on or off would change the
    estimator's state dimension)."""
    wm = estimator.wave_model
    if wm is None:
        return []
    specs = [
        ParamSpec(
            "wave_peak_frequency_rad_s",
            float(wm.peak_frequency),
            "peak frequency omega0 of the estimator's linear wave model (wave filtering)",
            range=(0.05, 5.0),
        ),
        ParamSpec(
            "wave_damping",
            float(wm.damping),
            "relative damping of the linear wave model",
            range=(0.01, 1.0),
        ),
    ]
    for dof, (u, f), value in zip(DOF, _WAVE_STD, wm.motion_std):
        specs.append(
            ParamSpec(
                f"wave_motion_std_{dof}_{u}",
                float(value * f),
                "standard deviation of the first-order wave motion in the estimator's wave model",
                range=(1e-4, 100.0),
            )
        )
    return specs


def estimator_from_values(estimator: EstimatorParams, values: dict[str, Any]) -> EstimatorParams:
    """The file's estimator with the wave model of the parameter values (as it is without one)."""
    if estimator.wave_model is None:
        return estimator
    std = np.array([values[f"wave_motion_std_{dof}_{u}"] / f for dof, (u, f) in zip(DOF, _WAVE_STD)])
    wm = WaveModelParams(values["wave_peak_frequency_rad_s"], values["wave_damping"], std)
    return dataclasses.replace(estimator, wave_model=wm)
