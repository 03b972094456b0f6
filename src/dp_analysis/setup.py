from setuptools import find_packages, setup

package_name = "dp_analysis"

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
    description="Analysis of DP simulator bags: figures, metrics, report (no rclpy).",
    license="MIT",
    entry_points={
        "console_scripts": [
            "dp-analyze = dp_analysis.cli:main",
            "dp-bag = dp_analysis.bag_tool:main",
        ],
    },
)
