"""``dp-analyze BAG``: figures, ``metrics.json`` and ``report.md`` for one bag.

Exit status 0 on success; 2 with a one-line error (no traceback) when the bag
or an option is unusable.  Each standard topic missing from the bag is named
on its own line, and the figures that can be drawn are drawn.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from dp_analysis.bag import BagError, load_bag
from dp_analysis.figures import make_figures
from dp_analysis.metrics import compute_metrics
from dp_analysis.report import write_report
from dp_core.config import ConfigError
from dp_core.paths import output_folder
from dp_core.sensors import LocalFrame, load_sensors
from dp_core.thrusters import load_thrusters

__all__ = ["DEFAULT_SENSORS", "DEFAULT_THRUSTERS", "main"]

PROG = "dp-analyze"
DEFAULT_THRUSTERS = Path("config/thrusters/azimuths.yaml")
DEFAULT_SENSORS = Path("config/sensors/pb200.yaml")


class _UsageError(ValueError):
    """A bad option value; reported as one line, exit status 2."""


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG,
        description="Analyse a rosbag2 MCAP bag of a DP run: thesis-style figures, metrics.json, report.md.",
    )
    p.add_argument("bag", type=Path, help="rosbag2 bag directory (metadata.yaml + .mcap) or its .mcap file")
    p.add_argument("--out", type=Path, help="output directory (default: <bag>_analysis next to the bag)")
    p.add_argument(
        "--warmup",
        type=float,
        default=0.0,
        metavar="S",
        help="seconds at the start left out of the statistics (default 0)",
    )
    p.add_argument(
        "--thrusters",
        type=Path,
        metavar="FILE",
        help=f"thruster YAML for the maximum thrust (default {DEFAULT_THRUSTERS})",
    )
    p.add_argument(
        "--sensors",
        type=Path,
        metavar="FILE",
        help=f"sensor YAML whose GPS datum converts fixes to NED (default {DEFAULT_SENSORS})",
    )
    p.add_argument(
        "--topic-map",
        action="append",
        default=[],
        metavar="FROM=TO",
        help="read bag topic FROM as the standard topic TO (repeatable): /v2/dp/vessel/odom=/dp/vessel/odom",
    )
    p.add_argument(
        "--namespace",
        metavar="NS",
        help="read the standard topics under /NS (a vessel of a namespaced graph); found automatically "
        "when the bag holds one namespace only",
    )
    p.add_argument(
        "--datum",
        metavar="LAT,LON[,H]",
        help="GPS datum in degrees (and metres), instead of the one in the sensor file",
    )
    return p


def _max_thrust(arg: Path | None, notes: list[str]) -> np.ndarray | None:
    """Maximum thrust from the thruster file; the default file may be absent (noted)."""
    path = arg if arg is not None else DEFAULT_THRUSTERS
    if arg is None and not path.exists():
        notes.append(f"thruster file {path} not found: thrust in N (pass --thrusters FILE for fractions)")
        return None
    return np.asarray(load_thrusters(path).max_thrust, dtype=float)


def _parse_datum(text: str) -> LocalFrame:
    try:
        parts = [float(x) for x in text.split(",")]
    except ValueError:
        raise _UsageError(f"--datum: expected LAT,LON[,H] in degrees (and m), got {text!r}") from None
    if len(parts) not in (2, 3) or not all(math.isfinite(x) for x in parts):
        raise _UsageError(f"--datum: expected LAT,LON[,H] in degrees (and m), got {text!r}")
    lat, lon, h = (*parts, 0.0)[:3]
    if abs(lat) > 90.0 or abs(lon) > 180.0:
        raise _UsageError(
            f"--datum: latitude must be in [-90, 90] and longitude in [-180, 180], got {text!r}"
        )
    return LocalFrame(math.radians(lat), math.radians(lon), h)


def _frame(args: argparse.Namespace, notes: list[str]) -> LocalFrame | None:
    """GPS datum: --datum, else the sensor file's (the default file may be absent)."""
    if args.datum is not None:
        notes.append(f"GPS datum from --datum {args.datum}")
        return _parse_datum(args.datum)
    path = args.sensors if args.sensors is not None else DEFAULT_SENSORS
    if args.sensors is None and not path.exists():
        notes.append(f"sensor file {path} not found: no GPS datum (pass --sensors FILE or --datum LAT,LON)")
        return None
    frame = load_sensors(path).gps.frame()
    notes.append(
        f"GPS datum from {path}: {math.degrees(frame.lat0):.6f} deg, {math.degrees(frame.lon0):.6f} deg, "
        f"{frame.h0:g} m (must be the datum the run used)"
    )
    return frame


def _topic_map(args: argparse.Namespace) -> dict[str, str]:
    """Bag name -> standard name from --topic-map and --namespace."""
    from dp_analysis.bag import STANDARD_TOPICS

    mapping: dict[str, str] = {}
    if args.namespace:
        ns = "/" + args.namespace.strip("/")
        mapping.update({ns + s.name: s.name for s in STANDARD_TOPICS})
        mapping[ns + "/clock"] = "/clock"  # harmless: /clock is global
    for item in args.topic_map:
        src, sep, dst = item.partition("=")
        if not sep or not src.startswith("/") or not dst.startswith("/"):
            raise _UsageError(f"--topic-map: expected /FROM=/TO, got {item!r}")
        mapping[src] = dst
    return mapping


def _default_out(bag: Path) -> Path:
    bag_dir = bag.parent if bag.is_file() else bag
    return bag_dir.parent / f"{bag_dir.name}_analysis"


def _run(args: argparse.Namespace) -> int:
    option_notes: list[str] = []
    max_thrust = _max_thrust(args.thrusters, option_notes)
    frame = _frame(args, option_notes)
    data = load_bag(args.bag, _topic_map(args))
    for line in data.missing:
        print(f"{PROG}: {line}", file=sys.stderr)
    metrics = compute_metrics(data, args.warmup, max_thrust=max_thrust, frame=frame)
    # created once the bag and the options have passed, before anything is written
    out = output_folder(args.out if args.out is not None else _default_out(args.bag))
    metrics["notes"] = option_notes + metrics["notes"]
    for line in metrics["warnings"]:
        print(f"{PROG}: WARNING: {line}", file=sys.stderr)
    for line in metrics["notes"]:
        print(f"{PROG}: note: {line}", file=sys.stderr)
    figures = make_figures(data, out, warmup_s=args.warmup, max_thrust=max_thrust, frame=frame)
    metrics["figures"] = [p.name for p in figures]
    metrics_path = out / "metrics.json"
    metrics_path.write_text(json.dumps(metrics, indent=2, allow_nan=False) + "\n")
    report = write_report(metrics, figures, out)
    for p in (*figures, metrics_path, report):
        print(p)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point (console script ``dp-analyze``); returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        return _run(args)
    except (BagError, ConfigError, _UsageError) as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # e.g. a warm-up longer than the bag
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
