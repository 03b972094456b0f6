"""colcon / setuptools build of dp_vessel_sim (ament_python).

Its executables are installed into ``lib/dp_vessel_sim/``, where ``ros2 run`` finds them; the
configuration files they read by default are the ``dp_config`` package's.
"""

from setuptools import find_packages, setup

package_name = "dp_vessel_sim"
executables = {
    "vessel_plant": "dp_vessel_sim.vessel_plant:main",
    "disturbances": "dp_vessel_sim.disturbances:main",
    "bag_recorder": "dp_vessel_sim.bag_recorder:main",
    "foxglove_bridge": "dp_vessel_sim.foxglove_bridge:main",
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
    description="DP simulator nodes: vessel plant (publishes /clock), disturbances, MCAP bag recorder.",
    license="MIT",
    entry_points={"console_scripts": [f"{exe} = {target}" for exe, target in executables.items()]},
)
