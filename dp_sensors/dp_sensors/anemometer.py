"""``anemometer`` node: apparent wind at the mast (geometry_msgs/Vector3Stamped).

The PB200 of the thesis (2.2.4) is a weather station: besides position and heading
it measures the apparent (relative) wind, which the LQG controller's wind
feed-forward uses (:mod:`dp_core.feedforward`).  The node subscribes
``/dp/vessel/odom`` (plant ground truth: heading and body velocity) and
``/dp/environment/wind`` (the wind field's air velocity over ground, from the
``disturbances`` node), samples at ``rate_hz`` on sim time with
:class:`dp_core.sensors.Anemometer` (white noise: ``sigma_speed_percent`` of the
speed, ``sigma_direction_deg`` on the angle) and publishes
``/dp/sensors/anemometer/wind``: the velocity of the air relative to the vessel in
``anemometer_link`` (axes of base_link, FLU), m/s.  A head wind is ``x < 0``, a
wind from port ``y < 0``.

No sample is taken while the newest wind field is older than ``wind_timeout_s``
(it comes at the disturbances node's wind rate); that is reported on
``/diagnostics``.

Run::

    ros2 run dp_sensors anemometer --ros-args --params-file config/nodes/anemometer.yaml
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from geometry_msgs.msg import Vector3Stamped

from dp_core.environment.wind import Wind
from dp_core.sensors import Anemometer, SensorParams, sensor_seed
from dp_interfaces import convert, frames, validate
from dp_interfaces.frames import FRAME_ANEMOMETER, FRAME_MAP
from dp_interfaces.topics import TOPICS
from dp_runtime.node import run_node, validated_subscription
from dp_runtime.params import ParamSpec
from dp_sensors.sensor_node import SensorNode

__all__ = ["AnemometerNode", "main"]

WIND_TOPIC = TOPICS.environment_wind.name


class AnemometerNode(SensorNode):
    """Anemometer node (node name ``anemometer``)."""

    NODE_NAME = "anemometer"
    TOPIC = TOPICS.apparent_wind
    MSG_TYPE = Vector3Stamped
    DEFAULT_SEED = sensor_seed(0, "anemometer")  # the stream of scenario seed 0
    DEFAULT_FRAME = FRAME_ANEMOMETER
    ODOM_TIMEOUT_S = 1.0

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__(**node_kwargs)
        self._air: tuple[float, np.ndarray] | None = None  # (stamp s, [V_n, V_e])
        validated_subscription(
            self,
            TOPICS.environment_wind,
            lambda msg: validate.validate_vector3(msg, FRAME_MAP),
            self._on_wind,
            self.diagnostics,
        )

    def model_specs(self, file_params: SensorParams) -> list[ParamSpec]:
        a = file_params.anemometer
        return [
            ParamSpec(
                "rate_hz",
                float(a.rate_hz),
                "apparent-wind rate (Hz), default from sensors_file",
                range=(0.01, 100.0),
            ),
            ParamSpec(
                "sigma_speed_percent",
                float(100.0 * a.sigma_speed_fraction),
                "1-sigma speed noise (% of the reading), default from sensors_file",
                range=(0.0, 99.0),
            ),
            ParamSpec(
                "sigma_direction_deg",
                float(math.degrees(a.sigma_direction)),
                "1-sigma noise on the relative wind angle (deg; radians inside), default from sensors_file",
                range=(0.0, 90.0),
            ),
            ParamSpec(
                "noise_enabled", bool(a.enabled_noise), "add the random noise (false: ideal apparent wind)"
            ),
            ParamSpec(
                "wind_timeout_s",
                2.0,
                "no sample when the newest wind field (/dp/environment/wind) is older than this (sim s)",
                range=(0.01, 3600.0),
            ),
        ]

    def build_model(self, values: dict[str, Any]) -> Anemometer:
        params = replace(
            self.file_params.anemometer,
            rate_hz=values["rate_hz"],
            sigma_speed_fraction=values["sigma_speed_percent"] / 100.0,
            sigma_direction=math.radians(values["sigma_direction_deg"]),
            enabled_noise=values["noise_enabled"],
        )
        return Anemometer(params, values["seed"])

    def _on_wind(self, msg: Vector3Stamped) -> None:
        self._air = (frames.stamp_to_sec(msg.header.stamp), convert.parse_air_velocity(msg))

    def not_ready(self, t: float) -> str | None:
        if self._air is None:
            return f"no wind field yet on {WIND_TOPIC}: not sampling"
        age = t - self._air[0]
        if age > self.values["wind_timeout_s"]:
            return f"wind field on {WIND_TOPIC} is {age:.2f} s old: not sampling"
        return None

    def sample(self, t: float, eta: np.ndarray, nu: np.ndarray) -> Vector3Stamped | None:
        speed, angle = Wind.relative_wind_from_air(self._air[1], float(eta[2]), nu)
        reading = self.model.measure(t, speed, angle)
        if reading is None:
            return None
        return convert.apparent_wind_msg(reading.speed, reading.angle, t, frame_id=self.frame_id(t))


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of the ``anemometer`` executable."""
    return run_node(AnemometerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
