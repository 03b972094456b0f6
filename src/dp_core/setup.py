from setuptools import find_packages, setup

package_name = "dp_core"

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
    description="Pure-Python numerical core of the DP simulator (no rclpy).",
    license="MIT",
    entry_points={
        "console_scripts": [
            "dp-batch = dp_core.cli:batch_main",
            "dp-campaign = dp_core.campaign.cli:main",
            "dp-capability = dp_core.capability.cli:main",
        ],
    },
)
