"""Fair LQG/PID comparison: ``make tune``.

Both controllers run the same estimator (``config/controller/estimator.yaml``), the same
3 s command low-pass, the same wind feed-forward and allocation; they differ only in
their control law.  Each is tuned on its own, on seeds kept apart from the evaluation:

1. **Budget.**  The LQG as shipped on experiment 6, tuning seeds 101-110: the mean
   angle-command RMS above 0.2 Hz (command smoothness) and the mean thrust fraction.
2. **Tuning.**  A coarse grid of one stiffness factor per controller (LQG: the Bryson
   position limits ``max_error`` scaled by ``s``, the integral weight with them; PID: the
   closed-loop bandwidths scaled by ``k`` and the integral times by ``1/k``, Fossen's
   rule), each point run on experiment 6 over the tuning seeds.  The point with the
   lowest mean horizontal 95th percentile within both budgets is chosen (if none is
   within, the smoothest).  The search is deliberately small: it tunes the loop's speed
   only, not every weight.
3. **Evaluation.**  The two chosen controllers on experiments 5 and 6, held-out seeds
   201-220: per metric the mean and worst seed of each, and the mean of the paired
   difference PID - LQG with its 95 % confidence interval (Student t over the seeds).
   Where the interval excludes zero one controller is better; otherwise they are equal
   within what 20 seeds resolve.

Writes ``results/tuning.json``, ``results/controllers.json`` and ``results/controllers.md``.
Runs on ``--workers`` processes (default 2).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from multiprocessing import Pool
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "dp_core"))  # the pure core is all this needs

import numpy as np  # noqa: E402
from scipy import stats as sstats  # noqa: E402

from dp_core.lqg import bryson, load_lqg  # noqa: E402
from dp_core.metrics import evaluate  # noqa: E402
from dp_core.pid import load_pid  # noqa: E402
from dp_core.simulate import Scenario, simulate  # noqa: E402

SCENARIOS = ROOT / "config" / "scenarios"
CONTROLLER = ROOT / "config" / "controller"
RESULTS = ROOT / "results"
EXP5, EXP6 = "exp5_full_environment", "exp6_full_environment_noise"
#: Stiffness factors of the grid (1.0 = the shipped file).  LQG: max_error times s (s < 1
#: is stiffer); PID: bandwidth times k (k > 1 is stiffer).
GRID = {"lqg": (0.8, 1.0, 1.25), "pid": (0.9, 1.0, 1.15, 1.3)}
KEYS = (
    ("horizontal_p95_m", "horizontal p95 (m)"),
    ("horizontal_max_m", "horizontal max (m)"),
    ("horizontal_rms_m", "horizontal RMS (m)"),
    ("heading_p95_deg", "heading p95 (deg)"),
    ("heading_max_deg", "heading max (deg)"),
    ("hf_angle_rms_deg", "angle command RMS > 0.2 Hz (deg)"),
    ("hf_fraction_rms", "thrust command RMS > 0.2 Hz"),
    ("mean_fraction", "mean thrust fraction"),
)


def controller_params(ctrl: str, factor: float) -> Any:
    """The shipped parameters of ``ctrl`` with the stiffness ``factor`` of the grid applied."""
    if ctrl == "lqg":
        p = load_lqg(CONTROLLER / "lqg.yaml")
        max_error = 1.0 / np.sqrt(p.Q[:3])
        integral_time = 1.0 / (np.sqrt(p.Qi) * max_error)
        Q = p.Q.copy()
        Q[:3] = bryson(factor * max_error)
        return dataclasses.replace(p, Q=Q, Qi=bryson(factor * max_error * integral_time))
    p = load_pid(CONTROLLER / "pid.yaml")
    return dataclasses.replace(p, bandwidth=factor * p.bandwidth, integral_time=p.integral_time / factor)


def run_case(case: tuple[str, str, float, int]) -> dict[str, Any]:
    """One batch run: (scenario, controller, factor, seed) -> the figures of :data:`KEYS`."""
    name, ctrl, factor, seed = case
    base = Scenario.load(SCENARIOS / f"{name}.yaml")
    files = dict(base.files)
    files["controller"] = CONTROLLER / f"{ctrl}.yaml"
    sc = dataclasses.replace(base, seed=seed, controller_type=ctrl, files=files)
    m = evaluate(simulate(sc, controller_params=controller_params(ctrl, factor)))
    return {"scenario": name, "controller": ctrl, "factor": factor, "seed": seed} | {
        k: float(m[k]) for k, _ in KEYS
    }


def _seeds(text: str) -> list[int]:
    a, _, b = text.partition("-")
    return list(range(int(a), int(b) + 1)) if b else [int(s) for s in text.split(",")]


def _mean(rows: list[dict], key: str) -> float:
    return float(np.mean([r[key] for r in rows]))


def tune(rows: list[dict], budget: dict[str, float]) -> dict[str, Any]:
    """Choose each controller's factor from the tuning runs (see the module docstring)."""
    out: dict[str, Any] = {}
    for ctrl, grid in GRID.items():
        points = []
        for f in grid:
            sel = [r for r in rows if r["controller"] == ctrl and r["factor"] == f]
            pt = {k: _mean(sel, k) for k, _ in KEYS} | {"factor": f}
            pt["within_budget"] = bool(
                pt["hf_angle_rms_deg"] <= budget["hf_angle_rms_deg"] + 1e-12
                and pt["mean_fraction"] <= budget["mean_fraction"] + 1e-12
            )
            points.append(pt)
        ok = [p for p in points if p["within_budget"]]
        best = (
            min(ok, key=lambda p: p["horizontal_p95_m"])
            if ok
            else min(points, key=lambda p: p["hf_angle_rms_deg"])
        )
        out[ctrl] = {"chosen_factor": best["factor"], "within_budget": bool(ok), "grid": points}
    return out


def paired(lqg: list[float], pid: list[float]) -> dict[str, float]:
    """Mean of PID - LQG over paired seeds and its 95 % Student-t confidence interval."""
    d = np.asarray(pid) - np.asarray(lqg)
    n = d.size
    half = float(sstats.t.ppf(0.975, n - 1) * d.std(ddof=1) / math.sqrt(n)) if n > 1 else math.inf
    return {"mean": float(d.mean()), "ci_low": float(d.mean() - half), "ci_high": float(d.mean() + half)}


def verdict(ci: dict[str, float]) -> str:
    """Lower is better for every figure of :data:`KEYS`."""
    if ci["ci_low"] > 0.0:
        return "LQG better"
    if ci["ci_high"] < 0.0:
        return "PID better"
    return "equal (CI spans 0)"


def report(tuning: dict, budget: dict, evaluation: dict, eval_seeds: list[int], tune_seeds: list[int]) -> str:
    lines = [
        "# LQG vs PID (batch simulator), tuned alike",
        "",
        "Written by `make tune` (tools/tune.py). Both controllers run the same estimator",
        "(config/controller/estimator.yaml), the same 3 s command low-pass, wind feed-forward and",
        "allocation; they differ only in the control law.",
        "",
        f"Tuning: experiment 6, seeds {tune_seeds[0]}-{tune_seeds[-1]}. "
        "Budget, the shipped LQG's means there:",
        f"angle-command RMS > 0.2 Hz <= {budget['hf_angle_rms_deg']:.3f} deg, mean thrust fraction <= "
        f"{budget['mean_fraction']:.3f}.",
        "A coarse grid of one stiffness factor per controller (LQG: Bryson position limits x s; PID:",
        "bandwidths x k, integral times / k); chosen: the lowest mean horizontal p95 within the budget.",
        "",
        "| controller | factor | within budget | tuning p95 (m) | angle RMS > 0.2 Hz (deg) | mean thrust |",
        "|---|---|---|---|---|---|",
    ]
    for ctrl, t in tuning.items():
        for p in t["grid"]:
            mark = " (chosen)" if p["factor"] == t["chosen_factor"] else ""
            lines.append(
                f"| {ctrl.upper()} | {p['factor']:g}{mark} | {'yes' if p['within_budget'] else 'no'} | "
                f"{p['horizontal_p95_m']:.2f} | {p['hf_angle_rms_deg']:.3f} | {p['mean_fraction']:.3f} |"
            )
    lines += [
        "",
        f"Evaluation: held-out seeds {eval_seeds[0]}-{eval_seeds[-1]} ({len(eval_seeds)} seeds),",
        "1800 s after the 300 s warm-up each. Mean over seeds (worst seed in brackets);",
        "difference = PID - LQG, paired by seed, mean and 95 % confidence interval;",
        "lower is better for every row.",
        "",
    ]
    for name, ev in evaluation.items():
        lines += [
            f"## {name}",
            "",
            "| metric | LQG | PID | PID - LQG (95 % CI) | verdict |",
            "|---|---|---|---|---|",
        ]
        for k, label in KEYS:
            a, b = np.asarray(ev["lqg"][k]), np.asarray(ev["pid"][k])
            ci = ev["difference"][k]
            lines.append(
                f"| {label} | {a.mean():.3g} ({a.max():.3g}) | {b.mean():.3g} ({b.max():.3g}) | "
                f"{ci['mean']:+.3g} ({ci['ci_low']:+.3g} .. {ci['ci_high']:+.3g}) | {verdict(ci)} |"
            )
        lines.append("")
    lines += ["## In short", ""]
    for name, ev in evaluation.items():
        by = {
            v: [label for k, label in KEYS if verdict(ev["difference"][k]) == v]
            for v in ("LQG better", "PID better", "equal (CI spans 0)")
        }
        lines.append(
            f"- {name}: LQG better in {', '.join(by['LQG better']) or 'nothing'}; "
            f"PID better in {', '.join(by['PID better']) or 'nothing'}; "
            f"equal within the interval in {', '.join(by['equal (CI spans 0)']) or 'nothing'}."
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Tune the LQG and the PID alike and compare them.")
    ap.add_argument("--tune-seeds", default="101-110")
    ap.add_argument("--eval-seeds", default="201-220")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    tune_seeds, eval_seeds = _seeds(a.tune_seeds), _seeds(a.eval_seeds)
    if set(tune_seeds) & set(eval_seeds):
        print("error: tuning and evaluation seeds overlap", file=sys.stderr)
        return 2
    t0 = time.monotonic()
    cases = [(EXP6, c, f, s) for c, grid in GRID.items() for f in grid for s in tune_seeds]
    with Pool(a.workers) as pool:
        rows = pool.map(run_case, cases)
        shipped = [r for r in rows if r["controller"] == "lqg" and r["factor"] == 1.0]
        budget = {k: _mean(shipped, k) for k in ("hf_angle_rms_deg", "mean_fraction")}
        tuning = tune(rows, budget)
        print(
            f"tuning ({time.monotonic() - t0:.0f} s): "
            + ", ".join(f"{c} x{t['chosen_factor']:g}" for c, t in tuning.items()),
            flush=True,
        )
        eval_cases = [
            (name, c, tuning[c]["chosen_factor"], s)
            for name in (EXP5, EXP6)
            for c in GRID
            for s in eval_seeds
        ]
        eval_rows = pool.map(run_case, eval_cases)
    evaluation: dict[str, Any] = {}
    for name in (EXP5, EXP6):
        ev: dict[str, Any] = {}
        for c in GRID:
            sel = sorted(
                (r for r in eval_rows if r["scenario"] == name and r["controller"] == c),
                key=lambda r: r["seed"],
            )
            ev[c] = {k: [r[k] for r in sel] for k, _ in KEYS}
        ev["difference"] = {k: paired(ev["lqg"][k], ev["pid"][k]) for k, _ in KEYS}
        evaluation[name] = ev
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "tuning.json").write_text(
        json.dumps({"seeds": tune_seeds, "budget": budget, "tuning": tuning, "runs": rows}, indent=2) + "\n"
    )
    (RESULTS / "controllers.json").write_text(
        json.dumps(
            {
                "seeds": eval_seeds,
                "factors": {c: t["chosen_factor"] for c, t in tuning.items()},
                "results": evaluation,
            },
            indent=2,
        )
        + "\n"
    )
    (RESULTS / "controllers.md").write_text(report(tuning, budget, evaluation, eval_seeds, tune_seeds))
    print(f"wrote results/controllers.md ({time.monotonic() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
