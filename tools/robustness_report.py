"""The markdown report of ``make robustness`` (``results/robustness.md``), from the data
``tools/robustness.py`` writes to ``results/robustness.json``."""

from __future__ import annotations

import math
from pathlib import Path


def _f(x: float, nd: int = 2) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "not recovered"
    return f"{x:.{nd}f}"


def write_report(data: dict, out_md: Path, goals: dict, sweep_after: float, loss_m: float) -> None:
    """``results/robustness.md`` from the data of ``results/robustness.json``; ``goals``,
    ``sweep_after`` and ``loss_m`` are the fault goals, the sweep's run length past a
    fault's end and the horizontal error of a loss (m), as ``tools/robustness.py``
    applied them."""
    loss = f"{loss_m:g} m"
    lines = ["# Robustness (issue 11)", "", "Written by `make robustness` (`tools/robustness.py`).", ""]
    storms = data.get("storms", {})
    if storms:
        lines += [
            "## Storm population",
            "",
            "Batch simulator, held-out seeds (the allocation's changes were tuned on exp6 seeds "
            f"1-50). Loss: max horizontal error over the whole run > {loss}; within bounds: max "
            "horizontal <= 10 m and max heading <= 5 deg after the 300 s warm-up. "
            "Goal: 0 losses, >= 99 % within bounds.",
            "",
            "| scenario | seeds | run (s) | losses | within 10 m & 5 deg | > 10 m | > 5 deg "
            "| max horiz. p50 / p95 / p99 / max (m) | max heading p50 / p95 / p99 / max (deg) | goal met |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for name, s in storms.items():
            h, d = s["max_horizontal_m"], s["max_heading_deg"]
            met = s["losses"] == 0 and s["within_bounds_fraction"] >= 0.99
            lines.append(
                f"| {name} | {s['seeds']} ({s['seed_range'][0]}-{s['seed_range'][1]}) | {s['duration_s']:g} "
                f"| {s['losses']} | {100 * s['within_bounds_fraction']:.1f} % "
                f"| {100 * s['beyond_10m_fraction']:.1f} % | {100 * s['beyond_5deg_fraction']:.1f} % "
                f"| {h['p50']:.2f} / {h['p95']:.2f} / {h['p99']:.2f} / {h['max']:.2f} "
                f"| {d['p50']:.2f} / {d['p95']:.2f} / {d['p99']:.2f} / {d['max']:.2f} "
                f"| {'yes' if met else 'NO'} |"
            )
        lines.append("")
        for name, s in storms.items():
            if s["seeds"] < s.get("requested_seeds", s["seeds"]):
                lines.append(
                    f"- {name}: only {s['seeds']} of the {s['requested_seeds']} requested seeds had run "
                    "when this was written (the campaign is resumable: `make robustness` continues it)."
                )
        for name, s in storms.items():
            lines.append(
                f"- {name}: lost seeds {s['lost_seeds'] or 'none'}; outside bounds: {s['outside_seeds']}"
            )
        lines.append("")
    faults = data.get("faults", [])
    if faults:
        lines += [
            "## Faults (exp6, seed 6)",
            "",
            "Each case is `config/scenarios/faults/exp6_<case>.yaml` (fault at 500 s, 900 s run), "
            "the same file the node graph takes. Max errors from the fault's start; 'during' and "
            "'after' split at its end; recovery: time after its end until the horizontal error "
            "stays inside the fault-free run's envelope (its max before the fault + 1 m); estimate "
            "step: largest change of the position estimate between control cycles (0.1 s) from the "
            "fault's start.",
            "",
            "| case | mode | fault | max horiz. (m) | max heading (deg) | during (m / deg) | after (m / deg) "
            "| fault-free (m / deg) | recovery (s) | largest estimate step (m) | goal | pass |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in faults:
            lines.append(
                f"| {r['case']} | {r['mode']} | {r['fault']} | {_f(r['max_horizontal_m'])} "
                f"| {_f(r['max_heading_deg'])} "
                f"| {_f(r['during_max_horizontal_m'])} / {_f(r['during_max_heading_deg'])} "
                f"| {_f(r['after_max_horizontal_m'])} / {_f(r['after_max_heading_deg'])} "
                f"| {_f(r['reference_max_horizontal_m'])} / {_f(r['reference_max_heading_deg'])} "
                f"| {_f(r['recovery_time_s'], 1)} | {_f(r['largest_estimate_step_m'])} | {r['goal']} "
                f"| {'-' if r['pass'] is None else ('yes' if r['pass'] else 'NO')} |"
            )
        lines.append("")
    graph = [r for r in faults if r.get("mode") == "graph"]
    if faults and not graph:
        lines += [
            "No graph rows: `make robustness` was run without `--graph` (the nodes take the same "
            "files: the sensors' `faults_file`, the plant's `scenario_file`).",
            "",
        ]
    if graph:
        lines += [
            "Graph rows: the same files in the node graph (one OS process per node), the "
            "fault-free reference a graph run of the same seed; 'controller_restart_takeover' "
            "is a SIGKILL of the controller process at 500 s and a new one started with the same "
            "arguments, which takes over from `/dp/thrusters/state`; the plant holds sim time "
            "for the new process's first command (up to 15 s of wall time, as a real controller "
            "restarts in seconds, not in the tens of sim seconds its start-up takes at rtf 10), "
            "and holds the last command for its command timeout meanwhile. Achieved real-time "
            "factor and wall time per run:",
            "",
        ]
        for r in graph:
            extra = ""
            if "command_outage_s" in r:
                extra = f", {r['command_outage_s']:.1f} s of sim time without commands"
            lines.append(f"- {r['case']}: rtf {r['rtf']:.1f}, {r['wall_s']:.0f} s wall{extra}")
        lines.append("")
    sweep = data.get("sweep", {})
    if sweep:
        first = next(iter(sweep.values()))
        seeds, starts = first["seeds"], first["starts_s"]
        lines += [
            "## Fault timings and seeds not used to tune (batch)",
            "",
            f"Each case's fault moved to starts {', '.join(f'{t:g}' for t in starts)} s on exp6 seeds "
            f"{seeds[0]}-{seeds[-1]} ({len(seeds) * len(starts)} runs per case, {sweep_after:g} s "
            "past the fault's end); the goals as above, the 'no visible effect' cases against the "
            "fault-free run of the same seed.",
            "",
            f"| case | runs | meet the goal | losses (> {loss}) | max horiz. (m) | max heading (deg) "
            "| worst (seed @ start) | goal |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for case, c in sweep.items():
            goal = goals[case]
            if goal == "reference":
                gtxt = "< fault-free + 1 m / 1 deg"
            else:
                gtxt = f"< {goal[0]:g} m" + ("" if math.isinf(goal[1]) else f", < {goal[1]:g} deg")
            lines.append(
                f"| {case} | {c['runs']} | {c['passed']} | {c['losses']} | {_f(c['max_horizontal_m'])} "
                f"| {_f(c['max_heading_deg'])} | {c['worst']['seed']} @ {c['worst']['start_s']:g} s "
                f"| {gtxt} |"
            )
        lines.append("")
        for case, c in sweep.items():
            if c["failed"]:
                misses = "; ".join(
                    f"{r['seed']} @ {r['start_s']:g} s: {r['max_horizontal_m']:.1f} m / "
                    f"{r['max_heading_deg']:.1f} deg"
                    for r in c["failed"]
                )
                lines.append(f"- {case} misses: {misses}")
        lines.append("")
    startup = data.get("startup", {})
    if startup:
        first = next(iter(startup.values()))
        seeds = first["seeds"]
        lines += [
            "## A reference missing at start-up (batch)",
            "",
            "DP engaged on a vessel already drifting in the weather: exp6 with the GPS or the gyro "
            "out from 0 s while the environment ramps up (nothing commands the thrusters until both "
            f"report), seeds {seeds[0]}-{seeds[-1]}, {first['run_s']:g} s runs. Recovered: within "
            f"{first['bounds'][0]:g} m and {first['bounds'][1]:g} deg from {first['settle_s']:g} s "
            "after the reference returns to the end; "
            f"loss: more than {loss} off in that window. No goal in the issue.",
            "",
            "| reference out | runs | recovered | losses | max horiz. over the run (m) "
            "| misses (seed: m / deg) |",
            "|---|---|---|---|---|---|",
        ]
        for case, c in startup.items():
            miss = [r for r in c["runs_detail"] if not r["recovered"]]
            mtxt = "; ".join(
                f"{r['seed']}: {r['settled_horizontal_m']:.1f} / {r['settled_heading_deg']:.1f}" for r in miss
            )
            lines.append(
                f"| {case.split('_')[0].upper()} 0-{c['outage_s']:g} s | {c['runs']} | {c['recovered']} "
                f"| {c['losses']} | {_f(c['max_horizontal_m'])} | {mtxt or '-'} |"
            )
        lines.append("")
    out_md.write_text("\n".join(lines) + "\n")
