"""Session set-up shared by every test: the configuration the tests read.

The project finds its YAML files through :func:`dp_core.paths.config_dir`; tests
run from the repository without sourcing the workspace, so they point it at the
repository's own ``config/`` (child processes inherit it).
"""

from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
os.environ.setdefault("DP_CONFIG_DIR", str(REPO / "config"))
