"""Convert an MSS vessel ``.mat`` (ShipX/Veres or WAMIT) into the project's compact ShipX copy.

    python tools/convert_mss.py SUPPLY.mat [-o config/vessel/supply_shipx.npz]

Reads the 3-DOF (surge, sway, yaw) zero-speed tables with :mod:`dp_core.mss` (force
RAOs, mean drift with the yaw mirror fixed, motion RAOs, A and B + Bv per frequency)
and writes them with :func:`dp_core.environment.shipx.save_shipx`.  The layout is
documented in :mod:`dp_core.environment.shipx`; provenance and licence of the shipped
copy in ``docs/data-sources.md``.  Exit status 2 on a bad input file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "dp_core"))

from dp_core.config import ConfigError  # noqa: E402
from dp_core.environment.shipx import load_shipx, save_shipx  # noqa: E402
from dp_core.mss import load_mss_motion_data, load_mss_wave_data  # noqa: E402

SOURCE = (
    "MSS (Marine Systems Simulator, T. I. Fossen and T. Perez, github.com/cybergalactic/MSS, "
    "MIT licence) vessel file {name}, computed with ShipX (Veres); 3 DOF (MSS DOFs 1, 2, 6), zero speed"
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="MSS vessel .mat -> compact ShipX .npz")
    ap.add_argument("mat", type=Path, help="MSS vessel .mat file (struct 'vessel')")
    ap.add_argument("-o", "--out", type=Path, default=ROOT / "config" / "vessel" / "supply_shipx.npz")
    a = ap.parse_args(argv)
    try:
        wave = load_mss_wave_data(a.mat)
        motion = load_mss_motion_data(a.mat)
    except ConfigError as exc:
        print(exc, file=sys.stderr)
        return 2
    out = save_shipx(a.out, wave, motion, SOURCE.format(name=a.mat.name))
    back, _ = load_shipx(out)  # round trip
    assert (back.drift == wave.drift).all() and (back.force_amp == wave.force_amp).all()
    size = out.stat().st_size / 1024
    print(f"{out}: {size:.0f} KiB, {wave.freqs.size} frequencies x {wave.headings.size} headings")
    return 0


if __name__ == "__main__":
    sys.exit(main())
