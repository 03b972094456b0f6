"""Every package.xml names what its Python code imports, with keys rosdep knows.

A user with ROS 2 Jazzy from apt runs ``rosdep install --from-paths . --ignore-src`` and
then the one ``pip install`` line of the README for what rosdep has no key for: a key
rosdep does not know stops the whole install, and a missing one fails only when a node
first imports it.  The keys below were read from ros/rosdistro's ``rosdep/python.yaml``
(2026-12-21); a distribution with no key there is pip-only and must be on the README's
line.
"""

from __future__ import annotations

import ast
import functools
import os
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

#: import name -> rosdep key (present in rosdep/python.yaml)
ROSDEP_KEY = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "numba": "python3-numba",
    "pymap3d": "python3-pymap3d",
    "tqdm": "python3-tqdm",
    "websockets": "python3-websockets",
    "rosbags": "python3-rosbags-pip",
}
#: import name -> PyPI distribution, for modules rosdep has no key for
PIP_ONLY = {
    "pyarrow": "pyarrow",
    "dask": "dask",
    "distributed": "distributed",
    "threadpoolctl": "threadpoolctl",
    "mcap": "mcap",
    "mcap_ros2": "mcap-ros2-support",
    "foxglove": "foxglove-sdk",
}
#: ROS packages the code imports by their package name
ROS_PACKAGES = {
    "rclpy",
    "ament_index_python",
    "builtin_interfaces",
    "rcl_interfaces",
    "std_msgs",
    "geometry_msgs",
    "sensor_msgs",
    "nav_msgs",
    "diagnostic_msgs",
    "rosgraph_msgs",
}


def _packages() -> list[Path]:
    """Folders holding a package.xml, not descending into venvs, colcon output or runs."""
    skip = {".venv", "build", "install", "log", ".git", "runs", "__pycache__", "node_modules"}
    found = []
    for dirpath, dirnames, filenames in os.walk(REPO):
        dirnames[:] = [d for d in dirnames if d not in skip]
        if "package.xml" in filenames:
            found.append(Path(dirpath))
    return sorted(found)


def _exec_depends(pkg_dir: Path) -> tuple[str, set[str]]:
    root = ET.parse(pkg_dir / "package.xml").getroot()
    deps = {e.text.strip() for tag in ("exec_depend", "depend") for e in root.iter(tag)}
    return root.findtext("name").strip(), deps


@functools.cache
def _imports(pkg_dir: Path, name: str) -> frozenset[str]:
    """Top-level modules imported anywhere in the package's Python module (not its tests)."""
    found: set[str] = set()
    src = pkg_dir / name
    for path in src.rglob("*.py") if src.is_dir() else []:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                found.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split(".")[0])
    return frozenset(found - set(sys.stdlib_module_names) - {name, "__future__"})


PACKAGES = _packages()
PROJECT = {_exec_depends(p)[0] for p in PACKAGES}


def test_every_package_found() -> None:
    assert {"dp_core", "dp_analysis", "dp_interfaces", "dp_runtime", "dp_config"} <= PROJECT


@pytest.mark.parametrize("pkg_dir", PACKAGES, ids=lambda p: p.name)
def test_imports_declared_with_known_keys(pkg_dir: Path) -> None:
    name, declared = _exec_depends(pkg_dir)
    imports = _imports(pkg_dir, name)
    unknown = imports - set(ROSDEP_KEY) - set(PIP_ONLY) - ROS_PACKAGES - PROJECT
    assert not unknown, f"{name}: imports {sorted(unknown)}: add them to this test's tables"
    needed = {ROSDEP_KEY.get(m, m) for m in imports if m not in PIP_ONLY}
    missing = needed - declared
    assert not missing, f"{name}/package.xml lacks exec_depend {sorted(missing)}"
    third_party = {d for d in declared if d.startswith("python3-") and d != "python3-pytest"}
    not_rosdep = third_party - set(ROSDEP_KEY.values())
    assert not not_rosdep, f"{name}/package.xml: {sorted(not_rosdep)} are not rosdep keys"
    unused = third_party - needed
    assert not unused, f"{name}/package.xml declares {sorted(unused)}, which its code does not import"
    stray = declared - third_party - ROS_PACKAGES - PROJECT - {"python3-pytest"}
    assert not stray, f"{name}/package.xml: unknown dependencies {sorted(stray)}"


def test_readme_pip_line_names_the_pip_only_modules() -> None:
    text = (REPO / "README.md").read_text()
    section = text.split("## On a machine with ROS 2 Jazzy from apt", 1)[1].split("\n## ", 1)[0]
    lines = [ln for ln in section.splitlines() if re.match(r"\s+pip install ", ln)]
    assert len(lines) == 1, "the apt section has one pip install line"
    named = set(lines[0].split("#")[0].split()[2:])
    used = {PIP_ONLY[m] for p in PACKAGES for m in _imports(p, _exec_depends(p)[0]) if m in PIP_ONLY}
    assert used <= named, f"README pip line lacks {sorted(used - named)}"
    assert "rosdep install --from-paths" in section
