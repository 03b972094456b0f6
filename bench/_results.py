"""What the benchmarks write: their figures plus the machine they ran on, as JSON."""

from __future__ import annotations

import json
import platform
from pathlib import Path
from typing import Any


def write_result(path: Path, result: dict[str, Any]) -> None:
    """Add the Python version and machine type to ``result``, write it to ``path`` as
    indented JSON (folders made) and print it."""
    out = {**result, "python": platform.python_version(), "machine": platform.machine()}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))
