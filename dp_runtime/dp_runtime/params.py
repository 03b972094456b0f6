"""Declared parameters of the project's nodes, and the errors that stop a node at start-up.

- :class:`ParamSpec` + :func:`declare_parameters`: every parameter declared in
  ``__init__`` with a ParameterDescriptor (description, range, read-only);
  a bad start-up value raises :class:`ParameterError`, one line naming the
  parameter and what is allowed.
- :func:`register_update_checks`: run-time updates are checked against the
  same specs and rejected with a reason.
- :func:`check_file` / :func:`installed_config`: path parameters and their default
  in the configuration folder; :func:`warn_unknown_overrides`: one warning per
  ``-p`` / ``--params-file`` value the node has no parameter for.
- :class:`StartupError`: a node cannot start (one line for the user).
"""

from __future__ import annotations

import array
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from dp_core.config import ConfigError
from dp_core.paths import config_path

__all__ = [
    "ParamSpec",
    "ParameterError",
    "StartupError",
    "check_file",
    "check_value",
    "declare_parameters",
    "installed_config",
    "register_update_checks",
    "warn_unknown_overrides",
]


class StartupError(Exception):
    """A node cannot start; the message is one line for the user.

    :func:`dp_runtime.node.run_node` prints it and exits with 2.
    """


class ParameterError(StartupError):
    """A parameter's start-up value is invalid (message names it and what is allowed)."""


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
