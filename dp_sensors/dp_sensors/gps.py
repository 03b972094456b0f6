"""``gps`` node: GPS fixes (sensor_msgs/NavSatFix) from the ground truth (thesis 2.2.4).

Subscribes ``/dp/vessel/odom`` (plant ground truth), samples it at ``rate_hz``
on sim time with :class:`dp_core.sensors.Gps` (white noise of ``sigma_m``
per horizontal axis, bias and dropouts from the sensors file) and publishes
``/dp/sensors/gps/fix``: latitude/longitude in degrees, altitude at the
datum height, ENU ``position_covariance`` diag(sigma_m^2, sigma_m^2,
UNUSED_VARIANCE) with ``COVARIANCE_TYPE_DIAGONAL_KNOWN``.  The covariance
states the receiver's rated accuracy ``sigma_m`` also when
``noise_enabled`` is false (ideal fixes for the noise-free experiments),
so a consumer's filter keeps a well-posed measurement model.

Run::

    ros2 run dp_sensors gps --ros-args --params-file config/nodes/gps.yaml
    python -m dp_runtime.process run dp_sensors gps --params-file config/nodes/gps.yaml
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from sensor_msgs.msg import NavSatFix

from dp_core.sensors import Gps, SensorParams, sensor_seed
from dp_interfaces import convert
from dp_interfaces.frames import FRAME_GPS
from dp_interfaces.topics import TOPICS
from dp_runtime.node import run_node
from dp_runtime.params import ParamSpec
from dp_sensors.sensor_node import SensorNode

__all__ = ["GpsNode", "main"]


class GpsNode(SensorNode):
    """GPS receiver node (node name ``gps``)."""

    NODE_NAME = "gps"
    TOPIC = TOPICS.gps
    MSG_TYPE = NavSatFix
    DEFAULT_SEED = sensor_seed(0, "gps")  # the stream of scenario seed 0
    DEFAULT_FRAME = FRAME_GPS
    ODOM_TIMEOUT_S = 1.0

    def model_specs(self, file_params: SensorParams) -> list[ParamSpec]:
        gps = file_params.gps
        return [
            ParamSpec(
                "rate_hz", float(gps.rate_hz), "fix rate (Hz), default from sensors_file", range=(0.01, 50.0)
            ),
            ParamSpec(
                "sigma_m",
                float(gps.sigma_horizontal),
                "1-sigma position noise per horizontal axis (m), default from sensors_file",
                range=(0.0, 100.0),
            ),
            ParamSpec(
                "noise_enabled",
                bool(gps.enabled_noise),
                "add the random noise (false: ideal fixes, covariance still from sigma_m)",
            ),
        ]

    def build_model(self, values: dict[str, Any]) -> Gps:
        params = replace(
            self.file_params.gps,
            rate_hz=values["rate_hz"],
            sigma_horizontal=values["sigma_m"],
            enabled_noise=values["noise_enabled"],
        )
        return Gps(params, values["seed"])

    def sample(self, t: float, eta: np.ndarray, nu: np.ndarray) -> NavSatFix | None:
        reading = self.model.measure(t, eta)
        if reading is None:
            return None
        lat, lon = reading.lat, reading.lon
        if self.faults and not self.faults.wrong_frame(t):  # dp_core.faults, as the batch
            p = self.faults.position(t, reading.north, reading.east)
            if p is None:
                return None
            if p != (reading.north, reading.east):
                lat, lon, _ = self.model.frame.to_geodetic(p[0], p[1], 0.0)
        sigma = self.values["sigma_m"]
        alt = self.model.frame.h0  # the antenna is taken at the datum height (planar model)
        return convert.navsatfix_msg(lat, lon, alt, sigma, sigma, t, frame_id=self.frame_id(t))


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of the ``gps`` executable."""
    return run_node(GpsNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
