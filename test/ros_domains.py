"""The ROS domains tests may use: a random ``ROS_DOMAIN_ID`` (never the user's), each
pytest-xdist worker in its own slice of 1..101 so two workers never share a domain."""

from __future__ import annotations

import os
import random

# Domain ids 1..101 are valid on every platform (0 is everybody's default: avoided).
DOMAINS = range(1, 102)


def domain_slice(worker: str | None, count: str | None) -> range:
    """The domains a test process may use: all of :data:`DOMAINS` outside xdist
    (``worker`` None or empty), else worker ``gwN``'s share of ``count`` contiguous slices."""
    if not worker:
        return DOMAINS
    n, total = int(worker.removeprefix("gw")), int(count or 1)
    size = len(DOMAINS) // total
    if size < 1 or not 0 <= n < total:
        raise RuntimeError(f"cannot give xdist worker {worker} of {count} its own ROS domain")
    return DOMAINS[n * size : (n + 1) * size]


def pick_domain() -> int:
    """A random ROS_DOMAIN_ID from this test process's slice (:func:`domain_slice`)."""
    env = os.environ
    return random.SystemRandom().choice(
        domain_slice(env.get("PYTEST_XDIST_WORKER"), env.get("PYTEST_XDIST_WORKER_COUNT"))
    )
