"""The tests' ROS domains: valid ids, and xdist workers never sharing one."""

from __future__ import annotations

import pytest
from ros_domains import DOMAINS, domain_slice, pick_domain


def test_outside_xdist_every_valid_domain_but_zero():
    assert domain_slice(None, None) == DOMAINS == range(1, 102)
    assert domain_slice("", "") == DOMAINS


@pytest.mark.parametrize("count", [1, 2, 3, 8])
def test_worker_slices_are_disjoint_and_valid(count):
    slices = [set(domain_slice(f"gw{n}", str(count))) for n in range(count)]
    assert all(s and s <= set(DOMAINS) for s in slices)
    assert sum(len(s) for s in slices) == len(set().union(*slices))


def test_a_worker_outside_its_count_is_refused():
    with pytest.raises(RuntimeError, match="gw2 of 2"):
        domain_slice("gw2", "2")
    with pytest.raises(RuntimeError, match="gw0 of 200"):
        domain_slice("gw0", "200")


def test_pick_domain_stays_in_this_workers_slice(monkeypatch):
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw1")
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", "2")
    picks = {pick_domain() for _ in range(200)}
    assert picks <= set(domain_slice("gw1", "2"))
