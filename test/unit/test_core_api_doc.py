"""docs/core-api.md matches the code: every documented call names a real object with those parameters.

The document writes each call as a backticked full path with its parameter list,
e.g. `dp_core.vessel.Vessel.step(eta, nu, tau, dt)`. This test imports each one and
compares the documented parameter names (in order, defaults as written ignored)
with ``inspect.signature``.
"""

from __future__ import annotations

import importlib
import inspect
import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "core-api.md"
CALL = re.compile(r"`(dp_core(?:\.\w+)+)\(([^`]*)\)")


def _entries() -> list[tuple[str, list[str]]]:
    out = []
    for m in CALL.finditer(DOC.read_text()):
        params = []
        depth = 0
        cur = ""
        for ch in m.group(2):  # split on top-level commas only (defaults may hold tuples)
            if ch in "([{":
                depth += 1
            elif ch in ")]}":
                depth -= 1
            if ch == "," and depth == 0:
                params.append(cur)
                cur = ""
            else:
                cur += ch
        if cur.strip():
            params.append(cur)
        names = [p.split("=")[0].split(":")[0].strip() for p in params]
        out.append((m.group(1), [n for n in names if n and n not in {"*", "/"}]))
    return out


def _resolve(path: str):
    parts = path.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(path)


ENTRIES = _entries()


def test_document_lists_calls():
    assert len(ENTRIES) >= 30, "docs/core-api.md should document the core's main calls"


@pytest.mark.parametrize(("path", "names"), ENTRIES, ids=[p for p, _ in ENTRIES])
def test_documented_signature_matches_code(path: str, names: list[str]):
    obj = _resolve(path)
    sig = inspect.signature(obj)
    actual = [
        p.name
        for p in sig.parameters.values()
        if p.name != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
    ]
    assert actual == names, f"{path}: documented ({', '.join(names)}), code ({', '.join(actual)})"
