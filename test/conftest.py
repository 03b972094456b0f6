"""Session set-up shared by every test: the configuration the tests read, and the ROS
domains they may use.

The project finds its YAML files through :func:`dp_core.paths.config_dir`; tests
run from the repository without sourcing the workspace, so they point it at the
repository's own ``config/`` (child processes inherit it).

A test that talks DDS takes its ``ROS_DOMAIN_ID`` from the ``domain_picker`` fixture
(``ros_domains.py``): random, never the user's, and under pytest-xdist (``make test``
runs two workers) from this worker's own slice.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest
from ros_domains import pick_domain

REPO = Path(__file__).resolve().parents[1]
os.environ.setdefault("DP_CONFIG_DIR", str(REPO / "config"))


@pytest.fixture(scope="session")
def domain_picker() -> Callable[[], int]:
    """:func:`ros_domains.pick_domain`: a random ROS domain of this test process's slice."""
    return pick_domain
