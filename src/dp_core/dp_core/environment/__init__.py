"""Environmental disturbances: current, wind and waves (thesis sec. 2.2, eq. 21-25).

:class:`Environment` bundles the three (each may be off) and returns, for a time and
vessel state, the body-frame wind and wave loads and the NED current velocity (the
current acts through the relative velocity inside the vessel model, eq. 21).

Scenario YAML (the ``environment:`` mapping of a scenario file; every sub-section
may be absent or carry ``enabled: false``; units such as kn and deg are converted by
:mod:`dp_core.config`)::

    environment:
      current:
        speed: {value: 2.0, unit: kn, source: "thesis fig. 21: 2 kn current"}
        direction_to: {value: 45, unit: deg, source: "45 deg off the beam of a north-facing vessel"}
        # optional slow variation (first-order Gauss-Markov):
        speed_std: {value: 0.05, unit: m/s, source: "estimate"}
        direction_std: {value: 3, unit: deg, source: "estimate"}
        time_constant: {value: 900, unit: s, source: "estimate"}
      wind:
        mean_speed: {value: 60, unit: kn, source: "thesis fig. 21: 60 kn wind"}
        direction_from: {value: 30, unit: deg, source: "scenario choice"}
        spectrum: harris                  # harris | norsok
        gusts: true
        n_components: 100
        speed_std: {value: 1.0, unit: m/s, source: "estimate"}
        speed_time_constant: {value: 300, unit: s, source: "estimate"}
        direction_std: {value: 5, unit: deg, source: "estimate"}
        direction_time_constant: {value: 300, unit: s, source: "estimate"}
        vessel_type: offshore_supply      # Blendermann (1994) table row
      waves:
        hs: {value: 13, unit: ft, source: "thesis fig. 21: 13 ft waves"}
        tp: {value: 9.0, unit: s, source: "estimate for Hs 4 m wind sea"}
        gamma: 3.3
        direction_from: {value: 30, unit: deg, source: "aligned with the wind"}
        spreading: 2                      # cos^(2s); 0 = long-crested
        n_frequencies: 40
        n_directions: 5
        include_first_order: true
        include_second_order: true
        drift_band: {value: 0.1, unit: rad/s}   # slowly varying drift: component pairs < 0.1-0.2 rad/s apart
        model: shipx                      # shipx | parametric | parametric_hull (default: below)
        shipx_file: ../vessel/supply_shipx.npz  # model shipx: .npz copy or MSS .mat, relative path
        # model parametric_hull: hull_file: ../vessel/supply_wave_hull.yaml (HullShape: an
        # asymmetric waterline and stern reflection for the drift; parametric: symmetric hull)
        first_order_motion: rao           # rao: motion from the shipx_file's motion RAOs;
                                          # force (default): dp_core.wave_motion driven by the load

Without ``model`` the vessel file's ``wave_loads:`` mapping (same keys, files relative to
the vessel file) chooses, e.g. ShipX for the supply vessel; a vessel file without one
gives ``parametric``.

``ramp: {value: 120.0, unit: s}`` (optional, default 0) switches the environment on
smoothly over that time (:meth:`Environment.ramp`).

Sub-seeds: the scenario seed is split deterministically (``numpy.random.SeedSequence``
with a fixed key per part) into one seed each for current, wind and waves, so
switching one part off does not change the realisation of the others.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from dp_core.config import ConfigError, Section, load_yaml
from dp_core.environment.current import Current, CurrentParams
from dp_core.environment.spectra import GUST_SPECTRA, cos2s_spreading, jonswap, spectral_moment
from dp_core.environment.wave_loads import HullShape, MssWaveLoads, ParametricWaveLoads, WaveLoadModel
from dp_core.environment.waves import WaveParams, Waves, relative_wave_heading
from dp_core.environment.wind import BLENDERMANN, Wind, WindParams

__all__ = [
    "BLENDERMANN",
    "FIRST_ORDER_MOTIONS",
    "GUST_SPECTRA",
    "MEAN_DRIFTS",
    "MODEL_FILE_KEYS",
    "Current",
    "CurrentParams",
    "EnvForces",
    "Environment",
    "HullShape",
    "MssWaveLoads",
    "ParametricWaveLoads",
    "WaveLoadModel",
    "WaveParams",
    "Waves",
    "Wind",
    "WindParams",
    "cos2s_spreading",
    "first_order_motion_choice",
    "jonswap",
    "load_hull_shape",
    "mean_drift_choice",
    "relative_wave_heading",
    "spectral_moment",
    "sub_seed",
    "validate_wave_load_choice",
    "wave_load_choice",
    "wave_load_model",
    "wave_load_model_from_section",
]

#: Fixed keys of the sub-seeds (never change them: they define the realisations).
_SEED_KEYS = {"current": 1, "wind": 2, "waves": 3}


def sub_seed(seed: int, part: str) -> int:
    """Deterministic seed of ``part`` ("current", "wind", "waves") from a scenario seed."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return int(np.random.SeedSequence([int(seed), _SEED_KEYS[part]]).generate_state(1, np.uint64)[0])


def _enabled_part(sec: Section, key: str) -> Section | None:
    """The ``key`` sub-mapping of an environment, or None when absent or ``enabled: false``."""
    if key not in sec:
        return None
    sub = sec.section(key)
    return sub if sub.boolean("enabled", True) else None


#: Keys of ``waves:`` that choose the load model (read here, not by :class:`WaveParams`).
_LOAD_MODEL_KEYS = ("model", "shipx_file", "hull_file", "first_order_motion", "mean_drift")


def _sea_state_section(waves_sec: Section) -> Section:
    """``waves_sec`` without the load-model keys (what :meth:`WaveParams.from_section` reads)."""
    data = {k: waves_sec.raw(k) for k in waves_sec.keys() if k not in _LOAD_MODEL_KEYS}
    return Section(data, waves_sec.file, waves_sec.prefix)


def load_hull_shape(path: str | Path) -> HullShape:
    """The ``hull:`` mapping of a file as a :class:`HullShape` (lengths with units)."""
    sec = load_yaml(path).section("hull")
    keys = HullShape.__dataclass_fields__
    sec.reject_unknown(set(keys))
    values = {
        "entrance_length": sec.quantity("entrance_length", "length", gt=0.0),
        "entrance_exponent": sec.number("entrance_exponent", gt=0.0),
        "run_length": sec.quantity("run_length", "length", gt=0.0),
        "run_exponent": sec.number("run_exponent", gt=0.0),
        "transom_ratio": sec.number("transom_ratio", ge=0.0, lt=1.0),
        "stern_reflection": sec.number("stern_reflection", ge=0.0, le=1.0),
    }
    return HullShape(**values)


#: File key of each wave-load model that needs one.
MODEL_FILE_KEYS = {"shipx": "shipx_file", "parametric_hull": "hull_file"}
#: Values of ``first_order_motion``: the motion model driven by the first-order force
#: (:class:`dp_core.wave_motion.WaveFrequencyMotion`, default) or the ShipX motion RAOs
#: (:class:`dp_core.rao_motion.RaoWaveMotion`, needs ``model: shipx``).
FIRST_ORDER_MOTIONS = ("force", "rao")
#: Values of ``mean_drift``: the mean drift of the realised components (default, the
#: thesis's) or the sea state's spectral integral, the components giving the slowly varying
#: part (:mod:`dp_core.environment.spectral_drift`), as the static capability balance has it.
MEAN_DRIFTS = ("realised", "full_spectrum")


def _motion_kind(sec: Section) -> str:
    """``first_order_motion`` of a load-model mapping (:data:`FIRST_ORDER_MOTIONS`)."""
    return sec.string("first_order_motion", "force", choices=list(FIRST_ORDER_MOTIONS))


def _mean_drift_kind(sec: Section) -> str:
    """``mean_drift`` of a load-model mapping (:data:`MEAN_DRIFTS`)."""
    return sec.string("mean_drift", "realised", choices=list(MEAN_DRIFTS))


def validate_wave_load_choice(sec: Section, required: bool = False) -> tuple[str, Path | None]:
    """The wave-load model a mapping names and its file: ``(model, path or None)``.

    ``sec`` is a scenario's ``waves:`` mapping or a vessel file's ``wave_loads:``; its
    ``first_order_motion`` (:data:`FIRST_ORDER_MOTIONS`) and ``mean_drift``
    (:data:`MEAN_DRIFTS`) are checked here too.
    ``model`` is one of ``parametric`` (default unless ``required``), ``parametric_hull``
    (with ``hull_file``) or ``shipx`` (with ``shipx_file``); a file key belongs only to
    its model and is relative to the file ``sec`` comes from (it must exist).
    """
    from dp_core.environment.shipx import WAVE_LOAD_MODELS

    model = sec.string("model", ... if required else "parametric", choices=list(WAVE_LOAD_MODELS))
    motion = _motion_kind(sec)
    _mean_drift_kind(sec)
    if motion == "rao" and model != "shipx":
        raise sec.error(
            "first_order_motion", f"rao needs model: shipx (its file's motion RAOs), got model: {model}"
        )
    own = MODEL_FILE_KEYS.get(model)
    for other_model, key in MODEL_FILE_KEYS.items():
        if key in sec and key != own:
            raise sec.error(key, f"only allowed with model: {other_model}")
    if own is None:
        return model, None
    rel = sec.string(own)
    path = (Path(sec.file).parent / rel).resolve()
    if not path.is_file():
        what = "a ShipX .npz or MSS .mat" if own == "shipx_file" else "a hull: mapping, HullShape"
        raise sec.error(own, f"file not found: {rel} ({what})")
    return model, path


def wave_load_model(model: str, path: Path | None, vessel_params: Any) -> WaveLoadModel:
    """Build the wave-load model ``model`` (a name of :func:`validate_wave_load_choice`)."""
    if model == "parametric":
        return ParametricWaveLoads.from_vessel(vessel_params)
    if model == "parametric_hull":
        return ParametricWaveLoads.from_vessel(vessel_params, hull=load_hull_shape(path))
    if model == "shipx":
        from dp_core.environment.shipx import shipx_wave_loads

        return shipx_wave_loads(path)
    raise ValueError(f"unknown wave-load model {model!r}")


def wave_load_choice(waves_sec: Section, vessel_params: Any) -> tuple[Section, str, Path | None]:
    """Which mapping chooses the wave loads, and its ``(model, path)``.

    The scenario's ``waves:`` when it names a ``model``; otherwise the vessel file's
    ``wave_loads:`` when it has one (``vessel_params.wave_loads``, e.g. ShipX for the
    supply vessel); otherwise ``parametric``.
    """
    default = getattr(vessel_params, "wave_loads", None)
    if "model" in waves_sec or default is None:
        return (waves_sec, *validate_wave_load_choice(waves_sec))
    for key in (*MODEL_FILE_KEYS.values(), "first_order_motion", "mean_drift"):
        if key in waves_sec:
            raise waves_sec.error(
                key,
                f"only allowed with a model: key (without one the vessel file's {default.prefix} applies)",
            )
    return (default, *validate_wave_load_choice(default, required=True))


def first_order_motion_choice(waves_sec: Section, vessel_params: Any) -> tuple[str, Path | None]:
    """``("force", None)`` or ``("rao", shipx_file)``: how the first-order motion is made,
    from the mapping that chooses the wave loads (:func:`wave_load_choice`)."""
    sec, _, path = wave_load_choice(waves_sec, vessel_params)
    kind = _motion_kind(sec)
    return kind, (path if kind == "rao" else None)


def mean_drift_choice(waves_sec: Section, vessel_params: Any) -> str:
    """``realised`` or ``full_spectrum`` (:data:`MEAN_DRIFTS`), from the mapping that
    chooses the wave loads (:func:`wave_load_choice`)."""
    return _mean_drift_kind(wave_load_choice(waves_sec, vessel_params)[0])


def wave_load_model_from_section(waves_sec: Section, vessel_params: Any) -> WaveLoadModel:
    """The load model a ``waves:`` mapping selects (:func:`wave_load_choice`).

    ``shipx_file`` / ``hull_file`` are relative to the file of the mapping that names
    them; see :mod:`dp_core.environment.shipx`.
    """
    return _model_of_choice(wave_load_choice(waves_sec, vessel_params), vessel_params)


def _model_of_choice(choice: tuple[Section, str, Path | None], vessel_params: Any) -> WaveLoadModel:
    """The load model of a :func:`wave_load_choice` result (a bad ShipX file is reported
    against the mapping's ``shipx_file``)."""
    sec, model, path = choice
    try:
        return wave_load_model(model, path, vessel_params)
    except ConfigError as exc:
        if model != "shipx":
            raise
        raise sec.error("shipx_file", str(exc)) from None


class EnvForces(NamedTuple):
    """Environment output at one instant.

    Attributes
    ----------
    wind : numpy.ndarray
        (3,) wind load [X, Y, N] (N, N, N*m), body frame.
    waves : numpy.ndarray
        (3,) total wave load ``waves_first + waves_second``, body frame.
    waves_first : numpy.ndarray
        (3,) first-order wave load.
    waves_second : numpy.ndarray
        (3,) second-order (mean + slowly varying drift) wave load.
    current_ned : numpy.ndarray
        (2,) current velocity over ground [V_north, V_east] (m/s).
    """

    wind: np.ndarray
    waves: np.ndarray
    waves_first: np.ndarray
    waves_second: np.ndarray
    current_ned: np.ndarray


class Environment:
    """Current, wind and waves together; any of them may be ``None`` (off).

    Parameters
    ----------
    current : Current or None
    wind : Wind or None
    waves : Waves or None
    """

    def __init__(
        self,
        current: Current | None = None,
        wind: Wind | None = None,
        waves: Waves | None = None,
        ramp_time: float = 0.0,
        motion_rao: Any = None,
    ):
        if not (math.isfinite(ramp_time) and ramp_time >= 0.0):
            raise ValueError(f"ramp_time must be finite and >= 0 s, got {ramp_time}")
        self.current = current
        self.wind = wind
        self.waves = waves
        self.ramp_time = float(ramp_time)
        #: ShipX motion RAOs (``dp_core.mss.MssMotionData``) when the scenario takes the
        #: first-order motion from them (``first_order_motion: rao``), else None.
        self.motion_rao = motion_rao

    def ramp(self, t: float) -> float:
        """Start-up factor in [0, 1]: 0.5 (1 - cos(pi t / ramp_time)) until ``ramp_time``, then 1.

        Switching a storm on at t = 0 is an impulse no real vessel meets; a smooth
        ramp (as in MSS/OrcaFlex-style simulations) lets the run start from rest.
        """
        if t >= self.ramp_time:
            return 1.0
        if t <= 0.0:
            return 0.0
        return 0.5 * (1.0 - math.cos(math.pi * t / self.ramp_time))

    def ramp_rate(self, t: float) -> float:
        """Time derivative (1/s) of :meth:`ramp`."""
        if t >= self.ramp_time or t <= 0.0:
            return 0.0
        return 0.5 * math.pi / self.ramp_time * math.sin(math.pi * t / self.ramp_time)

    def forces(
        self, t: float, eta: np.ndarray, nu: np.ndarray, wave_eta: np.ndarray | None = None
    ) -> EnvForces:
        """Loads and current at time ``t`` (s) for ``eta = [n, e, psi]``, ``nu = [u, v, r]``.

        ``wave_eta`` (default ``eta``) is the pose the wave loads are evaluated at: the
        low-frequency (mean) pose when ``eta`` includes the wave-frequency motion, since
        the RAOs and drift coefficients belong to the mean position and heading.
        """
        k = self.ramp(t)
        ramping = k != 1.0  # after the ramp the loads are used as they are (x * 1.0 == x)
        if self.wind is not None:
            wind = self.wind.force(t, eta, nu)
            if ramping:
                wind = k * wind
        else:
            wind = np.zeros(3)
        if self.waves is not None:
            tau1, tau2 = self.waves.force(t, eta if wave_eta is None else wave_eta)
            if ramping:
                tau1, tau2 = k * tau1, k * tau2
        else:
            tau1, tau2 = np.zeros(3), np.zeros(3)
        if self.current is not None:
            current = self.current.velocity_ned(t)
            if ramping:
                current = k * current
        else:
            current = np.zeros(2)
        return EnvForces(wind, tau1 + tau2, tau1, tau2, current)

    def current_ned(self, t: float) -> np.ndarray:
        """Current velocity over ground ``[V_n, V_e]`` (m/s) at ``t``, ramped as :meth:`forces`."""
        if self.current is None:
            return np.zeros(2)
        k = self.ramp(t)
        v = self.current.velocity_ned(t)  # a new array
        return v if k == 1.0 else k * v

    @staticmethod
    def wave_params(sec: Section) -> WaveParams | None:
        """The sea state of an ``environment:`` mapping, or None without (enabled) waves.

        Reads only the ``waves:`` part: cheaper than building the environment when a
        node only needs to know the sea state (the plant, for its wave-motion model).
        """
        waves_sec = _enabled_part(sec, "waves")
        return None if waves_sec is None else WaveParams.from_section(_sea_state_section(waves_sec))

    @staticmethod
    def motion_from_raos(sec: Section, vessel_params: Any) -> bool:
        """Whether an ``environment:`` mapping's waves take their first-order motion from
        motion RAOs (``first_order_motion: rao``; the plant then needs the sea itself)."""
        waves_sec = _enabled_part(sec, "waves")
        return waves_sec is not None and first_order_motion_choice(waves_sec, vessel_params)[0] == "rao"

    def air_velocity_ned(self, t: float) -> np.ndarray:
        """Air velocity over ground ``[V_n, V_e]`` (m/s), zero without wind.

        Scaled by ``sqrt(ramp(t))`` so that the wind load computed from it ramps up as the
        wind load of :meth:`forces` does (what an anemometer measures during the start-up).
        """
        if self.wind is None:
            return np.zeros(2)
        return math.sqrt(self.ramp(t)) * self.wind.velocity_ned(t)

    def apparent_wind(self, t: float, eta: np.ndarray, nu: np.ndarray) -> tuple[float, float] | None:
        """Relative wind ``(V_rw (m/s), gamma_rw (rad))`` at the vessel (eq. 25); None without wind."""
        if self.wind is None:
            return None
        return self.wind.relative_wind_from_air(self.air_velocity_ned(t), float(eta[2]), nu)

    @classmethod
    def from_section(
        cls,
        sec: Section,
        vessel_params: Any,
        seed: int,
        wave_load_model: WaveLoadModel | None = None,
        parts: Collection[str] = ("current", "wind", "waves"),
    ) -> Environment:
        """Build from a scenario's ``environment:`` mapping (see the module docstring).

        Parameters
        ----------
        sec : Section
            The ``environment`` mapping (may be empty: everything off).
        vessel_params : object
            Vessel parameters (windage areas, ``loa``; main dimensions and mass for the
            parametric wave loads), e.g. :class:`dp_core.vessel_params.VesselParams`.
        seed : int
            Scenario seed, split into one sub-seed per part (:func:`sub_seed`).
        wave_load_model : WaveLoadModel, optional
            RAO source for the waves; default: what ``waves.model`` selects
            (:func:`wave_load_model_from_section`; the vessel's default when absent).
        parts : collection of {"current", "wind", "waves"}
            The parts to build (the others are off); the plant needs only the current.
            The whole section is validated either way.
        """
        unknown = set(parts) - set(_SEED_KEYS)
        if unknown:
            raise ValueError(f"parts must be among {sorted(_SEED_KEYS)}, got {sorted(unknown)}")
        sec.reject_unknown({"current", "wind", "waves", "ramp"})
        ramp_time = sec.quantity("ramp", "time", 0.0, ge=0.0)
        current_sec, wind_sec = _enabled_part(sec, "current"), _enabled_part(sec, "wind")
        current = wind = waves = None
        if current_sec is not None:
            cp = CurrentParams.from_section(current_sec)
            if "current" in parts:
                current = Current(cp, sub_seed(seed, "current"))
        if wind_sec is not None:
            wp = WindParams.from_section(wind_sec)
            if "wind" in parts:
                wind = Wind(wp, vessel_params, sub_seed(seed, "wind"))
        params = cls.wave_params(sec)
        motion_rao = None
        if params is not None:
            # the load-model choice is made (and checked) once, whichever parts are built
            choice = wave_load_choice(_enabled_part(sec, "waves"), vessel_params)
            choice_sec, _, path = choice
            full = _mean_drift_kind(choice_sec) == "full_spectrum"
            rao = _motion_kind(choice_sec) == "rao"
            if "waves" in parts:
                model = (
                    wave_load_model
                    if wave_load_model is not None
                    else _model_of_choice(choice, vessel_params)
                )
                waves = Waves(params, model, sub_seed(seed, "waves"), full_spectrum_drift=full)
                if rao:
                    from dp_core.environment.shipx import load_shipx

                    motion_rao = load_shipx(path)[1]
        return cls(current, wind, waves, ramp_time, motion_rao)
