"""ShipX (Veres) hydrodynamic data in the loop: the compact copy or a user's MSS .mat.

The wave loads of a scenario come either from the parametric hull
(:class:`dp_core.environment.wave_loads.ParametricWaveLoads`) or from a vessel's ShipX
tables through :class:`dp_core.environment.wave_loads.MssWaveLoads` (first-order force
RAOs, mean drift and, via Newman's approximation in
:class:`dp_core.environment.waves.Waves`, the slowly varying drift).  Scenario YAML::

    environment:
      waves:
        model: shipx                                  # shipx | parametric (default)
        shipx_file: ../vessel/supply_shipx.npz        # relative to the scenario file

``shipx_file`` is either the project's compact copy (``.npz``, written by
``tools/convert_mss.py`` from an MSS vessel ``.mat``; licence and provenance in
``docs/data-sources.md``) or an MSS ``.mat`` itself, read by :mod:`dp_core.mss`.

Layout of the ``.npz`` (3 DOF = MSS DOFs 1, 2, 6 = surge, sway, yaw; zero speed)::

    freqs (nf,) rad/s; headings (nh,) rad, MSS convention (0 following, pi head sea)
    force_amp, force_phase (3, nf, nh)      forceRAO.amp/phase{1, 2, 6}
    drift (3, nf, nh)                       driftfrc.amp{1, 2, 3} (yaw in cell 3), yaw mirror fixed
    motion_amp, motion_phase (3, nf, nh)    motionRAO.amp/phase{1, 2, 6}
    added_mass, damping (nf, 3, 3)          A, B + Bv rows/columns 1, 2, 6
    yaw_drift_mirror_fixed ()               bool, see dp_core.mss.load_mss_wave_data
    source ()                               str, provenance line
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from dp_core.config import ConfigError
from dp_core.mss import MssMotionData, MssWaveData, load_mss_motion_data, load_mss_wave_data

__all__ = [
    "NPZ_KEYS",
    "WAVE_LOAD_MODELS",
    "load_shipx",
    "save_shipx",
    "shipx_wave_loads",
]

#: Values of ``environment.waves.model``.
WAVE_LOAD_MODELS = ("parametric", "parametric_hull", "shipx")

#: Arrays of the compact ``.npz``.
NPZ_KEYS = (
    "freqs",
    "headings",
    "force_amp",
    "force_phase",
    "drift",
    "motion_amp",
    "motion_phase",
    "added_mass",
    "damping",
    "yaw_drift_mirror_fixed",
    "source",
)


def save_shipx(path: str | Path, wave: MssWaveData, motion: MssMotionData, source: str) -> Path:
    """Write the compact ``.npz`` (compressed, float64) and return its path."""
    if wave.freqs.shape != motion.freqs.shape or np.max(np.abs(wave.freqs - motion.freqs)) > 1e-4:
        raise ValueError("wave and motion data must share the frequency grid")
    path = Path(path)
    np.savez_compressed(
        path,
        freqs=wave.freqs,
        headings=wave.headings,
        force_amp=wave.force_amp,
        force_phase=wave.force_phase,
        drift=wave.drift,
        motion_amp=motion.motion_amp,
        motion_phase=motion.motion_phase,
        added_mass=motion.added_mass,
        damping=motion.damping,
        yaw_drift_mirror_fixed=np.array(wave.yaw_drift_mirror_fixed),
        source=np.array(source),
    )
    return path


@functools.lru_cache(maxsize=8)
def _load(path: str, mtime: float) -> tuple[MssWaveData, MssMotionData]:
    p = Path(path)
    if p.suffix == ".mat":
        return load_mss_wave_data(p), load_mss_motion_data(p)
    try:
        with np.load(p, allow_pickle=False) as z:
            missing = [k for k in NPZ_KEYS if k not in z.files]
            if missing:
                raise ConfigError(f"{p}: {missing[0]}: missing array; needs {', '.join(NPZ_KEYS)}")
            a = {k: z[k] for k in NPZ_KEYS}
    except (OSError, ValueError) as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f"{p}: cannot read ShipX .npz: {exc}") from None
    try:
        wave = MssWaveData(
            freqs=a["freqs"],
            headings=a["headings"],
            force_amp=a["force_amp"],
            force_phase=a["force_phase"],
            drift=a["drift"],
            yaw_drift_mirror_fixed=bool(a["yaw_drift_mirror_fixed"]),
        )
        motion = MssMotionData(
            freqs=a["freqs"],
            headings=a["headings"],
            motion_amp=a["motion_amp"],
            motion_phase=a["motion_phase"],
            added_mass=a["added_mass"],
            damping=a["damping"],
        )
    except ValueError as exc:
        raise ConfigError(f"{p}: {exc}") from None
    return wave, motion


def load_shipx(path: str | Path) -> tuple[MssWaveData, MssMotionData]:
    """Wave and motion tables from a compact ``.npz`` or an MSS ``.mat`` (cached per file).

    Raises
    ------
    ConfigError
        If the file is missing, unreadable or malformed (one line naming file and key).
    """
    p = Path(path).resolve()
    if not p.is_file():
        raise ConfigError(f"{path}: ShipX data file not found (expected .npz or MSS .mat)")
    return _load(str(p), p.stat().st_mtime)


def shipx_wave_loads(path: str | Path):
    """:class:`dp_core.environment.wave_loads.MssWaveLoads` on the tables of ``path``."""

    wave, _ = load_shipx(path)
    return _wave_loads(wave)


@functools.lru_cache(maxsize=8)
def _wave_loads(wave: MssWaveData):
    from dp_core.environment.wave_loads import MssWaveLoads

    return MssWaveLoads(wave)
