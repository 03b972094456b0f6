"""The core imports no rclpy and no other project package: every dp_core module loads alone."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
CORE = REPO / "src" / "dp_core"


def test_every_core_module_imports_with_only_the_core_on_the_path():
    modules = sorted(
        ".".join(p.relative_to(CORE).with_suffix("").parts)
        for p in (CORE / "dp_core").rglob("*.py")
        if p.name != "__main__.py"
    )
    code = (
        "import importlib, sys\n"
        f"for m in {modules!r}:\n"
        "    importlib.import_module(m.removesuffix('.__init__'))\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
        "{'rclpy', 'dp_interfaces', 'dp_runtime', 'dp_analysis',"
        " 'dp_vessel_sim', 'dp_sensors', 'dp_controller'})\n"
        "print(bad); sys.exit(1 if bad else 0)\n"
    )
    env = dict(os.environ, PYTHONPATH=str(CORE))
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
