"""colcon / setuptools build of dp_controller (ament_python).

Its executables are installed into ``lib/dp_controller/``, where ``ros2 run`` finds them; the
configuration files they read by default are the ``dp_config`` package's.
"""

from setuptools import find_packages, setup

package_name = "dp_controller"
executables = {
    "lqg_controller": "dp_controller.lqg_controller:main",
    "pid_controller": "dp_controller.pid_controller:main",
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
    description="DP controller nodes: LQG (LQR + Kalman filter with integral action) and a baseline PID.",
    license="MIT",
    entry_points={"console_scripts": [f"{exe} = {target}" for exe, target in executables.items()]},
)
