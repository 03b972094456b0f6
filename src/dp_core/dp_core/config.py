"""Load and validate YAML configuration into typed parameter objects.

Every dimensional number in the project's YAML is written as a quantity mapping::

    mass: {value: 6.362e6, unit: kg, source: "MSS supply.mat, vessel.main.m"}

The loader converts it once to SI (radians for angles, m/s for speeds) and
checks its range and shape.  Any problem raises :class:`ConfigError` whose
message is one line naming the file, the key path and what is allowed, e.g.::

    config/vessel/supply.yaml: vessel.mass: must be > 0 kg, got -1.0

Dimensionless numbers may be written bare (``gamma: 3.3``) or as a quantity
with unit ``"1"``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from dp_core.memo import memoize

__all__ = [
    "UNITS",
    "ConfigError",
    "Section",
    "load_yaml",
    "to_si",
]


#: libyaml's safe loader when PyYAML was built with it (same result, about ten times faster)
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class ConfigError(ValueError):
    """A configuration value is missing, malformed or out of range.

    The message is a single line: ``<file>: <key path>: <what is allowed>``.
    """


# unit string -> (dimension, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "1": ("dimensionless", 1.0),
    "m": ("length", 1.0),
    "km": ("length", 1000.0),
    "ft": ("length", 0.3048),
    "kg": ("mass", 1.0),
    "t": ("mass", 1000.0),
    "s": ("time", 1.0),
    "min": ("time", 60.0),
    "h": ("time", 3600.0),
    "rad": ("angle", 1.0),
    "deg": ("angle", math.pi / 180.0),
    "m/s": ("speed", 1.0),
    "kn": ("speed", 1852.0 / 3600.0),
    "rad/s": ("angular_rate", 1.0),
    "deg/s": ("angular_rate", math.pi / 180.0),
    "Hz": ("frequency", 1.0),
    "1/s": ("rate", 1.0),
    "N": ("force", 1.0),
    "kN": ("force", 1000.0),
    "N*m": ("moment", 1.0),
    "kN*m": ("moment", 1000.0),
    "W": ("power", 1.0),
    "kW": ("power", 1000.0),
    "MW": ("power", 1.0e6),
    "kg*m^2": ("inertia", 1.0),
    "m^2": ("area", 1.0),
    "kg/m^3": ("density", 1.0),
    "m/s^2": ("acceleration", 1.0),
    # Mixed-unit 3x3 matrices (M, D) are written in SI, element units per DOF
    # pair (kg, kg*m, kg*m^2 for M; N*s/m, N*s, N*m*s for D).
    "SI": ("si_matrix", 1.0),
}

_DIM_DEFAULT_UNIT = {
    "dimensionless": "1",
    "length": "m",
    "mass": "kg",
    "time": "s",
    "angle": "rad",
    "speed": "m/s",
    "angular_rate": "rad/s",
    "frequency": "Hz",
    "rate": "1/s",
    "force": "N",
    "moment": "N*m",
    "power": "W",
    "inertia": "kg*m^2",
    "area": "m^2",
    "density": "kg/m^3",
    "acceleration": "m/s^2",
    "si_matrix": "SI",
}


def _allowed_units(dim: str) -> str:
    return ", ".join(u for u, (d, _) in UNITS.items() if d == dim)


def wrong_unit_message(unit: Any, dim: str) -> str:
    """``unit 'm' is not an angle unit; allowed units: rad, deg``: the one wording of a
    unit of the wrong dimension (scenario files and campaign grids)."""
    kind = f"{'an' if dim[0] in 'aeiou' else 'a'} {dim}"
    return f"unit {unit!r} is not {kind} unit; allowed units: {_allowed_units(dim)}"


def to_si(value: float, unit: str) -> float:
    """Convert ``value`` given in ``unit`` (a key of :data:`UNITS`) to SI."""
    if unit not in UNITS:
        raise ValueError(f"unknown unit {unit!r}")
    return value * UNITS[unit][1]


@memoize
def _parse(text: str) -> Any:
    """The YAML document ``text`` (parsed once per distinct content, :mod:`dp_core.memo`)."""
    return yaml.load(text, Loader=_YAML_LOADER)


def load_yaml(path: str | Path) -> Section:
    """Read a YAML file into a :class:`Section` that remembers the file name.

    Raises
    ------
    ConfigError
        If the file is missing, is not valid YAML, or is not a mapping.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read file: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a UTF-8 text file (byte {exc.start}): not YAML") from None
    try:
        data = _parse(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{path}: invalid YAML{where}") from None
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(data).__name__}")
    return Section(data, str(path), "")


class Section:
    """A mapping from a YAML file with typed, validated accessors.

    Parameters
    ----------
    data : Mapping
        The parsed YAML mapping.
    file : str
        File name used in error messages.
    prefix : str
        Dotted key path of this section inside the file ("" at top level).
    """

    def __init__(self, data: Mapping[str, Any], file: str, prefix: str = "") -> None:
        self._data = dict(data)
        self.file = file
        self.prefix = prefix

    # -- helpers -----------------------------------------------------------
    def path(self, key: str) -> str:
        """Dotted key path of ``key`` in this section."""
        return f"{self.prefix}.{key}" if self.prefix else key

    def error(self, key: str, message: str) -> ConfigError:
        """Build a one-line :class:`ConfigError` for ``key``."""
        return ConfigError(f"{self.file}: {self.path(key)}: {message}")

    def __contains__(self, key: str) -> bool:
        return key in self._data

    def keys(self) -> list[str]:
        return list(self._data)

    def raw(self, key: str, default: Any = ...) -> Any:
        """The raw YAML value of ``key`` (``default`` if given and absent)."""
        if key not in self._data:
            if default is ...:
                raise self.error(key, "missing required key")
            return default
        return self._data[key]

    def reject_unknown(self, allowed: set[str] | list[str]) -> None:
        """Raise if the section has keys outside ``allowed`` (catches typos)."""
        extra = sorted(set(self._data) - set(allowed))
        if extra:
            raise self.error(extra[0], f"unknown key; allowed keys: {', '.join(sorted(allowed))}")

    # -- accessors ---------------------------------------------------------
    def section(self, key: str, optional: bool = False) -> Section:
        """A nested mapping as a :class:`Section` (empty if ``optional`` and absent)."""
        value = self.raw(key, {} if optional else ...)
        if not isinstance(value, Mapping):
            raise self.error(key, f"must be a mapping, got {type(value).__name__}")
        return Section(value, self.file, self.path(key))

    def sections(self, key: str) -> list[Section]:
        """A YAML list of mappings as a list of :class:`Section`."""
        value = self.raw(key)
        if not isinstance(value, list) or not value:
            raise self.error(key, "must be a non-empty list of mappings")
        out = []
        for i, item in enumerate(value):
            if not isinstance(item, Mapping):
                raise self.error(f"{key}[{i}]", "must be a mapping")
            out.append(Section(item, self.file, f"{self.path(key)}[{i}]"))
        return out

    def string(self, key: str, default: Any = ..., choices: list[str] | None = None) -> str:
        """A string value, optionally restricted to ``choices``."""
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(key, f"must be one of {', '.join(choices)}, got {value!r}")
        return value

    def boolean(self, key: str, default: Any = ...) -> bool:
        """A true/false value."""
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, got {value!r}")
        return value

    def integer(self, key: str, default: Any = ..., *, min: int | None = None, max: int | None = None) -> int:
        """An integer value within ``[min, max]``."""
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"must be an integer, got {value!r}")
        if (min is not None and value < min) or (max is not None and value > max):
            raise self.error(key, f"must be in [{min}, {max}], got {value}")
        return value

    def quantity(
        self,
        key: str,
        dim: str,
        default: Any = ...,
        *,
        gt: float | None = None,
        ge: float | None = None,
        lt: float | None = None,
        le: float | None = None,
        shape: tuple[int, ...] | None = None,
    ) -> Any:
        """A number or array with a unit, converted to SI.

        Parameters
        ----------
        key : str
            Key in this section.
        dim : str
            Expected dimension, e.g. ``"length"``, ``"angle"``, ``"speed"``;
            the unit written in the file must be of this dimension.
        default : optional
            Value (already SI) when the key is absent; absent and no default
            raises.
        gt, ge, lt, le : float, optional
            Bounds checked on the SI value (every element for arrays), with
            the message stated in the default unit of ``dim``.
        shape : tuple of int, optional
            Required array shape; ``None`` means a scalar.

        Returns
        -------
        float or numpy.ndarray
            The value in SI units.
        """
        if key not in self._data:
            if default is ...:
                raise self.error(key, "missing required key")
            return default
        raw = self._data[key]
        if isinstance(raw, Mapping):
            extra = set(raw) - {"value", "unit", "source", "note"}
            if extra:
                raise self.error(key, f"quantity keys are value, unit, source, note; got {sorted(extra)}")
            if "value" not in raw:
                raise self.error(key, "quantity needs a 'value'")
            unit = raw.get("unit", None)
            value = raw["value"]
        else:
            unit, value = None, raw
        if unit is None:
            if dim != "dimensionless":
                raise self.error(
                    key,
                    f"needs a unit (write {{value: ..., unit: ...}}); allowed units: {_allowed_units(dim)}",
                )
            unit = "1"
        unit = str(unit)
        if unit not in UNITS or UNITS[unit][0] != dim:
            raise self.error(key, wrong_unit_message(unit, dim))
        factor = UNITS[unit][1]
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise self.error(key, f"value must be numeric, got {value!r}") from None
        if shape is None:
            if arr.ndim != 0:
                raise self.error(key, f"must be a single number, got shape {arr.shape}")
        elif arr.shape != tuple(shape):
            raise self.error(key, f"must have shape {tuple(shape)}, got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise self.error(key, "must be finite")
        si = arr * factor
        du = _DIM_DEFAULT_UNIT[dim]

        def fmt(x: float) -> str:
            return f"{x / factor:g} {unit}" if unit != du else f"{x:g} {du}"

        checks = (
            (gt, lambda a, b: a > b, ">"),
            (ge, lambda a, b: a >= b, ">="),
            (lt, lambda a, b: a < b, "<"),
            (le, lambda a, b: a <= b, "<="),
        )
        for bound, ok, op in checks:
            if bound is not None and not np.all(ok(si, bound)):
                bad = si[~ok(si, bound)] if si.ndim else si
                bad_val = float(np.ravel(bad)[0])
                raise self.error(key, f"must be {op} {fmt(bound)}, got {fmt(bad_val)}")
        return float(si) if shape is None else si

    def number(self, key: str, default: Any = ..., **bounds: float | None) -> float:
        """A dimensionless number (bare or with unit "1")."""
        return self.quantity(key, "dimensionless", default, **bounds)
