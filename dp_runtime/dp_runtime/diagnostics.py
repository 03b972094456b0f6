"""Diagnostics of the project's nodes.

- :class:`Diagnostics`: dropped inputs counted per reason, a throttled warning,
  and a periodic ``/diagnostics`` DiagnosticArray (OK / WARN / ERROR).
"""

from __future__ import annotations

import math
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from dp_interfaces.topics import TOPICS

__all__ = ["ERROR", "OK", "WARN", "Diagnostics"]

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR


class Diagnostics:
    """Dropped-input counts, throttled warnings and a periodic ``/diagnostics`` status.

    Parameters
    ----------
    node : rclpy.node.Node
        Owner; publishes on ``/diagnostics``.
    component : str
        Suffix of the status name (``"<node>: <component>"``).
    period_s : float
        Publishing period in wall-clock seconds (steady clock, so a stalled
        ``/clock`` is still reported).
    throttle_s : float
        Minimum wall-clock time between two warnings for the same reason.
    max_reasons : int
        Distinct drop reasons kept; further ones are counted as ``"other"``.
    """

    def __init__(
        self,
        node: Node,
        component: str = "",
        period_s: float = 1.0,
        throttle_s: float = 5.0,
        max_reasons: int = 16,
    ) -> None:
        self._node = node
        self.name = f"{node.get_name()}: {component}" if component else node.get_name()
        self._throttle_s = throttle_s
        self._max_reasons = max_reasons
        self.dropped: dict[str, int] = {}
        self._dropped_since_publish: dict[str, int] = {}
        self._last_warn: dict[str, float] = {}
        self._level = OK
        self._message = "starting"
        self._values: dict[str, str] = {}
        self._pub = TOPICS.diagnostics.publisher(node)
        self._timer = node.create_timer(period_s, self.publish, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def drop(self, reason: str, source: str = "") -> None:
        """Count one dropped input and log a throttled warning."""
        key = f"{source}: {reason}" if source else reason
        if key not in self.dropped and len(self.dropped) >= self._max_reasons:
            key = f"{source}: other" if source else "other"
        self.dropped[key] = self.dropped.get(key, 0) + 1
        self._dropped_since_publish[key] = self._dropped_since_publish.get(key, 0) + 1
        now = time.monotonic()
        if now - self._last_warn.get(key, -math.inf) >= self._throttle_s:
            self._last_warn[key] = now
            self._node.get_logger().warning(f"dropped input {key} ({self.dropped[key]} so far)")

    @property
    def total_dropped(self) -> int:
        """Number of inputs dropped since start."""
        return sum(self.dropped.values())

    def set_state(self, level: int, message: str) -> None:
        """The node's own state (OK / WARN / ERROR and a message) until changed.

        A change of level is logged once (not every call: messages may carry
        changing numbers such as an age), at the logger level of the same name
        (the line carries its level once: ``[WARN] ... message``).
        """
        if level != self._level:
            logger = self._node.get_logger()
            if level == ERROR:
                logger.error(message)
            elif level == WARN:
                logger.warning(message)
            else:
                logger.info(message)
        self._level, self._message = level, message

    def ok(self, message: str = "ok") -> None:
        """Set the state to OK."""
        self.set_state(OK, message)

    def warn(self, message: str) -> None:
        """Set the state to WARN."""
        self.set_state(WARN, message)

    def error(self, message: str) -> None:
        """Set the state to ERROR."""
        self.set_state(ERROR, message)

    def set_value(self, key: str, value: Any) -> None:
        """A key/value shown in the status (e.g. ``published``)."""
        self._values[key] = str(value)

    def status(self) -> DiagnosticStatus:
        """The current status; recent drops raise OK to WARN."""
        level, message = self._level, self._message
        recent = self._dropped_since_publish
        if recent:
            level = max(level, WARN)
            worst = max(recent, key=recent.get)
            message = f"{message}; dropped {sum(recent.values())} input(s) since last report ({worst})"
        values = [KeyValue(key=k, value=v) for k, v in self._values.items()]
        values += [KeyValue(key=f"dropped {k}", value=str(n)) for k, n in self.dropped.items()]
        values.append(KeyValue(key="dropped total", value=str(self.total_dropped)))
        return DiagnosticStatus(
            level=level, name=self.name, message=message, hardware_id=self._node.get_name(), values=values
        )

    def publish(self) -> None:
        """Publish the status on ``/diagnostics`` (called by the timer)."""
        msg = DiagnosticArray()
        msg.header.stamp = self._node.get_clock().now().to_msg()
        msg.status = [self.status()]
        self._pub.publish(msg)
        self._dropped_since_publish = {}
