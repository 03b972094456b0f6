"""Fixtures for tests that talk DDS: an isolated domain, child environments, an in-test node.

Network rule: DDS stays on loopback (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``
unless the caller set it) and every test session picks its own random
``ROS_DOMAIN_ID`` (``test/ros_domains.py``: in 1..101, each xdist worker in its own
slice), so concurrent runs on one machine do not see each other.  Child processes
are started with :mod:`dp_runtime.process` (own session, stopped by process group).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from dp_runtime.process import NodeGroup, find_install_base, ros_env

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def ros_domain(domain_picker) -> Iterator[int]:
    """A random ROS_DOMAIN_ID for this test session, set in ``os.environ`` (restored afterwards)."""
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


@pytest.fixture(scope="session")
def install_base() -> Path:
    """The colcon install directory (built by ``make setup``); fails clearly if missing."""
    base = find_install_base(REPO / "src")
    if base is None or not (base / "dp_interfaces").is_dir():
        pytest.fail(f"no colcon install under {REPO} (run `make setup`)")
    return base


@pytest.fixture(scope="session")
def child_env(ros_domain: int, install_base: Path) -> dict[str, str]:
    """Environment for node processes: same domain, loopback discovery, workspace on the index."""
    env = ros_env(domain_id=ros_domain, install_base=install_base)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"]
    return env


@pytest.fixture
def node_group(child_env: dict[str, str], tmp_path: Path) -> Iterator[NodeGroup]:
    """Processes started in a test; all stopped at the end (reverse order), pass or fail."""
    group = NodeGroup(env=child_env, log_dir=tmp_path / "logs", stop_timeout=5.0)
    with group:
        yield group


class RosHarness:
    """An rclpy context + node + executor owned by the test, with polling helpers."""

    def __init__(self, domain: int, name: str) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = Node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_for(self, seconds: float) -> None:
        """Process callbacks for ``seconds`` of wall time."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.05, max(0.0, end - time.monotonic())))

    def wait_for(self, predicate: Callable[[], bool], timeout: float, what: str) -> None:
        """Spin until ``predicate()`` holds; fail the test after ``timeout`` s."""
        end = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > end:
                pytest.fail(f"timed out after {timeout} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.05)

    def node_names(self) -> set[str]:
        """Names of the nodes currently in the graph (fully qualified)."""
        return {ns.rstrip("/") + "/" + n for n, ns in self.node.get_node_names_and_namespaces()}

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture(scope="session")
def make_harness(ros_domain: int) -> Callable[[str], RosHarness]:
    """Factory ``name -> RosHarness`` on the session's domain (the caller closes it)."""
    return lambda name: RosHarness(ros_domain, name)


@pytest.fixture
def ros(ros_domain: int) -> Iterator[RosHarness]:
    """An in-test rclpy node on the session's domain."""
    harness = RosHarness(ros_domain, f"test_harness_{os.getpid()}")
    try:
        yield harness
    finally:
        harness.close()


@pytest.fixture
def context(ros_domain: int) -> Iterator[Context]:
    """A private rclpy context on the session's domain, for nodes built in process."""
    ctx = Context()
    rclpy.init(context=ctx, domain_id=ros_domain)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)
