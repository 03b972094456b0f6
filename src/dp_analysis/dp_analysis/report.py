"""``report.md``: the metrics as tables and the figures embedded, for one bag."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from dp_interfaces.frames import THRUSTER_NAMES

__all__ = ["write_report"]

_CAPTIONS = {
    "pose.png": "North, east and heading against the set point",
    "error.png": "Position and heading error with and without sensor noise",
    "thrusters.png": "Azimuth thrust and angle, command and actual",
    "environment.png": "Wind, wave and current loads",
    "track.png": "Track with 5 m and 10 m footprint circles",
}

_ERROR_ROWS = (
    ("position_error_m", "horizontal position error, ground truth (no noise)", "m"),
    ("position_error_gps_m", "horizontal position error, GPS (with noise)", "m"),
    ("heading_error_deg", "heading error, ground truth (no noise)", "deg"),
    ("heading_error_gyro_deg", "heading error, gyro (with noise)", "deg"),
)


def _num(x: float | int | None, fmt: str = ".3g") -> str:
    return "n/a" if x is None else format(x, fmt)


def _error_table(metrics: dict) -> list[str]:
    lines = ["| quantity | RMS | 95th pct | max | unit | samples |", "|---|---:|---:|---:|---|---:|"]
    for key, label, unit in _ERROR_ROWS:
        s = metrics.get(key)
        if s is None:
            lines.append(f"| {label} | n/a | n/a | n/a | {unit} | 0 |")
        else:
            values = " | ".join(_num(s[k]) for k in ("rms", "p95", "max"))
            lines.append(f"| {label} | {values} | {unit} | {s['samples']} |")
    return lines


def _thruster_table(thr: dict) -> list[str]:
    unit = thr["unit"]
    u = "fraction of max" if unit == "fraction" else "N"
    lines = [
        f"| azimuth | mean command ({u}) | peak command ({u}) | mean actual ({u}) | peak actual ({u}) "
        f"| RMS command rate ({unit}/s) | RMS angle rate (deg/s) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name in THRUSTER_NAMES:
        m = thr.get(name, {})
        lines.append(
            f"| {name} | {_num(m.get('command_mean'))} | {_num(m.get('command_peak'))} "
            f"| {_num(m.get('state_mean'))} | {_num(m.get('state_peak'))} "
            f"| {_num(m.get(f'command_rate_rms_{unit}_per_s'))} "
            f"| {_num(m.get('command_angle_rate_rms_deg_per_s'))} |"
        )
    sat_s, sat_f = thr.get("time_saturated_s"), thr.get("time_saturated_fraction")
    sat = "n/a" if sat_s is None else f"{sat_s:.1f} s ({100.0 * sat_f:.1f} % of the commanded time)"
    lines += ["", f"Time saturated (any command at >= 99.9 % of maximum thrust): {sat}."]
    return lines


def _topic_table(topics: dict) -> list[str]:
    lines = ["| topic | type | messages | rate (Hz) |", "|---|---|---:|---:|"]
    for name, t in topics.items():
        lines.append(f"| `{name}` | {t['type']} | {t['count']} | {_num(t['rate_hz'])} |")
    return lines


def write_report(metrics: dict, figures: Sequence[str | Path], out_dir: str | Path) -> Path:
    """Write ``report.md`` in ``out_dir``: metric tables, missing topics, notes, figures.

    Parameters
    ----------
    metrics : dict
        From :func:`dp_analysis.compute_metrics`.
    figures : sequence of path
        PNG files to embed (linked relative to ``out_dir``).
    out_dir : str or pathlib.Path

    Returns
    -------
    pathlib.Path
        The report written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        "# DP station-keeping report",
        "",
        *(f"> **WARNING: {w}**\n" for w in metrics.get("warnings", ())),
        f"Bag: `{metrics['bag']}`; ground truth spans {metrics['duration_s']:.1f} s; "
        f"statistics after a warm-up of {metrics['warmup_s']:g} s.",
        "",
        "## Position and heading error",
        "",
        *_error_table(metrics),
        "",
        "## Thrusters",
        "",
        *_thruster_table(metrics["thrusters"]),
        "",
    ]
    if metrics["missing_topics"] or metrics["notes"]:
        lines += ["## Missing topics and notes", ""]
        lines += [f"- {line}" for line in (*metrics["missing_topics"], *metrics["notes"])]
        lines.append("")
    lines += ["## Figures", ""]
    for fig in figures:
        fig = Path(fig)
        rel = fig.relative_to(out) if fig.is_relative_to(out) else fig
        lines += [f"![{_CAPTIONS.get(fig.name, fig.stem)}]({rel.as_posix()})", ""]
    lines += ["## Topics", "", *_topic_table(metrics["topics"]), ""]
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path
