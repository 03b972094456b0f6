"""Runtime of the project's nodes: what keeps each of them thin.

About 600 lines: the pieces below are used together by every node, and the parameter
checks, diagnostics and spin loop share the node's logger and clock handling.

- :class:`ParamSpec` + :func:`declare_parameters`: every parameter declared in
  ``__init__`` with a ParameterDescriptor (description, range, read-only);
  a bad start-up value raises :class:`ParameterError`, one line naming the
  parameter and what is allowed.
- :func:`register_update_checks`: run-time updates are checked against the
  same specs and rejected with a reason.
- :class:`Diagnostics`: dropped inputs counted per reason, a throttled warning,
  and a periodic ``/diagnostics`` DiagnosticArray (OK / WARN / ERROR).
- :func:`validated_subscription`: subscribe, validate every message, drop and
  count the bad ones; with a :class:`StampCheck`, also messages stamped in the
  future or too long ago (parameters :func:`stamp_specs`).
- :func:`run_node`: the body of every ``main()``: init, construct, spin, clean
  shutdown on Ctrl-C / SIGINT / SIGTERM, and a :class:`StartupError` turned
  into a one-line message and exit status 2.
"""

from __future__ import annotations

import array
import math
import os
import signal
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy_impl
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile

from dp_core.config import ConfigError
from dp_core.paths import config_path
from dp_interfaces.topics import TOPICS, Topic
from dp_interfaces.validate import check_stamp_window

__all__ = [
    "ERROR",
    "EXIT_STARTUP_ERROR",
    "OK",
    "WARN",
    "Diagnostics",
    "ParamSpec",
    "ParameterError",
    "StampCheck",
    "StartupError",
    "check_file",
    "check_value",
    "declare_parameters",
    "installed_config",
    "make_executor",
    "next_grid_instant",
    "node_time_or_none",
    "prefer_sim_time",
    "quiet_after_shutdown",
    "register_update_checks",
    "run_node",
    "sim_now",
    "spin",
    "stamp_specs",
    "validated_subscription",
    "warn_unknown_overrides",
]

_RCLError = _rclpy_impl.RCLError  # raised by rcl calls on a context that was shut down

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR
# Exit status of a node that refused to start (bad parameter or config file).
EXIT_STARTUP_ERROR = 2


class StartupError(Exception):
    """A node cannot start; the message is one line for the user. :func:`run_node` exits with 2."""


class ParameterError(StartupError):
    """A parameter's start-up value is invalid (message names it and what is allowed)."""


# -- parameters ------------------------------------------------------------------

ParamValue = bool | int | float | str | list


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter.

    Parameters
    ----------
    name : str
        Parameter name; put the unit in it when it has one (``rate_hz``, ``sigma_m``).
    default : bool, int, float, str or list
        Default value; its Python type is the parameter's type (write floats as
        floats: ``1.0``, not ``1``).
    description : str
        One line for ``ros2 param describe``.
    range : tuple of two numbers, optional
        Inclusive ``(low, high)``; becomes a FloatingPointRange or IntegerRange.
    read_only : bool
        Only settable at start-up (``--ros-args -p`` or ``--params-file``).
    choices : tuple of str, optional
        Allowed values of a string parameter.
    check : callable, optional
        Extra rule ``value -> reason or None`` (e.g. :func:`check_file`).
    """

    name: str
    default: ParamValue
    description: str
    range: tuple[float, float] | None = None
    read_only: bool = False
    choices: tuple[str, ...] | None = None
    check: Callable[[Any], str | None] | None = None

    def __post_init__(self) -> None:
        if self.range is not None:
            if isinstance(self.default, bool) or not isinstance(self.default, int | float):
                raise ValueError(f"{self.name}: a range needs a numeric default, got {self.default!r}")
            lo, hi = self.range
            if not lo <= hi:
                raise ValueError(f"{self.name}: range low {lo} > high {hi}")
        if self.choices is not None and not isinstance(self.default, str):
            raise ValueError(f"{self.name}: choices need a string default")
        reason = check_value(self, self.default, check_extra=False)
        if reason is not None:
            raise ValueError(f"{self.name}: invalid default: {reason}")

    @property
    def allowed(self) -> str:
        """What values are allowed, in words."""
        parts = [_type_name(self.default)]
        if self.range is not None:
            parts.append(f"in [{self.range[0]}, {self.range[1]}]")
        if self.choices is not None:
            parts.append("one of " + ", ".join(self.choices))
        return " ".join(parts)

    def descriptor(self) -> ParameterDescriptor:
        """The ParameterDescriptor declared for this parameter."""
        d = ParameterDescriptor(
            description=self.description, read_only=self.read_only, additional_constraints=self.allowed
        )
        if self.range is not None:
            lo, hi = self.range
            if isinstance(self.default, float):
                d.floating_point_range = [
                    FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)
                ]
            else:
                d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
        return d


def _type_name(value: Any) -> str:
    names = {bool: "a boolean", int: "an integer", float: "a float", str: "a string", list: "a list"}
    return names[type(value)]


def check_value(spec: ParamSpec, value: Any, check_extra: bool = True) -> str | None:
    """Reason why ``value`` is not allowed for ``spec``, or None.

    List parameters: rclpy hands numeric arrays back as ``array.array``; any
    sequence whose elements have the default's element type is accepted.
    """
    if isinstance(spec.default, list):
        if isinstance(value, list | tuple | array.array) and _elements_like(value, spec.default):
            return spec.check(list(value)) if check_extra and spec.check is not None else None
        return f"must be {spec.allowed}, got {value!r}"
    if type(value) is not type(spec.default):
        hint = f" (write {float(value)!r})" if isinstance(spec.default, float) and type(value) is int else ""
        return f"must be {spec.allowed}{hint}, got {value!r}"
    if isinstance(value, float) and not math.isfinite(value):
        return f"must be {spec.allowed}, got {value!r}"
    if spec.range is not None and not spec.range[0] <= value <= spec.range[1]:
        return f"must be {spec.allowed}, got {value!r}"
    if spec.choices is not None and value not in spec.choices:
        return f"must be {spec.allowed}, got {value!r}"
    if check_extra and spec.check is not None:
        return spec.check(value)
    return None


def _elements_like(value: Sequence[Any], default: list) -> bool:
    if not default:
        return True
    kind = type(default[0])
    if kind is float:
        return all(isinstance(v, float | int) and not isinstance(v, bool) for v in value)
    return all(type(v) is kind for v in value)


def declare_parameters(node: Node, specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Declare ``specs`` on ``node`` and return their start-up values.

    Raises
    ------
    ParameterError
        One line ``<node>: parameter '<name>': must be <allowed>, got <value>``
        for the first invalid start-up value (from ``-p`` or ``--params-file``).
    """
    values: dict[str, Any] = {}
    for spec in specs:
        try:
            node.declare_parameter(spec.name, spec.default, spec.descriptor())
        except (InvalidParameterValueException, InvalidParameterTypeException):
            overrides = getattr(node, "_parameter_overrides", {})
            got = overrides[spec.name].value if spec.name in overrides else "?"
            reason = check_value(spec, got, check_extra=False) or f"must be {spec.allowed}, got {got!r}"
            raise ParameterError(f"{node.get_name()}: parameter '{spec.name}': {reason}") from None
        value = node.get_parameter(spec.name).value
        reason = check_value(spec, value)
        if reason is not None:
            raise ParameterError(f"{node.get_name()}: parameter '{spec.name}': {reason}")
        values[spec.name] = value
    return values


def register_update_checks(
    node: Node,
    specs: Sequence[ParamSpec],
    apply: Callable[[dict[str, Any]], None] | None = None,
) -> None:
    """Reject run-time parameter updates that ``specs`` do not allow, with a reason.

    Parameters
    ----------
    node : rclpy.node.Node
        Node whose parameters were declared with :func:`declare_parameters`.
    specs : sequence of ParamSpec
        The same specs.
    apply : callable, optional
        Called after a successful update with ``{name: new value}`` of the
        updated parameters that have a spec.
    """
    by_name = {s.name: s for s in specs}

    def on_set(params: list[Parameter]) -> SetParametersResult:
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue
            if spec.read_only:
                return SetParametersResult(successful=False, reason=f"{p.name}: read-only")
            reason = check_value(spec, p.value)
            if reason is not None:
                return SetParametersResult(successful=False, reason=f"{p.name}: {reason}")
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    if apply is not None:

        def post_set(params: list[Parameter]) -> None:
            changed = {p.name: p.value for p in params if p.name in by_name}
            if changed:
                apply(changed)

        node.add_post_set_parameters_callback(post_set)


def check_file(value: str) -> str | None:
    """Reason if ``value`` does not name a readable file (for path parameters)."""
    if not value:
        return (
            "must name a file (no default: no configuration found; "
            "source install/setup.bash or set DP_CONFIG_DIR)"
        )
    if not Path(value).is_file() or not os.access(value, os.R_OK):
        return f"no readable file {value!r}"
    return None


def installed_config(relpath: str) -> str:
    """``relpath`` in the configuration folder (:func:`dp_core.paths.config_dir`), or ``""``.

    Used as the default of a ``*_file`` parameter; :func:`check_file` turns ``""``
    (no configuration found) into a clear start-up error.
    """
    try:
        return str(config_path(relpath))
    except ConfigError:
        return ""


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


# -- diagnostics -----------------------------------------------------------------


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


def warn_unknown_overrides(node: Node) -> list[str]:
    """Log one warning per ``-p``/``--params-file`` value the node has no parameter for.

    rclpy ignores such values silently; a misspelt or renamed parameter would then
    leave its default in force unnoticed. Not an error: a params file may carry
    values for several nodes (``/**:``).

    Returns
    -------
    list of str
        The unknown names, sorted.
    """
    overrides = getattr(node, "_parameter_overrides", {})
    unknown = sorted(name for name in overrides if not node.has_parameter(name))
    for name in unknown:
        node.get_logger().warning(
            f"ignoring unknown parameter '{name}' (not a parameter of {node.get_name()})"
        )
    return unknown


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
