"""``dp-capability SPEC.yaml [--out DIR] [--no-level3] [--no-thesis-check]``: capability outputs.

Writes into ``--out`` (default ``results/capability``): ``level1_<case>.png``,
``level3_<case>.png`` and ``level3_transient.png`` (when Level 3 runs), ``capability.json``::

    {"spec": ..., "level1": {CASE: [{"direction_deg", "wind_speed_m_s", "beaufort",
     "above_table"}, ...]}, "level3": {CASE: [...]}, "transient": [{"direction_deg",
     "thruster", "wind_speed_m_s", "peak_position_m", "peak_heading_deg", "lost",
     "recovery_position_s", "recovery_s", "seeds"}, ...], "timing": {...}}

and ``report.md``.  Exit status 0, or 2 with one line naming file, key and what is
allowed on bad input (spec, thruster, vessel or environment file).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.capability.spec import CapabilitySpec, load_spec
from dp_core.capability.static import Level1Result, level1
from dp_core.config import ConfigError
from dp_core.paths import output_folder

__all__ = ["main", "polar_plot", "transient_plot", "write_report"]


def polar_plot(
    path: Path,
    title: str,
    curves: dict[str, list[dict[str, Any]]],
    table_wind: np.ndarray,
    table_numbers: np.ndarray,
) -> None:
    """Polar plot of limiting wind speed per direction (0 deg = from ahead, clockwise)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.4, 6.4))
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    for label, rows in curves.items():
        if not rows:  # e.g. Level 3 of a case that was not run
            continue
        d = np.radians([r["direction_deg"] for r in rows] + [rows[0]["direction_deg"]])
        v = [r["wind_speed_m_s"] for r in rows] + [rows[0]["wind_speed_m_s"]]
        ax.plot(d, v, marker=".", label=label)
    ax.set_rticks(list(table_wind))
    ax.set_yticklabels([f"BF{n}" for n in table_numbers], fontsize=7)
    ax.set_ylim(0, float(table_wind[-1]) * 1.05)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="lower left", bbox_to_anchor=(-0.12, -0.12), fontsize=8)
    fig.text(0.99, 0.01, "radius: limiting 10 m wind speed (Beaufort rings)", ha="right", fontsize=7)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def transient_plot(path: Path, spec: CapabilitySpec, rows: list[dict[str, Any]]) -> None:
    """Polar plot of the peak excursion after a thruster failure per direction and azimuth."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    loss = spec.level3.transient_loss
    fig = plt.figure(figsize=(6.4, 6.4))
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    for thr in sorted({r["thruster"] for r in rows}):
        rs = sorted((r for r in rows if r["thruster"] == thr), key=lambda r: r["direction_deg"])
        d = np.radians([r["direction_deg"] for r in rs])
        v = np.array([loss if r["lost"] else r["peak_position_m"] for r in rs])
        (line,) = ax.plot(d, v, marker=".", linestyle="none", label=f"{thr} fails")
        lost = np.array([r["lost"] for r in rs])
        if lost.any():
            ax.plot(d[lost], v[lost], marker="x", linestyle="none", color=line.get_color())
    ax.plot(np.linspace(0, 2 * np.pi, 181), np.full(181, spec.level3.footprint_position), "k--", lw=0.8,
            label=f"footprint {spec.level3.footprint_position:g} m")  # fmt: skip
    ax.set_ylim(0, loss * 1.05)
    ax.set_title(f"{spec.name}: peak excursion after a thruster failure (x: lost, > {loss:g} m)", fontsize=9)
    ax.legend(loc="lower left", bbox_to_anchor=(-0.12, -0.12), fontsize=8)
    fig.text(
        0.99,
        0.01,
        "radius: peak horizontal excursion (m); intact Level 3 environment",
        ha="right",
        fontsize=7,
    )
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _rows(results: list[Level1Result]) -> list[dict[str, Any]]:
    return [
        {
            "direction_deg": round(r.direction_deg, 6),
            "wind_speed_m_s": round(r.wind_speed_m_s, 3),
            "beaufort": r.beaufort,
            "above_table": r.above_table,
        }
        for r in results
    ]


def write_report(out: Path, spec: CapabilitySpec, data: dict[str, Any]) -> None:
    """``report.md``: inputs, Level 1 and Level 3 per case, timings and caveats."""
    tp = spec.thrusters
    power = "" if tp.power is None else f", {tp.power[0] / 1e3:.0f} + {tp.power[1] / 1e3:.0f} kW"
    lines = [
        f"# DP capability: {spec.name}",
        "",
        f"Written by `dp-capability {spec.path.name}`. Vessel {spec.vessel.name}; thrusters "
        f"{spec.files['thrusters'].name} ({tp.max_thrust[0] / 1e3:.0f} + "
        f"{tp.max_thrust[1] / 1e3:.0f} kN{power}"
        f"{', thruster-thruster interaction' if tp.interaction is not None else ''}); wave loads "
        f"{spec.waves['model']}; current load `{spec.current_load}`; environments "
        f"{spec.files['environments'].name} (co-linear wind, waves and current from each direction, "
        "relative to the bow; 0 deg = from ahead, 90 deg = from starboard).",
        "",
        "## Level 1 (static)",
        "",
        "Limiting 10 m wind speed (m/s) and Beaufort number per direction; `>=` where the vessel "
        "holds the strongest environment of the table.",
        "",
    ]
    cases = list(data["level1"])
    lines += ["| direction (deg) | " + " | ".join(cases) + " |", "|---" * (len(cases) + 1) + "|"]
    n = len(data["level1"][cases[0]])
    for i in range(n):
        cells = []
        for c in cases:
            r = data["level1"][c][i]
            cells.append(f"{'>=' if r['above_table'] else ''}{r['wind_speed_m_s']:.1f} (BF{r['beaufort']})")
        lines.append(f"| {data['level1'][cases[0]][i]['direction_deg']:.0f} | " + " | ".join(cells) + " |")
    for c in cases:
        w = [r["wind_speed_m_s"] for r in data["level1"][c]]
        k = int(np.argmin(w))
        lines.append("")
        lines.append(
            f"- {c}: weakest direction {data['level1'][c][k]['direction_deg']:.0f} deg "
            f"({w[k]:.1f} m/s, BF{data['level1'][c][k]['beaufort']}), image `level1_{c}.png`."
        )
    lines += [
        "",
        "With one azimuth failed the remaining centreline unit can produce a sway force only "
        "together with the yaw moment `l_x Y`: any environment with a side component and a "
        "different moment arm cannot be balanced at fixed heading (Level 1 keeps the heading), "
        "so the failed cases hold only from ahead and astern. A real vessel of this size adds "
        "tunnel thrusters; the model has the thesis's two azimuths only.",
        "",
    ]
    tc = data.get("thesis_check")
    if tc:
        lines += [
            "## The thesis's storm with these thrusters",
            "",
            f"`{tc['scenario']}` (batch, its own seed) with `{spec.files['thrusters'].name}`: max "
            f"horizontal error {tc['horizontal_max_m']:.2f} m, max heading error "
            f"{tc['heading_max_deg']:.2f} deg, mean thrust fraction {tc['mean_fraction']:.2f}, peak "
            f"{tc['peak_fraction']:.2f}: the vessel {'holds' if tc['holds'] else '**does not hold**'} "
            "(< 10 m and < 5 deg, the thesis experiments' bound).",
            "",
        ]
    if data.get("level3"):
        lines += data["level3_report"]
    t = data["timing"]
    lines += ["## Timing", ""] + [f"- {k}: {v:.2f} s" for k, v in t.items()] + [""]
    (out / "report.md").write_text("\n".join(lines) + "\n")


def thesis_check(spec: CapabilitySpec) -> dict[str, Any]:
    """Run the spec's ``thesis_check`` scenario with the spec's thrusters (batch)."""
    import dataclasses

    from dp_core.metrics import evaluate
    from dp_core.simulate import Scenario, simulate

    sc = Scenario.load(spec.thesis_check)
    sc = dataclasses.replace(sc, files={**sc.files, "thrusters": spec.files["thrusters"]})
    m = evaluate(simulate(sc))
    keys = ("horizontal_max_m", "heading_max_deg", "mean_fraction", "peak_fraction")
    out: dict[str, Any] = {"scenario": spec.thesis_check.name, **{k: float(m[k]) for k in keys}}
    out["holds"] = bool(m["horizontal_max_m"] < 10.0 and m["heading_max_deg"] < 5.0)
    return out


def run(spec_path: Path, out: Path, level3: bool = True, check: bool = True) -> dict[str, Any]:
    """Run the analysis of ``spec_path`` into ``out`` and return the JSON data."""
    spec = load_spec(spec_path)
    output_folder(out)
    t0 = time.perf_counter()
    l1 = level1(spec)
    t1 = time.perf_counter() - t0
    data: dict[str, Any] = {
        "spec": spec.name,
        "level1": {c: _rows(r) for c, r in l1.items()},
        "level3": {},
        "timing": {"level1_wall_s": t1},
    }
    if check and spec.thesis_check is not None:
        data["thesis_check"] = thesis_check(spec)
        data["timing"]["thesis_check_wall_s"] = time.perf_counter() - t0 - t1
    for case, rows in data["level1"].items():
        polar_plot(
            out / f"level1_{case}.png",
            f"{spec.name}: Level 1, {case}",
            {"Level 1": rows},
            spec.table.wind,
            spec.table.number,
        )
    if level3 and spec.level3.enabled:
        from dp_core.capability.dynamic import level3 as run_level3

        t0 = time.perf_counter()
        l3, report = run_level3(spec, l1)
        data["timing"]["level3_wall_s"] = time.perf_counter() - t0
        for k, v in l3.pop("timing")[0].items():
            data["timing"][f"level3_{k}"] = v
        data["transient"] = l3.pop("transient")
        data["level3"] = l3
        data["level3_report"] = report
        if data["transient"]:
            transient_plot(out / "level3_transient.png", spec, data["transient"])
        for case, rows in l3.items():
            if not rows:
                continue
            polar_plot(
                out / f"level3_{case}.png",
                f"{spec.name}: Level 3 over Level 1, {case}",
                {"Level 1": data["level1"][case], "Level 3": rows},
                spec.table.wind,
                spec.table.number,
            )
    write_report(out, spec, data)
    data.pop("level3_report", None)
    (out / "capability.json").write_text(json.dumps(data, indent=1) + "\n")
    return data


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description="DP capability (DNV-ST-0111 Level 1 static, Level 3 time domain)"
    )
    ap.add_argument("spec", type=Path, help="capability spec YAML (config/capability/*.yaml)")
    ap.add_argument("--out", type=Path, default=Path("results/capability"))
    ap.add_argument("--no-level3", action="store_true", help="Level 1 only")
    ap.add_argument("--no-thesis-check", action="store_true", help="skip the thesis_check run")
    a = ap.parse_args(argv)
    try:
        data = run(a.spec, a.out, level3=not a.no_level3, check=not a.no_thesis_check)
    except ConfigError as exc:
        print(str(exc).splitlines()[0], file=sys.stderr)
        return 2
    intact = data["level1"].get("intact")
    if intact:
        worst = min(intact, key=lambda r: r["wind_speed_m_s"])
        print(
            f"{a.out}: Level 1 intact weakest {worst['direction_deg']:.0f} deg at "
            f"{worst['wind_speed_m_s']:.1f} m/s (BF{worst['beaufort']}); "
            + ", ".join(f"{k} {v:.1f} s" for k, v in data["timing"].items())
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
