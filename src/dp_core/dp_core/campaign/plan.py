"""What a campaign would run, without running it (``dp-campaign SPEC --dry-run``).

A campaign of thousands of runs is worth a look before it starts: how many cases the
grid and seeds make, what each axis sweeps, how much sim time that is, and, for a
results folder that exists, how many cases its journal already holds.  Nothing is
written: the journal is read, never cut (:func:`dp_core.campaign.runner.cases_left`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from dp_core.campaign.runner import cases_left, check_out_dir
from dp_core.campaign.spec import CampaignSpec, GridAxis

__all__ = ["PROBE_S", "describe", "probe_cost"]


def _value_text(v: Any) -> str:
    return v if isinstance(v, str) else json.dumps(v, default=str)


def _axis_text(axis: GridAxis) -> str:
    unit = f" {axis.unit}" if axis.unit else ""
    paired = f" (with {axis.linked})" if axis.linked else ""
    return f"{axis.key}{paired}: {', '.join(_value_text(v) for v in axis.values)}{unit}"


def _seed_text(seeds: tuple[int, ...]) -> str:
    s = sorted(seeds)
    if s == list(range(s[0], s[-1] + 1)):
        return f"{len(s)} ({s[0]}-{s[-1]})" if len(s) > 1 else f"1 ({s[0]})"
    shown = ", ".join(str(x) for x in s[:8])
    return f"{len(s)} ({shown}{', ...' if len(s) > 8 else ''})"


#: Sim seconds of the probe run behind the dry run's time estimate.
PROBE_S = 60.0


def probe_cost(scenario: Any, seed: int, length: float) -> tuple[float, float]:
    """``(fixed s, s per sim s)`` of one case here and now: a :data:`PROBE_S` run of
    ``scenario`` (or ``length`` if shorter) timed whole (build, loop, metrics) and its loop
    alone (:attr:`dp_core.simulate.SimResult.wall_seconds`)."""
    import dataclasses
    import time

    from dp_core.metrics import evaluate
    from dp_core.simulate import simulate

    probe = min(PROBE_S, length)
    t0 = time.perf_counter()
    result = simulate(dataclasses.replace(scenario, seed=seed), duration=probe)
    evaluate(result, warmup=0.0)
    total = time.perf_counter() - t0
    return max(0.0, total - result.wall_seconds), result.wall_seconds / probe


def describe(spec: CampaignSpec, out_dir: Path | None = None, workers: int | None = None) -> str:
    """The campaign's plan as text: cases, axes, run lengths and sim time, the state of
    ``out_dir`` (new, or how many of its cases are journalled) and, with ``workers``, an
    estimate of the wall time from a short probe run (:func:`probe_cost`).

    Raises
    ------
    dp_core.campaign.runner.CampaignError, dp_core.config.ConfigError
        ``out_dir`` holds another campaign's results, or cannot be written
        (:func:`dp_core.campaign.runner.check_out_dir`, as a start checks it).
    """
    from dp_core.simulate import Scenario, run_length

    cases = spec.cases()
    combos = spec.combinations()
    lengths, first = [], None
    for values in combos:
        sc = Scenario.load(spec.scenario_path, spec.scenario_mapping(spec.overrides(values)))
        first = sc if first is None else first
        lengths.append(run_length(sc, spec.duration))
    sim_s = sum(lengths) * len(spec.seeds)
    runs = f"{lengths[0]:g} s" if len(set(lengths)) == 1 else f"{min(lengths):g}-{max(lengths):g} s"
    lines = [
        f"campaign {spec.name} ({spec.path}): {len(cases)} cases = {len(combos)} grid point"
        f"{'s' if len(combos) != 1 else ''} x {len(spec.seeds)} seeds",
        f"  scenario: {spec.scenario_path}",
        f"  seeds: {_seed_text(spec.seeds)}",
    ]
    if spec.grid:
        lines.append("  grid:")
        lines += [f"    {_axis_text(a)}" for a in spec.grid]
    if spec.fixed:
        lines.append("  set:")
        for a in spec.fixed:
            lines.append(f"    {a.key} = {_value_text(a.values[0])}{f' {a.unit}' if a.unit else ''}")
    lines.append(f"  run length: {runs} each, {sim_s:g} s of sim time in all")
    lines.append(f"  metrics: {', '.join(spec.metrics)}")
    todo = len(cases)
    if out_dir is not None:
        out_dir = Path(out_dir)
        check_out_dir(spec, out_dir)
        if not (out_dir / "journal.jsonl").exists():
            lines.append(f"  results folder {out_dir}: new, all {len(cases)} cases to run")
        else:
            todo, dropped = cases_left(spec, out_dir)
            done = len(cases) - todo
            torn = "; a partial line would be dropped and its case run again" if dropped else ""
            lines.append(
                f"  results folder {out_dir}: {done} of {len(cases)} cases journalled, {todo} to run{torn}"
            )
    if workers is not None and todo:
        try:
            fixed, per_s = probe_cost(first, spec.seeds[0], lengths[0])
        except Exception as exc:  # a case that fails at run time: the campaign records it
            why = f"{type(exc).__name__}: {exc}".splitlines()[0]
            lines.append(f"  estimate: none, the probe run of the first case failed ({why})")
            return "\n".join(lines)
        left = todo / len(cases)  # the cases to run, assumed alike in length
        worker_s = left * (len(cases) * fixed + per_s * sim_s)
        lines.append(
            f"  estimate: {_duration_text(worker_s / workers)} on {workers} worker"
            f"{'s' if workers != 1 else ''} ({_duration_text(worker_s)} of worker time) at the speed of "
            f"a {min(PROBE_S, lengths[0]):g} s probe run just now; workers sharing the cores run slower"
        )
    return "\n".join(lines)


def _duration_text(seconds: float) -> str:
    if seconds < 10.0:
        return f"{seconds:.1f} s"
    if seconds < 90.0:
        return f"{seconds:.0f} s"
    if seconds < 5400.0:
        return f"{seconds / 60.0:.0f} min"
    return f"{seconds / 3600.0:.1f} h"
