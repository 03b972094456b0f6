"""``gyro`` node: gyrocompass heading (sensor_msgs/Imu) from the ground truth (thesis 2.2.4).

Subscribes ``/dp/vessel/odom`` (plant ground truth), samples the heading at
``rate_hz`` on sim time with :class:`dp_core.sensors.Gyro` (white noise of
``sigma_deg``, bias and dropouts from the sensors file) and publishes
``/dp/sensors/gyro/imu``: orientation = the ENU yaw quaternion of the
measured heading, ``orientation_covariance`` diag(UNUSED_VARIANCE,
UNUSED_VARIANCE, sigma^2) (rad^2).  With ``rate_of_turn`` (default: when the
sensors file gives a ``rate_of_turn_sigma``) the rate of turn, with white noise of
``rate_of_turn_sigma_deg_s``, is ``angular_velocity.z`` (FLU) with the covariance
diag(UNUSED_VARIANCE, UNUSED_VARIANCE, sigma_rate^2); otherwise the angular
velocity is unknown.  Linear acceleration is unknown (``covariance[0] = -1``,
REP-145).  The covariances state the rated accuracies also when
``noise_enabled`` is false.

Run::

    ros2 run dp_sensors gyro --ros-args --params-file config/nodes/gyro.yaml
    python -m dp_runtime.process run dp_sensors gyro --params-file config/nodes/gyro.yaml
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from sensor_msgs.msg import Imu

from dp_core.sensors import Gyro, SensorParams, sensor_seed
from dp_interfaces import convert
from dp_interfaces.frames import FRAME_IMU
from dp_interfaces.topics import TOPICS
from dp_runtime.node import run_node
from dp_runtime.params import ParamSpec
from dp_sensors.sensor_node import SensorNode

__all__ = ["GyroNode", "main"]


class GyroNode(SensorNode):
    """Gyrocompass node (node name ``gyro``)."""

    NODE_NAME = "gyro"
    TOPIC = TOPICS.imu
    MSG_TYPE = Imu
    DEFAULT_SEED = sensor_seed(0, "gyro")  # the stream of scenario seed 0
    DEFAULT_FRAME = FRAME_IMU
    ODOM_TIMEOUT_S = 0.5

    def model_specs(self, file_params: SensorParams) -> list[ParamSpec]:
        gyro = file_params.gyro
        return [
            ParamSpec(
                "rate_hz",
                float(gyro.rate_hz),
                "heading rate (Hz), default from sensors_file",
                range=(0.01, 100.0),
            ),
            ParamSpec(
                "sigma_deg",
                float(math.degrees(gyro.sigma)),
                "1-sigma heading noise (deg; radians inside), default from sensors_file",
                range=(0.0, 90.0),
            ),
            ParamSpec(
                "rate_of_turn",
                gyro.rate_sigma is not None,
                "send the rate of turn in angular_velocity.z, default: the sensors_file gives its sigma",
            ),
            ParamSpec(
                "rate_of_turn_sigma_deg_s",
                float(math.degrees(gyro.rate_sigma if gyro.rate_sigma is not None else math.radians(0.1))),
                "1-sigma rate-of-turn noise (deg/s; rad/s inside), default from sensors_file",
                range=(0.0, 10.0),
            ),
            ParamSpec(
                "noise_enabled",
                bool(gyro.enabled_noise),
                "add the random noise (false: ideal heading, covariance still from sigma_deg)",
            ),
        ]

    def build_model(self, values: dict[str, Any]) -> Gyro:
        params = replace(
            self.file_params.gyro,
            rate_hz=values["rate_hz"],
            sigma=math.radians(values["sigma_deg"]),
            enabled_noise=values["noise_enabled"],
            rate_sigma=math.radians(values["rate_of_turn_sigma_deg_s"]) if values["rate_of_turn"] else None,
        )
        return Gyro(params, values["seed"])

    def sample(self, t: float, eta: np.ndarray, nu: np.ndarray) -> Imu | None:
        reading = self.model.measure(t, float(eta[2]), float(nu[2]))  # nu: body FRD, r = NED yaw rate
        if reading is None:
            return None
        if self.faults and not self.faults.wrong_frame(t):  # dp_core.faults, as the batch
            psi = self.faults.heading(t, reading.psi)
            if psi is None:
                return None
            reading = reading._replace(psi=psi)
        sigma = math.radians(self.values["sigma_deg"])
        rate_sigma = (
            math.radians(self.values["rate_of_turn_sigma_deg_s"]) if reading.rate is not None else None
        )
        return convert.imu_msg(
            reading.psi,
            sigma,
            t,
            frame_id=self.frame_id(t),
            rate_ned=reading.rate,
            sigma_rate=rate_sigma,
        )


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of the ``gyro`` executable."""
    return run_node(GyroNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
