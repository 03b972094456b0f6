"""colcon / setuptools build of dp_config: every file below this folder into share/dp_config/.

Paths are relative to the current directory, which colcon sets to this folder
(or to its build folder with ``--symlink-install``, where the installed files
become symlinks back to these sources).
"""

import os
from glob import glob

from setuptools import setup

package_name = "dp_config"
_HERE = os.path.dirname(os.path.realpath(__file__))
# Build metadata is not configuration.
_SKIP = {"setup.py", "setup.cfg", "package.xml"}


def data_files() -> list[tuple[str, list[str]]]:
    """(share destination, [sources]) for every configuration file, folder by folder."""
    groups: dict[str, list[str]] = {}
    for path in sorted(glob(os.path.join(_HERE, "**", "*"), recursive=True)):
        rel = os.path.relpath(path, _HERE)
        top = rel.split(os.sep)[0]
        if not os.path.isfile(path) or rel in _SKIP or top in {"resource", "build"} or "egg-info" in rel:
            continue
        dest = os.path.join("share", package_name, os.path.dirname(rel))
        groups.setdefault(dest, []).append(os.path.relpath(path))
    return sorted(groups.items())


setup(
    name=package_name,
    version="0.1.0",
    packages=[],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        *data_files(),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="DP simulator maintainers",
    maintainer_email="maintainers@example.com",
    description="Configuration files of the DP simulator.",
    license="MIT",
)
