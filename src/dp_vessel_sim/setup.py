"""colcon / setuptools build of dp_vessel_sim (ament_python).

Besides the Python package, this installs the repository's top-level
``config/`` files that dp_vessel_sim's nodes read into ``share/dp_vessel_sim/config/<folder>/``,
where a node finds its default files through the ament index
(``get_package_share_directory("dp_vessel_sim")``).  The sources are given relative
to the current directory, which colcon sets to the package's source folder
(package discovery) or to its build folder (``--symlink-install``, where the
installed files become symlinks to the repository's config/ files); both sit
at the same depth below the workspace root.
"""

import os
from glob import glob

from setuptools import find_packages, setup

package_name = "dp_vessel_sim"
executables = {
    "vessel_plant": "dp_vessel_sim.vessel_plant:main",
    "disturbances": "dp_vessel_sim.disturbances:main",
    "bag_recorder": "dp_vessel_sim.bag_recorder:main",
    "foxglove_bridge": "dp_vessel_sim.foxglove_bridge:main",
}
# Top-level config/ folders installed whole (a scenario refers to ../vessel/... etc.).
config_folders = ("vessel", "thrusters", "sensors", "controller", "scenarios")

# setup.py may be a symlink in colcon's build folder: resolve to the source.
_REPO_CONFIG = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__)))), "config"
)


def _config_files(folder: str, pattern: str = "**/*") -> list[tuple[str, list[str]]]:
    """(share destination, [sources relative to the cwd]) for the files under config/<folder>."""
    groups: dict[str, list[str]] = {}
    for path in sorted(glob(os.path.join(_REPO_CONFIG, folder, pattern), recursive=True)):
        if os.path.isfile(path) and not os.path.basename(path).startswith("."):
            rel_dir = os.path.relpath(os.path.dirname(path), _REPO_CONFIG)
            dest = os.path.join("share", package_name, "config", rel_dir)
            groups.setdefault(dest, []).append(os.path.relpath(path))
    return sorted(groups.items())


def config_data_files() -> list[tuple[str, list[str]]]:
    """Config folders of this package plus config/nodes/<exe>*.yaml of its executables."""
    if not os.path.isdir(_REPO_CONFIG):
        raise RuntimeError(
            f"{package_name}: config folder {_REPO_CONFIG} not found (build from the repository)"
        )
    files = [entry for folder in config_folders for entry in _config_files(folder)]
    for exe in executables:
        files += _config_files("nodes", f"{exe}*.yaml")
    return files


setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        *config_data_files(),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="DP simulator maintainers",
    maintainer_email="maintainers@example.com",
    description="DP simulator nodes: vessel plant (publishes /clock), disturbances, MCAP bag recorder.",
    license="MIT",
    entry_points={"console_scripts": [f"{exe} = {target}" for exe, target in executables.items()]},
)
