"""Station-keeping figures, one implementation for the batch simulator, the bag analysis and
the experiments.

* :func:`stats`, :func:`high_frequency_rms`, :func:`rms_rate`, :func:`saturation_time` --
  the building blocks.
* :func:`hold_metrics` -- the flat figures of a run from its time series (pose, set point,
  commands): horizontal and heading error RMS / 95th percentile / maximum after the
  warm-up, overshoot, settling, steady offset, thrust use, command content above 0.2 Hz
  and command rates.  The batch simulator's :class:`dp_core.simulate.SimResult` goes in
  through :func:`evaluate`; a recorded graph run through the bag analysis
  (``dp_analysis``), which resamples the bag on the command grid and calls the same
  function.
* :func:`noise_command_ratio` -- the thesis' relative smoothness claim (exp6).

All angles in radians inside, reported in degrees (keys ending ``_deg``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dp_core.frames import wrap_angle

__all__ = [
    "EVALUATED",
    "HF_CUT_HZ",
    "SATURATION_FRACTION",
    "evaluate",
    "high_frequency_rms",
    "hold_metrics",
    "noise_command_ratio",
    "rms_rate",
    "saturation_time",
    "stats",
]

#: A command at or above this fraction of the maximum thrust counts as saturated.
SATURATION_FRACTION = 0.999
#: Cut-off of the command-smoothness figures (Hz): above the DP loop's bandwidth
#: (0.01-0.04 Hz), below the wave band (0.08-0.2 Hz peak, energy up to 0.3 Hz).
HF_CUT_HZ = 0.2
#: The series of a batch run :func:`evaluate` reads besides the set point and the
#: saturation flags (``record`` of :func:`dp_core.simulate.simulate`, e.g. in a campaign).
EVALUATED = ("t", "eta", "cmd_fraction", "cmd_angle", "fraction")


def stats(x: Any) -> dict[str, float | int]:
    """RMS, 95th percentile (linear interpolation) and maximum of ``|x|``, and the sample count."""
    a = np.abs(np.asarray(x, dtype=float))
    return {
        "rms": float(np.sqrt(np.mean(a**2))),
        "p95": float(np.percentile(a, 95.0)),
        "max": float(np.max(a)),
        "samples": int(a.size),
    }


def high_frequency_rms(x: np.ndarray, fs: float, f_cut: float) -> float:
    """RMS of the part of ``x`` above ``f_cut`` Hz (ideal FFT high-pass).

    Parameters
    ----------
    x : (n,) array
        Uniformly sampled signal.
    fs : float
        Sampling rate (Hz).
    f_cut : float
        Cut-off frequency (Hz).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 4:
        raise ValueError(f"x must be a 1-D signal of at least 4 samples, got shape {x.shape}")
    X = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    X[f <= f_cut] = 0.0
    return float(np.sqrt(np.mean(np.fft.irfft(X, n=x.size) ** 2)))


def rms_rate(t: np.ndarray, x: np.ndarray, wrap: bool = False) -> float | None:
    """RMS of the finite-difference rate of ``x`` (unit/s); None below two samples."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        return None
    dt = np.diff(t)
    dx = np.diff(np.asarray(x, dtype=float))
    if wrap:
        dx = wrap_angle(dx)
    ok = dt > 0
    if not np.any(ok):
        return None
    return float(np.sqrt(np.mean((dx[ok] / dt[ok]) ** 2)))


def saturation_time(t: np.ndarray, fraction: np.ndarray) -> tuple[float, float] | None:
    """Seconds and share of time (zero-order hold) with any fraction >= SATURATION_FRACTION."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        return None
    dt = np.diff(t)
    sat = np.any(np.asarray(fraction)[:-1] >= SATURATION_FRACTION, axis=1)
    span = float(t[-1] - t[0])
    seconds = float(np.sum(dt[sat]))
    return seconds, (seconds / span if span > 0 else 0.0)


def hold_metrics(
    t: Any,
    eta: Any,
    setpoint: Any,
    cmd_fraction: Any,
    cmd_angle: Any,
    *,
    warmup: float,
    fraction: Any = None,
    saturated: Any = None,
    wall_seconds: float = 0.0,
) -> dict[str, float]:
    """Hold-performance figures of a run sampled uniformly at the control rate.

    Parameters
    ----------
    t : (n,) array
        Time (s), uniform.
    eta : (n, 3) array
        True pose [north, east, heading] (m, m, rad).
    setpoint : (n, 3) or (3,) array
        Set point in force at each sample.
    cmd_fraction, cmd_angle : (n, 2) arrays
        Thrust command (fraction of maximum) and azimuth command (rad).
    warmup : float
        Samples before this time (s) are left out of the hold statistics.
    fraction : (n, 2) array, optional
        Actual thrust fraction (for the mean thrust; default the command).
    saturated : (n,) bool array, optional
        Allocation saturated (default: any command at :data:`SATURATION_FRACTION`).
    wall_seconds : float
        Wall time of the run, for the real-time factor.

    Returns
    -------
    dict
        ``horizontal_{rms,p95,max}_m``, ``heading_{rms,p95,max}_deg``, ``final_*``,
        ``overshoot_m``/``overshoot_deg`` (offset starts), ``steady_offset_*``,
        ``settle_time_s``, ``mean_fraction``, ``peak_fraction``,
        ``saturated_fraction_of_time``, ``hf_fraction_rms``, ``hf_angle_rms_deg``,
        ``fraction_rate_rms_per_s``, ``angle_rate_rms_deg_s``, ``duration_s``,
        ``wall_seconds``, ``realtime_factor``.
    """
    t = np.asarray(t, dtype=float)
    e = np.asarray(eta, dtype=float) - np.broadcast_to(np.asarray(setpoint, dtype=float), (t.size, 3))
    e[:, 2] = wrap_angle(e[:, 2])
    cmd_fraction = np.asarray(cmd_fraction, dtype=float)
    fraction = cmd_fraction if fraction is None else np.asarray(fraction, dtype=float)
    if saturated is None:
        saturated = np.any(cmd_fraction >= SATURATION_FRACTION, axis=1)
    horiz = np.hypot(e[:, 0], e[:, 1])
    head = np.abs(e[:, 2])
    sel = t >= warmup
    if not np.any(sel):
        raise ValueError(f"warm-up {warmup:g} s leaves no sample (the run covers {t[-1]:.1f} s)")
    fs = 1.0 / float(np.median(np.diff(t)))
    h, p = stats(horiz[sel]), stats(np.degrees(head[sel]))
    out: dict[str, float] = {
        "duration_s": float(t[-1]),
        "horizontal_rms_m": h["rms"],
        "horizontal_p95_m": h["p95"],
        "horizontal_max_m": h["max"],
        "heading_rms_deg": p["rms"],
        "heading_p95_deg": p["p95"],
        "heading_max_deg": p["max"],
        # whole run, warm-up included (issue 11: a loss during the start-up counts too)
        "horizontal_max_run_m": float(horiz.max()),
        "heading_max_run_deg": float(np.degrees(head.max())),
        "final_horizontal_m": float(horiz[-1]),
        "final_heading_deg": float(np.degrees(head[-1])),
        "mean_fraction": float(np.nanmean(fraction[sel])),
        "peak_fraction": float(cmd_fraction[sel].max()),
        "saturated_fraction_of_time": float(np.asarray(saturated)[sel].mean()),
        "wall_seconds": float(wall_seconds),
        "realtime_factor": float(t[-1] / wall_seconds) if wall_seconds > 0 else math.nan,
    }
    # Overshoot past the set point along the initial offset direction (exp. 1-2).
    e0 = e[0]
    d0 = math.hypot(e0[0], e0[1])
    if d0 > 1e-6:
        along = (e[:, 0] * e0[0] + e[:, 1] * e0[1]) / d0
        out["overshoot_m"] = float(max(0.0, -along.min()))
    if abs(e0[2]) > 1e-6:
        out["overshoot_deg"] = float(np.degrees(max(0.0, -(e[:, 2] * math.copysign(1.0, e0[2])).min())))
    # Mean offset over the last 10 % of the run (steady state).
    last = t >= t[-1] - 0.1 * t[-1]
    out["steady_offset_m"] = float(np.hypot(e[last, 0].mean(), e[last, 1].mean()))
    out["steady_offset_deg"] = float(np.degrees(abs(e[last, 2].mean())))
    # Time after which the vessel stays within 1 m and 1 deg.
    inside = (horiz < 1.0) & (head < math.radians(1.0))
    outside_idx = np.flatnonzero(~inside)
    if outside_idx.size == 0:
        out["settle_time_s"] = 0.0
    elif outside_idx[-1] < len(t) - 1:
        out["settle_time_s"] = float(t[outside_idx[-1] + 1])
    else:
        out["settle_time_s"] = math.inf
    cf = cmd_fraction[sel]
    ca = np.unwrap(np.asarray(cmd_angle, dtype=float)[sel], axis=0)
    if cf.shape[0] >= 16:
        out["hf_fraction_rms"] = max(high_frequency_rms(cf[:, i], fs, HF_CUT_HZ) for i in range(2))
        out["hf_angle_rms_deg"] = max(
            math.degrees(high_frequency_rms(ca[:, i], fs, HF_CUT_HZ)) for i in range(2)
        )
        out["fraction_rate_rms_per_s"] = float(np.sqrt(np.mean((np.diff(cf, axis=0) * fs) ** 2)))
        out["angle_rate_rms_deg_s"] = float(np.degrees(np.sqrt(np.mean((np.diff(ca, axis=0) * fs) ** 2))))
    return out


def evaluate(result: Any, warmup: float | None = None) -> dict[str, float]:
    """:func:`hold_metrics` of a batch run (:class:`dp_core.simulate.SimResult`).

    ``warmup`` defaults to the scenario's ``evaluation.warmup``.
    """
    return hold_metrics(
        result.t,
        result.eta,
        result.setpoint,
        result.cmd_fraction,
        result.cmd_angle,
        warmup=result.scenario.warmup if warmup is None else warmup,
        fraction=result.fraction,
        saturated=result.saturated,
        wall_seconds=result.wall_seconds,
    )


def noise_command_ratio(
    t: Any,
    tau_demand: Any,
    measurement_error: Any,
    psi: Any,
    position_gain: Any,
    *,
    warmup: float,
    f_cut: float = HF_CUT_HZ,
) -> np.ndarray:
    """How much of the sensor noise's high frequencies reaches the demand, per DOF.

    The thesis claims the commands are smooth although the measurements are noisy:
    the sensor noise's high frequencies do not reach them.  The reference is the noise
    itself as the same controller would pass it without any filtering: its position
    feedback acting on the raw measurement error, ``-K_p R(psi)^T n``.  The ratio is the
    RMS of the demand above ``f_cut`` over the RMS of that reference above ``f_cut``;
    the demand's content also includes the answer to the wave loads, so the ratio
    over-states the noise's share (a conservative figure).

    Parameters
    ----------
    t : (n,) array
        Control instants (s), uniform.
    tau_demand : (n, 3) array
        Controller output [X, Y, N].
    measurement_error : (n, 3) array
        Newest GPS north/east minus true north/east (m) and newest gyro heading minus
        true heading (rad) at each instant.
    psi : (n,) array
        True heading (rad), to rotate the position error into the body frame.
    position_gain : (3, 3) array
        The controller's feedback on the body-frame pose error (LQG ``K_x[:, :3]``,
        PID ``Kp``).
    warmup : float
        Samples before this time (s) are left out.

    Returns
    -------
    numpy.ndarray, shape (3,)
        Ratio per DOF (surge, sway, yaw); below 1 the controller attenuates the noise.
    """
    t = np.asarray(t, dtype=float)
    sel = t >= warmup
    n = np.asarray(measurement_error, dtype=float)[sel]
    c, s = np.cos(np.asarray(psi)[sel]), np.sin(np.asarray(psi)[sel])
    body = np.column_stack([c * n[:, 0] + s * n[:, 1], -s * n[:, 0] + c * n[:, 1], wrap_angle(n[:, 2])])
    reference = -(body @ np.asarray(position_gain, dtype=float).T)
    tau = np.asarray(tau_demand, dtype=float)[sel]
    fs = 1.0 / float(np.median(np.diff(t)))
    return np.array(
        [
            high_frequency_rms(tau[:, i], fs, f_cut) / high_frequency_rms(reference[:, i], fs, f_cut)
            for i in range(3)
        ]
    )
