"""Run a campaign: resume from the journal, run what is left, write the results.

``run_campaign`` is what ``dp-campaign`` does after the spec and the backend have
been checked: the results folder is bound to the campaign's fingerprint
(``campaign.json``), finished cases come from the journal and are never run again,
every other case goes to the backend, each record is journalled (fsynced) as it
arrives, and the table, report and figures are written at the end.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from dp_core.campaign.backends import Backend
from dp_core.campaign.journal import Journal, parse_journal
from dp_core.campaign.results import build_table, write_figures, write_report, write_table
from dp_core.campaign.spec import CampaignSpec
from dp_core.paths import output_folder

__all__ = ["CampaignError", "CampaignSummary", "Progress", "check_out_dir", "run_campaign"]


class CampaignError(RuntimeError):
    """The results folder cannot be used for this campaign (one line)."""


@dataclass
class CampaignSummary:
    """Outcome of :func:`run_campaign`."""

    cases: int
    ran: int
    resumed: int
    failed: int
    wall_s: float
    out_dir: Path


class Progress:
    """Progress with rate and ETA: tqdm on a terminal, a plain line every ``every_s`` otherwise."""

    def __init__(self, total: int, done: int, stream: TextIO | None = None, every_s: float = 10.0) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.total, self.done, self.failed = total, done, 0
        self.start_done = done
        self.t0 = self._last = time.monotonic()
        self.every_s = every_s
        self._printed = -1
        self._bar = None
        if getattr(self.stream, "isatty", lambda: False)():
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=done, unit="case", file=self.stream, dynamic_ncols=True)
        else:
            self._line(force=True)

    def update(self, rec: dict[str, Any]) -> None:
        self.done += 1
        if rec.get("status") != "ok":
            self.failed += 1
        if self._bar is not None:
            self._bar.update(1)
            self._bar.set_postfix(failed=self.failed, refresh=False)
        else:
            self._line()

    def _line(self, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now - self._last < self.every_s and self.done < self.total:
            return
        if self._printed == self.done:
            return
        self._last, self._printed = now, self.done
        ran = self.done - self.start_done
        rate = ran / (now - self.t0) if now > self.t0 and ran else 0.0
        eta = f"{(self.total - self.done) / rate:.0f} s" if rate > 0 else "?"
        print(
            f"campaign: {self.done}/{self.total} cases ({self.failed} failed), {rate:.2f} cases/s, ETA {eta}",
            file=self.stream,
            flush=True,
        )

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        elif self.done != self.start_done:
            self._line(force=True)


def check_out_dir(spec: CampaignSpec, out_dir: Path) -> None:
    """Check ``out_dir`` can take ``spec``'s results, creating nothing.

    Raises
    ------
    CampaignError
        ``out_dir`` holds another campaign's results.
    dp_core.config.ConfigError
        ``out_dir`` cannot be written (:func:`dp_core.paths.output_folder`).
    """
    output_folder(out_dir, create=False)
    meta = out_dir / "campaign.json"
    if meta.exists():
        try:
            fp = json.loads(meta.read_text()).get("fingerprint")
        except ValueError:
            fp = None
        if fp != spec.fingerprint:
            raise CampaignError(
                f"{out_dir}: holds results of another campaign (or of changed spec/scenario files); "
                "give another --out or remove it"
            )


def cases_left(spec: CampaignSpec, out_dir: Path | None) -> tuple[int, bool]:
    """Cases of ``spec`` not yet journalled in ``out_dir``, and whether its journal ends in a
    partial line (dropped, its case run again, when the campaign starts). Reads, never cuts."""
    cases = spec.cases()
    journal = None if out_dir is None else Path(out_dir) / "journal.jsonl"
    if journal is None or not journal.exists():
        return len(cases), False
    records, _, dropped = parse_journal(journal.read_bytes())
    return sum(1 for c in cases if c.case_id not in records), dropped


def run_campaign(
    spec: CampaignSpec, out_dir: Path, backend: Backend, stream: TextIO | None = None
) -> CampaignSummary:
    """Run every case of ``spec`` not already journalled in ``out_dir`` on a started ``backend``."""
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    check_out_dir(spec, out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    meta = out_dir / "campaign.json"
    if not meta.exists():
        meta.write_text(
            json.dumps(
                {
                    "name": spec.name,
                    "fingerprint": spec.fingerprint,
                    "spec": str(spec.path),
                    "scenario": str(spec.scenario_path),
                    "grid": {
                        a.key: {"values": list(a.values), "unit": a.unit, "with": a.linked} for a in spec.grid
                    },
                    "seeds": list(spec.seeds),
                },
                indent=2,
            )
            + "\n"
        )
    cases = spec.cases()
    journal = Journal(out_dir / "journal.jsonl")
    done = journal.load()
    known = {c.case_id for c in cases}
    resumed = sum(1 for cid in done if cid in known)
    todo = [c for c in cases if c.case_id not in done]
    progress = Progress(len(cases), resumed, stream)
    ran = 0

    def on_result(rec: dict[str, Any]) -> None:
        nonlocal ran
        journal.append(rec)
        ran += 1
        progress.update(rec)

    try:
        backend.run(spec, todo, on_result)
    finally:
        journal.close()
        progress.close()
    cols = build_table(spec, cases, journal.records)
    write_table(spec, cols, out_dir)
    figures = write_figures(spec, cols, out_dir)
    wall = time.perf_counter() - t0
    info = {"backend": backend.name, "workers": backend.workers, "wall_s": wall}
    recs = [journal.records[c.case_id] for c in cases if c.case_id in journal.records]
    if recs:
        info["case_wall_s"] = sum(r.get("wall_s", 0.0) for r in recs) / len(recs)
        info["case_cpu_s"] = sum(r.get("cpu_s", 0.0) for r in recs) / len(recs)
        info["peak_rss_mb"] = max(r.get("maxrss_mb", 0.0) for r in recs)
    write_report(spec, cols, out_dir, figures, info)
    failed = sum(1 for s in cols["status"] if s != "ok")
    return CampaignSummary(len(cases), ran, resumed, failed, wall, out_dir)
