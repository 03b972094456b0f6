"""Append-only journal of finished cases (JSON lines, fsynced per case).

A campaign writes one line per finished case the moment its result arrives and
fsyncs it, so a campaign killed at any instant loses at most the cases still
running.  On start the journal is read back: complete lines are finished cases
(never recomputed); a half-written last line (the kill came mid-write) is cut off
and its case runs again.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

__all__ = ["Journal", "parse_journal"]


def parse_journal(data: bytes) -> tuple[dict[str, dict[str, Any]], int, bool]:
    """The finished cases in a journal's bytes, read only.

    Returns
    -------
    records : dict
        ``case_id -> record`` of every complete, well-formed line.
    end : int
        Length of the complete lines: what follows the last newline is a partial line.
    dropped : bool
        A partial last line or a torn line was skipped (its case runs again).
    """
    end = data.rfind(b"\n") + 1
    dropped = end < len(data)
    records: dict[str, dict[str, Any]] = {}
    for line in data[:end].splitlines():
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except ValueError:
            dropped = True  # a torn line followed by a newline: re-run its case
            continue
        if isinstance(rec, dict) and "case_id" in rec:
            records[rec["case_id"]] = rec
    return records, end, dropped


class Journal:
    """The journal file of a results folder.

    Parameters
    ----------
    path : Path
        ``DIR/journal.jsonl``.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.records: dict[str, dict[str, Any]] = {}
        self.dropped_partial = False
        self._fh = None

    def load(self) -> dict[str, dict[str, Any]]:
        """Read the finished cases (``case_id -> record``), cutting off a partial last line."""
        self.records = {}
        if not self.path.exists():
            return self.records
        data = self.path.read_bytes()
        self.records, end, self.dropped_partial = parse_journal(data)
        if end < len(data):
            with open(self.path, "r+b") as fh:
                fh.truncate(end)
                fh.flush()
                os.fsync(fh.fileno())
        return self.records

    def append(self, record: dict[str, Any]) -> None:
        """Write one finished case and fsync it before returning."""
        if self._fh is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._fh = open(self.path, "ab")
        self._fh.write((json.dumps(record, allow_nan=True) + "\n").encode())
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.records[record["case_id"]] = record

    def close(self) -> None:
        """Close the file (records stay readable)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None
