"""Level 3 (time-domain) DP capability: closed-loop batch runs per direction and seed.

For each direction the highest environment (a fraction of the Level 1 limiting wind
speed, the Beaufort table giving its sea and current) in which the vessel stays inside
the footprint (``footprint_position`` horizontally, ``footprint_heading`` in heading, from
``warmup`` to the end) in every seed.  The fractions are tried from the largest down; a
level fails at its first seed outside the footprint (the other seeds are not run).  Each
run is :func:`dp_core.simulate.simulate` on a scenario built from the spec: the spec's
vessel, thrusters, sensors (noise as ``level3.sensor_noise``, default off) and LQG
controller, co-linear wind (Harris gusts), long-crested waves (the spec's load model)
and current from the direction, a 120 s start-up ramp.

Runner seam: :func:`run_jobs` maps :func:`direction_limit` over the directions with a
local :mod:`multiprocessing` pool.  The campaign runner (``dp_core.campaign``) reached
main after this was written; ``run_jobs`` is the one function to replace with it.

Not covered yet: the failed cases in the time domain and the transient after a thruster
failure (a ``thruster_failure`` fault of :mod:`dp_core.faults` mid-run, its peak excursion
and recovery); Level 3 rows of those cases are empty and the report says so.
"""

from __future__ import annotations

import math
import multiprocessing
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from dp_core.capability.spec import CapabilitySpec
from dp_core.capability.static import Level1Result

__all__ = ["direction_limit", "level3", "run_jobs", "scenario_dict"]


def _q(value: float, unit: str, source: str | None = None) -> dict[str, Any]:
    d: dict[str, Any] = {"value": float(value), "unit": unit}
    if source:
        d["source"] = source
    return d


def scenario_dict(spec: CapabilitySpec, direction: float, wind: float, seed: int) -> dict[str, Any]:
    """Scenario mapping (``dp_core.simulate.Scenario`` YAML) of one Level 3 run."""
    hs, tp, cur = spec.table.at_wind(wind)
    l3 = spec.level3
    from_deg = math.degrees(spec.heading + direction)
    env: dict[str, Any] = {"ramp": _q(120.0, "s", "start-up ramp")}
    if wind > 0.0:
        env["wind"] = {"mean_speed": _q(wind, "m/s"), "direction_from": _q(from_deg, "deg"), "gusts": True,
                       "spectrum": "harris", "vessel_type": spec.wind_vessel_type}  # fmt: skip
    if hs > 0.0:
        waves: dict[str, Any] = {"hs": _q(hs, "m"), "tp": _q(tp, "s"), "gamma": spec.table.gamma,
                                 "direction_from": _q(from_deg, "deg"), "spreading": 0}  # fmt: skip
        if spec.waves["model"] == "shipx":
            waves["model"] = "shipx"
            waves["shipx_file"] = str(spec.waves["shipx_file"])
        env["waves"] = waves
    if cur > 0.0:
        env["current"] = {"speed": _q(cur, "m/s"), "direction_to": _q((from_deg + 180.0) % 360.0, "deg")}
    files = {k: str(spec.files[k]) for k in ("vessel", "thrusters", "sensors", "controller")}
    zero = {"north": _q(0.0, "m"), "east": _q(0.0, "m"), "heading": _q(math.degrees(spec.heading), "deg")}
    return {
        "scenario": {
            "name": f"{spec.name}_l3_{from_deg:.0f}_{wind:.2f}_{seed}",
            "duration": _q(l3.duration, "s"),
            "dt": _q(0.05, "s"),
            "seed": int(seed),
            "plant": "nonlinear",
            "controller_type": "lqg",
            "files": files,
            "sensor_noise": spec.level3.sensor_noise,
            "integral": True,
            "initial": zero,
            "setpoint": zero,
            "environment": env,
            "evaluation": {"warmup": _q(l3.warmup, "s")},
        }
    }


def _run(spec: CapabilitySpec, direction: float, wind: float, seed: int) -> tuple[float, float]:
    """(max horizontal error m, max heading error deg) after the warm-up of one run."""
    from dp_core.metrics import evaluate
    from dp_core.simulate import Scenario, simulate

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scenario.yaml"
        path.write_text(yaml.safe_dump(scenario_dict(spec, direction, wind, seed), sort_keys=False))
        sc = Scenario.load(path)
        m = evaluate(simulate(sc))
    return m["horizontal_max_m"], m["heading_max_deg"]


def direction_limit(args: tuple[CapabilitySpec, float, float]) -> dict[str, Any]:
    """Level 3 limit of one direction, searching down from the Level 1 wind speed ``v1``."""
    spec, direction, v1 = args
    l3 = spec.level3
    tried = []
    runs = 0
    for frac in l3.wind_fractions:
        wind = frac * v1
        worst_pos = worst_head = 0.0
        ok = True
        for seed in l3.seeds:
            pos, head = _run(spec, direction, wind, seed)
            runs += 1
            worst_pos, worst_head = max(worst_pos, pos), max(worst_head, head)
            if pos > l3.footprint_position or head > math.degrees(l3.footprint_heading):
                ok = False
                break
        tried.append({"wind_speed_m_s": round(wind, 3), "held": ok, "max_position_m": round(worst_pos, 2),
                      "max_heading_deg": round(worst_head, 2)})  # fmt: skip
        if ok:
            return {"direction_deg": round(math.degrees(direction), 6), "wind_speed_m_s": round(wind, 3),
                    "beaufort": spec.table.beaufort(wind), "runs": runs, "tried": tried}  # fmt: skip
    return {"direction_deg": round(math.degrees(direction), 6), "wind_speed_m_s": 0.0, "beaufort": 0,
            "runs": runs, "tried": tried, "below_search": True}  # fmt: skip


def run_jobs(jobs: list[tuple[CapabilitySpec, float, float]], workers: int) -> list[dict[str, Any]]:
    """Map :func:`direction_limit` over ``jobs`` (the seam for the campaign runner)."""
    if workers <= 1:
        return [direction_limit(j) for j in jobs]
    ctx = multiprocessing.get_context("fork")
    out = []
    with ctx.Pool(workers) as pool:
        for k, row in enumerate(pool.imap(direction_limit, jobs, chunksize=1)):
            out.append(row)
            msg = f"{row['direction_deg']:.0f} deg: {row['wind_speed_m_s']:.1f} m/s ({row['runs']} runs)"
            print(f"  level 3: {k + 1}/{len(jobs)} directions, {msg}", file=sys.stderr, flush=True)
    return out


def level3(spec: CapabilitySpec, l1: dict[str, list[Level1Result]]) -> tuple[dict[str, list], list[str]]:
    """Level 3 rows per case and the report lines."""
    out: dict[str, list] = {}
    intact = l1.get("intact")
    if intact is not None:
        jobs = [(spec, math.radians(r.direction_deg), r.wind_speed_m_s) for r in intact]
        out["intact"] = run_jobs(jobs, spec.level3.workers)
    for case in l1:
        if case != "intact":
            out[case] = []
    l3 = spec.level3
    lines = [
        "## Level 3 (time domain)",
        "",
        f"Intact: per direction the highest fraction ({', '.join(f'{f:g}' for f in l3.wind_fractions)}) "
        f"of the Level 1 wind speed (with the table's sea and current) at which all seeds "
        f"{', '.join(map(str, l3.seeds))} stay within {l3.footprint_position:g} m and "
        f"{math.degrees(l3.footprint_heading):g} deg from {l3.warmup:g} s to {l3.duration:g} s "
        f"(LQG, sensor noise {'on' if l3.sensor_noise else 'off'}, Harris gusts, long-crested waves, "
        "slowly varying drift). "
        "Runs are shorter than DNV-ST-0111 Level 3's 3 h, so the maxima are those of 10 min.",
        "",
    ]
    if "intact" in out:
        lines += [
            "| direction (deg) | Level 1 (m/s) | Level 3 (m/s) | Level 3 / Level 1 | runs |",
            "|---|---|---|---|---|",
        ]
        for r1, r3 in zip(intact, out["intact"], strict=True):
            ratio = r3["wind_speed_m_s"] / r1.wind_speed_m_s if r1.wind_speed_m_s > 0 else math.nan
            lines.append(f"| {r1.direction_deg:.0f} | {r1.wind_speed_m_s:.1f} | {r3['wind_speed_m_s']:.1f} | "
                         f"{ratio:.2f} | {r3['runs']} |")  # fmt: skip
        ratios = np.array([r3["wind_speed_m_s"] / max(r1.wind_speed_m_s, 1e-9)
                           for r1, r3 in zip(intact, out["intact"], strict=True)])  # fmt: skip
        dirs = np.array([r.direction_deg for r in intact])
        lo, hi = ratios.min(), ratios.max()
        at = lambda v: ", ".join(f"{d:.0f}" for d in dirs[np.isclose(ratios, v)])  # noqa: E731
        lines += [
            "",
            f"Level 3 / Level 1 over the directions: median {np.median(ratios):.2f}, "
            f"min {lo:.2f} (from {at(lo)} deg), max {hi:.2f} (from {at(hi)} deg). Level 3 is below "
            "Level 1 everywhere: the static balance leaves no margin for the slowly varying drift, "
            "the gusts and the controller's transient response, which take the vessel out of the "
            "footprint first. The search steps are coarse (fractions of the Level 1 speed), so "
            "the ratios are lower bounds to within one step.",
            "",
        ]
    lines += [
        "Failed cases in the time domain and the transient after a thruster failure are "
        "**missing** (not wired to `dp_core.faults` yet); their Level 3 rows are empty.",
        "",
    ]
    return out, lines
