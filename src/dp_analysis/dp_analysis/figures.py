"""Thesis-style PNG figures of a DP run (matplotlib, Agg canvas, no display).

One function per figure; each returns None when the bag lacks what it needs.
The figures follow the thesis (Hansen 2013):

* ``pose.png``: north, east and heading against the set point (fig. 16, 20, 21);
* ``error.png``: position and heading error with and without sensor noise (fig. 23);
* ``thrusters.png``: thrust fraction and azimuth angle of both azimuths (fig. 22, 24);
* ``environment.png``: wind, wave and current forces X, Y, N (fig. 8);
* ``track.png``: the x-y track (east right, north up) with 5 m and 10 m footprint circles.

Analysis is in NED; headings and azimuth angles are drawn in degrees
clockwise (from north, from the bow), the mariner's convention, at this edge only.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from dp_analysis.bag import BagData, Series
from dp_analysis.metrics import (
    ErrorSeries,
    gps_error,
    gyro_error,
    position_error,
    setpoint_at,
    thrust_values,
)
from dp_core.sensors import LocalFrame
from dp_interfaces.frames import THRUSTER_NAMES

__all__ = ["FIGURES", "FOOTPRINT_RADII_M", "make_figures"]

DPI = 110
#: Radii (m) of the footprint circles and of the error limit lines.
FOOTPRINT_RADII_M = (5.0, 10.0)
#: Heading limit (deg) drawn around the set point (thesis: overshoot < 5 deg).
HEADING_LIMIT_DEG = 5.0

_C_TRUTH = "tab:blue"
_C_EST = "tab:orange"
_C_MEAS = "0.55"
_C_SP = "black"
_C_LIMIT = "tab:red"
_C_LIMIT2 = "tab:purple"
_C_CMD = "tab:green"
_C_SRC = {
    "wind": "tab:orange",
    "waves": "tab:blue",
    "wave_drift": "tab:purple",
    "current": "tab:green",
    "total": "0.15",
}
_MAX_CIRCLED = 6
_LABEL = {"azimuth_aft": "aft azimuth", "azimuth_fwd": "forward azimuth"}
_SRC_LABEL = {"waves": "waves, first order", "wave_drift": "wave drift"}


class _Ctx:
    """What every figure needs: the data, the derived errors and the options."""

    def __init__(self, data: BagData, warmup_s: float, max_thrust: np.ndarray | None, frame) -> None:
        self.data = data
        self.warmup_s = warmup_s
        self.max_thrust = None if max_thrust is None else np.asarray(max_thrust, dtype=float)
        self.frame = frame
        self.truth: ErrorSeries | None = position_error(data)
        self.gps: ErrorSeries | None = gps_error(data, frame)
        self.gyro: ErrorSeries | None = gyro_error(data)
        self.has_setpoint = data.get("setpoint") is not None or data.get("odom") is not None
        self.sp_label = "set point" if data.get("setpoint") is not None else "set point (first pose)"

    def t_range(self) -> tuple[float, float]:
        spans = [(float(s.t[0]), float(s.t[-1])) for s in self.data.series.values()]
        odom = self.data.get("odom")
        if odom is not None:
            spans = [(float(odom.t[0]), float(odom.t[-1]))]
        lo, hi = min(a for a, _ in spans), max(b for _, b in spans)
        return (lo, hi) if hi > lo else (lo - 1.0, hi + 1.0)


def _new(rows: int, cols: int = 1, height: float = 2.6) -> tuple[Figure, np.ndarray]:
    fig = Figure(figsize=(10.0 if cols == 1 else 12.0, 1.2 + height * rows), dpi=DPI, layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    for ax in axes.flat:
        ax.grid(True, alpha=0.35)
    return fig, axes


def _warmup(ax: Axes, ctx: _Ctx, label: bool) -> None:
    if ctx.warmup_s > 0:
        ax.axvspan(ctx.t_range()[0], ctx.warmup_s, color="0.9", zorder=0, label="warm-up" if label else None)


def _setpoint_line(ctx: _Ctx, t: np.ndarray) -> np.ndarray:
    return setpoint_at(ctx.data, t)


def _dense_t(ctx: _Ctx) -> np.ndarray:
    """Times at which to draw the set point step (odometry or a uniform grid)."""
    odom = ctx.data.get("odom")
    if odom is not None:
        return odom.t
    lo, hi = ctx.t_range()
    return np.linspace(lo, hi, 500)


def _deg_near(psi: np.ndarray, ref_deg: np.ndarray) -> np.ndarray:
    """Heading (rad, NED) in degrees clockwise from north, continuous around ``ref_deg``."""
    return ref_deg + np.degrees(np.angle(np.exp(1j * (psi - np.radians(ref_deg)))))


def _sp_heading_deg(ctx: _Ctx, t: np.ndarray) -> np.ndarray:
    return np.mod(np.degrees(_setpoint_line(ctx, t)[:, 2]), 360.0)


def _legend(ax: Axes, outside: bool = True) -> None:
    """Legend to the right of the axes (never over the data), or inside at the best spot."""
    if not ax.get_legend_handles_labels()[0]:
        return
    if outside:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)
    else:
        ax.legend(loc="best", fontsize=8, framealpha=0.9)


# -- figures ----------------------------------------------------------------------


def _fig_pose(ctx: _Ctx) -> Figure | None:
    odom, est = ctx.data.get("odom"), ctx.data.get("estimate")
    if odom is None and est is None:
        return None
    fig, axes = _new(3)
    ts = _dense_t(ctx)
    sp = _setpoint_line(ctx, ts) if ctx.has_setpoint else None
    lim = FOOTPRINT_RADII_M[0]
    for ax, i, name in ((axes[0, 0], 0, "north"), (axes[1, 0], 1, "east")):
        _warmup(ax, ctx, i == 0)
        if ctx.gps is not None:
            ax.plot(
                ctx.gps.t,
                getattr(ctx.gps, name) + _setpoint_line(ctx, ctx.gps.t)[:, i],
                ".",
                ms=3,
                color=_C_MEAS,
                label="GPS fix (with noise)",
            )
        if odom is not None:
            ax.plot(odom.t, odom.col(name), color=_C_TRUTH, lw=1.4, label="ground truth", zorder=3)
        if est is not None:
            ax.plot(est.t, est.col(name), "--", color=_C_EST, lw=1.0, label="Kalman estimate")
        if sp is not None:
            ax.plot(ts, sp[:, i], color=_C_SP, lw=1.2, ls=(0, (6, 3)), label=ctx.sp_label, zorder=4)
            ax.plot(ts, sp[:, i] + lim, color=_C_LIMIT, lw=0.9, ls=":", label=f"set point ± {lim:g} m")
            ax.plot(ts, sp[:, i] - lim, color=_C_LIMIT, lw=0.9, ls=":")
        ax.set_ylabel(f"{name} (m)")
        ax.set_title(f"{name.capitalize()} position", fontsize=10)
        _legend(ax)
    ax = axes[2, 0]
    _warmup(ax, ctx, False)
    if sp is not None:
        if ctx.gyro is not None:
            ax.plot(
                ctx.gyro.t,
                _sp_heading_deg(ctx, ctx.gyro.t) + np.degrees(ctx.gyro.heading),
                ".",
                ms=2,
                color=_C_MEAS,
                label="gyro (with noise)",
            )
        for s, style, color, label in (
            (odom, "-", _C_TRUTH, "ground truth"),
            (est, "--", _C_EST, "Kalman estimate"),
        ):
            if s is not None:
                ax.plot(
                    s.t,
                    _deg_near(s.col("psi"), _sp_heading_deg(ctx, s.t)),
                    style,
                    color=color,
                    lw=1.4 if style == "-" else 1.0,
                    label=label,
                    zorder=3 if style == "-" else 2,
                )
        hd = _sp_heading_deg(ctx, ts)
        ax.plot(ts, hd, color=_C_SP, lw=1.2, ls=(0, (6, 3)), label=ctx.sp_label, zorder=4)
        ax.plot(
            ts,
            hd + HEADING_LIMIT_DEG,
            color=_C_LIMIT,
            lw=0.9,
            ls=":",
            label=f"set point ± {HEADING_LIMIT_DEG:g}°",
        )
        ax.plot(ts, hd - HEADING_LIMIT_DEG, color=_C_LIMIT, lw=0.9, ls=":")
    ax.set_ylabel("heading (deg, clockwise from north)")
    ax.set_title("Heading", fontsize=10)
    ax.set_xlabel("time (s)")
    _legend(ax)
    fig.suptitle("Vessel pose against the set point (NED; thesis fig. 16/20/21)")
    return fig


def _fig_error(ctx: _Ctx) -> Figure | None:
    truth, gps, gyro = ctx.truth, ctx.gps, ctx.gyro
    if truth is None and gps is None and gyro is None:
        return None
    fig, axes = _new(2, height=3.0)
    ax = axes[0, 0]
    _warmup(ax, ctx, True)
    if gps is not None:
        ax.plot(gps.t, gps.horizontal, ".-", ms=3, lw=0.6, color=_C_MEAS, label="with sensor noise (GPS)")
    if truth is not None:
        ax.plot(truth.t, truth.horizontal, color=_C_TRUTH, lw=1.4, label="without noise (ground truth)")
    for r, c in zip(FOOTPRINT_RADII_M, (_C_LIMIT, _C_LIMIT2)):
        ax.axhline(r, color=c, lw=1.0, ls=":", label=f"{r:g} m footprint")
    ax.set_ylim(bottom=0.0)
    ax.set_ylabel("horizontal error (m)")
    ax.set_title("Distance from the set point", fontsize=10)
    _legend(ax)
    ax = axes[1, 0]
    _warmup(ax, ctx, False)
    if gyro is not None:
        ax.plot(gyro.t, np.degrees(gyro.heading), ".", ms=2, color=_C_MEAS, label="with sensor noise (gyro)")
    if truth is not None:
        ax.plot(
            truth.t, np.degrees(truth.heading), color=_C_TRUTH, lw=1.4, label="without noise (ground truth)"
        )
    ax.axhline(0.0, color=_C_SP, lw=0.8)
    for s in (1.0, -1.0):
        ax.axhline(
            s * HEADING_LIMIT_DEG,
            color=_C_LIMIT,
            lw=1.0,
            ls=":",
            label=f"± {HEADING_LIMIT_DEG:g}°" if s > 0 else None,
        )
    ax.set_ylabel("heading error (deg)")
    ax.set_xlabel("time (s)")
    ax.set_title("Heading error (positive: clockwise of the set point)", fontsize=10)
    _legend(ax)
    fig.suptitle("Position and heading error with and without sensor noise (thesis fig. 23)")
    return fig


def _unwrap_deg(angle: np.ndarray) -> np.ndarray:
    """Azimuth angle (rad) in degrees, continuous, shifted so its median lies in (-180, 180]."""
    d = np.degrees(np.unwrap(angle))
    if d.size:
        d = d - 360.0 * np.round(np.median(d) / 360.0)
    return d


def _fig_thrusters(ctx: _Ctx) -> Figure | None:
    cmd, state = ctx.data.get("command"), ctx.data.get("state")
    if cmd is None and state is None:
        return None
    fig, axes = _new(2, 2, height=3.0)
    frac = ctx.max_thrust is not None
    scale = 1.0 if frac else 1e-3
    unit_label = "thrust fraction |T| / T_max (-)" if frac else "thrust (kN)"
    for row, name in enumerate(THRUSTER_NAMES):
        ax_f, ax_a = axes[row, 0], axes[row, 1]
        for ax in (ax_f, ax_a):
            _warmup(ax, ctx, row == 0 and ax is ax_f)
        for s, what, style in (
            (state, "actual (state)", dict(color=_C_TRUTH, lw=1.6)),
            (cmd, "command", dict(color=_C_CMD, lw=0.9, ls="--", drawstyle="steps-post")),
        ):
            if s is None:
                continue
            ax_f.plot(s.t, thrust_values(s, ctx.max_thrust)[:, row] * scale, label=what, **style)
            ax_a.plot(s.t, _unwrap_deg(s.col(f"angle_{name}")), label=what, **style)
        if frac:
            ax_f.axhline(1.0, color=_C_LIMIT, ls=":", lw=1.0, label="maximum thrust")
            ax_f.set_ylim(-0.02, 1.08)
        ax_f.set_ylabel(unit_label)
        ax_a.set_ylabel("azimuth angle (deg, from bow,\n+ towards starboard)")
        ax_f.set_title(f"{_LABEL[name]}: thrust", fontsize=10)
        ax_a.set_title(f"{_LABEL[name]}: angle", fontsize=10)
        _legend(ax_f, outside=False)
        _legend(ax_a, outside=False)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    note = "" if frac else " (maximum thrust unknown: thrust in kN)"
    fig.suptitle(f"Azimuth thrust and angle, command and actual (thesis fig. 22/24){note}")
    return fig


def _fig_environment(ctx: _Ctx) -> Figure | None:
    srcs = {k: ctx.data.get(k) for k in ("wind", "waves", "wave_drift", "current")}
    srcs = {k: s for k, s in srcs.items() if s is not None}
    if not srcs:
        return None
    fig, axes = _new(3)
    # The first-order wave load drives the wave-frequency motion only; the total is what acts
    # on the low-frequency model (wind, wave drift, current), drawn over the faint first order.
    lf = {k: v for k, v in srcs.items() if k != "waves"}
    total = _total(lf) if len(lf) > 1 else None
    labels = ("surge force X (kN)", "sway force Y (kN)", "yaw moment N (kN·m)")
    titles = ("Surge force X (FRD)", "Sway force Y (FRD, + to starboard)", "Yaw moment N (FRD, + clockwise)")
    for i, (col, lab, title) in enumerate(zip(("X", "Y", "N"), labels, titles)):
        ax = axes[i, 0]
        _warmup(ax, ctx, i == 0)
        if "waves" in srcs:
            w = srcs["waves"]
            ax.plot(
                w.t, w.col(col) * 1e-3, color=_C_SRC["waves"], lw=0.6, alpha=0.3, label=_SRC_LABEL["waves"]
            )
        if total is not None:  # underneath, so the components stay visible
            ax.plot(
                total[0],
                total[1][:, i] * 1e-3,
                color=_C_SRC["total"],
                lw=0.9,
                alpha=0.7,
                label="total on LF model",
            )
        for k, s in lf.items():
            ax.plot(s.t, s.col(col) * 1e-3, color=_C_SRC[k], lw=1.0, label=_SRC_LABEL.get(k, k))
        ax.axhline(0.0, color="0.3", lw=0.6)
        ax.set_ylabel(lab)
        ax.set_title(title, fontsize=10)
        _legend(ax)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle("Environmental loads on the vessel, body frame (thesis fig. 8)")
    return fig


def _total(srcs: dict[str, Series]) -> tuple[np.ndarray, np.ndarray]:
    """Sum of the loads on the time base of the densest source (linear interpolation)."""
    base = max(srcs.values(), key=len)
    tot = np.zeros((len(base), 3))
    for s in srcs.values():
        for i, col in enumerate(("X", "Y", "N")):
            tot[:, i] += np.interp(base.t, s.t, s.col(col))
    return base.t, tot


def _fig_track(ctx: _Ctx) -> Figure | None:
    odom, est = ctx.data.get("odom"), ctx.data.get("estimate")
    if odom is None and est is None and ctx.gps is None:
        return None
    fig = Figure(figsize=(9.0, 7.0), dpi=DPI, layout="constrained")
    ax = fig.subplots()
    ax.grid(True, alpha=0.35)
    pts = []
    if ctx.gps is not None:
        sp = _setpoint_line(ctx, ctx.gps.t)
        gn, ge = ctx.gps.north + sp[:, 0], ctx.gps.east + sp[:, 1]
        ax.plot(ge, gn, ".", ms=3, color=_C_MEAS, label="GPS fix (with noise)")
        pts.append(np.column_stack([ge, gn]))
    for s, style, color, label in (
        (est, "--", _C_EST, "Kalman estimate"),
        (odom, "-", _C_TRUTH, "ground truth"),
    ):
        if s is not None:
            ax.plot(
                s.col("east"),
                s.col("north"),
                style,
                color=color,
                lw=1.4 if style == "-" else 1.0,
                label=label,
                zorder=3 if style == "-" else 2,
            )
            pts.append(s.cols("east", "north"))
    track = odom if odom is not None else est
    if track is not None:
        ax.plot(
            track.col("east")[0],
            track.col("north")[0],
            "o",
            color=_C_TRUTH,
            mfc="white",
            label="start",
            zorder=5,
        )
        ax.plot(track.col("east")[-1], track.col("north")[-1], "s", color=_C_TRUTH, label="end", zorder=5)
    if ctx.has_setpoint:
        # Footprint circles around every set point the run used (at most a few).
        seq = dict.fromkeys(map(tuple, _setpoint_line(ctx, _dense_t(ctx))[:, :2]))  # in time order
        sps = np.array(list(seq))[:_MAX_CIRCLED]
        ax.plot(sps[:, 1], sps[:, 0], "+", color=_C_SP, ms=14, mew=2, label=ctx.sp_label, zorder=6)
        reach = 1.2 * FOOTPRINT_RADII_M[-1]
        for k, (n, e) in enumerate(sps):
            for r, c in zip(FOOTPRINT_RADII_M, (_C_LIMIT, _C_LIMIT2)):
                label = f"{r:g} m footprint" if k == 0 else None
                ax.add_patch(Circle((e, n), r, fill=False, color=c, ls=":", lw=1.2, label=label))
            pts.append(np.array([[e - reach, n - reach], [e + reach, n + reach]]))
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    half = 0.5 * max(hi[0] - lo[0], hi[1] - lo[1], 1.0) * 1.05
    mid = 0.5 * (lo + hi)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title("Track in the map frame (north up), footprint circles around the set point")
    _legend(ax)
    return fig


#: Figure file name -> function building it from the context.
FIGURES: dict[str, Callable[[_Ctx], Figure | None]] = {
    "pose.png": _fig_pose,
    "error.png": _fig_error,
    "thrusters.png": _fig_thrusters,
    "environment.png": _fig_environment,
    "track.png": _fig_track,
}


def make_figures(
    data: BagData,
    out_dir: str | Path,
    *,
    warmup_s: float = 0.0,
    max_thrust: np.ndarray | None = None,
    frame: LocalFrame | None = None,
) -> list[Path]:
    """Write every figure the bag allows into ``out_dir`` (created if needed).

    Parameters
    ----------
    data : BagData
    out_dir : str or pathlib.Path
    warmup_s : float
        Shaded on the time axes (s).
    max_thrust : numpy.ndarray, shape (2,), optional
        Maximum thrust (N) per azimuth; without it thrust is drawn in kN.
    frame : dp_core.sensors.LocalFrame, optional
        GPS datum; without it no GPS curves are drawn.

    Returns
    -------
    list of pathlib.Path
        The PNG files written, in the order of :data:`FIGURES`.
    """
    if not (math.isfinite(warmup_s) and warmup_s >= 0.0):
        raise ValueError(f"warm-up must be a finite number of seconds >= 0, got {warmup_s}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ctx = _Ctx(data, warmup_s, max_thrust, frame)
    written = []
    for name, build in FIGURES.items():
        fig = build(ctx)
        if fig is None:
            continue
        path = out / name
        fig.savefig(path, dpi=DPI)
        written.append(path)
    return written
