"""Command line of the batch simulator: ``dp-batch SCENARIO`` and the batch demo."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from dp_core.config import ConfigError
from dp_core.frames import wrap_angle
from dp_core.metrics import evaluate
from dp_core.paths import config_path, output_folder
from dp_core.simulate import Scenario, SimResult, faults_after, run_length, simulate

#: Default scenario, relative to the configuration folder (dp_core.paths).
DEFAULT_SCENARIO = "scenarios/exp5_full_environment.yaml"


def plot_batch(result: SimResult, path: Path) -> Path:
    """Thesis-style overview of a batch run: pose vs set point, error, thrusters."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result.t
    fig, ax = plt.subplots(3, 2, figsize=(13, 9), sharex=True)
    labels = (("north", "m"), ("east", "m"))
    for i, (name, unit) in enumerate(labels):
        ax[i, 0].plot(t, result.eta[:, i], label=f"true {name}")
        ax[i, 0].plot(t, result.setpoint[:, i], "k--", label="set point")
        ax[i, 0].set_ylabel(f"{name} [{unit}]")
        ax[i, 0].legend(loc="upper right")
    # Heading drawn continuously around the set point (no jumps at north).
    sp_deg = np.degrees(result.setpoint[:, 2]) % 360.0
    psi_deg = sp_deg + np.degrees(wrap_angle(result.eta[:, 2] - result.setpoint[:, 2]))
    ax[2, 0].plot(t, psi_deg, label="true heading")
    ax[2, 0].plot(t, sp_deg, "k--", label="set point")
    ax[2, 0].set_ylabel("heading [deg from north]")
    ax[2, 0].legend(loc="upper right")
    e = result.error_ned
    ax[0, 1].plot(t, np.hypot(e[:, 0], e[:, 1]), label="horizontal error")
    ax[0, 1].axhline(5.0, color="tab:orange", ls=":", label="5 m")
    ax[0, 1].set_ylabel("error [m]")
    ax[0, 1].legend(loc="upper right")
    for i, name in enumerate(("aft", "fwd")):
        ax[1, 1].plot(t, result.cmd_fraction[:, i], label=f"{name} command")
        ax[2, 1].plot(t, np.degrees(result.cmd_angle[:, i]), label=f"{name} command")
    ax[1, 1].axhline(1.0, color="k", ls=":", label="max thrust")
    ax[1, 1].set_ylabel("thrust fraction [-]")
    ax[1, 1].legend(loc="lower right")
    ax[2, 1].set_ylabel("azimuth angle [deg, FRD]")
    ax[2, 1].legend(loc="upper right")
    for a in ax[-1]:
        a.set_xlabel("time [s]")
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.suptitle(f"{result.scenario.name}: {result.scenario.description}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def checked_duration(scenario: Scenario, duration: float | None) -> float:
    """The run length of a command's ``--duration`` (None: the scenario's), checked as
    :func:`dp_core.simulate.run_length` does and against the scenario's faults.

    Raises
    ------
    ConfigError
        One line naming ``--duration`` and why.
    """
    try:
        T = run_length(scenario, duration)
    except ValueError as exc:
        raise ConfigError(f"--duration: {exc}") from None
    late = faults_after(scenario, T)
    if late is not None:
        raise ConfigError(f"--duration: {late}")
    return T


def run_batch(
    scenario_path: Path, out_dir: Path, duration: float | None = None, seed: int | None = None
) -> dict:
    """Run one scenario, write metrics.json and overview.png into ``out_dir``.

    ``seed`` replaces the scenario's ``seed`` (the same realisation as a scenario file
    with that seed: environment, sensors and every sub-seed derive from it).
    """
    sc = Scenario.load(scenario_path)
    if seed is not None:
        sc = dataclasses.replace(sc, seed=seed)
    T = checked_duration(sc, duration)
    if T <= sc.warmup:
        raise ConfigError(
            f"--duration: {T:g} s leaves nothing after the scenario's {sc.warmup:g} s warm-up "
            "(the metrics are taken after it)"
        )
    output_folder(out_dir)  # before the run, not after minutes of it
    res = simulate(sc, duration=duration)
    metrics = evaluate(res)
    (out_dir / "metrics.json").write_text(json.dumps(metrics, indent=2, allow_nan=True) + "\n")
    plot_batch(res, out_dir / "overview.png")
    return metrics


def batch_main(argv: list[str] | None = None) -> int:
    """``dp-batch SCENARIO [--out DIR] [--duration S] [--seed N]``."""
    p = argparse.ArgumentParser(prog="dp-batch", description="Run a scenario in the batch simulator.")
    p.add_argument(
        "scenario",
        type=Path,
        nargs="?",
        default=None,
        help=f"scenario YAML (default: {DEFAULT_SCENARIO} of the configuration)",
    )
    p.add_argument("--out", type=Path, default=None, help="output folder (default runs/<time>-<name>)")
    p.add_argument("--duration", type=float, default=None, help="override the duration [s]")
    p.add_argument("--seed", type=int, default=None, help="override the scenario's seed (>= 0)")
    a = p.parse_args(argv)
    if a.seed is not None and a.seed < 0:
        p.error(f"--seed must be >= 0, got {a.seed}")
    try:
        if a.scenario is None:
            a.scenario = config_path(DEFAULT_SCENARIO)
        out = a.out or Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}-{a.scenario.stem}"
        m = run_batch(a.scenario, out, a.duration, a.seed)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"results in {out}")
    for k in ("horizontal_rms_m", "horizontal_p95_m", "horizontal_max_m", "heading_rms_deg", "peak_fraction"):
        v = m.get(k, math.nan)
        print(f"  {k:>24}: {v:.3f}")
    print(f"  {'realtime_factor':>24}: {m['realtime_factor']:.0f}x")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "demo":
        return batch_main(argv[1:])
    return batch_main(argv)


if __name__ == "__main__":
    sys.exit(main())
