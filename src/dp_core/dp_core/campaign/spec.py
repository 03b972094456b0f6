"""Campaign specification: a base scenario, seeds and a grid of scenario values.

A spec file (YAML, the project's unit conventions of :mod:`dp_core.config`)::

    campaign:
      name: exp6_wind_directions          # optional (default: the file's stem)
      scenario: ../config/scenarios/exp6_full_environment_noise.yaml
      duration: {value: 600, unit: s}     # optional (default: the scenario's)
      seeds: {from: 1, to: 100}           # or {values: [1, 5, 9]}
      grid:                               # optional: dotted scenario key -> values
        environment.wind.direction_from: {values: [0, 45, 90], unit: deg}
        faults:                           # a whole YAML value per case (no unit)
          values: [[], [{kind: gyro_dropout, start: {value: 300, unit: s}, duration: {value: 60, unit: s}}]]
        controller_type: {values: [lqg, pid]}
        files.controller:                 # paired with controller_type, not crossed with it
          values: [../config/controller/lqg.yaml, ../config/controller/pid.yaml]
          with: controller_type
      set:                                # optional: dotted scenario key -> one value, every case
        evaluation.warmup: {value: 120, unit: s}
      metrics: [horizontal_max_m, heading_max_deg]   # optional: report/figure metrics

Every grid (and ``set``) key is a dotted path below the scenario file's ``scenario:`` mapping; the
cases are the cross product of the grid values and the seeds, except that an axis with
``with: KEY`` goes one to one with the grid key ``KEY`` (as many values, the i-th with
the i-th; e.g. a controller type and its file, or the Hs, Tp and wind speed of a sea
state) instead of being crossed with it.  A value with a
``unit`` replaces the scenario's quantity (``{value: v, unit: u}``, its unit must be
of the same dimension as the scenario's own); one without replaces a plain value
(string, number, boolean, or a whole list or mapping such as a ``faults:`` list, which
the results table holds as JSON text).  File names under ``files.`` resolve against the spec
file.  The scenario path resolves against the spec file, else the working directory.

Everything is checked before a case runs: every distinct combination of grid values
is applied to the scenario and the result validated as :meth:`Scenario.load` does,
so a bad spec fails with one line naming the spec file, the key and what is allowed.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dp_core.config import UNITS, ConfigError, Section, load_yaml, wrong_unit_message

__all__ = ["CampaignSpec", "Case", "GridAxis", "apply_overrides", "load_spec", "value_label"]

#: metrics shown in the report and figures when the spec names none (dp-batch metrics.json names)
DEFAULT_METRICS = (
    "horizontal_max_m",
    "horizontal_rms_m",
    "horizontal_p95_m",
    "heading_max_deg",
    "peak_fraction",
)
#: metrics of :func:`dp_core.metrics.evaluate` that measure the machine, not the run
TIMING_KEYS = frozenset({"wall_seconds", "realtime_factor"})
_SPEC_KEYS = {"name", "scenario", "duration", "seeds", "grid", "set", "metrics"}


@dataclass(frozen=True)
class GridAxis:
    """One swept scenario key.

    Attributes
    ----------
    key : str
        Dotted path below ``scenario:`` in the scenario file.
    values : tuple
        The values as written in the spec (in ``unit`` when it has one).
    unit : str or None
        Unit of ``values`` (a :data:`dp_core.config.UNITS` key), None for plain values.
    linked : str or None
        The grid key whose values this axis pairs with one to one (``with:``), or None
        for an axis crossed with the others.
    """

    key: str
    values: tuple[Any, ...]
    unit: str | None
    linked: str | None = None

    def override(self, value: Any) -> Any:
        """The raw YAML value written into the scenario for ``value``."""
        if self.unit is None:
            return value
        return {"value": value, "unit": self.unit, "source": "campaign grid"}


@dataclass(frozen=True)
class Case:
    """One run of a campaign.

    Attributes
    ----------
    index : int
        Position in the campaign's case list (grid-major, seeds fastest).
    values : tuple
        One value per grid axis, as written in the spec.
    seed : int
        Scenario seed of the run.
    case_id : str
        Stable identifier (hash of the grid values and seed): the journal's key.
    """

    index: int
    values: tuple[Any, ...]
    seed: int
    case_id: str


@dataclass(frozen=True)
class CampaignSpec:
    """A parsed, validated campaign.

    Attributes
    ----------
    path : pathlib.Path
        The spec file.
    name : str
        Campaign name.
    scenario_path : pathlib.Path
        Absolute path of the base scenario file.
    scenario_data : dict
        The base scenario file's parsed mapping (grid values are applied to a copy).
    duration : float or None
        Run length (s); None keeps the scenario's.
    seeds : tuple of int
        Seeds of every grid point.
    grid : tuple of GridAxis
        Swept keys (possibly empty: seeds only).
    fixed : tuple of GridAxis
        ``set:`` keys: one value each, applied to every case.
    metrics : tuple of str
        Metrics shown in the report and figures.
    fingerprint : str
        Hash of everything that determines the results (spec, scenario and referenced
        files' contents): a results folder belongs to one fingerprint.
    """

    path: Path
    name: str
    scenario_path: Path
    scenario_data: dict
    duration: float | None
    seeds: tuple[int, ...]
    grid: tuple[GridAxis, ...]
    fixed: tuple[GridAxis, ...]
    metrics: tuple[str, ...]
    fingerprint: str

    @property
    def grid_keys(self) -> tuple[str, ...]:
        """Dotted keys of the grid axes."""
        return tuple(a.key for a in self.grid)

    def combinations(self) -> list[tuple[Any, ...]]:
        """Every combination of grid values, one value per axis (one empty tuple without a
        grid): the cross product of the axes without ``with:``, the last fastest; a linked
        axis takes the value at its partner's position."""
        primary = [i for i, a in enumerate(self.grid) if a.linked is None]
        where = {a.key: i for i, a in enumerate(self.grid)}
        out = []
        for idx in itertools.product(*(range(len(self.grid[i].values)) for i in primary)):
            pos = dict(zip(primary, idx))
            out.append(
                tuple(
                    a.values[pos[i] if a.linked is None else pos[where[a.linked]]]
                    for i, a in enumerate(self.grid)
                )
            )
        return out

    def overrides(self, values: tuple[Any, ...]) -> tuple[tuple[str, Any], ...]:
        """``(dotted key, raw YAML value)`` pairs of one grid combination (hashable order)."""
        fixed = tuple((a.key, _freeze(a.override(a.values[0]))) for a in self.fixed)
        return fixed + tuple((a.key, _freeze(a.override(v))) for a, v in zip(self.grid, values))

    def cases(self) -> list[Case]:
        """The campaign's cases: every grid combination crossed with every seed."""
        out = []
        for values in self.combinations():
            for seed in self.seeds:
                ident = json.dumps({"grid": list(values), "seed": seed}, sort_keys=True, default=str)
                case_id = hashlib.sha1(ident.encode()).hexdigest()[:16]
                out.append(Case(len(out), tuple(values), seed, case_id))
        return out

    def scenario_mapping(self, overrides: tuple[tuple[str, Any], ...]) -> dict:
        """A copy of the scenario file's mapping with ``overrides`` applied."""
        return apply_overrides(self.scenario_data, overrides, str(self.scenario_path))


_MAP = "\0map"  # marks a frozen mapping (a list of pairs stays a list)


def _freeze(x: Any) -> Any:
    """Hashable form of a raw YAML value (mappings as marked sorted item tuples)."""
    if isinstance(x, Mapping):
        return (_MAP, *sorted((k, _freeze(v)) for k, v in x.items()))
    if isinstance(x, list | tuple):
        return tuple(_freeze(v) for v in x)
    return x


def _thaw(x: Any) -> Any:
    if isinstance(x, tuple) and x and x[0] == _MAP:
        return {k: _thaw(v) for k, v in x[1:]}
    if isinstance(x, tuple):
        return [_thaw(v) for v in x]
    return x


def value_label(v: Any) -> Any:
    """A grid value as it goes into the results table: structured values as JSON text."""
    return json.dumps(v, sort_keys=True) if isinstance(v, Mapping | list) else v


def apply_overrides(data: Mapping, overrides: tuple[tuple[str, Any], ...], file: str = "scenario") -> dict:
    """Copy of a scenario file's mapping with dotted keys below ``scenario:`` replaced.

    Raises
    ------
    ConfigError
        If a key's parent is not a mapping of the scenario (unknown scenario path).
    """
    out = copy.deepcopy(dict(data))
    for key, value in overrides:
        node = out.get("scenario")
        parts = key.split(".")
        where = "scenario"
        for part in parts[:-1]:
            if not isinstance(node, dict) or part not in node or not isinstance(node[part], dict):
                have = ", ".join(sorted(node)) if isinstance(node, dict) else "nothing"
                raise ConfigError(f"{file}: {where}: has no mapping {part!r} (it has: {have})")
            node = node[part]
            where = f"{where}.{part}"
        if not isinstance(node, dict):
            raise ConfigError(f"{file}: {where}: not a mapping")
        node[parts[-1]] = _thaw(value)
    return out


def _scenario_leaf(data: Mapping, key: str) -> tuple[bool, Any, str | None]:
    """``(exists, value, problem)`` of a dotted key below ``scenario:``.

    ``problem`` describes a missing parent mapping (an unknown scenario path), else None.
    """
    node: Any = data.get("scenario", {})
    parts = key.split(".")
    where = "scenario"
    for part in parts[:-1]:
        if not isinstance(node.get(part), Mapping):
            return False, None, f"{where} has no mapping {part!r} (it has: {', '.join(sorted(node))})"
        node = node[part]
        where = f"{where}.{part}"
    return parts[-1] in node, node.get(parts[-1]), None


def _resolve_scenario(spec_file: Path, rel: str) -> Path | None:
    for base in (spec_file.parent, Path.cwd()):
        p = (base / rel).resolve()
        if p.is_file():
            return p
    return None


def _seeds(sec: Section) -> tuple[int, ...]:
    raw = sec.raw("seeds")
    if isinstance(raw, list):
        seeds = raw
    elif isinstance(raw, Mapping):
        s = sec.section("seeds")
        if "values" in s:
            s.reject_unknown({"values"})
            seeds = s.raw("values")
            if not isinstance(seeds, list):
                raise s.error("values", f"must be a list of integers >= 0, got {seeds!r}")
        else:
            s.reject_unknown({"from", "to"})
            lo = s.integer("from", min=0)
            hi = s.integer("to", min=0)
            seeds = list(range(lo, hi + 1))
            if not seeds:
                raise sec.error("seeds", f"empty: 'to' ({hi}) is below 'from' ({lo})")
    else:
        raise sec.error("seeds", f"must be {{from: A, to: B}}, {{values: [...]}} or a list, got {raw!r}")
    if not seeds:
        raise sec.error("seeds", "empty: give at least one seed")
    for s_ in seeds:
        if isinstance(s_, bool) or not isinstance(s_, int) or s_ < 0:
            raise sec.error("seeds", f"seeds must be integers >= 0, got {s_!r}")
    if len(set(seeds)) != len(seeds):
        raise sec.error("seeds", "repeated seed")
    return tuple(seeds)


def _axis(
    grid: Section, key: str, spec_file: Path, scenario: Path, data: Mapping, single: bool = False
) -> GridAxis:
    if single:  # a ``set:`` entry: {value: v, unit: u} or a plain value
        raw = grid.raw(key)
        if isinstance(raw, Mapping):
            sec = grid.section(key)
            sec.reject_unknown({"value", "unit", "source", "note"})
            raw = {**raw, "values": [sec.raw("value")]}
            raw.pop("value")
        else:
            raw = {"values": [raw]}
        sec = Section(raw, grid.file, grid.path(key))
    else:
        sec = grid.section(key)
        sec.reject_unknown({"values", "unit", "with", "source", "note"})
    linked = None if single or "with" not in sec else sec.string("with")
    values = sec.raw("values")
    if not isinstance(values, list) or not values:
        raise sec.error("values", "must be a non-empty list")
    _exists, base, problem = _scenario_leaf(data, key)
    if problem is not None:
        raise grid.error(key, f"unknown scenario path: in {scenario.name}, {problem}")
    unit = sec.raw("unit", None)
    if isinstance(base, Mapping) and "value" not in base:
        raise grid.error(key, "is a mapping in the scenario; sweep one of its values (a dotted key below it)")
    if isinstance(base, Mapping) and "unit" in base:
        base_unit = str(base["unit"])
        dim = UNITS.get(base_unit, ("?", 0))[0]
        allowed = ", ".join(u for u, (d, _) in UNITS.items() if d == dim)
        if unit is None:
            raise grid.error(key, f"needs a unit (the scenario's is {base_unit!r}); allowed units: {allowed}")
        if str(unit) not in UNITS or UNITS[str(unit)][0] != dim:
            raise grid.error(key, wrong_unit_message(unit, dim))
    elif unit is not None and str(unit) not in UNITS:
        raise grid.error(key, f"unknown unit {unit!r}; allowed units: {', '.join(UNITS)}")
    for v in values:
        if unit is not None and isinstance(v, Mapping | list):
            raise grid.error(key, f"values with a unit must be plain numbers, got {v!r}")
        if unit is not None and (
            isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v)
        ):
            raise grid.error(key, f"values with a unit must be finite numbers, got {v!r}")
    # a linked axis may repeat a value (e.g. one Tp for two wind speeds): its partner's do not
    if linked is None and len({json.dumps(v, sort_keys=True) for v in values}) != len(values):
        raise grid.error(key, "repeated value")
    if key.startswith("files.") and unit is None:
        # file names in a spec are relative to the spec; the scenario needs absolute ones
        values = [str((spec_file.parent / str(v)).resolve()) for v in values]
    return GridAxis(key, tuple(values), None if unit is None else str(unit), linked)


def _check_links(grid: Section, axes: list[GridAxis]) -> None:
    """Each ``with:`` names another grid key, itself crossed (no chains), of as many values."""
    by_key = {a.key: a for a in axes}
    for a in axes:
        if a.linked is None:
            continue
        where = f"{a.key}.with"
        partner = by_key.get(a.linked)
        if a.linked == a.key:
            raise grid.error(where, "names the key itself; give another grid key")
        if partner is None:
            raise grid.error(where, f"{a.linked!r} is not a grid key; grid keys: {', '.join(by_key)}")
        if partner.linked is not None:
            raise grid.error(
                where, f"{a.linked!r} is itself paired with {partner.linked!r}; pair with {partner.linked!r}"
            )
        if len(a.values) != len(partner.values):
            raise grid.error(
                where,
                f"{len(a.values)} values, but {a.linked!r} has {len(partner.values)}; "
                "a paired axis needs one value per value of its partner",
            )


def _fingerprint(spec_text: str, scenario: Path, data: Mapping) -> str:
    h = hashlib.sha256(spec_text.encode())
    h.update(scenario.read_bytes())
    files = data.get("scenario", {}).get("files", {}) if isinstance(data.get("scenario"), Mapping) else {}
    for rel in sorted(str(v) for v in files.values()) if isinstance(files, Mapping) else []:
        p = (scenario.parent / rel).resolve()
        if p.is_file():
            h.update(p.read_bytes())
    return h.hexdigest()[:16]


def load_spec(path: str | Path, validate: bool = True) -> CampaignSpec:
    """Parse a campaign spec file and check it (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The spec file.
    validate : bool
        Also apply every distinct grid combination to the scenario and validate it
        (:meth:`dp_core.simulate.Scenario.load`).

    Raises
    ------
    ConfigError
        One line naming the spec file, the key and what is allowed.
    """
    path = Path(path)
    top = load_yaml(path)
    top.reject_unknown({"campaign"})
    sec = top.section("campaign")
    sec.reject_unknown(_SPEC_KEYS)
    rel = sec.string("scenario")
    scenario = _resolve_scenario(path, rel)
    if scenario is None:
        raise sec.error(
            "scenario", f"file not found: {rel} (relative to the spec file or the working directory)"
        )
    data = load_yaml(scenario)._data
    if not isinstance(data.get("scenario"), Mapping):
        raise sec.error("scenario", f"{rel} has no 'scenario:' mapping")
    duration = sec.quantity("duration", "time", None, gt=0.0)
    seeds = _seeds(sec)
    axes: list[GridAxis] = []
    if "grid" in sec:
        grid = sec.section("grid")
        if not grid.keys():
            raise sec.error(
                "grid", "empty; give at least one dotted scenario key with values, or leave grid out"
            )
        axes = [_axis(grid, key, path, scenario, data) for key in grid.keys()]
        _check_links(grid, axes)
    fixed: list[GridAxis] = []
    if "set" in sec:
        fixed_sec = sec.section("set")
        fixed = [_axis(fixed_sec, key, path, scenario, data, single=True) for key in fixed_sec.keys()]
        both = sorted({a.key for a in axes} & {a.key for a in fixed})
        if both:
            raise fixed_sec.error(both[0], "is also a grid key; give it in one of grid or set")
    for where, keys in (("grid", [a.key for a in axes]), ("set", [a.key for a in fixed])):
        # values a case would replace, so that every case of the sweep ran the same
        if "seed" in keys:
            raise sec.section(where).error(
                "seed", "each case's seed comes from campaign.seeds; give the seeds there"
            )
        if "duration" in keys and duration is not None:
            raise sec.section(where).error(
                "duration", "campaign.duration replaces the scenario's in every case; give one of the two"
            )
    metrics = DEFAULT_METRICS
    if "metrics" in sec:
        raw = sec.raw("metrics")
        if not isinstance(raw, list) or not raw or not all(isinstance(m, str) for m in raw):
            raise sec.error("metrics", f"must be a non-empty list of metric names, got {raw!r}")
        metrics = tuple(raw)
    spec = CampaignSpec(
        path=path,
        name=sec.string("name", path.stem),
        scenario_path=scenario,
        scenario_data=data,
        duration=duration,
        seeds=seeds,
        grid=tuple(axes),
        fixed=tuple(fixed),
        metrics=metrics,
        fingerprint=_fingerprint(path.read_text(), scenario, data),
    )
    if validate:
        validate_spec(spec, sec)
    return spec


def validate_spec(spec: CampaignSpec, sec: Section | None = None) -> None:
    """Apply every grid combination to the scenario and validate it; check metric names.

    Raises
    ------
    ConfigError
        Naming the spec file and the grid key whose value the scenario rejects.
    """
    from dp_core.simulate import Scenario, faults_after

    where = Section({}, str(spec.path), "campaign") if sec is None else sec
    grid = Section({}, str(spec.path), "campaign.grid")
    for n, values in enumerate(spec.combinations()):
        label = ", ".join(f"{a.key}={v!r}" for a, v in zip(spec.grid, values))
        ov = spec.overrides(values)
        try:
            sc = Scenario.load(spec.scenario_path, spec.scenario_mapping(ov))
        except ConfigError as exc:
            msg = str(exc)
            detail = msg.split(": ", 1)[1] if msg.startswith(str(spec.scenario_path)) else msg
            key = next((a.key for a in spec.grid if a.key in detail), None)
            if key is None:
                key = spec.grid[0].key if spec.grid else "scenario"
                raise (grid if spec.grid else where).error(
                    key, f"scenario {spec.scenario_path.name} rejects {label or 'the base'}: {detail}"
                ) from None
            raise grid.error(key, f"scenario {spec.scenario_path.name} rejects {label}: {detail}") from None
        if spec.duration is not None and spec.duration < 10 * sc.dt:
            raise where.error("duration", f"must be at least 10 time steps ({10 * sc.dt:g} s)")
        late = None if spec.duration is None else faults_after(sc, spec.duration)
        if late is not None:
            raise where.error("duration", f"{late}{f' (with {label})' if label else ''}")
        if spec.duration is not None and sc.warmup >= spec.duration:
            raise where.error(
                "duration",
                f"must be longer than the scenario's warm-up ({sc.warmup:g} s), got {spec.duration:g} s",
            )
        if n == 0:
            _check_metrics(spec, sc, where)


def _check_metrics(spec: CampaignSpec, scenario: Any, where: Section) -> None:
    """Check the spec's metric names against what :func:`evaluate` returns (a short probe run)."""
    from dp_core.metrics import EVALUATED, evaluate
    from dp_core.simulate import simulate

    ctrl_dt = scenario.params["controller"].dt
    probe = evaluate(simulate(scenario, duration=20 * ctrl_dt, record=EVALUATED), warmup=0.0)
    known = sorted(k for k in probe if k not in TIMING_KEYS)
    for m in spec.metrics:
        if m not in probe or m in TIMING_KEYS:
            raise where.error("metrics", f"unknown metric {m!r}; known: {', '.join(known)}")
