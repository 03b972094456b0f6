"""Graph tests pick their own random ROS_DOMAIN_ID (never the user's) and stay on loopback.

Under pytest-xdist they all run on one worker, one after another (``xdist_group``): each
starts a whole node graph in real time, which two at once on a two-core machine would
load enough to move its results (``docs/decisions.md``, the loaded-graph drift).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    here = Path(__file__).parent
    for item in items:
        if here in item.path.parents:
            item.add_marker(pytest.mark.xdist_group("graph"))


@pytest.fixture(scope="session", autouse=True)
def graph_domain(domain_picker) -> Iterator[int]:
    """A random ROS_DOMAIN_ID for this session (``test/ros_domains.py``), in ``os.environ``
    (restored afterwards)."""
    saved = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    domain = domain_picker()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        yield domain
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
