"""Runtime of the project's nodes: sim time, validated subscriptions and the ``main()`` loop.

Parameters are declared with :mod:`dp_runtime.params`, the node's status published
with :mod:`dp_runtime.diagnostics`.

- :func:`prefer_sim_time`, :func:`sim_now`, :func:`next_grid_instant`,
  :func:`node_time_or_none`: the node's sim time.
- :func:`validated_subscription`: subscribe, validate every message, drop and
  count the bad ones; with a :class:`StampCheck`, also messages stamped in the
  future or too long ago (parameters :func:`stamp_specs`).
- :func:`run_node`: the body of every ``main()``: init, construct, spin, clean
  shutdown on Ctrl-C / SIGINT / SIGTERM, and a :class:`StartupError` turned
  into a one-line message and exit status 2.
"""

from __future__ import annotations

import math
import os
import signal
import sys
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy_impl
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile

from dp_interfaces.topics import Topic
from dp_interfaces.validate import check_stamp_window
from dp_runtime.diagnostics import Diagnostics
from dp_runtime.params import ParamSpec, StartupError, warn_unknown_overrides

__all__ = [
    "EXIT_STARTUP_ERROR",
    "StampCheck",
    "make_executor",
    "next_grid_instant",
    "node_time_or_none",
    "prefer_sim_time",
    "quiet_after_shutdown",
    "run_node",
    "sim_now",
    "spin",
    "stamp_specs",
    "validated_subscription",
]

_RCLError = _rclpy_impl.RCLError  # raised by rcl calls on a context that was shut down

# Exit status of a node that refused to start (bad parameter or config file).
EXIT_STARTUP_ERROR = 2


# -- sim time --------------------------------------------------------------------


def prefer_sim_time(node: Node, default: bool = True) -> None:
    """Make ``use_sim_time`` default to ``default`` unless the user set it (``-p`` or params file).

    The graph runs on the plant's ``/clock``, so its
    nodes default to sim time; rclpy itself defaults to wall time.
    """
    overrides = getattr(node, "_parameter_overrides", {})
    if "use_sim_time" not in overrides:
        node.set_parameters([Parameter("use_sim_time", value=default)])


def sim_now(node: Node) -> float:
    """The node's clock (sim time when ``use_sim_time``) in seconds."""
    return node.get_clock().now().nanoseconds * 1e-9


def next_grid_instant(t: float, period: float) -> float:
    """The first instant ``k * period`` after ``t`` (s); ``t`` on the grid counts as reached.

    Nodes triggered by the plant's odometry sample on this grid, so their rates are exact
    in sim time and a message stamped at an instant is never taken twice.
    """
    if not (math.isfinite(t) and math.isfinite(period) and period > 0.0):
        raise ValueError(f"need finite t and period > 0, got {t}, {period}")
    return (math.floor(t / period + 1e-6) + 1) * period


# -- validated subscriptions -----------------------------------------------------

# Defaults of the stamp window (docs/ros-tooling.md, docs/decisions.md 2026-12-20): well
# above what normal traffic shows (readings reach the controller up to ~0.2 s of sim time
# after their stamp at rtf 20 on a loaded machine; a sim-time node's clock trails the
# stamps by up to one /clock period, 0.2 s at the plant's default 5 Hz), so only clocks
# that are wrong or messages held up for seconds are dropped.
MAX_STAMP_LEAD_S = 2.0
MAX_STAMP_AGE_S = 2.0


def stamp_specs(what: str = "input") -> list[ParamSpec]:
    """The parameters ``max_stamp_lead_s`` and ``max_stamp_age_s`` of a :class:`StampCheck`."""
    return [
        ParamSpec(
            "max_stamp_lead_s",
            MAX_STAMP_LEAD_S,
            f"drop (and count) a {what} stamped more than this ahead of the node's time (sim s); "
            "keep above the /clock period",
            range=(0.0, 3600.0),
        ),
        ParamSpec(
            "max_stamp_age_s",
            MAX_STAMP_AGE_S,
            f"drop (and count) a {what} stamped more than this before the node's time (sim s)",
            range=(0.0, 3600.0),
        ),
    ]


class StampCheck:
    """Window of acceptable header stamps around a node's time, with counters.

    Parameters
    ----------
    now : callable
        The node's time in seconds, or None when it has none yet (nothing is checked
        then): see :func:`node_time_or_none`.
    max_lead, max_age : float
        Seconds a stamp may be ahead of / behind ``now``.
    diagnostics : Diagnostics, optional
        Where the totals ``stamps_future`` and ``stamps_stale`` are shown.
    """

    def __init__(
        self,
        now: Callable[[], float | None],
        max_lead: float = MAX_STAMP_LEAD_S,
        max_age: float = MAX_STAMP_AGE_S,
        diagnostics: Diagnostics | None = None,
    ) -> None:
        self.now = now
        self.max_lead = float(max_lead)
        self.max_age = float(max_age)
        self.future = 0
        self.stale = 0
        self._diagnostics = diagnostics

    def update(self, values: dict[str, Any]) -> None:
        """Take new ``max_stamp_lead_s`` / ``max_stamp_age_s`` values from a parameter update."""
        self.max_lead = float(values.get("max_stamp_lead_s", self.max_lead))
        self.max_age = float(values.get("max_stamp_age_s", self.max_age))

    def __call__(self, msg: Any) -> str | None:
        """Reason to drop ``msg`` for its stamp (counted), or None."""
        reason = check_stamp_window(msg.header, self.now(), self.max_lead, self.max_age)
        if reason is None:
            return None
        if reason == "stamp in the future":
            self.future += 1
        else:
            self.stale += 1
        if self._diagnostics is not None:
            self._diagnostics.set_value("stamps_future", self.future)
            self._diagnostics.set_value("stamps_stale", self.stale)
        return reason


def node_time_or_none(node: Node) -> float | None:
    """The node's time (s), or None for a sim-time node that has not had a ``/clock`` yet.

    Before its first ``/clock`` such a node's time is 0, against which every stamp of a
    running graph would be in the future.  (At sim time 0 itself the check is skipped
    too: the stamps are then 0 or one step ahead, nothing to reject.)
    """
    t = sim_now(node)
    if t == 0.0 and node.get_parameter("use_sim_time").value:
        return None
    return t


def validated_subscription(
    node: Node,
    topic: Topic,
    validator: Callable[[Any], str | None],
    on_message: Callable[[Any], None],
    diagnostics: Diagnostics,
    qos: QoSProfile | None = None,
    stamps: StampCheck | None = None,
) -> Any:
    """Subscribe to ``topic`` (a row of ``TOPICS``; its QoS unless given); drop and count bad messages.

    ``on_message`` only ever sees messages for which ``validator`` returned None and,
    with ``stamps``, whose header stamp is in its window (checked after the validator,
    so a malformed stamp is the validator's reason); drops are counted per reason under
    the resolved name (``/vessel2/dp/vessel/odom``).
    """
    source = [topic.name]

    def callback(msg: Any) -> None:
        reason = validator(msg)
        if reason is None and stamps is not None:
            reason = stamps(msg)
        if reason is not None:
            diagnostics.drop(reason, source[0])
            return
        on_message(msg)

    sub = topic.subscription(node, callback, qos)
    source[0] = sub.topic_name
    return sub


# -- main() ----------------------------------------------------------------------


def _events_executor(context: Any = None) -> Any:
    from rclpy.experimental import EventsExecutor

    # EventsExecutor() calls faulthandler.enable() on sys.stderr, which needs a real
    # file descriptor; where stderr is replaced by one without (pytest's capture),
    # let it use the process's own stderr instead of failing.
    saved = sys.stderr
    try:
        sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):
        sys.stderr = sys.__stderr__
    try:
        return EventsExecutor(context=context)
    finally:
        sys.stderr = saved


#: Executors a node can spin on, chosen with the ``DP_EXECUTOR`` environment variable.
#: ``events`` (default) is rclpy's C++ EventsExecutor: it dispatches a callback in
#: microseconds where SingleThreadedExecutor rebuilds its wait set in Python for every
#: callback, which is what limits the graph's real-time factor on two cores.
EXECUTORS: dict[str, Callable[..., Any]] = {
    "events": _events_executor,
    "single": SingleThreadedExecutor,
}


def make_executor(context: Any = None) -> Any:
    """A new executor of the kind named by ``DP_EXECUTOR`` (``events``, the default, or ``single``).

    Parameters
    ----------
    context : rclpy.Context, optional
        Default: rclpy's default context.

    Raises
    ------
    StartupError
        ``DP_EXECUTOR`` names no known executor.
    """
    name = os.environ.get("DP_EXECUTOR", "events")
    if name not in EXECUTORS:
        raise StartupError(f"DP_EXECUTOR={name!r}: must be one of {', '.join(EXECUTORS)}")
    return EXECUTORS[name](context=context)


def spin(executor: Any) -> None:
    """Spin until the context shuts down (Ctrl-C, SIGTERM, or a node's own ``try_shutdown``).

    A ``spin_once`` loop rather than ``executor.spin()``: the Jazzy wheel's EventsExecutor
    never runs timers from ``spin()`` and does not return from it on shutdown.
    """
    context = executor.context
    while context.ok():
        executor.spin_once(timeout_sec=0.2)


def quiet_after_shutdown(node: Node, callback: Callable[..., Any]) -> Callable[..., Any]:
    """``callback`` that ends silently if it fails because the node's context was shut down.

    Ctrl-C either raises KeyboardInterrupt inside the callback or shuts the context
    down during it (a publish then raises from rcl); the executor reports either as
    ``[FATAL] Exception in 'timers' callback`` with a trace, although the node is
    only stopping. Here both end the node quietly (the context is shut down, so
    :func:`spin` returns). Errors while the context is still up propagate unchanged.
    """

    def guarded(*args: Any) -> Any:
        try:
            return callback(*args)
        except KeyboardInterrupt:
            # Ctrl-C raised inside the callback: stop as run_node would, quietly. rclpy's
            # signal handler may be shutting the same context down at this moment.
            try:
                rclpy.try_shutdown(context=node.context)
            except _RCLError:
                pass
            return None
        except Exception:
            if node.context.ok():
                raise
            return None

    return guarded


def _shutdown_on_sigint(signum: int, frame: Any) -> None:
    """SIGINT: shut rclpy down (no KeyboardInterrupt); harmless if rclpy already did."""
    try:
        rclpy.try_shutdown()
    except _RCLError:
        pass


def run_node(node_factory: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Run one node until shutdown; the whole body of a node's ``main()``.

    ``rclpy.init(args=args)``; construct with ``node_factory()``; spin; on
    Ctrl-C, SIGINT or SIGTERM (rclpy's signal handlers shut the context down)
    leave cleanly; always ``destroy_node()`` and ``rclpy.try_shutdown()``.

    Returns
    -------
    int
        Exit status: 0 after a normal shutdown, 2 if the node refused to start
        (:class:`StartupError`, printed as one line on stderr, no traceback).
    """
    # Ctrl-C shuts the context down (rclpy's handler, which chains to this one) instead of
    # raising KeyboardInterrupt at whatever line Python is on, e.g. a timer callback's entry.
    signal.signal(signal.SIGINT, _shutdown_on_sigint)
    rclpy.init(args=None if args is None else list(args))
    # The executor exists before the node, so a signal arriving while the node
    # is being built ends in ExternalShutdownException, not in a half-made executor.
    executor = None
    node = None
    try:
        executor = make_executor()
        node = node_factory()
        warn_unknown_overrides(node)
        executor.add_node(node)
        spin(executor)
    except StartupError as exc:
        print(f"error: {exc}", file=sys.stderr, flush=True)
        return EXIT_STARTUP_ERROR
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except _RCLError:
        if rclpy.ok():
            raise
        # SIGINT/SIGTERM shut the context down while the node was being set up: a clean stop.
    finally:
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
