"""Benchmark: where one batch step's time goes, and what the compiled arithmetic alone costs.

Measured on exp6 at dt 0.05 s (one core), written to ``bench/results/batch_profile.json``:

- ``parts_us_per_step``: an instrumented run (``--duration``, default 600 s) with a
  wall-clock accumulator around each part ``dp_core.simulate.simulate`` calls from its
  loop (environment loads, plant step, control cycle every second step, the recorded
  current load, the anemometer's apparent wind); ``loop_and_sensors`` is the rest (the
  loop itself, sensors, faults, recording).  The accumulators add about 1 us per call.
- ``rounds``: ``--rounds`` pairs, each a plain run of the same length and right after it
  the numba kernels the plant side of a step runs in, each timed alone on a run's own
  arrays (wave phasors, wave-load sums, wind harmonics and load, the plant's thruster +
  RK4 + wave-frequency step; the control cycle's kernels, every second step, are left
  out).  Their sum is a floor for any loop that keeps this arithmetic (IEEE, no
  fastmath, the same summation order); ``kernel_share`` is that floor over the plain
  run's time per step, measured minutes apart at most, so it holds whichever speed the
  machine runs at (which drifts by up to 2x), where the floor's own real-time factor
  does not.

The issue 12 goal is 2000x real time, 25 us per step.

    .venv/bin/python bench/batch_profile.py [--duration 600] [--rounds 3] [--calls 5000]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "dp_core"))
sys.path.insert(0, str(ROOT / "bench"))

from _results import write_result  # noqa: E402

from dp_core import control_cycle, environment, plant  # noqa: E402
from dp_core.environment import waves, wind  # noqa: E402
from dp_core.simulate import Scenario, build, simulate  # noqa: E402

SCENARIO = ROOT / "config" / "scenarios" / "exp6_full_environment_noise.yaml"
# (owner, method, label): the parts simulate() calls from its loop
PARTS = (
    (environment.Environment, "forces", "environment_loads"),
    (environment.Environment, "apparent_wind", "anemometer_apparent_wind"),
    (plant.Plant, "step", "plant_step"),
    (plant.Plant, "current_load", "recorded_current_load"),
    (control_cycle.ControlCycle, "run", "control_cycle"),
)


def _instrumented(duration: float, sc: Scenario) -> tuple[dict[str, float], float, int]:
    """Seconds spent in each part during one run, the run's wall time and its step count."""
    acc = {label: 0.0 for _, _, label in PARTS}
    saved = []
    for owner, name, label in PARTS:
        fn = getattr(owner, name)
        saved.append((owner, name, fn))

        def timed(*a, _fn=fn, _label=label, **k):
            t0 = time.perf_counter()
            try:
                return _fn(*a, **k)
            finally:
                acc[_label] += time.perf_counter() - t0

        setattr(owner, name, timed)
    try:
        t0 = time.perf_counter()
        res = simulate(sc, duration=duration)
        wall = time.perf_counter() - t0
    finally:
        for owner, name, fn in saved:
            setattr(owner, name, fn)
    return acc, wall, round(float(res.t[-1]) / sc.dt)


def _per_call_us(fn, calls: int) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - t0) / calls * 1e6


def _kernels(sc: Scenario, calls: int) -> dict[str, float]:
    """Per-step cost (us) of the compiled kernels, on a run's arrays after 300 s."""
    parts = build(sc, None)
    p, env = parts["plant"], parts["environment"]
    for k in range(6000):  # on station, in the full storm, heading rows filled
        f = env.forces(k * sc.dt, p.eta, p.nu, wave_eta=p.eta_lf)
        p.step((0.3, 0.3), (0.0, 3.1), plant.PlantLoads(f.wind + f.waves_second, f.waves_first))
    wv, wd = env.waves, env.wind
    t, (n, e, psi) = 300.0, p.eta_lf.tolist()
    kmat, eps = wv.phasor_cache.kmat, wv.phasor_cache.eps
    er, ei = waves.phasors(t, n, e, kmat, eps)
    load_args = (er, ei, psi, wv._amp, wv._rows1, wv._rows2, wv._band, wv._n_bands, wv._inv_step,
                 wv._n_grid, wv._tail)  # fmt: skip
    thr, v = p.thrusters, p.vessel
    out = np.empty(15)
    eta_lf, nu_lf = p.eta_lf.copy(), p.nu_lf.copy()
    xi = p._wm_x.copy()

    def plant_kernel() -> None:
        plant._plant_step(
            thr._x.copy(), thr._kv, 0.3, 0.3, 0.0, 3.1, sc.dt, 1e4, 1e4, 1e5, v._fast_step.coef,
            eta_lf, nu_lf, 0.1, 0.1, p.wave_load_driven, p._wm_ad, p._wm_bd, xi.copy(),
            1e4, 1e4, 1e5, out,
        )  # fmt: skip

    out_us = {
        "wave_phasors": _per_call_us(lambda: waves.phasors(t, n, e, kmat, eps), calls),
        "wave_load_sums": _per_call_us(lambda: waves._wave_loads(*load_args), calls),
        "wind_harmonics": _per_call_us(lambda: wind._harmonic_sum(t, wd._omega, wd._phase, wd._amp), calls),
        "wind_load": _per_call_us(lambda: wind._wind_load(20.0, 0.8, psi, 0.1, 0.1, wd._k), calls),
        "plant_step": _per_call_us(plant_kernel, calls),
    }
    return out_us


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=600.0, help="sim seconds of each run")
    ap.add_argument("--rounds", type=int, default=3, help="plain run + kernel timing pairs")
    ap.add_argument("--calls", type=int, default=5000, help="calls per kernel timing")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "batch_profile.json")
    a = ap.parse_args()
    if a.duration <= 0 or a.calls < 1 or a.rounds < 1:
        ap.error("--duration must be > 0, --rounds and --calls >= 1")
    sc = Scenario.load(SCENARIO)
    simulate(sc, duration=1.0)  # compile / load the kernels outside the timed runs
    acc, wall, steps = _instrumented(a.duration, sc)
    parts = {k: v / steps * 1e6 for k, v in acc.items()}
    parts["loop_and_sensors"] = wall / steps * 1e6 - sum(parts.values())
    rounds = []
    for _ in range(a.rounds):
        t0 = time.perf_counter()
        plain = simulate(sc, duration=a.duration)
        step_us = (time.perf_counter() - t0) / round(float(plain.t[-1]) / sc.dt) * 1e6
        kernels = _kernels(sc, a.calls)
        floor = sum(kernels.values())
        rounds.append(
            {
                "us_per_step": round(step_us, 2),
                "realtime_factor": round(sc.dt / (step_us * 1e-6), 1),
                "kernels_us_per_step": {k: round(v, 2) for k, v in kernels.items()},
                "kernel_floor_us_per_step": round(floor, 2),
                "floor_realtime_factor": round(sc.dt / (floor * 1e-6), 1),
                "kernel_share": round(floor / step_us, 3),
            }
        )
    share = sorted(r["kernel_share"] for r in rounds)
    out = {
        "scenario": sc.name,
        "dt_s": sc.dt,
        "sim_seconds_per_run": a.duration,
        "instrumented_us_per_step": round(wall / steps * 1e6, 2),
        "parts_us_per_step": {k: round(v, 2) for k, v in parts.items()},
        "rounds": rounds,
        "kernel_share_median": share[len(share) // 2],
        "target_realtime_factor": 2000.0,
        "target_us_per_step": round(sc.dt / 2000.0 * 1e6, 2),
        "loadavg_1min_after": round(os.getloadavg()[0], 2),
    }
    write_result(a.out, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
