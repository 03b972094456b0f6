"""Capability specification (``config/capability/*.yaml``) and the Beaufort environment table.

A spec names the vessel, thruster, environment-table, controller and sensor files
(paths relative to the spec), the wave-load model, the directions and cases; see
``config/capability/supply_rated.yaml``.  Every problem is a one-line
:class:`dp_core.config.ConfigError` naming the file, the key and what is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.config import ConfigError, Section, load_yaml
from dp_core.thrusters import THRUSTER_NAMES, ThrusterParams, load_thrusters
from dp_core.vessel_params import VesselParams, load_vessel

__all__ = ["CASES", "BeaufortTable", "CapabilitySpec", "Level3Spec", "load_spec"]

#: Cases of a capability analysis: intact and each single azimuth failed.
CASES = ("intact", *(f"{name}_failed" for name in THRUSTER_NAMES))


@dataclass(frozen=True)
class BeaufortTable:
    """Co-linear Level 1 environments per Beaufort number (SI), ascending."""

    number: np.ndarray  # (n,) int
    wind: np.ndarray  # (n,) m/s, 10 m mean
    hs: np.ndarray  # (n,) m
    tp: np.ndarray  # (n,) s
    current: np.ndarray  # (n,) m/s
    gamma: float

    def at_wind(self, wind: float) -> tuple[float, float, float]:
        """``(hs, tp, current)`` at a wind speed: linear between the table's levels (0 at rest)."""
        w = np.concatenate([[0.0], self.wind])
        hs = float(np.interp(wind, w, np.concatenate([[0.0], self.hs])))
        tp = float(np.interp(wind, w, np.concatenate([[self.tp[0]], self.tp])))
        cur = float(np.interp(wind, w, np.concatenate([[0.0], self.current])))
        return hs, tp, cur

    def beaufort(self, wind: float) -> int:
        """Highest Beaufort number whose upper wind speed is at most ``wind`` (0 below the first)."""
        held = self.number[self.wind <= wind + 1e-9]
        return int(held.max()) if held.size else 0

    @classmethod
    def load(cls, path: Path) -> BeaufortTable:
        sec = load_yaml(path).section("beaufort")
        sec.reject_unknown({"source_wind", "source_waves", "source_current", "tp_over_tz", "gamma", "levels"})
        ratio = sec.number("tp_over_tz", gt=1.0, lt=2.0)
        gamma = sec.number("gamma", ge=1.0, le=10.0)
        rows = []
        for lv in sec.sections("levels"):
            lv.reject_unknown({"number", "wind", "hs", "tz", "current"})
            rows.append(
                (
                    lv.integer("number", min=0, max=17),
                    lv.quantity("wind", "speed", gt=0.0),
                    lv.quantity("hs", "length", ge=0.0),
                    ratio * lv.quantity("tz", "time", gt=0.0),
                    lv.quantity("current", "speed", ge=0.0),
                )
            )
        arr = np.array(rows, dtype=float)
        for col, key in ((0, "number"), (1, "wind")):
            if np.any(np.diff(arr[:, col]) <= 0.0):
                raise sec.error("levels", f"{key} must increase from level to level")
        return cls(arr[:, 0].astype(int), arr[:, 1], arr[:, 2], arr[:, 3], arr[:, 4], gamma)


@dataclass(frozen=True)
class Level3Spec:
    """Time-domain (Level 3) settings."""

    enabled: bool = True
    seeds: tuple[int, ...] = (1, 2, 3, 4, 5)
    duration: float = 900.0
    warmup: float = 300.0
    footprint_position: float = 5.0
    footprint_heading: float = math.radians(3.0)
    wind_fractions: tuple[float, ...] = (1.0, 0.85, 0.7, 0.55, 0.4)
    failure_time: float = 300.0
    transient_window: float = 400.0
    transient_loss: float = 20.0
    transient_seeds: tuple[int, ...] | None = None  # None: the same as ``seeds``
    workers: int = 2
    sensor_noise: bool = False


@dataclass
class CapabilitySpec:
    """A parsed capability spec (SI)."""

    name: str
    path: Path
    files: dict[str, Path]
    vessel: VesselParams
    thrusters: ThrusterParams
    table: BeaufortTable
    waves: dict[str, Any]
    wind_vessel_type: str
    current_load: str
    heading: float
    directions: np.ndarray  # rad, environment FROM, relative to the bow
    cases: tuple[str, ...]
    level3: Level3Spec = field(default_factory=Level3Spec)
    thesis_check: Path | None = None


def _file(sec: Section, base: Path, key: str) -> Path:
    rel = sec.string(key)
    p = (base / rel).resolve()
    if not p.is_file():
        raise sec.error(key, f"file not found: {rel}")
    return p


def load_spec(path: str | Path) -> CapabilitySpec:
    """Read and validate a capability spec and every file it names (ConfigError on bad input)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: capability spec not found")
    top = load_yaml(path)
    top.reject_unknown({"capability"})
    sec = top.section("capability")
    sec.reject_unknown(
        {
            "name",
            "files",
            "waves",
            "wind_vessel_type",
            "current_load",
            "heading",
            "directions",
            "cases",
            "level3",
            "thesis_check",
        }
    )
    fs = sec.section("files")
    fs.reject_unknown({"vessel", "thrusters", "environments", "controller", "sensors"})
    files = {k: _file(fs, path.parent, k) for k in ("vessel", "thrusters", "environments")}
    for k in ("controller", "sensors"):
        if k in fs:
            files[k] = _file(fs, path.parent, k)
    vessel = load_vessel(files["vessel"])
    ws = sec.section("waves", optional=True)
    ws.reject_unknown({"model", "shipx_file", "hull_file", "first_order_motion", "mean_drift"})
    from dp_core.environment import first_order_motion_choice, mean_drift_choice, wave_load_choice

    _, model, wave_file = wave_load_choice(ws, vessel)  # without model: the vessel file's
    motion, _ = first_order_motion_choice(ws, vessel)
    waves = {"model": model, "file": wave_file, "first_order_motion": motion,
             "mean_drift": mean_drift_choice(ws, vessel)}  # fmt: skip
    from dp_core.environment.wind import BLENDERMANN

    ds = sec.section("directions", optional=True)
    ds.reject_unknown({"start", "stop", "step"})
    start = ds.quantity("start", "angle", 0.0, ge=0.0, lt=2 * math.pi)
    stop = ds.quantity("stop", "angle", math.radians(350.0), ge=0.0, lt=2 * math.pi)
    step = ds.quantity("step", "angle", math.radians(10.0), gt=0.0, le=math.pi)
    if stop < start:
        raise ds.error("stop", "must be >= start")
    directions = np.arange(start, stop + 0.5 * step, step)
    cases = sec.raw("cases", list(CASES))
    if not isinstance(cases, list) or not cases:
        raise sec.error("cases", f"must be a non-empty list of {', '.join(CASES)}")
    for c in cases:
        if c not in CASES:
            raise sec.error("cases", f"unknown case {c!r}; allowed: {', '.join(CASES)}")
    l3 = sec.section("level3", optional=True)
    l3.reject_unknown(set(Level3Spec.__dataclass_fields__))
    seeds = l3.raw("seeds", [1, 2, 3, 4, 5])
    fracs = l3.raw("wind_fractions", [1.0, 0.85, 0.7, 0.55, 0.4])
    tseeds = l3.raw("transient_seeds", None)
    for key, value in (("seeds", seeds), ("transient_seeds", tseeds)):
        if value is None and key == "transient_seeds":
            continue
        if not (isinstance(value, list) and value and all(isinstance(s, int) and s >= 0 for s in value)):
            raise l3.error(key, "must be a non-empty list of non-negative integers")
    if not (
        isinstance(fracs, list) and fracs and all(isinstance(f, int | float) and 0 < f <= 1 for f in fracs)
    ):
        raise l3.error("wind_fractions", "must be a non-empty list of numbers in (0, 1]")
    level3 = Level3Spec(
        enabled=l3.boolean("enabled", True),
        seeds=tuple(seeds),
        duration=l3.quantity("duration", "time", 900.0, gt=0.0),
        warmup=l3.quantity("warmup", "time", 300.0, ge=0.0),
        footprint_position=l3.quantity("footprint_position", "length", 5.0, gt=0.0),
        footprint_heading=l3.quantity("footprint_heading", "angle", math.radians(3.0), gt=0.0),
        wind_fractions=tuple(sorted((float(f) for f in fracs), reverse=True)),
        failure_time=l3.quantity("failure_time", "time", 300.0, gt=0.0),
        transient_window=l3.quantity("transient_window", "time", 400.0, gt=0.0),
        transient_loss=l3.quantity("transient_loss", "length", 20.0, gt=0.0),
        transient_seeds=None if tseeds is None else tuple(tseeds),
        workers=l3.integer("workers", 2, min=1, max=64),
        sensor_noise=l3.boolean("sensor_noise", False),
    )
    if level3.warmup >= level3.duration:
        raise l3.error("warmup", "must be shorter than the duration")
    if level3.transient_loss <= level3.footprint_position:
        raise l3.error("transient_loss", "must be larger than footprint_position")
    return CapabilitySpec(
        name=sec.string("name", path.stem),
        path=path,
        files=files,
        vessel=vessel,
        thrusters=load_thrusters(files["thrusters"]),
        table=BeaufortTable.load(files["environments"]),
        waves=waves,
        wind_vessel_type=sec.string("wind_vessel_type", "offshore_supply", choices=list(BLENDERMANN)),
        current_load=sec.string("current_load", "vessel", choices=["vessel", "drag"]),
        heading=sec.quantity("heading", "angle", 0.0),
        directions=directions,
        cases=tuple(cases),
        level3=level3,
        thesis_check=_file(sec, path.parent, "thesis_check") if "thesis_check" in sec else None,
    )
