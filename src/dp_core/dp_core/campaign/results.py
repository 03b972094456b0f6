"""Campaign results: the table (Parquet + CSV), report.md and the figures.

One row per case, in case order: ``case`` (index), ``case_id``, one column per grid
key (the value as written in the spec, its unit in report.md and the Parquet field
metadata), ``seed``, every metric of :func:`dp_core.metrics.evaluate` (names as in
``dp-batch``'s metrics.json), ``wall_s``, ``status`` (ok | failed), ``error``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.campaign.spec import CampaignSpec, Case, value_label

__all__ = ["build_table", "write_figures", "write_report", "write_table"]


def build_table(spec: CampaignSpec, cases: Sequence[Case], records: dict[str, dict]) -> dict[str, list]:
    """Column name -> values, one row per case that has a record, in case order."""
    rows = [(c, records[c.case_id]) for c in cases if c.case_id in records]
    metric_names: list[str] = []
    for _, r in rows:
        for k in r.get("metrics", {}):
            if k not in metric_names:
                metric_names.append(k)
    cols: dict[str, list] = {"case": [c.index for c, _ in rows], "case_id": [c.case_id for c, _ in rows]}
    for i, key in enumerate(spec.grid_keys):
        cols[key] = [value_label(c.values[i]) for c, _ in rows]
    cols["seed"] = [c.seed for c, _ in rows]
    for m in metric_names:
        cols[m] = [float(r.get("metrics", {}).get(m, math.nan)) for _, r in rows]
    cols["wall_s"] = [float(r.get("wall_s", math.nan)) for _, r in rows]
    cols["status"] = [r.get("status", "failed") for _, r in rows]
    cols["error"] = [r.get("error", "") for _, r in rows]
    return cols


def write_table(spec: CampaignSpec, cols: dict[str, list], out_dir: Path) -> tuple[Path, Path]:
    """Write ``results.parquet`` (pyarrow) and ``results.csv``; return both paths."""
    import pyarrow as pa
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq

    fields = []
    arrays = []
    units = {a.key: a.unit for a in spec.grid}
    for name, values in cols.items():
        arr = pa.array(values) if values else pa.array([], type=pa.string())
        meta = {b"unit": units[name].encode()} if units.get(name) else None
        fields.append(pa.field(name, arr.type, metadata=meta))
        arrays.append(arr)
    table = pa.Table.from_arrays(arrays, schema=pa.schema(fields, metadata={b"campaign": spec.name.encode()}))
    pq_path, csv_path = out_dir / "results.parquet", out_dir / "results.csv"
    tmp = pq_path.with_suffix(".parquet.tmp")
    pq.write_table(table, tmp)
    tmp.replace(pq_path)
    tmp = csv_path.with_suffix(".csv.tmp")
    pacsv.write_csv(table, tmp)
    tmp.replace(csv_path)
    return pq_path, csv_path


def _label(spec: CampaignSpec, key: str) -> str:
    unit = next((a.unit for a in spec.grid if a.key == key), None)
    return f"{key} [{unit}]" if unit else key


def _ok(cols: dict[str, list]) -> np.ndarray:
    return np.array([s == "ok" for s in cols["status"]], dtype=bool)


def write_figures(spec: CampaignSpec, cols: dict[str, list], out_dir: Path) -> list[Path]:
    """Histogram + CDF of each chosen metric and each metric against each swept value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_dir = out_dir / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    ok = _ok(cols)
    paths: list[Path] = []
    for m in spec.metrics:
        if m not in cols:
            continue
        x = np.asarray(cols[m], dtype=float)[ok]
        x = x[np.isfinite(x)]
        if x.size == 0:
            continue
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
        a1.hist(x, bins=min(30, max(5, x.size // 3)), color="tab:blue", alpha=0.8)
        a1.set_xlabel(m)
        a1.set_ylabel("cases")
        xs = np.sort(x)
        a2.step(xs, np.arange(1, xs.size + 1) / xs.size, where="post")
        a2.set_xlabel(m)
        a2.set_ylabel("fraction of cases <= x")
        for a in (a1, a2):
            a.grid(alpha=0.3)
        fig.suptitle(f"{spec.name}: {m} over {x.size} cases")
        fig.tight_layout()
        p = fig_dir / f"dist_{m}.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(p)
        for key in spec.grid_keys:
            vals = [v for v, good in zip(cols[key], ok) if good]
            y = np.asarray(cols[m], dtype=float)[ok]
            levels = list(
                dict.fromkeys(value_label(v) for v in next(a.values for a in spec.grid if a.key == key))
            )
            numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in levels)
            pos = {v: (float(v) if numeric else i) for i, v in enumerate(levels)}
            xv = np.array([pos[v] for v in vals], dtype=float)
            fig, ax = plt.subplots(figsize=(7, 4))
            ax.plot(xv, y, "o", alpha=0.4, label="cases")
            means = [np.nanmean(y[xv == pos[v]]) if np.any(xv == pos[v]) else np.nan for v in levels]
            maxes = [np.nanmax(y[xv == pos[v]]) if np.any(xv == pos[v]) else np.nan for v in levels]
            ax.plot([pos[v] for v in levels], means, "k-", label="mean")
            ax.plot([pos[v] for v in levels], maxes, "r--", label="max")
            if not numeric:
                ax.set_xticks([pos[v] for v in levels], [str(v)[:30] for v in levels])
            ax.set_xlabel(_label(spec, key))
            ax.set_ylabel(m)
            ax.grid(alpha=0.3)
            ax.legend()
            fig.tight_layout()
            p = fig_dir / f"{m}_vs_{key.replace('.', '_')}.png"
            fig.savefig(p, dpi=100)
            plt.close(fig)
            paths.append(p)
    return paths


def _fmt(x: float) -> str:
    return "-" if not math.isfinite(x) else f"{x:.3g}"


def write_report(
    spec: CampaignSpec, cols: dict[str, list], out_dir: Path, figures: Sequence[Path], info: dict[str, Any]
) -> Path:
    """``report.md``: the campaign, the statistics of the chosen metrics, per swept value, failures."""
    ok = _ok(cols)
    n, n_ok = len(ok), int(ok.sum())
    lines = [
        f"# Campaign {spec.name}",
        "",
        f"- spec: `{spec.path.name}`; scenario: `{spec.scenario_path.name}`",
        f"- duration: {spec.duration:g} s" if spec.duration else "- duration: the scenario's",
        f"- seeds: {len(spec.seeds)} ({min(spec.seeds)}..{max(spec.seeds)})",
    ]
    for a in spec.grid:
        unit = f" {a.unit}" if a.unit else ""
        paired = f" (paired with `{a.linked}`)" if a.linked else ""
        lines.append(f"- grid `{a.key}`: {', '.join(str(value_label(v)) for v in a.values)}{unit}{paired}")
    lines += [
        f"- cases: {n}, ok {n_ok}, failed {n - n_ok}",
        f"- backend: {info.get('backend', '?')}, {info.get('workers', '?')} workers, "
        f"wall {info.get('wall_s', math.nan):.1f} s this session",
        f"- per case (mean): {info.get('case_wall_s', math.nan):.2f} s wall, "
        f"{info.get('case_cpu_s', math.nan):.2f} s CPU; "
        f"peak worker memory {info.get('peak_rss_mb', math.nan):.0f} MB",
        "",
        "## Metrics (cases that ran)",
        "",
        "| metric | mean | std | min | p50 | p95 | max |",
        "|---|---|---|---|---|---|---|",
    ]
    for m in spec.metrics:
        if m not in cols:
            lines.append(f"| {m} | (not computed) | | | | | |")
            continue
        x = np.asarray(cols[m], dtype=float)[ok]
        x = x[np.isfinite(x)]
        if x.size == 0:
            lines.append(f"| {m} | - | - | - | - | - | - |")
            continue
        stats = [x.mean(), x.std(), x.min(), np.percentile(x, 50), np.percentile(x, 95), x.max()]
        lines.append(f"| {m} | " + " | ".join(_fmt(float(s)) for s in stats) + " |")
    for a in spec.grid:
        if a.linked is not None:
            continue  # its values are columns of its partner's table: one row per pair
        paired = [b for b in spec.grid if b.linked == a.key]
        lines += ["", f"## Against `{_label(spec, a.key)}` (mean / max over seeds)", ""]
        present = [m for m in spec.metrics if m in cols]
        head = [a.key] + [f"{b.key} (paired)" for b in paired] + present
        lines.append("| " + " | ".join(head) + " |")
        lines.append("|---" * len(head) + "|")
        for i, value in enumerate(a.values):
            v = value_label(value)
            sel = ok & np.array([c == v for c in cols[a.key]], dtype=bool)
            cells = [str(value_label(b.values[i])) for b in paired]
            for m in present:
                y = np.asarray(cols[m], dtype=float)[sel]
                y = y[np.isfinite(y)]
                cells.append(f"{_fmt(float(y.mean()))} / {_fmt(float(y.max()))}" if y.size else "-")
            lines.append(f"| {v} | " + " | ".join(cells) + " |")
    failed = [i for i, good in enumerate(ok) if not good]
    if failed:
        lines += ["", "## Failed cases", "", "| case | seed | values | error |", "|---|---|---|---|"]
        for i in failed[:200]:
            vals = ", ".join(f"{k}={cols[k][i]}" for k in spec.grid_keys)
            err = str(cols["error"][i]).replace("|", "\\|")
            lines.append(f"| {cols['case'][i]} | {cols['seed'][i]} | {vals} | {err} |")
        if len(failed) > 200:
            lines.append(f"| ... | | | {len(failed) - 200} more in results.csv |")
    if figures:
        lines += ["", "## Figures", ""]
        lines += [f"![{p.stem}]({p.relative_to(out_dir).as_posix()})" for p in figures]
    path = out_dir / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
