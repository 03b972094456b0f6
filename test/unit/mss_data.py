"""Where the tests find the optional MSS reference data (never copied into the repository).

``DP_MSS_DATA`` names the directory holding ``supply.mat``; by default it is the
``shared/data/mss`` directory beside the repository.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
MSS_DIR = Path(os.environ.get("DP_MSS_DATA", REPO.parent / "shared" / "data" / "mss"))
SUPPLY_MAT = MSS_DIR / "supply.mat"

needs_mat = pytest.mark.skipif(
    not SUPPLY_MAT.is_file(),
    reason=f"MSS reference data {SUPPLY_MAT} not present (optional; the project runs without shared/)",
)
