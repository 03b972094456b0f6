"""colcon / setuptools build of dp_sensors (ament_python).

Its executables are installed into ``lib/dp_sensors/``, where ``ros2 run`` finds them; the
configuration files they read by default are the ``dp_config`` package's.
"""

from setuptools import find_packages, setup

package_name = "dp_sensors"
executables = {
    "gps": "dp_sensors.gps:main",
    "gyro": "dp_sensors.gyro:main",
    "anemometer": "dp_sensors.anemometer:main",
}

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="DP simulator maintainers",
    maintainer_email="maintainers@example.com",
    description="DP simulator sensor nodes: GPS, gyrocompass and anemometer noise models on ground truth.",
    license="MIT",
    entry_points={"console_scripts": [f"{exe} = {target}" for exe, target in executables.items()]},
)
