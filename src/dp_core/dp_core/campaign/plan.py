"""What a campaign would run, without running it (``dp-campaign SPEC --dry-run``).

A campaign of thousands of runs is worth a look before it starts: how many cases the
grid and seeds make, what each axis sweeps, how much sim time that is, and, for a
results folder that exists, how many cases its journal already holds.  Nothing is
written: the journal is read, never cut (:func:`dp_core.campaign.journal.parse_journal`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from dp_core.campaign.journal import parse_journal
from dp_core.campaign.runner import check_out_dir
from dp_core.campaign.spec import CampaignSpec, GridAxis

__all__ = ["describe"]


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


def describe(spec: CampaignSpec, out_dir: Path | None = None) -> str:
    """The campaign's plan as text: cases, axes, run lengths and sim time, and the state of
    ``out_dir`` (new, or how many of its cases are journalled).

    Raises
    ------
    dp_core.campaign.runner.CampaignError
        ``out_dir`` holds another campaign's results.
    """
    from dp_core.simulate import Scenario, run_length

    cases = spec.cases()
    combos = spec.combinations()
    lengths = []
    for values in combos:
        sc = Scenario.load(spec.scenario_path, spec.scenario_mapping(spec.overrides(values)))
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
    if out_dir is not None:
        out_dir = Path(out_dir)
        check_out_dir(spec, out_dir)
        journal = out_dir / "journal.jsonl"
        if not journal.exists():
            lines.append(f"  results folder {out_dir}: new, all {len(cases)} cases to run")
        else:
            records, _, dropped = parse_journal(journal.read_bytes())
            done = sum(1 for c in cases if c.case_id in records)
            torn = "; a partial line would be dropped and its case run again" if dropped else ""
            lines.append(
                f"  results folder {out_dir}: {done} of {len(cases)} cases journalled, "
                f"{len(cases) - done} to run{torn}"
            )
    return "\n".join(lines)
