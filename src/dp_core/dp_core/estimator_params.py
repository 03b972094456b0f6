"""Parameters of the Kalman estimator (:mod:`dp_core.estimator`) and their YAML reading.

What :class:`dp_core.estimator.KalmanEstimator` is built from, read from the controller
files (the LQG controller node also builds a :class:`WaveModelParams` from its parameters).

* :class:`WaveModelParams` -- Fossen's linear wave-frequency motion model (wave filtering).
* :class:`DeadReckoningParams` -- bias re-anchoring when a position or heading reference
  goes silent; the ``dead_reckoning:`` block.
* :class:`EstimatorParams` -- process and measurement noise (eq. 30, 32), bias states,
  start-up, rate of turn; the ``estimator:`` section of the controller files.
* :func:`estimator_section` -- the estimator of a controller file (``estimator_file:``
  or an inline ``estimator:`` mapping).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.config import Section, load_yaml

__all__ = [
    "DeadReckoningParams",
    "EstimatorParams",
    "WaveModelParams",
    "estimator_section",
]

DOF = ("surge", "sway", "yaw")


# ---------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------
def _dof_quantities(sec: Section, key: str, dims: Sequence[str], names: Sequence[str] = DOF) -> np.ndarray:
    """Read ``key: {surge: q, sway: q, yaw: q}`` (each > 0) into a (3,) SI array."""
    sub = sec.section(key)
    sub.reject_unknown(names)
    return np.array([sub.quantity(n, d, gt=0.0) for n, d in zip(names, dims, strict=True)])


def _positive(name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {arr}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class WaveModelParams:
    """Linear wave-frequency (WF) motion model of the estimator (Fossen 2011, sec. 11.2.2).

    Per DOF the first-order wave-induced motion is modelled as white noise through
    the second-order resonant filter (Fossen's linear wave model)::

        xi1_dot = xi2
        xi2_dot = -omega0^2 xi1 - 2 zeta omega0 xi2 + K_w w,     eta_w = xi2

    i.e. ``eta_w(s) / w(s) = K_w s / (s^2 + 2 zeta omega0 s + omega0^2)``, and the
    measurement is the low-frequency position plus ``eta_w``.  With unit-intensity
    white noise ``w`` the stationary variance of ``eta_w`` is ``K_w^2 / (4 zeta omega0)``,
    so the gain is written through the WF motion standard deviation:
    ``K_w = motion_std * sqrt(4 zeta omega0)``.

    Attributes
    ----------
    peak_frequency : float
        omega0 (rad/s), the peak (modal) frequency of the wave-induced motion, > 0.
    damping : float
        Relative damping zeta of the filter, in (0, 1].
    motion_std : numpy.ndarray, shape (3,)
        Standard deviation of the WF motion [surge (m), sway (m), yaw (rad)], each > 0.
    """

    peak_frequency: float
    damping: float
    motion_std: np.ndarray

    def __post_init__(self) -> None:
        w0, z = float(self.peak_frequency), float(self.damping)
        if not (math.isfinite(w0) and w0 > 0.0):
            raise ValueError(f"peak_frequency must be finite and > 0 rad/s, got {self.peak_frequency}")
        if not (math.isfinite(z) and 0.0 < z <= 1.0):
            raise ValueError(f"damping must be in (0, 1], got {self.damping}")
        object.__setattr__(self, "peak_frequency", w0)
        object.__setattr__(self, "damping", z)
        object.__setattr__(self, "motion_std", _positive("motion_std", self.motion_std, (3,)))

    @property
    def gain(self) -> np.ndarray:
        """K_w (3,): noise gain giving the stationary standard deviation ``motion_std``."""
        return self.motion_std * math.sqrt(4.0 * self.damping * self.peak_frequency)

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Continuous state space of the WF model, states ``[xi1 (3), xi2 (3)]``.

        Returns
        -------
        A_w : numpy.ndarray, shape (6, 6)
        B_w : numpy.ndarray, shape (6, 3)
            Input matrix of the unit-intensity white noise.
        C_w : numpy.ndarray, shape (3, 6)
            ``eta_w = C_w xi``.
        """
        w0, z = self.peak_frequency, self.damping
        Z, I = np.zeros((3, 3)), np.eye(3)
        A_w = np.block([[Z, I], [-(w0**2) * I, -2.0 * z * w0 * I]])
        B_w = np.vstack([Z, np.diag(self.gain)])
        C_w = np.hstack([Z, I])
        return A_w, B_w, C_w

    def transfer(self, omega: Any) -> np.ndarray:
        """Frequency response ``eta_w / w`` at ``omega`` (rad/s), complex, shape ``(3, *omega.shape)``."""
        s = 1j * np.asarray(omega, dtype=float)
        w0, z = self.peak_frequency, self.damping
        h = s / (s**2 + 2.0 * z * w0 * s + w0**2)
        return self.gain.reshape((3,) + (1,) * h.ndim) * h

    @classmethod
    def from_section(cls, sec: Section) -> WaveModelParams:
        """Read an ``estimator.wave_model`` mapping (see ``config/controller/lqg.yaml``)."""
        sec.reject_unknown({"peak_frequency", "damping", "motion_std"})
        return cls(
            peak_frequency=sec.quantity("peak_frequency", "angular_rate", gt=0.0, le=10.0),
            damping=sec.number("damping", gt=0.0, le=1.0),
            motion_std=_dof_quantities(sec, "motion_std", ("length", "length", "angle")),
        )


@dataclass(frozen=True)
class DeadReckoningParams:
    """Bias re-anchoring when a position or heading reference goes silent.

    The random-walk bias states follow the slowly varying environmental force slowly
    (``bias_change`` per ``bias_time``); until they have settled, the integral action
    of the control law carries part of the load, which the model does not know. In an
    outage the prediction would then accelerate the estimate away from where the
    vessel is, and the controller would follow it. So the estimator keeps the force
    balance of the last minutes, the low-passed ``-tau`` (the force the environment
    supplied while the vessel was held on station, at zero mean velocity; the velocity
    estimate is biased while the bias settles), and when no fix of a reference
    has been fused for ``outage_after`` seconds it sets the bias components that
    reference observes to that balance: surge and sway for the GPS, yaw for the
    heading. The estimate and covariance are not touched, so the command does not
    step.

    The rest of the outage handling keys on the same :attr:`dp_core.estimator.KalmanEstimator.outage`:
    while the GPS is out, headings and rates correct only the yaw states (a consider
    update, :func:`dp_core.kalman_update.fuse_consider`); the controllers hold the
    integral of the axes in outage (:func:`dp_core.observer.hold_in_outage`); and while
    the reference is re-acquired (:attr:`dp_core.estimator.KalmanEstimator.reacquiring`) the set-point
    reference filter rests at the estimate (:meth:`dp_core.reference.ReferenceFilter.hold`).

    Attributes
    ----------
    outage_after : float
        Filter time without a fused fix after which a reference is in outage (s, > 0).
    balance_time : float
        Time constant of the force-balance low-pass (s, > 0).
    """

    outage_after: float
    balance_time: float

    def __post_init__(self) -> None:
        for name in ("outage_after", "balance_time"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"dead_reckoning.{name} must be finite and > 0 s, got {getattr(self, name)}")
            object.__setattr__(self, name, v)

    @classmethod
    def from_section(cls, sec: Section) -> DeadReckoningParams:
        """Read a ``dead_reckoning:`` mapping (``outage_after``, ``balance_time``: times)."""
        sec.reject_unknown({"outage_after", "balance_time"})
        return cls(
            outage_after=sec.quantity("outage_after", "time", gt=0.0),
            balance_time=sec.quantity("balance_time", "time", gt=0.0),
        )


@dataclass(frozen=True)
class EstimatorParams:
    """Noise model of the Kalman estimator (thesis eq. 30, 32).

    Attributes
    ----------
    process_noise : numpy.ndarray, shape (3,)
        Magnitude of B_w: white-noise force on [X, Y, N] (N, N, N*m per sqrt(Hz)),
        entering like tau, so the continuous process noise is
        ``B diag(process_noise**2) B'``.
    bias_change : numpy.ndarray, shape (3,)
        Standard deviation of the change of the slowly varying environmental force
        [X, Y, N] (N, N, N*m) over ``bias_time`` (random-walk bias states).
    bias_time : float
        Time over which ``bias_change`` accumulates (s).
    sigma : numpy.ndarray, shape (3,)
        Measurement noise standard deviations [north (m), east (m), heading (rad)];
        Rn = diag(sigma**2) per sample.
    wave_model : WaveModelParams or None
        Wave-frequency motion states (wave filtering); None = no WF states.
    rate_sigma : float or None
        Standard deviation (rad/s) of a rate-of-turn measurement per sample (the
        heading sensor's yaw rate, which includes the wave-frequency yaw rate);
        None = rates are not used.
    initial_fixes : int
        GPS fixes averaged before the estimate starts (>= 1), at the mean of those
        fixes and of the headings received meanwhile: a single 3 m fix would start
        the estimate, and a set-point reference filter with it, metres off.
    dead_reckoning : DeadReckoningParams or None
        Force-balance re-anchoring of the bias at the start of a reference outage
        (:class:`DeadReckoningParams`); None = the bias is kept as it is.
    """

    process_noise: np.ndarray
    bias_change: np.ndarray
    bias_time: float
    sigma: np.ndarray
    wave_model: WaveModelParams | None = None
    rate_sigma: float | None = None
    initial_fixes: int = 1
    dead_reckoning: DeadReckoningParams | None = None

    def __post_init__(self) -> None:
        if self.dead_reckoning is not None and not isinstance(self.dead_reckoning, DeadReckoningParams):
            kind = type(self.dead_reckoning).__name__
            raise ValueError(f"dead_reckoning must be DeadReckoningParams or None, got {kind}")
        if isinstance(self.initial_fixes, bool) or not isinstance(self.initial_fixes, int | np.integer):
            raise ValueError(f"initial_fixes must be an integer >= 1, got {self.initial_fixes!r}")
        if self.initial_fixes < 1:
            raise ValueError(f"initial_fixes must be >= 1, got {self.initial_fixes}")
        object.__setattr__(self, "process_noise", _positive("process_noise", self.process_noise, (3,)))
        object.__setattr__(self, "bias_change", _positive("bias_change", self.bias_change, (3,)))
        object.__setattr__(self, "sigma", _positive("sigma", self.sigma, (3,)))
        t = float(self.bias_time)
        if not (math.isfinite(t) and t > 0.0):
            raise ValueError(f"bias_time must be finite and > 0 s, got {self.bias_time}")
        object.__setattr__(self, "bias_time", t)
        if self.wave_model is not None and not isinstance(self.wave_model, WaveModelParams):
            kind = type(self.wave_model).__name__
            raise ValueError(f"wave_model must be WaveModelParams or None, got {kind}")
        if self.rate_sigma is not None:
            r = float(self.rate_sigma)
            if not (math.isfinite(r) and r > 0.0):
                raise ValueError(f"rate_sigma must be finite and > 0 rad/s, got {self.rate_sigma}")
            object.__setattr__(self, "rate_sigma", r)

    @classmethod
    def from_section(cls, sec: Section) -> EstimatorParams:
        """Read an ``estimator:`` mapping (see ``config/controller/lqg.yaml``)."""
        sec.reject_unknown(
            {
                "process_noise",
                "bias_change",
                "bias_time",
                "measurement_sigma",
                "rate_of_turn_sigma",
                "initial_fixes",
                "wave_model",
                "dead_reckoning",
            }
        )
        force3 = ("force", "force", "moment")
        wave = sec.section("wave_model") if "wave_model" in sec else None
        dr = sec.section("dead_reckoning") if "dead_reckoning" in sec else None
        return cls(
            dead_reckoning=None if dr is None else DeadReckoningParams.from_section(dr),
            rate_sigma=sec.quantity("rate_of_turn_sigma", "angular_rate", None, gt=0.0),
            initial_fixes=sec.integer("initial_fixes", 1, min=1, max=1000),
            wave_model=None if wave is None else WaveModelParams.from_section(wave),
            process_noise=_dof_quantities(sec, "process_noise", force3),
            bias_change=_dof_quantities(sec, "bias_change", force3),
            bias_time=sec.quantity("bias_time", "time", gt=0.0),
            sigma=_dof_quantities(
                sec, "measurement_sigma", ("length", "length", "angle"), ("north", "east", "heading")
            ),
        )


def estimator_section(sec: Section) -> EstimatorParams:
    """The estimator of a controller file: ``estimator_file: <path>`` (relative to that file;
    its ``estimator:`` mapping) or an inline ``estimator:`` mapping, exactly one of them."""
    if ("estimator_file" in sec) == ("estimator" in sec):
        raise sec.error("estimator_file", "give exactly one of estimator_file and estimator")
    if "estimator" in sec:
        return EstimatorParams.from_section(sec.section("estimator"))
    rel = sec.string("estimator_file")
    path = Path(sec.file).parent / rel
    if not path.is_file():
        raise sec.error("estimator_file", f"file not found: {rel}")
    top = load_yaml(path)
    top.reject_unknown({"estimator"})
    return EstimatorParams.from_section(top.section("estimator"))
