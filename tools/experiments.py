"""The thesis experiments in one command: ``make experiments [MODE=graph]``.

Runs the six thesis experiments plus thesis Table 1, in the
batch simulator (default) or as the ROS node graph (``--mode graph``: one OS
process per node, recorded to a bag, the bag analysed), and writes

- ``results/experiments.json`` and ``results/experiments.md``: experiment,
  thesis claim, measured figure, pass or fail, figure file;
- ``results/controllers.md`` / ``.json`` (batch): LQG against the PID baseline on
  experiments 5 and 6 over several seeds;
- the experiments table into README.md between its ``experiments`` markers.

Exit status 0 even when a claim fails (the table says so); 2 on bad input.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for pkg in ("dp_core", "dp_interfaces", "dp_vessel_sim"):
    sys.path.insert(0, str(ROOT / "src" / pkg))

import numpy as np  # noqa: E402

from dp_core.cli import plot_batch  # noqa: E402
from dp_core.lqg import table1_eigenvalues  # noqa: E402
from dp_core.simulate import Scenario, SimResult, evaluate, simulate  # noqa: E402

SCENARIOS = ROOT / "config" / "scenarios"
RESULTS = ROOT / "results"
README_BEGIN = "<!-- experiments:begin (written by make experiments) -->"
README_END = "<!-- experiments:end -->"
MODE_TEXT = {"batch": "in-process batch simulator", "graph": "ROS node graph, one process per node"}


@dataclasses.dataclass
class Claim:
    """One row of the table: a thesis claim, how it is measured, and the bound."""

    experiment: str
    scenario: str | None
    thesis: str
    check: Callable[[dict[str, float]], tuple[str, bool]]


def _lt(key: str, bound: float, unit: str, label: str) -> Callable[[dict[str, float]], tuple[str, bool]]:
    def f(m: dict[str, float]) -> tuple[str, bool]:
        v = m[key]
        return f"{label} {v:.2f} {unit} (< {bound:g})", bool(v < bound)

    return f


def _all(
    *checks: Callable[[dict[str, float]], tuple[str, bool]],
) -> Callable[[dict[str, float]], tuple[str, bool]]:
    def f(m: dict[str, float]) -> tuple[str, bool]:
        parts = [c(m) for c in checks]
        return "; ".join(p[0] for p in parts), all(p[1] for p in parts)

    return f


def _peak(m: dict[str, float]) -> tuple[str, bool]:
    v = m["peak_fraction"]
    return f"peak thrust fraction {v:.2f} (0.8..1.0)", bool(0.8 <= v <= 1.0)


def _offset(m: dict[str, float]) -> tuple[str, bool]:
    v = m["steady_offset_m"]
    return f"steady offset {v:.2f} m (> 1)", bool(v > 1.0)


def _settle(m: dict[str, float]) -> tuple[str, bool]:
    v = m["settle_time_s"]
    return f"within 1 m and 1 deg from {v:.0f} s (<= 300)", bool(v <= 300.0)


HOLD = (
    _lt("horizontal_max_m", 10.0, "m", "max horizontal error"),
    _lt("heading_max_deg", 5.0, "deg", "max heading error"),
)

CLAIMS = [
    Claim(
        "1 linear model, offset start",
        "exp1_linear_offset",
        "fig. 15: returns to zero",
        _all(
            _lt("final_horizontal_m", 0.5, "m", "final error"),
            _lt("final_heading_deg", 0.5, "deg", "final heading error"),
        ),
    ),
    Claim(
        "2 nonlinear model, offset start",
        "exp2_nonlinear_offset",
        "fig. 16: overshoot < 5 m and < 5 deg",
        _all(
            _lt("overshoot_m", 5.0, "m", "overshoot"), _lt("overshoot_deg", 5.0, "deg", "overshoot"), _settle
        ),
    ),
    Claim(
        "3 current, no integral",
        "exp3_current_no_integral",
        "fig. 17: settles at a non-zero offset",
        _offset,
    ),
    Claim(
        "4 current, with integral",
        "exp4_current_integral",
        "fig. 20: returns to the set point",
        _lt("horizontal_max_m", 0.2, "m", "max error after 900 s"),
    ),
    Claim(
        "5 full environment",
        "exp5_full_environment",
        "fig. 21-22: holds, thrusters near maximum",
        _all(*HOLD, _peak),
    ),
    Claim(
        "6 full environment + sensor noise",
        "exp6_full_environment_noise",
        "fig. 23-24: holds, commands smooth",
        _all(
            *HOLD,
            _lt("hf_fraction_rms", 0.02, "", "thrust command RMS > 0.2 Hz"),
            _lt("hf_angle_rms_deg", 1.0, "deg", "angle command RMS > 0.2 Hz"),
        ),
    ),
]


def table1(sc: Scenario) -> tuple[dict, str, bool]:
    """Thesis Table 1: with Q = R = Qn = Rn = I the closed-loop eigenvalues equal the plant's."""
    vessel = sc.parts["vessel"]
    ev = table1_eigenvalues(vessel.M, vessel.D)
    plant = np.sort_complex(ev["plant"])
    diffs = {k: float(np.max(np.abs(np.sort_complex(ev[k]) - plant))) for k in ("regulator", "estimator")}
    ok = all(d < 1e-3 for d in diffs.values())
    text = (
        f"plant {', '.join(f'{x.real:.4f}' for x in plant)}; largest difference from the plant: "
        f"regulator {diffs['regulator']:.1e}, estimator {diffs['estimator']:.1e} (< 1e-3)"
    )
    data = {k: [float(x.real) for x in np.sort_complex(ev[k])] for k in ("plant", "regulator", "estimator")}
    return data, text, ok


def result_from_bag(bag: Path, sc: Scenario, max_thrust: np.ndarray) -> SimResult:
    """The graph run's bag as a :class:`SimResult` on the controller's 10 Hz grid."""
    from dp_analysis import load_bag

    data = load_bag(bag)
    odom, cmd, state = data.get("odom"), data.get("command"), data.get("state")
    if odom is None or cmd is None:
        raise RuntimeError(f"{bag}: no odometry or command in the bag")
    t0 = data.t0_ns * 1e-9
    t = cmd.t
    n = t.size

    def interp(s, cols: int) -> np.ndarray:
        return np.column_stack([np.interp(t, s.t, s.values[:, i]) for i in range(cols)])

    eta = interp(odom, 3)
    eta[:, 2] = np.angle(np.exp(1j * eta[:, 2]))
    nan3, nan2 = np.full((n, 3), np.nan), np.full((n, 2), np.nan)
    cmd_angle, cmd_thrust = cmd.values[:, :2], cmd.values[:, 2:4]
    frac = interp(state, 4)[:, 2:4] / max_thrust if state is not None else nan2
    return SimResult(
        scenario=sc,
        t=t + t0,
        eta=eta,
        nu=nan3,
        eta_wave=nan3,
        eta_hat=nan3,
        gps=nan2,
        gyro=np.full(n, np.nan),
        setpoint=np.tile(sc.setpoint, (n, 1)),
        tau_demand=nan3,
        tau_thrusters=nan3,
        cmd_fraction=cmd_thrust / max_thrust,
        cmd_angle=cmd_angle,
        fraction=frac,
        angle=nan2,
        saturated=np.any(cmd_thrust / max_thrust >= 0.999, axis=1),
        tau_wind=nan3,
        tau_waves=nan3,
        tau_wave_drift=nan3,
        tau_current=nan3,
    )


def run_experiment(sc: Scenario, mode: str, fig_dir: Path, rtf: float) -> tuple[dict[str, float], Path]:
    fig = fig_dir / f"{sc.name}.png"
    if mode == "batch":
        res = simulate(sc)
    else:
        from dp_vessel_sim.graph import run_graph

        with tempfile.TemporaryDirectory() as tmp:
            run = run_graph(sc.path, tmp, rtf=rtf, progress=None)
            res = result_from_bag(run.bag, sc, np.asarray(sc.parts["thrusters"].params.max_thrust))
            res.wall_seconds = run.wall_seconds
    plot_batch(res, fig)
    return evaluate(res), fig


def controllers(seeds: list[int], out_md: Path, out_json: Path) -> None:
    """LQG vs PID on experiments 5 and 6, same seeds, batch simulator."""
    keys = [
        ("horizontal_rms_m", "horizontal RMS (m)"),
        ("horizontal_p95_m", "horizontal p95 (m)"),
        ("horizontal_max_m", "horizontal max (m)"),
        ("heading_rms_deg", "heading RMS (deg)"),
        ("heading_p95_deg", "heading p95 (deg)"),
        ("heading_max_deg", "heading max (deg)"),
        ("mean_fraction", "mean thrust fraction"),
        ("fraction_rate_rms_per_s", "thrust command rate RMS (1/s)"),
        ("angle_rate_rms_deg_s", "angle command rate RMS (deg/s)"),
    ]
    table: dict[str, dict[str, dict[str, list[float]]]] = {}
    for name in ("exp5_full_environment", "exp6_full_environment_noise"):
        base = Scenario.load(SCENARIOS / f"{name}.yaml")
        for ctrl in ("lqg", "pid"):
            files = dict(base.files)
            if ctrl == "pid":
                files["controller"] = files["controller"].with_name("pid.yaml")
            runs = table.setdefault(name, {}).setdefault(ctrl, {k: [] for k, _ in keys})
            for seed in seeds:
                sc = dataclasses.replace(base, seed=seed, controller_type=ctrl, files=files)
                m = evaluate(simulate(sc))
                for k, _ in keys:
                    runs[k].append(m[k])
                print(
                    f"  {name} {ctrl} seed {seed}: horizontal RMS {m['horizontal_rms_m']:.2f} m", flush=True
                )
    out_json.write_text(json.dumps({"seeds": seeds, "results": table}, indent=2) + "\n")
    lines = [
        "# LQG vs PID (batch simulator)",
        "",
        f"Experiments 5 and 6, seeds {', '.join(map(str, seeds))} (the same seeds for both controllers),",
        "1800 s after the 300 s warm-up each; mean over seeds, with the worst seed in brackets.",
        "Controllers: config/controller/lqg.yaml and config/controller/pid.yaml (its bandwidth and",
        "how it was chosen are written there). Written by `make experiments`.",
        "",
    ]
    for name, by_ctrl in table.items():
        lines += [f"## {name}", "", "| metric | LQG | PID |", "|---|---|---|"]
        for k, label in keys:
            cells = []
            for ctrl in ("lqg", "pid"):
                v = np.asarray(by_ctrl[ctrl][k])
                cells.append(f"{v.mean():.3g} ({v.max():.3g})")
            lines.append(f"| {label} | {cells[0]} | {cells[1]} |")
        lqg = np.mean(by_ctrl["lqg"]["horizontal_rms_m"])
        pid = np.mean(by_ctrl["pid"]["horizontal_rms_m"])
        better = "LQG" if lqg < pid else "PID"
        lines += [
            "",
            f"Lower horizontal RMS: **{better}** ({min(lqg, pid):.2f} m vs {max(lqg, pid):.2f} m).",
            "",
        ]
    out_md.write_text("\n".join(lines) + "\n")


def write_readme_table(md_table: str) -> None:
    readme = ROOT / "README.md"
    text = readme.read_text()
    if README_BEGIN not in text or README_END not in text:
        return
    head, rest = text.split(README_BEGIN, 1)
    _, tail = rest.split(README_END, 1)
    readme.write_text(head + README_BEGIN + "\n" + md_table + "\n" + README_END + tail)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Run the thesis experiments and write results/.")
    ap.add_argument("--mode", choices=("batch", "graph"), default="batch")
    ap.add_argument("--rtf", type=float, default=20.0, help="graph mode real-time factor")
    ap.add_argument("--seeds", default="1,2,3,4,5", help="seeds of the LQG/PID comparison")
    ap.add_argument("--no-controllers", action="store_true", help="skip the LQG/PID comparison")
    a = ap.parse_args(argv)
    RESULTS.mkdir(exist_ok=True)
    fig_dir = RESULTS / "figures" / a.mode
    fig_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    t_start = time.monotonic()
    sc1 = Scenario.load(SCENARIOS / "exp1_linear_offset.yaml")
    data, text, ok = table1(sc1)
    rows.append(
        {
            "experiment": "Table 1 untuned LQG eigenvalues",
            "thesis": "with Q = R = Qn = Rn = I the closed-loop eigenvalues equal the plant's",
            "measured": text,
            "pass": ok,
            "figure": None,
            "eigenvalues": data,
        }
    )
    for claim in CLAIMS:
        sc = Scenario.load(SCENARIOS / f"{claim.scenario}.yaml")
        print(f"{claim.experiment} ({a.mode}) ...", flush=True)
        m, fig = run_experiment(sc, a.mode, fig_dir, a.rtf)
        text, ok = claim.check(m)
        text += (
            f"; RMS {m['horizontal_rms_m']:.2f} m, "
            f"p95 {m['horizontal_p95_m']:.2f} m / {m['heading_p95_deg']:.2f} deg"
        )
        print(f"  {'PASS' if ok else 'FAIL'}: {text}", flush=True)
        rows.append(
            {
                "experiment": claim.experiment,
                "scenario": claim.scenario,
                "thesis": claim.thesis,
                "measured": text,
                "pass": ok,
                "figure": str(fig.relative_to(ROOT)),
                "metrics": {
                    k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in m.items()
                },
            }
        )
    doc = {"mode": a.mode, "wall_seconds": time.monotonic() - t_start, "rows": rows}
    (RESULTS / f"experiments{'' if a.mode == 'batch' else '_graph'}.json").write_text(
        json.dumps(doc, indent=2) + "\n"
    )
    md = [
        f"Mode: **{a.mode}** ({MODE_TEXT[a.mode]}).",
        "",
        "| experiment | thesis claim | measured | result | figure |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        fig = f"[png]({r['figure']})" if r["figure"] else ""
        verdict = "pass" if r["pass"] else "FAIL"
        md.append(f"| {r['experiment']} | {r['thesis']} | {r['measured']} | {verdict} | {fig} |")
    table = "\n".join(md)
    name = "experiments.md" if a.mode == "batch" else "experiments_graph.md"
    (RESULTS / name).write_text("# Thesis experiments\n\nWritten by `make experiments`.\n\n" + table + "\n")
    if a.mode == "batch":
        write_readme_table(table)
        if not a.no_controllers:
            controllers(
                [int(s) for s in a.seeds.split(",")], RESULTS / "controllers.md", RESULTS / "controllers.json"
            )
    print(f"wrote {RESULTS / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
