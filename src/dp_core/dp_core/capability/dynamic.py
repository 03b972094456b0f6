"""Level 3 (time-domain) DP capability: closed-loop batch runs per direction and seed.

Hold search, per case (intact, one azimuth failed from the start: a ``thruster_failure``
fault of :mod:`dp_core.faults` at 0 s) and direction: the highest environment (a
fraction of the Level 1 limiting wind speed, the Beaufort table giving its sea and
current) in which the vessel stays inside the footprint (``footprint_position``
horizontally, ``footprint_heading`` in heading, from ``warmup`` to the end) in every
seed.  The fractions are tried from the largest down and a level fails at its first
seed outside the footprint: that run stops there (``simulate(stop=...)``), the other
seeds are not run, and the seed that failed is tried first at the next level.  Only the
accepted level costs full runs, which is why the search goes down from Level 1 instead
of bisecting (a bisection accepts, at full cost, every level above the answer it
passes).  Where Level 1 is 0 (no static balance) the one level tried is the table's
lowest.

Transient, per failed azimuth and direction: the intact vessel in the intact Level 3
environment of that direction loses the azimuth at ``failure_time`` (``zero_thrust``);
the run goes on for ``transient_window``, or stops once the vessel is
``transient_loss`` off (lost).  Reported: peak horizontal and heading excursion after the
failure, and the recovery time, from the failure until the vessel is back inside the
footprint for the rest of the window (position alone, and position and heading).

Each run is :func:`dp_core.simulate.simulate` on a scenario built from the spec: the
spec's vessel, thrusters, sensors (noise as ``level3.sensor_noise``, default off) and
LQG controller, co-linear wind (Harris gusts), long-crested waves (the spec's load
model) and current from the direction, a 120 s start-up ramp.

Runner seam: :func:`run_jobs` maps a job function over a list with a local
:mod:`multiprocessing` pool; it is the one function to replace with the campaign runner
(``dp_core.campaign``).
"""

from __future__ import annotations

import math
import multiprocessing
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from dp_core.capability.spec import CapabilitySpec
from dp_core.capability.static import Level1Result
from dp_core.environment import MODEL_FILE_KEYS

__all__ = ["direction_limit", "level3", "run_jobs", "scenario_dict", "transient"]


def _q(value: float, unit: str, source: str | None = None) -> dict[str, Any]:
    d: dict[str, Any] = {"value": float(value), "unit": unit}
    if source:
        d["source"] = source
    return d


def _failure(thruster: str, start: float) -> dict[str, Any]:
    """A ``thruster_failure`` fault entry (:mod:`dp_core.faults`): zero thrust from ``start``."""
    return {"kind": "thruster_failure", "start": _q(start, "s"), "thruster": thruster, "mode": "zero_thrust"}


def scenario_dict(
    spec: CapabilitySpec,
    direction: float,
    wind: float,
    seed: int,
    faults: list[dict[str, Any]] | None = None,
    duration: float | None = None,
) -> dict[str, Any]:
    """Scenario mapping (``dp_core.simulate.Scenario`` YAML) of one Level 3 run.

    ``faults``: a ``faults:`` list (:mod:`dp_core.faults`); ``duration`` (s): default
    ``level3.duration``.
    """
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
        waves["model"] = spec.waves["model"]  # explicit: the spec's choice, not the vessel's again
        waves["first_order_motion"] = spec.waves["first_order_motion"]
        waves["mean_drift"] = spec.waves["mean_drift"]
        if spec.waves["file"] is not None:
            waves[MODEL_FILE_KEYS[spec.waves["model"]]] = str(spec.waves["file"])
        env["waves"] = waves
    if cur > 0.0:
        env["current"] = {"speed": _q(cur, "m/s"), "direction_to": _q((from_deg + 180.0) % 360.0, "deg")}
    files = {k: str(spec.files[k]) for k in ("vessel", "thrusters", "sensors", "controller")}
    zero = {"north": _q(0.0, "m"), "east": _q(0.0, "m"), "heading": _q(math.degrees(spec.heading), "deg")}
    return {
        "scenario": {
            "name": f"{spec.name}_l3_{from_deg:.0f}_{wind:.2f}_{seed}",
            "duration": _q(l3.duration if duration is None else duration, "s"),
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
            **({"faults": faults} if faults else {}),
        }
    }


def _simulate(
    spec: CapabilitySpec,
    direction: float,
    wind: float,
    seed: int,
    faults: list[dict[str, Any]] | None,
    duration: float | None,
    stop: Callable[[float, np.ndarray], bool],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """``(t, horizontal error m, heading error rad, stopped)`` of one run."""
    from dp_core.simulate import Scenario, simulate

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scenario.yaml"
        path.write_text(
            yaml.safe_dump(scenario_dict(spec, direction, wind, seed, faults, duration), sort_keys=False)
        )
        sc = Scenario.load(path)
        res = simulate(sc, stop=stop)
    e = res.error_ned
    stopped = res.t[-1] < sc.duration - 1e-6
    return res.t, np.hypot(e[:, 0], e[:, 1]), np.abs(e[:, 2]), bool(stopped)


def _errors(spec: CapabilitySpec, eta: np.ndarray) -> tuple[float, float]:
    """(horizontal m, |heading| rad) error of a pose against the spec's set point (the origin)."""
    d = (eta[2] - spec.heading + math.pi) % (2.0 * math.pi) - math.pi
    return math.hypot(eta[0], eta[1]), abs(d)


def _run(spec: CapabilitySpec, direction: float, wind: float, seed: int, failed: str | None = None):
    """(max horizontal error m, max heading error deg) after the warm-up of one hold run.

    ``failed``: the azimuth failed from the start.  The run stops at its first sample
    outside the footprint after the warm-up (it has failed; the maxima are then those up
    to that sample).
    """
    l3 = spec.level3

    def outside(t: float, eta: np.ndarray) -> bool:
        if t < l3.warmup:
            return False
        pos, head = _errors(spec, eta)
        return pos > l3.footprint_position or head > l3.footprint_heading

    faults = None if failed is None else [_failure(failed, 0.0)]
    t, pos, head, _ = _simulate(spec, direction, wind, seed, faults, None, outside)
    after = t >= l3.warmup
    return float(np.max(pos[after])), math.degrees(float(np.max(head[after])))


def direction_limit(args: tuple[CapabilitySpec, float, float] | tuple[CapabilitySpec, float, float, str]):
    """Level 3 limit of one direction and case, searching down from the Level 1 wind speed ``v1``.

    ``args = (spec, direction rad, v1 m/s[, case])``; ``case`` defaults to ``"intact"``.
    """
    spec, direction, v1 = args[:3]
    case = args[3] if len(args) > 3 else "intact"
    failed = None if case == "intact" else case.removesuffix("_failed")
    l3 = spec.level3
    winds = [f * v1 for f in l3.wind_fractions] if v1 > 0.0 else [float(spec.table.wind[0])]
    order = list(l3.seeds)
    tried = []
    runs = 0
    for wind in winds:
        worst_pos = worst_head = 0.0
        ok = True
        for seed in list(order):
            pos, head = _run(spec, direction, wind, seed, failed)
            runs += 1
            worst_pos, worst_head = max(worst_pos, pos), max(worst_head, head)
            if pos > l3.footprint_position or head > math.degrees(l3.footprint_heading):
                ok = False
                order.remove(seed)
                order.insert(0, seed)  # the seed that failed is the likeliest to fail next
                break
        tried.append({"wind_speed_m_s": round(wind, 3), "held": ok, "max_position_m": round(worst_pos, 2),
                      "max_heading_deg": round(worst_head, 2)})  # fmt: skip
        if ok:
            return {"direction_deg": round(math.degrees(direction), 6), "case": case,
                    "wind_speed_m_s": round(wind, 3), "beaufort": spec.table.beaufort(wind), "runs": runs,
                    "tried": tried}  # fmt: skip
    return {"direction_deg": round(math.degrees(direction), 6), "case": case, "wind_speed_m_s": 0.0,
            "beaufort": 0, "runs": runs, "tried": tried, "below_search": True}  # fmt: skip


def transient(args: tuple[CapabilitySpec, float, float, str]) -> dict[str, Any]:
    """Transient after losing ``thruster`` at ``failure_time`` in one direction (module docstring).

    ``args = (spec, direction rad, wind m/s, thruster)``: the environment is that of
    ``wind`` (the intact Level 3 limit); per seed the peak excursions after the failure
    and the recovery times, and their worst over the seeds.
    """
    spec, direction, wind, thruster = args
    l3 = spec.level3
    tf = l3.failure_time

    def lost(t: float, eta: np.ndarray) -> bool:
        return t > tf and _errors(spec, eta)[0] > l3.transient_loss

    seeds = l3.transient_seeds or l3.seeds
    per_seed = []
    for seed in seeds:
        t, pos, head, stopped = _simulate(
            spec, direction, wind, seed, [_failure(thruster, tf)], tf + l3.transient_window, lost
        )
        after = t >= tf
        ta, pa, ha = t[after], pos[after], head[after]

        def recovery(outside: np.ndarray, ta: np.ndarray = ta, stopped: bool = stopped) -> float | None:
            if stopped or outside[-1]:
                return None
            idx = np.flatnonzero(outside)
            return 0.0 if idx.size == 0 else float(ta[idx[-1] + 1] - tf)

        out_pos = pa > l3.footprint_position
        out_both = out_pos | (ha > l3.footprint_heading)
        per_seed.append(
            {
                "seed": seed,
                "peak_position_m": round(float(pa.max()), 2),
                "peak_heading_deg": round(math.degrees(float(ha.max())), 2),
                "lost": stopped,
                "recovery_position_s": recovery(out_pos),
                "recovery_s": recovery(out_both),
            }
        )

    def worst(key: str) -> float | None:
        vals = [r[key] for r in per_seed]
        return None if any(v is None for v in vals) else max(vals)

    return {
        "direction_deg": round(math.degrees(direction), 6),
        "thruster": thruster,
        "wind_speed_m_s": round(wind, 3),
        "peak_position_m": max(r["peak_position_m"] for r in per_seed),
        "peak_heading_deg": max(r["peak_heading_deg"] for r in per_seed),
        "lost": any(r["lost"] for r in per_seed),
        "recovery_position_s": worst("recovery_position_s"),
        "recovery_s": worst("recovery_s"),
        "seeds": per_seed,
    }


def _job(job: tuple[Callable[[Any], dict[str, Any]], Any]) -> dict[str, Any]:
    fn, args = job
    return fn(args)


def run_jobs(
    jobs: list[Any], workers: int, fn: Callable[[Any], dict[str, Any]] = direction_limit
) -> list[dict[str, Any]]:
    """Map ``fn`` (:func:`direction_limit`, :func:`transient`) over ``jobs`` (the campaign-runner seam)."""
    if workers <= 1:
        return [fn(j) for j in jobs]
    ctx = multiprocessing.get_context("fork")
    out = []
    with ctx.Pool(workers) as pool:
        for k, row in enumerate(pool.imap(_job, [(fn, j) for j in jobs], chunksize=1)):
            out.append(row)
            if k % 12 == 11 or k + 1 == len(jobs):
                print(f"  level 3 ({fn.__name__}): {k + 1}/{len(jobs)}", file=sys.stderr, flush=True)
    return out


def _fmt_s(v: float | None) -> str:
    return "not recovered" if v is None else f"{v:.0f}"


def level3(spec: CapabilitySpec, l1: dict[str, list[Level1Result]]) -> tuple[dict[str, list], list[str]]:
    """Level 3 rows per case, the transients (key ``"transient"``) and the report lines."""
    import time

    l3 = spec.level3
    out: dict[str, list] = {}
    t0 = time.perf_counter()
    jobs = [(spec, math.radians(r.direction_deg), r.wind_speed_m_s, case) for case in l1 for r in l1[case]]
    rows = run_jobs(jobs, l3.workers)
    for case in l1:
        out[case] = [r for r in rows if r["case"] == case]
    t_hold = time.perf_counter() - t0
    failed_cases = [c for c in l1 if c != "intact"]
    trans: list[dict[str, Any]] = []
    if "intact" in out and failed_cases:
        tjobs = [
            (spec, math.radians(r["direction_deg"]), r["wind_speed_m_s"], c.removesuffix("_failed"))
            for c in failed_cases
            for r in out["intact"]
            if r["wind_speed_m_s"] > 0.0
        ]
        trans = run_jobs(tjobs, l3.workers, transient)
    out["transient"] = trans
    t_trans = time.perf_counter() - t0 - t_hold
    out["timing"] = [{"hold_wall_s": round(t_hold, 2), "transient_wall_s": round(t_trans, 2)}]
    lines = _report(spec, l1, out, t_hold, t_trans)
    return out, lines


def _dirs(ds: list[float]) -> str:
    return ", ".join(f"{d:.0f}" for d in ds) + " deg" if ds else "no direction"


def _agreement(spec: CapabilitySpec, l1: dict[str, list[Level1Result]], out: dict[str, list]) -> list[str]:
    """Report paragraph: where Level 1 and Level 3 agree or differ, and why, from the rows."""
    l3 = spec.level3
    fp, fh = l3.footprint_position, math.degrees(l3.footprint_heading)
    lines = ["Where Level 1 and Level 3 agree or differ and why:", ""]
    if "intact" in out:
        pairs = list(zip(l1["intact"], out["intact"], strict=True))
        same = [a.direction_deg for a, b in pairs if b["wind_speed_m_s"] >= a.wind_speed_m_s - 1e-6]
        lines.append(
            (
                f"- intact: Level 3 holds the Level 1 environment from {_dirs(same)} and is below it in "
                f"the other {len(pairs) - len(same)} of {len(pairs)} directions."
                if same
                else f"- intact: Level 3 is below Level 1 in all {len(pairs)} directions."
            )
            + " The static balance leaves no "
            "margin for the slowly varying drift, the gusts and the controller's transient response, which "
            f"take the vessel out of the {fp:g} m / {fh:g} deg footprint before the thrusters run out; "
            "the search steps are fractions of the Level 1 speed, so Level 3 is a lower bound to within "
            "one step."
        )
    for c in out:
        if c == "intact" or c not in l1:
            continue
        pairs = list(zip(l1[c], out[c], strict=True))
        a1 = [a.direction_deg for a, _ in pairs if a.wind_speed_m_s > 0.0]
        a3 = [a.direction_deg for a, b in pairs if b["wind_speed_m_s"] > 0.0]
        only3 = [d for d in a3 if d not in a1]
        only1 = [d for d in a1 if d not in a3]
        # where neither holds: what takes the vessel out at the one level tried
        zero = [b["tried"][-1] for a, b in pairs if a.wind_speed_m_s == 0.0 and b["wind_speed_m_s"] == 0.0]
        on_head = sum(t["max_heading_deg"] > fh and t["max_position_m"] <= fp for t in zero)
        text = f"- {c}: Level 1 holds from {_dirs(a1)}, Level 3 from {_dirs(a3)}."
        if only3:
            text += (
                f" Level 3 holds the table's lowest level from {_dirs(only3)} where Level 1 has no "
                "static balance: Level 1 keeps the heading exactly, the time domain lets it deviate within "
                f"{fh:g} deg and the position within {fp:g} m, a freedom Level 1 does not have."
            )
        if only1:
            last = {a.direction_deg: b["tried"][-1] for a, b in pairs}
            text += f" Level 1 holds but Level 3 does not from {_dirs(only1)} (at the lowest fraction: " + (
                "; ".join(
                    f"{d:.0f} deg {last[d]['max_position_m']:.1f} m, {last[d]['max_heading_deg']:.1f} deg"
                    for d in only1
                )
                + ")."
            )
        common = [(a, b) for a, b in pairs if a.wind_speed_m_s > 0.0 and b["wind_speed_m_s"] > 0.0]
        if common:
            r = [b["wind_speed_m_s"] / a.wind_speed_m_s for a, b in common]
            text += (
                f" Where both hold, Level 3 / Level 1 is {min(r):.2f}-{max(r):.2f}: the remaining unit must "
                "also take the gust and slow-drift yaw moments on its one lever arm."
            )
        if zero:
            n = len(zero)
            text += (
                f" Where neither holds ({n} direction{'s' if n > 1 else ''}), the vessel leaves the "
                f"footprint on heading alone (position within {fp:g} m) in {on_head}: with one unit on "
                "the centreline a side load turns the vessel (Level 1: no sway force without the yaw "
                "moment of the unit's lever arm)."
            )
        lines.append(text)
    return lines


def _report(
    spec: CapabilitySpec,
    l1: dict[str, list[Level1Result]],
    out: dict[str, list],
    t_hold: float,
    t_trans: float,
) -> list[str]:
    l3 = spec.level3
    lines = [
        "## Level 3 (time domain)",
        "",
        f"Per case and direction the highest fraction ({', '.join(f'{f:g}' for f in l3.wind_fractions)}) "
        f"of the Level 1 wind speed (with the table's sea and current) at which all seeds "
        f"{', '.join(map(str, l3.seeds))} stay within {l3.footprint_position:g} m and "
        f"{math.degrees(l3.footprint_heading):g} deg from {l3.warmup:g} s to {l3.duration:g} s "
        f"(LQG, sensor noise {'on' if l3.sensor_noise else 'off'}, Harris gusts, long-crested waves, "
        "slowly varying drift). Failed cases: the azimuth fails at 0 s (`thruster_failure`, zero "
        "thrust, `dp_core.faults`); where Level 1 is 0 the one level tried is the table's lowest "
        f"({spec.table.wind[0]:g} m/s). A run stops at its first sample outside the footprint. "
        f"Runs are shorter than DNV-ST-0111 Level 3's 3 h, so the maxima are those of "
        f"{(l3.duration - l3.warmup) / 60.0:g} min.",
        "",
    ]
    cases = list(l1)
    head = "| direction (deg) | " + " | ".join(f"{c} L1 | {c} L3 | runs" for c in cases) + " |"
    lines += [head, "|---" * (1 + 3 * len(cases)) + "|"]
    for i, r1 in enumerate(l1[cases[0]]):
        cells = []
        for c in cases:
            a, b = l1[c][i], out[c][i]
            cells.append(f"{a.wind_speed_m_s:.1f} | {b['wind_speed_m_s']:.1f} | {b['runs']}")
        lines.append(f"| {r1.direction_deg:.0f} | " + " | ".join(cells) + " |")
    lines.append("")
    if "intact" in out:
        intact = l1["intact"]
        ratios = np.array(
            [
                r3["wind_speed_m_s"] / max(r1.wind_speed_m_s, 1e-9)
                for r1, r3 in zip(intact, out["intact"], strict=True)
            ]
        )
        dirs = np.array([r.direction_deg for r in intact])
        lo, hi = ratios.min(), ratios.max()
        at = lambda v: ", ".join(f"{d:.0f}" for d in dirs[np.isclose(ratios, v)])  # noqa: E731
        lines += [
            f"Intact, Level 3 / Level 1 over the directions: median {np.median(ratios):.2f}, "
            f"min {lo:.2f} (from {at(lo)} deg), max {hi:.2f} (from {at(hi)} deg).",
            "",
        ]
    for c in cases:
        if c == "intact":
            continue
        held = [
            (r1.direction_deg, r1.wind_speed_m_s, r3["wind_speed_m_s"])
            for r1, r3 in zip(l1[c], out[c], strict=True)
            if r3["wind_speed_m_s"] > 0.0
        ]
        zero_l1_held = [d for d, v1, v3 in held if v1 == 0.0]
        lines.append(
            f"{c}: Level 3 holds in {len(held)} of {len(out[c])} directions"
            + (
                f" ({', '.join(f'{d:.0f}: {v3:.1f} m/s vs L1 {v1:.1f}' for d, v1, v3 in held)})"
                if held
                else ""
            )
            + (
                "; held the lowest table level although Level 1 is 0 from "
                + ", ".join(f"{d:.0f}" for d in zero_l1_held)
                + " deg"
                if zero_l1_held
                else ""
            )
            + "."
        )
    lines += [
        "",
        *_agreement(spec, l1, out),
        "",
        "### Transient after a thruster failure",
        "",
        f"Intact vessel in the intact Level 3 environment of each direction; the azimuth fails at "
        f"{l3.failure_time:g} s (zero thrust) and the run goes on {l3.transient_window:g} s, or stops once "
        f"the vessel is {l3.transient_loss:g} m off (lost). Peak excursion after the failure and the "
        f"recovery time (back inside {l3.footprint_position:g} m, and inside {l3.footprint_position:g} m and "
        f"{math.degrees(l3.footprint_heading):g} deg, for the rest of the window), worst of seeds "
        f"{', '.join(map(str, l3.transient_seeds or l3.seeds))}. Image `level3_transient.png`.",
        "",
    ]
    trans = out.get("transient", [])
    thr = sorted({r["thruster"] for r in trans})
    if trans:
        lines += [
            "| direction (deg) | wind (m/s) | "
            + " | ".join(
                f"{t} failed: peak (m) | peak heading (deg) | recovery position (s) | recovery (s)"
                for t in thr
            )
            + " |",
            "|---|---" + "|---" * (4 * len(thr)) + "|",
        ]
        by = {(r["direction_deg"], r["thruster"]): r for r in trans}
        for d in sorted({r["direction_deg"] for r in trans}):
            cells = []
            for t in thr:
                r = by[(d, t)]
                peak = f">{l3.transient_loss:g} (lost)" if r["lost"] else f"{r['peak_position_m']:.1f}"
                cells.append(
                    f"{peak} | {r['peak_heading_deg']:.0f} | {_fmt_s(r['recovery_position_s'])} | "
                    f"{_fmt_s(r['recovery_s'])}"
                )
            lines.append(f"| {d:.0f} | {by[(d, thr[0])]['wind_speed_m_s']:.1f} | " + " | ".join(cells) + " |")
        for t in thr:
            rs = [r for r in trans if r["thruster"] == t]
            n_lost = sum(r["lost"] for r in rs)
            n_rec = sum(r["recovery_position_s"] is not None for r in rs)
            n_both = sum(r["recovery_s"] is not None for r in rs)
            lines.append("")
            lines.append(
                f"- {t} failed: lost in {n_lost} of {len(rs)} directions, back inside "
                f"{l3.footprint_position:g} m in {n_rec}, inside {l3.footprint_position:g} m and "
                f"{math.degrees(l3.footprint_heading):g} deg in {n_both}"
                + (
                    f"; in {n_rec - n_both} the position comes back but the heading does not (one "
                    "centreline unit cannot give a sway force without a yaw moment, as in Level 1)."
                    if n_rec > n_both
                    else "."
                )
            )
    lines += [
        "",
        f"Level 3 wall time: hold searches {t_hold:.0f} s, transients {t_trans:.0f} s "
        f"({l3.workers} worker{'s' if l3.workers > 1 else ''}).",
        "",
    ]
    return lines
