"""The executor every node spins on, chosen by DP_EXECUTOR (default: EventsExecutor)."""

from __future__ import annotations

import pytest
from rclpy.executors import SingleThreadedExecutor

from dp_runtime.node import make_executor
from dp_runtime.params import StartupError


def test_default_is_the_events_executor(ros, monkeypatch) -> None:
    monkeypatch.delenv("DP_EXECUTOR", raising=False)
    ex = make_executor(ros.context)
    try:
        assert not isinstance(ex, SingleThreadedExecutor)
        assert type(ex).__name__ == "EventsExecutor"
    finally:
        ex.shutdown()


def test_single_selects_the_classic_executor(ros, monkeypatch) -> None:
    monkeypatch.setenv("DP_EXECUTOR", "single")
    ex = make_executor(ros.context)
    try:
        assert isinstance(ex, SingleThreadedExecutor)
    finally:
        ex.shutdown()


def test_unknown_executor_is_a_startup_error(ros, monkeypatch) -> None:
    monkeypatch.setenv("DP_EXECUTOR", "multi")
    with pytest.raises(StartupError, match=r"DP_EXECUTOR='multi'.*events, single"):
        make_executor(ros.context)
