"""The thesis experiments in one command: ``make experiments [MODE=graph]``.

Runs the six thesis experiments plus thesis Table 1, in the
batch simulator (default) or as the ROS node graph (``--mode graph``: one OS
process per node, recorded to a bag, the bag analysed), and writes

- ``results/experiments.json`` and ``results/experiments.md``: experiment,
  thesis claim, measured figure, pass or fail, figure file;
- the experiments table into README.md between its ``experiments`` markers.

The pass bounds of every claim are written here once (``CLAIMS``); the unit tests
(``test/unit/test_experiments.py``) judge the batch runs by the same claims.  The
LQG/PID comparison is ``make tune`` (``tools/tune.py``).

Exit status 0 even when a claim fails (the table says so); 2 on bad input.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# the packages from the source tree (make experiments also runs it in the workspace)
for pkg in ("src/dp_core", "src/dp_analysis", "dp_interfaces", "dp_runtime", "dp_vessel_sim"):
    sys.path.insert(0, str(ROOT / pkg))

import numpy as np  # noqa: E402

from dp_core.cli import plot_batch  # noqa: E402
from dp_core.lqg import table1_eigenvalues  # noqa: E402
from dp_core.metrics import evaluate, noise_command_ratio  # noqa: E402
from dp_core.simulate import Scenario, SimResult, build, simulate  # noqa: E402
from dp_core.vessel import Vessel  # noqa: E402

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


#: Bound of the exp6 smoothness claim, fixed before it was measured (docs/decisions.md,
#: 2026-12-15): the demand's content above 0.2 Hz at most a tenth (-20 dB) of what the
#: same controller's position feedback would make of the raw measurement noise
#: (dp_core.metrics.noise_command_ratio); "the noise does not reach the commands" means
#: at least an order of magnitude of attenuation.
NOISE_RATIO_BOUND = 0.1


def _smooth(m: dict[str, float]) -> tuple[str, bool]:
    hf = f"thrust / angle command RMS > 0.2 Hz {m['hf_fraction_rms']:.3f} / {m['hf_angle_rms_deg']:.2f} deg"
    if "noise_ratio_max" not in m:
        return f"{hf}; noise ratio not measured in this mode (batch figure)", True
    v = m["noise_ratio_max"]
    return f"{hf}; > 0.2 Hz demand / raw-noise feedback {v:.3f} (< {NOISE_RATIO_BOUND:g})", bool(
        v < NOISE_RATIO_BOUND
    )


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
        _all(*HOLD, _smooth),
    ),
]


def table1(sc: Scenario) -> tuple[dict, str, bool]:
    """Thesis Table 1: with Q = R = Qn = Rn = I the closed-loop eigenvalues equal the plant's."""
    vessel = Vessel(sc.params["vessel"])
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


def batch_metrics(sc: Scenario) -> tuple[dict[str, float], SimResult]:
    """Figures of a batch run, with the noise ratio of a scenario with sensor noise."""
    res = simulate(sc)
    m = evaluate(res)
    if sc.sensor_noise:
        ctrl = build(sc)["controller"]
        err = np.column_stack(
            [res.gps[:, 0] - res.eta[:, 0], res.gps[:, 1] - res.eta[:, 1], res.gyro - res.eta[:, 2]]
        )
        ratio = noise_command_ratio(
            res.t, res.tau_demand, err, res.eta[:, 2], ctrl.position_gain, warmup=sc.warmup
        )
        m.update({f"noise_ratio_{d}": float(r) for d, r in zip(("surge", "sway", "yaw"), ratio)})
        m["noise_ratio_max"] = float(ratio.max())
    return m, res


def run_experiment(sc: Scenario, mode: str, fig_dir: Path, rtf: float) -> tuple[dict[str, float], Path]:
    fig = fig_dir / f"{sc.name}.png"
    if mode == "batch":
        m, res = batch_metrics(sc)
        plot_batch(res, fig)
        return m, fig
    from dp_analysis import load_bag, make_figures
    from dp_analysis.metrics import bag_hold_metrics
    from dp_vessel_sim.graph import run_graph

    max_thrust = np.asarray(sc.params["thrusters"].max_thrust)
    with tempfile.TemporaryDirectory() as tmp:
        run = run_graph(sc.path, tmp, rtf=rtf, progress=None)
        data = load_bag(run.bag)
        m = bag_hold_metrics(data, sc.warmup, max_thrust)
        m["wall_seconds"] = run.wall_seconds
        pose = make_figures(data, Path(tmp) / "figures", warmup_s=sc.warmup, max_thrust=max_thrust)[0]
        shutil.copyfile(pose, fig)
    return m, fig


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
    ap.add_argument(
        "--rtf",
        type=float,
        default=10.0,
        help="graph mode real-time factor (default 10, what the graph holds)",
    )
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
    print(f"wrote {RESULTS / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
