"""LQG dynamic-positioning controller (thesis chapter 3, eq. 28-38).

The pieces, in the order the thesis introduces them:

* :func:`linear_model` -- the plant linearised at nu = 0 (eq. 28-29).
* :func:`table1_eigenvalues` -- the untuned continuous design of thesis Table 1
  (``control.lqr`` / ``control.lqe`` with Q = R = Qn = Rn = I).
* :class:`LQGParams` -- LQR weights (eq. 31, written by Bryson's rule in
  ``config/controller/lqg.yaml``), integral weight (eq. 36), LQE noise (eq. 32),
  control period and anti-windup switch.
* :class:`KalmanEstimator` -- the discrete estimator, fusing GPS and gyrocompass
  at their own rates.  Also used by :mod:`dp_core.pid`.
* :class:`LQGController` -- observer-based regulator with integral action
  (eq. 33-38), discretised with a zero-order hold and designed with
  ``control.dlqr`` / ``control.dlqe``.

Where this departs from the thesis, and why
-------------------------------------------
*Any heading.*  Eq. 29 writes eta_dot = nu, which is the kinematics only at
heading 0.  Here the regulator and the estimator work in vessel-parallel
coordinates: the position error is rotated into the body frame,
``e_b = R(psi)^T (eta - eta_d)`` with the heading error wrapped to (-pi, pi], and
the estimator propagates the NED position with ``R(psi_hat)`` times the body-frame
displacement of the linear model.  In those coordinates eq. 29 is the exact
linearisation at nu = 0 for every heading.

*Sign convention.*  python-control returns K for ``u = -K x``; the thesis writes
``K = -lqr(...)`` and ``u = K x``.  Here ``tau = -K_x x - K_e z`` with
``z = integral of e_b dt`` (the thesis integrates ``ybar - y`` = -e, eq. 35, so its
K_e has the other sign; the closed loop is the same).

*Estimator with a bias state.*  The thesis integrates the measured error
(eq. 35, ``e = ybar - y``).  With GPS at 1 Hz, gyro at 10 Hz and control at
10 Hz there is no measurement at most control steps, so the integrator here acts
on the estimated error.  A Kalman filter of eq. 29 alone is biased under a
constant environmental force (in continuous-time terms its steady-state position
error is ``(D L_1 + M L_2)^-1 d``: 1-3 m for 1e5 N with the shipped noise levels),
and integral action on a biased estimate leaves the real vessel off its set point.
The estimator therefore carries three slowly varying force states (a random-walk
"bias" as in DP observers, Fossen 2011 ch. 11), which makes the estimate unbiased
under constant loads.  The regulator of eq. 33-38 is unchanged: the bias is not
fed forward, the integral takes it out.

*Command low-pass.*  Optionally (``command_filter`` in the YAML) each DOF of
tau_d passes a first-order low-pass ``1 / (T s + 1)`` (exact ZOH recursion)
before it leaves the controller, so that sensor noise and first-order wave
motion that the estimator lets through do not reach the thruster commands
(Fossen 2011 ch. 11-12).  The regulator is designed without it; the estimator
is driven by the force the allocation achieved from the filtered demand.

*Multi-rate fusion.*  A covariance-propagating (time-varying) Kalman filter,
started from the steady-state covariance that ``control.dlqe`` returns for the
discretised model.  Fixed steady-state gains per measurement subset would each be
designed as if that subset arrived at every control step, which gives the 1 Hz
GPS too little weight; the optimal filter for 1 Hz GPS and 10 Hz gyro is
periodic, and during a sensor dropout the uncertainty should grow so that the
first fix afterwards is trusted more.  The propagating filter does both, at the
cost of two 9x9 matrix products per step (the step stays well inside its time
budget).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import control
import numpy as np
from scipy.signal import cont2discrete

from dp_core.config import ConfigError, Section, load_yaml
from dp_core.feedforward import (
    WindFeedForward,
    WindFeedForwardParams,
    make_wind_feedforward,
    wind_feedforward_section,
)
from dp_core.frames import wrap_angle as _wrap
from dp_core.reference import ReferenceFilter

__all__ = [
    "EstimatorParams",
    "GpsFix",
    "GyroFix",
    "KalmanEstimator",
    "LQGController",
    "LQGGains",
    "LQGParams",
    "ObserverController",
    "WaveModelParams",
    "bryson",
    "conditional_integration",
    "design_gains",
    "linear_model",
    "load_lqg",
    "reference_filter_section",
    "table1_eigenvalues",
]

DOF = ("surge", "sway", "yaw")


class GpsFix(Protocol):
    """What :meth:`LQGController.step` reads from a GPS reading (local NED, m)."""

    north: float
    east: float


class WindFix(Protocol):
    """Anything with ``speed`` (m/s) and ``angle`` (rad), e.g. dp_core.sensors.WindReading."""

    speed: float
    angle: float


class GyroFix(Protocol):
    """What :meth:`LQGController.step` reads from a gyrocompass reading (rad).

    An optional ``rate`` attribute (rad/s, or None) is the rate of turn
    (:class:`dp_core.sensors.GyroReading` has one).
    """

    psi: float


# ---------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------
def _matrix(name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _check_plant(M: Any, D: Any) -> tuple[np.ndarray, np.ndarray]:
    """Validate the 3-DOF mass (M = M_RB + M_A) and linear damping matrices."""
    M = _matrix("M", M, (3, 3))
    D = _matrix("D", D, (3, 3))
    if not np.allclose(M, M.T, rtol=1e-9, atol=0.0):
        raise ValueError("M must be symmetric")
    if np.min(np.linalg.eigvalsh(M)) <= 0.0:
        raise ValueError("M must be positive definite")
    return M, D


def _finite(name: str, value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x}")
    return x


def _vector3(name: str, value: Any) -> tuple[float, float, float]:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {arr.shape}")
    a, b, c = arr.tolist()
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c)):
        raise ValueError(f"{name} must be finite, got {arr}")
    return a, b, c


def bryson(max_values: Sequence[float]) -> np.ndarray:
    """Diagonal weights by Bryson's rule, ``1 / max_value**2``.

    Parameters
    ----------
    max_values : sequence of float
        Largest acceptable value of each state or input (SI units), all > 0.

    Returns
    -------
    numpy.ndarray
        The diagonal of the weight matrix.
    """
    m = np.asarray(max_values, dtype=float)
    if m.ndim != 1 or not np.all(np.isfinite(m)) or np.any(m <= 0.0):
        raise ValueError(f"Bryson limits must be a 1-D array of finite numbers > 0, got {m}")
    return 1.0 / m**2


# ---------------------------------------------------------------------------
# linear model and the untuned design of Table 1
# ---------------------------------------------------------------------------
def linear_model(M: Any, D: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """State-space model linearised at nu = 0 (thesis eq. 28-29).

    ``x = [eta, nu]``, ``u = tau``, ``y = eta``::

        A = [[0, I], [0, -M^-1 D]],  B = [[0], [M^-1]],  C = [I, 0]

    In vessel-parallel coordinates (eta rotated into the body frame) this is the
    linearisation at nu = 0 for every heading.

    Parameters
    ----------
    M : array_like, shape (3, 3)
        Mass matrix M_RB + M_A (kg, kg*m, kg*m^2), symmetric positive definite.
    D : array_like, shape (3, 3)
        Linear damping (N*s/m, N*s, N*m*s).

    Returns
    -------
    A : numpy.ndarray, shape (6, 6)
    B : numpy.ndarray, shape (6, 3)
    C : numpy.ndarray, shape (3, 6)
    """
    M, D = _check_plant(M, D)
    Minv = np.linalg.inv(M)
    Z, I = np.zeros((3, 3)), np.eye(3)
    A = np.block([[Z, I], [Z, -Minv @ D]])
    B = np.vstack([Z, Minv])
    C = np.hstack([I, Z])
    return A, B, C


def _sorted_eig(e: np.ndarray) -> np.ndarray:
    e = np.asarray(e, dtype=complex)
    return e[np.lexsort((e.imag, e.real))]


def table1_eigenvalues(M: Any, D: Any) -> dict[str, np.ndarray]:
    """Eigenvalues of thesis Table 1: plant, and untuned regulator and estimator.

    Continuous design with Q = I (6x6), R = I (3x3) for ``control.lqr`` and
    Qn = I, Rn = I for ``control.lqe``.  As in eq. 32 (Qn = B_w B_w'), the process
    noise enters where the force does (B_w = B times a unit noise force), so with
    unit weights actuation is expensive, the noise is negligible, and the closed
    loops keep the plant's eigenvalues.

    Returns
    -------
    dict
        ``"plant"`` eig(A), ``"regulator"`` eig(A - B K), ``"estimator"``
        eig(A - L C); each sorted by real then imaginary part (complex arrays).
    """
    A, B, C = linear_model(M, D)
    K, _, _ = control.lqr(A, B, np.eye(6), np.eye(3))
    L, _, _ = control.lqe(A, B, C, np.eye(3), np.eye(3))
    return {
        "plant": _sorted_eig(np.linalg.eigvals(A)),
        "regulator": _sorted_eig(np.linalg.eigvals(A - B @ K)),
        "estimator": _sorted_eig(np.linalg.eigvals(A - L @ C)),
    }


# ---------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------
def reference_filter_section(sec: Section) -> tuple[np.ndarray, np.ndarray]:
    """``(omega (rad/s), zeta)`` per DOF from a ``reference_filter:`` mapping (dp_core.reference)."""
    sec.reject_unknown({"omega", "zeta"})
    return (
        _dof_quantities(sec, "omega", ("angular_rate",) * 3),
        _dof_quantities(sec, "zeta", ("dimensionless",) * 3),
    )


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
    """

    process_noise: np.ndarray
    bias_change: np.ndarray
    bias_time: float
    sigma: np.ndarray
    wave_model: WaveModelParams | None = None
    rate_sigma: float | None = None
    initial_fixes: int = 1

    def __post_init__(self) -> None:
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
            }
        )
        force3 = ("force", "force", "moment")
        wave = sec.section("wave_model") if "wave_model" in sec else None
        return cls(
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


@dataclass(frozen=True)
class LQGParams:
    """Weights and settings of the LQG controller.

    Attributes
    ----------
    Q : numpy.ndarray, shape (6,)
        Diagonal LQR state weight (eq. 31, Q = Cz'Cz) on
        [e_surge (1/m^2), e_sway (1/m^2), e_yaw (1/rad^2), u, v (s^2/m^2), r (s^2/rad^2)].
    R : numpy.ndarray, shape (3,)
        Diagonal LQR input weight (eq. 31, R = Dzu'Dzu) on [X, Y (1/N^2), N (1/(N*m)^2)].
    Qi : numpy.ndarray, shape (3,)
        Diagonal weight on the integrated body-frame error (eq. 36),
        1/(m*s)^2, 1/(m*s)^2, 1/(rad*s)^2.
    integral : bool
        Use the integral augmentation (eq. 35-38).
    estimator : EstimatorParams
        LQE noise model.
    dt : float
        Control period (s).
    anti_windup : bool
        Conditional integration while the thrusters saturate.
    command_filter_time : numpy.ndarray, shape (3,)
        Time constants T (s) of the first-order low-pass ``1 / (T s + 1)`` on the
        demanded force [X, Y, N] (0 = off for that DOF).  Keeps GPS/gyro noise and first-order wave
        motion that the estimator passes out of the thruster commands (Fossen
        2011 ch. 11-12: a DP controller must not react to wave-frequency motion).
    wind_feedforward : WindFeedForwardParams or None
        Wind feed-forward from the measured apparent wind (:mod:`dp_core.feedforward`);
        None = off.
    reference_omega, reference_zeta : numpy.ndarray, shape (3,), or None
        Set-point reference filter (:mod:`dp_core.reference`): natural frequency
        (rad/s) and damping per DOF; None = the regulator acts on the set point itself.
    """

    Q: np.ndarray
    R: np.ndarray
    Qi: np.ndarray
    estimator: EstimatorParams
    integral: bool = True
    dt: float = 0.1
    anti_windup: bool = True
    command_filter_time: Any = (0.0, 0.0, 0.0)
    wind_feedforward: WindFeedForwardParams | None = None
    reference_omega: Any = None
    reference_zeta: Any = None

    def __post_init__(self) -> None:
        if self.wind_feedforward is not None and not isinstance(self.wind_feedforward, WindFeedForwardParams):
            raise ValueError(
                f"wind_feedforward must be WindFeedForwardParams or None, got {self.wind_feedforward!r}"
            )
        if (self.reference_omega is None) != (self.reference_zeta is None):
            raise ValueError("reference_omega and reference_zeta must both be given or both be None")
        if self.reference_omega is not None:
            object.__setattr__(
                self, "reference_omega", _positive("reference_omega", self.reference_omega, (3,))
            )
            object.__setattr__(self, "reference_zeta", _positive("reference_zeta", self.reference_zeta, (3,)))
        object.__setattr__(self, "Q", _positive("Q", self.Q, (6,)))
        object.__setattr__(self, "R", _positive("R", self.R, (3,)))
        object.__setattr__(self, "Qi", _positive("Qi", self.Qi, (3,)))
        if not isinstance(self.estimator, EstimatorParams):
            raise ValueError(f"estimator must be EstimatorParams, got {type(self.estimator).__name__}")
        dt = float(self.dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be finite and > 0 s, got {self.dt}")
        object.__setattr__(self, "dt", dt)
        tf = np.array(self.command_filter_time, dtype=float)
        if tf.shape != (3,) or not np.all(np.isfinite(tf)) or np.any(tf < 0.0):
            raise ValueError(
                f"command_filter_time must be 3 finite numbers >= 0 s, got {self.command_filter_time}"
            )
        tf.setflags(write=False)
        object.__setattr__(self, "command_filter_time", tf)
        for name in ("integral", "anti_windup"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be a bool, got {getattr(self, name)!r}")

    @classmethod
    def from_section(cls, sec: Section) -> LQGParams:
        """Read the LQG mapping (layout of ``config/controller/lqg.yaml``).

        The regulator weights are given as Bryson limits: ``max_error``,
        ``max_velocity``, ``max_force`` and ``integral_time`` per DOF, giving
        ``Q = 1/max^2``, ``R = 1/max_force^2`` and
        ``Qi = 1/(max_error * integral_time)^2``.
        """
        sec.reject_unknown(
            {
                "dt",
                "integral",
                "anti_windup",
                "command_filter",
                "reference_filter",
                "regulator",
                "estimator",
                "wind_feedforward",
            }
        )
        reg = sec.section("regulator")
        reg.reject_unknown({"max_error", "max_velocity", "max_force", "integral_time"})
        max_error = _dof_quantities(reg, "max_error", ("length", "length", "angle"))
        max_velocity = _dof_quantities(reg, "max_velocity", ("speed", "speed", "angular_rate"))
        max_force = _dof_quantities(reg, "max_force", ("force", "force", "moment"))
        integral_time = _dof_quantities(reg, "integral_time", ("time", "time", "time"))
        dt = sec.quantity("dt", "time", default=0.1, gt=0.0, le=10.0)
        cf = sec.section("command_filter", optional=True)
        cf.reject_unknown({"time_constant"})
        tc = cf.section("time_constant", optional=True)
        tc.reject_unknown(DOF)
        filter_time = np.array([tc.quantity(n, "time", 0.0, ge=0.0, le=60.0) for n in DOF])
        wind_ff = wind_feedforward_section(sec)
        ref_omega, ref_zeta = (
            reference_filter_section(sec.section("reference_filter"))
            if "reference_filter" in sec
            else (None, None)
        )
        try:
            return cls(
                Q=bryson(np.concatenate([max_error, max_velocity])),
                R=bryson(max_force),
                Qi=bryson(max_error * integral_time),
                estimator=EstimatorParams.from_section(sec.section("estimator")),
                integral=sec.boolean("integral", True),
                dt=dt,
                anti_windup=sec.boolean("anti_windup", True),
                command_filter_time=filter_time,
                wind_feedforward=wind_ff,
                reference_omega=ref_omega,
                reference_zeta=ref_zeta,
            )
        except ConfigError:
            raise
        except ValueError as exc:  # a cross-field check the per-key bounds did not catch
            raise sec.error("regulator", str(exc)) from None


def load_lqg(path: str | Path) -> LQGParams:
    """Load :class:`LQGParams` from a YAML file such as ``config/controller/lqg.yaml``."""
    return LQGParams.from_section(load_yaml(path))


# ---------------------------------------------------------------------------
# anti-windup
# ---------------------------------------------------------------------------
def conditional_integration(dz: np.ndarray, WG: np.ndarray, excess: np.ndarray) -> np.ndarray:
    """Zero the integral increments that would push a saturated demand further.

    Parameters
    ----------
    dz : numpy.ndarray, shape (3,)
        Proposed increment of the integral state (modified in place and returned).
    WG : numpy.ndarray, shape (3, 3)
        ``M^-1 @ G`` where ``G = d tau_d / d z``.  ``M^-1`` is the metric on
        generalized forces that makes N and N*m comparable (kinetic-energy metric).
    excess : numpy.ndarray, shape (3,)
        ``tau_demanded - tau_achieved`` (N, N, N*m).

    Returns
    -------
    numpy.ndarray
        ``dz`` with component i set to 0 where ``excess' M^-1 G[:, i] dz_i > 0``,
        i.e. where integrating would increase the unachievable part of the demand.
    """
    push = (excess @ WG) * dz
    dz[push > 0.0] = 0.0
    return dz


# ---------------------------------------------------------------------------
# estimator
# ---------------------------------------------------------------------------
class KalmanEstimator:
    """Multi-rate Kalman filter for [eta, nu, force bias] in vessel-parallel coordinates.

    Model (continuous, body-aligned at the estimated heading, linearised at nu = 0)::

        p_dot = nu
        nu_dot = -M^-1 D nu + M^-1 (tau + w) + a_b      (w: white force, eq. 30)
        a_b_dot = w_b                                    (a_b = M^-1 b, random walk)

    and, if ``params.wave_model`` is set, six wave-frequency states ``xi``
    (:class:`WaveModelParams`, Fossen 2011 sec. 11.2) with the measurement
    ``y = p + eta_w``: the estimate of eta and nu is then the low-frequency
    (wave-filtered) motion, which is what the regulator must act on.

    discretised with a zero-order hold (``scipy.signal.cont2discrete``).  The bias
    is carried as the acceleration ``a_b = M^-1 b`` so that the covariance is
    well scaled.  The covariance starts from the steady-state solution of
    ``control.dlqe`` (all three measurements every step) and is then propagated
    each period; GPS and gyro corrections are applied whenever they arrive
    (sequentially; their noises are independent), heading innovations wrapped.

    Parameters
    ----------
    M, D : array_like, shape (3, 3)
        Mass and linear damping matrices.
    params : EstimatorParams
        Noise model.
    dt : float
        Prediction period (s).
    """

    def __init__(self, M: Any, D: Any, params: EstimatorParams, dt: float) -> None:
        self._M, self._D = _check_plant(M, D)
        self._design(params, dt)
        self._P = self.P_steady.copy()
        self._n = self._e = self._psi = 0.0  # eta_hat (NED, m, m, rad)
        self._s = np.zeros(self._n_states)  # [nu_hat (3), a_b (3), xi (0 or 6), tau_applied (3)]
        # sums before the start: [north, east, fixes, cos psi, sin psi, headings]
        self._pending = np.zeros(6)
        self.initialised = False

    # -- design ----------------------------------------------------------------
    def _design(self, params: EstimatorParams, dt: float) -> None:
        if not isinstance(params, EstimatorParams):
            raise ValueError(f"params must be EstimatorParams, got {type(params).__name__}")
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be finite and > 0 s, got {dt}")
        A6, B6, _ = linear_model(self._M, self._D)
        Minv = np.linalg.inv(self._M)
        wave = params.wave_model
        nw = 0 if wave is None else 6
        n = 9 + nw
        if getattr(self, "_n_states", n) != n:
            raise ValueError("redesign cannot switch the wave model on or off (state dimension changes)")
        A = np.zeros((n, n))
        A[:6, :6] = A6
        A[3:6, 6:9] = np.eye(3)
        B = np.zeros((n, 6))  # [tau (3), unit white noise of the wave model (3)]
        B[:6, :3] = B6
        C = np.zeros((3, n))
        C[:, :3] = np.eye(3)
        if wave is not None:
            A_w, B_w, C_w = wave.matrices()
            A[9:, 9:] = A_w
            B[9:, 3:] = B_w
            C[:, 9:] = C_w
        Phi, Gam_all, _, _, _ = cont2discrete((A, B, C, np.zeros((3, 6))), dt, method="zoh")
        Gam = Gam_all[:, :3]
        # Discrete noise: white noise held over the step has variance (intensity)/dt and
        # enters through its ZOH input matrix; the bias random walk adds W_b*dt per step.
        W = params.process_noise**2  # N^2*s (intensity)
        Wb = (Minv @ np.diag(params.bias_change**2 / params.bias_time) @ Minv.T).diagonal()
        E_b = np.zeros((n, 3))
        E_b[6:9] = np.eye(3)
        G_parts, q_parts = [Gam, E_b], [W / dt, Wb * dt]
        if wave is not None:
            G_parts.append(Gam_all[:, 3:])
            q_parts.append(np.full(3, 1.0 / dt))
        G = np.hstack(G_parts)
        Qn = np.diag(np.concatenate(q_parts))
        Rn = np.diag(params.sigma**2)
        L, P, _ = control.dlqe(Phi, G, C, Qn, Rn)
        self.params = params
        self.dt = dt
        self._n_states = n
        self._nw = nw
        self.Phi, self.Gamma = Phi, Gam
        self.C = C
        self.Qd = G @ Qn @ G.T
        self.L_steady = np.asarray(L)  # predictor-form gain (x[n+1] = ... + L (y - C x))
        self.P_steady = np.asarray(P)  # a-priori steady-state covariance
        self._Fs = np.hstack([Phi[:, 3:n], Gam])  # acts on [nu, a_b, xi, tau]
        self._F = Phi.copy()
        self._F[:3, :3] = np.eye(3)
        self._Ft = self._F.T.copy()
        self._sig2 = (float(params.sigma[0]) ** 2, float(params.sigma[1]) ** 2, float(params.sigma[2]) ** 2)
        # rate of turn: r plus the WF yaw rate d/dt xi2 = -w0^2 xi1 - 2 zeta w0 xi2 (noise-free part)
        h = np.zeros(n)
        h[5] = 1.0
        if wave is not None:
            h[9:] = A_w[5]
        self._rate_idx = np.flatnonzero(h)  # 1 or 3 states: index the few columns, not all of P
        self._rate_sidx = self._rate_idx - 3  # the same states in s (x = [p (3), s])
        self._rate_hv = h[self._rate_idx]
        self._frame = 0.0

    def redesign(self, params: EstimatorParams, dt: float | None = None) -> None:
        """New noise model (and period); the estimate and covariance are kept."""
        self._design(params, self.dt if dt is None else dt)

    # -- state -------------------------------------------------------------------
    @property
    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        """``(eta_hat (3,), nu_hat (3,))``: NED position/heading and body velocity."""
        return np.array([self._n, self._e, self._psi]), self._s[0:3].copy()

    @property
    def bias(self) -> np.ndarray:
        """Estimated slowly varying environmental force [X, Y, N] (N, N, N*m), body frame."""
        return self._M @ self._s[3:6]

    @property
    def wave_motion(self) -> np.ndarray:
        """Estimated wave-frequency motion eta_w (3,) (m, m, rad, heading-aligned).

        Zeros without WF states.
        """
        if self._nw == 0:
            return np.zeros(3)
        return self._s[9:12].copy()

    @property
    def n_states(self) -> int:
        """Dimension of the filter state: 9 ([p, nu, a_b]) or 15 (with the WF states xi)."""
        return self._n_states

    @property
    def covariance(self) -> np.ndarray:
        """Error covariance (n, n) of [p, nu, a_b, xi], position axes aligned with the heading."""
        return self._P.copy()

    def reset(self) -> None:
        """Forget the estimate; the next fixes re-initialise it."""
        self.initialised = False
        self._pending[:] = 0.0
        self._s[:] = 0.0
        self._P = self.P_steady.copy()

    # -- filter --------------------------------------------------------------------
    def predict(self, tau: np.ndarray) -> None:
        """Propagate one period with the force ``tau`` (3,) applied over it (ZOH)."""
        if not self.initialised:
            return
        s = self._s
        n = self._n_states
        s[n - 3 :] = tau
        new = self._Fs @ s  # body-aligned displacement, new nu, new a_b, new xi
        dn, de, dpsi = new[0:3].tolist()
        # frame rotation of the covariance since the last step folded into F = Phi J
        c, sn = math.cos(self._psi - self._frame), math.sin(self._psi - self._frame)
        F, Ft = self._F, self._Ft
        F[0, 0] = F[1, 1] = Ft[0, 0] = Ft[1, 1] = c
        F[0, 1] = Ft[1, 0] = sn
        F[1, 0] = Ft[0, 1] = -sn
        P = F @ self._P @ Ft
        P += self.Qd
        self._P = P
        self._frame = self._psi
        # position in NED with the heading at mid-step
        pm = self._psi + 0.5 * dpsi
        cm, sm = math.cos(pm), math.sin(pm)
        self._n += cm * dn - sm * de
        self._e += sm * dn + cm * de
        self._psi = _wrap(self._psi + dpsi)
        s[0 : n - 3] = new[3:n]

    def correct(self, xy: tuple[float, float] | None, psi: float | None, rate: float | None = None) -> None:
        """Apply a GPS fix ``(north, east)`` (m), a heading ``psi`` (rad) and/or a yaw rate (rad/s).

        Before the estimator is initialised the fixes are collected until
        ``params.initial_fixes`` positions and at least one heading have arrived;
        the estimate then starts at their means (circular for the heading) with zero
        velocity and bias.  A rate is used only when the noise model has
        a ``rate_sigma``; it measures ``r + d/dt eta_w,yaw`` (the WF yaw rate too).
        """
        if not self.initialised:
            acc = self._pending
            if xy is not None:
                acc[0:3] += (xy[0], xy[1], 1.0)
            if psi is not None:
                acc[3:6] += (math.cos(psi), math.sin(psi), 1.0)
            if acc[2] >= self.params.initial_fixes and acc[5] > 0.0:
                self._n, self._e = float(acc[0] / acc[2]), float(acc[1] / acc[2])
                self._psi = _wrap(math.atan2(acc[4], acc[3]))
                self._frame = self._psi
                self._s[:] = 0.0
                self._P = self.P_steady.copy()
                self.initialised = True
            return
        if xy is None and psi is None and rate is None:
            return
        P = self._P
        if xy is not None:
            c, sn = math.cos(self._frame), math.sin(self._frame)
            inn_n, inn_e = xy[0] - self._n, xy[1] - self._e
            i0, i1 = c * inn_n + sn * inn_e, -sn * inn_n + c * inn_e
            if self._nw:
                # y = p + eta_w: H has ones at p and at the WF position state xi2
                i0 -= self._s[9]
                i1 -= self._s[10]
                PHt = P[:, 0:2] + P[:, 12:14]
                HPHt = PHt[0:2] + PHt[12:14]
            else:
                PHt = P[:, 0:2]
                HPHt = PHt[0:2]
            s2n, s2e, _ = self._sig2
            r00 = c * c * s2n + sn * sn * s2e
            r11 = sn * sn * s2n + c * c * s2e
            r01 = c * sn * (s2e - s2n)
            a, b, d = HPHt[0, 0] + r00, HPHt[0, 1] + r01, HPHt[1, 1] + r11
            det = a * d - b * b
            Sinv = np.array([[d, -b], [-b, a]]) / det
            K = PHt @ Sinv
            dx = K @ np.array([i0, i1])
            P = P - K @ PHt.T
            self._apply(dx, c, sn)
        if psi is not None:
            if self._nw:
                inn = _wrap(psi - self._psi - self._s[11])
                Ph = P[:, 2] + P[:, 14]
                K = Ph / (Ph[2] + Ph[14] + self._sig2[2])
            else:
                inn = _wrap(psi - self._psi)
                Ph = P[:, 2]
                K = Ph / (Ph[2] + self._sig2[2])
            P = P - np.outer(K, Ph)
            self._apply(K * inn, math.cos(self._frame), math.sin(self._frame))
        if rate is not None and self.params.rate_sigma is not None:
            idx, hv = self._rate_idx, self._rate_hv
            inn = rate - float(hv @ self._s[self._rate_sidx])
            Ph = P[:, idx] @ hv
            K = Ph / (hv @ Ph[idx] + self.params.rate_sigma**2)
            P = P - np.outer(K, Ph)
            self._apply(K * inn, math.cos(self._frame), math.sin(self._frame))
        self._P = 0.5 * (P + P.T)

    def _apply(self, dx: np.ndarray, c: float, sn: float) -> None:
        d0, d1, d2 = dx[0:3].tolist()
        self._n += c * d0 - sn * d1
        self._e += sn * d0 + c * d1
        self._psi = _wrap(self._psi + d2)
        self._s[0 : self._n_states - 3] += dx[3:]


# ---------------------------------------------------------------------------
# controller
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class LQGGains:
    """Discrete gains of the LQG controller (``tau = -K_x x - K_e z``).

    Attributes
    ----------
    K_x : numpy.ndarray, shape (3, 6)
        State feedback on ``x = [e_b, nu_hat]`` (with integral: from the augmented
        design, eq. 37; without: the plain regulator).
    K_e : numpy.ndarray, shape (3, 3)
        Feedback on the integral ``z`` of e_b (zeros without integral action).
    K : numpy.ndarray, shape (3, 6)
        The plain regulator (eq. 33) for the same Q, R.
    L : numpy.ndarray, shape (n, 3)
        Steady-state predictor gain from ``control.dlqe`` (estimator with bias states and, n = 15, WF states;
        GPS and heading every period, without the rate of turn); the running filter starts from its
        covariance.
    Ad, Bd : numpy.ndarray
        Zero-order-hold plant (6, 6), (6, 3) at the control period.
    Ad_aug, Bd_aug : numpy.ndarray
        Zero-order-hold integral augmentation (9, 9), (9, 3) (eq. 36).
    closed_loop_eigenvalues : numpy.ndarray
        Eigenvalues (z-plane) of the discrete regulator loop actually used
        (augmented with the integral if ``params.integral``).
    """

    K_x: np.ndarray
    K_e: np.ndarray
    K: np.ndarray
    L: np.ndarray
    Ad: np.ndarray
    Bd: np.ndarray
    Ad_aug: np.ndarray
    Bd_aug: np.ndarray
    closed_loop_eigenvalues: np.ndarray = field(repr=False)


def design_gains(M: Any, D: Any, params: LQGParams) -> tuple[np.ndarray, ...]:
    """Discrete regulator design: ZOH plant and augmentation, ``control.dlqr``.

    Returns ``(K_x, K_e, K, Ad, Bd, Ad_aug, Bd_aug, eig)`` where ``eig`` are the
    closed-loop eigenvalues of the design actually used (augmented if
    ``params.integral``).
    """
    A, B, C = linear_model(M, D)
    dt = params.dt
    Ad, Bd, _, _, _ = cont2discrete((A, B, C, np.zeros((3, 3))), dt, method="zoh")
    K, _, eig = control.dlqr(Ad, Bd, np.diag(params.Q), np.diag(params.R))
    # eq. 36 with z_dot = +e_b (the thesis integrates ybar - y = -e_b)
    A_aug = np.block([[A, np.zeros((6, 3))], [C, np.zeros((3, 3))]])
    B_aug = np.vstack([B, np.zeros((3, 3))])
    C_aug = np.eye(9)
    Ad_aug, Bd_aug, _, _, _ = cont2discrete((A_aug, B_aug, C_aug, np.zeros((9, 3))), dt, method="zoh")
    if params.integral:
        Q_aug = np.diag(np.concatenate([params.Q, params.Qi]))
        K_aug, _, eig = control.dlqr(Ad_aug, Bd_aug, Q_aug, np.diag(params.R))
        K_x, K_e = np.asarray(K_aug[:, :6]), np.asarray(K_aug[:, 6:])
    else:
        K_x, K_e = np.asarray(K), np.zeros((3, 3))
    return K_x, K_e, np.asarray(K), Ad, Bd, Ad_aug, Bd_aug, np.asarray(eig)


class ObserverController:
    """Common loop of the observer-based DP controllers (LQG here, PID in dp_core.pid).

    Handles input validation, the start-up (zero force until the first GPS and
    gyro fixes), the :class:`KalmanEstimator` (prediction with the force the
    thrusters achieved, correction with whatever arrived) and the anti-windup
    bookkeeping.  Subclasses implement :meth:`_law` (the control law at the
    current estimate) and :meth:`_end_of_period` (integral update).

    Parameters
    ----------
    M, D : array_like, shape (3, 3)
        Mass matrix M_RB + M_A (symmetric positive definite) and linear damping.
    estimator : EstimatorParams
        Noise model of the Kalman estimator.
    dt : float
        Control period (s).
    wind_feedforward : WindFeedForwardParams, optional
        Wind feed-forward (:mod:`dp_core.feedforward`): the demand becomes
        ``tau_fb - tau_ff`` and the estimator takes ``tau_ff`` as a known force.
    windage : object, optional
        The vessel's windage (``area_frontal_wind``, ``area_lateral_wind``, ``loa``);
        required with ``wind_feedforward``.
    """

    def __init__(
        self,
        M: Any,
        D: Any,
        estimator: EstimatorParams,
        dt: float,
        wind_feedforward: WindFeedForwardParams | None = None,
        windage: Any = None,
    ) -> None:
        self._M, self._D = _check_plant(M, D)
        self._Minv = np.linalg.inv(self._M)
        self.estimator = KalmanEstimator(self._M, self._D, estimator, dt)
        self._windage = windage
        self._ff_setting: tuple[WindFeedForwardParams | None, float] = (wind_feedforward, dt)
        self.wind_feedforward: WindFeedForward | None = make_wind_feedforward(wind_feedforward, windage, dt)
        self._ff = np.zeros(3)  # feed-forward estimate of the wind load of this period
        self._tau_d = np.zeros(3)  # last feedback demand
        self._tau_applied = np.zeros(3)  # what the thrusters achieved (estimator input)
        self._saturated = False
        self._have_prev = False  # a demand was computed in the previous period

    # -- properties -------------------------------------------------------------------
    @property
    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        """``(eta_hat (3,), nu_hat (3,))`` from the Kalman estimator."""
        return self.estimator.estimate

    @property
    def initialised(self) -> bool:
        """True once the first GPS and gyro fixes have arrived."""
        return self.estimator.initialised

    # -- loop ---------------------------------------------------------------------------
    def step(
        self, gps: GpsFix | None, gyro: GyroFix | None, setpoint: Any, wind: WindFix | None = None
    ) -> np.ndarray:
        """One control period: predict, correct with the new fixes, compute tau_d.

        Parameters
        ----------
        gps : object with ``.north``, ``.east`` (m, local NED), or None
            Newest GPS fix since the previous call.
        gyro : object with ``.psi`` (rad) and optionally ``.rate`` (rad/s, or None), or None
            Newest gyrocompass heading (and rate of turn) since the previous call.
        setpoint : array_like, shape (3,)
            eta_d = [north (m), east (m), heading (rad)].
        wind : object with ``.speed`` (m/s), ``.angle`` (rad), or None
            Newest apparent wind (``dp_core.sensors.WindReading``) since the previous
            call; used by the wind feed-forward (ignored without one).

        Returns
        -------
        numpy.ndarray, shape (3,)
            Demanded tau_d = [X (N), Y (N), N (N*m)] in the body frame; zero until
            the first GPS and gyro fixes have arrived.

        Raises
        ------
        ValueError
            On a non-finite or malformed setpoint or reading.
        """
        nd, ed, psid = _vector3("setpoint", setpoint)
        xy = None if gps is None else (_finite("gps.north", gps.north), _finite("gps.east", gps.east))
        psi_m = None if gyro is None else _finite("gyro.psi", gyro.psi)
        rate = (
            None if gyro is None or getattr(gyro, "rate", None) is None else _finite("gyro.rate", gyro.rate)
        )
        wff = self.wind_feedforward
        if wind is not None:
            speed, angle = _finite("wind.speed", wind.speed), _finite("wind.angle", wind.angle)
            if speed < 0.0:
                raise ValueError(f"wind.speed must be >= 0 m/s, got {speed}")
            if wff is not None:
                wff.measure(speed, angle)
        est = self.estimator
        if est.initialised:
            if self._have_prev:
                self._end_of_period()
            est.predict(self._tau_applied)
        est.correct(xy, psi_m, rate)
        if not est.initialised:
            self._tau_d[:] = 0.0
            self._tau_applied[:] = 0.0
            self._ff[:] = 0.0
            return np.zeros(3)
        tau = self._law(nd, ed, psid)
        X, Y, N = tau.tolist()
        if not (math.isfinite(X) and math.isfinite(Y) and math.isfinite(N)):
            raise FloatingPointError(f"{type(self).__name__} produced a non-finite force {tau}")
        self._ff[:] = wff.step() if wff is not None else 0.0
        self._tau_d[:] = tau
        # estimator input: thrust (tau - ff, until report_applied says otherwise) + ff
        self._tau_applied[:] = tau
        self._saturated = False
        self._have_prev = True
        return tau - self._ff

    def report_applied(self, tau_achieved: Any, saturated: bool) -> None:
        """Tell the controller what the thrust allocation achieved this period.

        Parameters
        ----------
        tau_achieved : array_like, shape (3,)
            Generalized force the thrusters deliver (N, N, N*m); the estimator's
            input for the next prediction.
        saturated : bool
            The allocation hit a thrust limit; with anti-windup on, integral
            components that would increase the unachievable part of the demand are
            frozen for this period (conditional integration).
        """
        tau = _vector3("tau_achieved", tau_achieved)
        if not isinstance(saturated, bool | np.bool_):
            raise ValueError(f"saturated must be a bool, got {saturated!r}")
        # the estimated wind load is a known force on the model (feed-forward)
        self._tau_applied[:] = tau
        self._tau_applied += self._ff
        self._saturated = bool(saturated)

    def _redesign_observer(
        self, estimator: EstimatorParams, wind_feedforward: WindFeedForwardParams | None, dt: float
    ) -> None:
        """New estimator noise model; a changed feed-forward setting starts it afresh."""
        self.estimator.redesign(estimator, dt)
        if (wind_feedforward, dt) != self._ff_setting:
            self.wind_feedforward = make_wind_feedforward(wind_feedforward, self._windage, dt)
            self._ff_setting = (wind_feedforward, dt)

    # -- subclass hooks ----------------------------------------------------------------
    def _law(self, nd: float, ed: float, psid: float) -> np.ndarray:
        raise NotImplementedError

    def _end_of_period(self) -> None:
        raise NotImplementedError

    def _error_ned(self, nd: float, ed: float, psid: float) -> tuple[float, float, float]:
        """``eta_hat - eta_d`` with the heading error wrapped (m, m, rad)."""
        est = self.estimator
        return est._n - nd, est._e - ed, _wrap(est._psi - psid)


class LQGController(ObserverController):
    """Discrete observer-based LQG DP controller with integral action (eq. 33-38).

    Call :meth:`step` once per control period ``params.dt`` with the newest GPS
    and gyro readings (or None), then :meth:`report_applied` with what the thrust
    allocation achieved.  The regulator is ``tau = -K_x [e_b, nu_hat] - K_e z``
    with ``e_b = R(psi_hat)^T (eta_hat - eta_d)`` and ``z`` the integral of e_b,
    advanced with the zero-order-hold augmentation of eq. 36.

    Parameters
    ----------
    M : array_like, shape (3, 3)
        Mass matrix M_RB + M_A, symmetric positive definite.
    D : array_like, shape (3, 3)
        Linear damping.
    params : LQGParams
        Weights and settings.
    windage : object, optional
        The vessel's ``area_frontal_wind``, ``area_lateral_wind`` (m^2) and ``loa`` (m)
        (e.g. :class:`dp_core.vessel.VesselParams`); required when
        ``params.wind_feedforward`` is set.
    """

    def __init__(self, M: Any, D: Any, params: LQGParams, windage: Any = None) -> None:
        if not isinstance(params, LQGParams):
            raise ValueError(f"params must be LQGParams, got {type(params).__name__}")
        super().__init__(M, D, params.estimator, params.dt, params.wind_feedforward, windage)
        self._z = np.zeros(3)  # integral of e_b (m*s, m*s, rad*s)
        self._xu = np.zeros(9)  # [e_b, nu_hat, tau] of the last period
        self._xz = np.zeros(9)  # [e_b, nu_hat, z] regulator input
        self._tau_lp = np.zeros(3)  # state of the command low-pass (N, N, N*m)
        self._reference: ReferenceFilter | None = None
        self._design(params)

    def _design(self, params: LQGParams) -> None:
        K_x, K_e, K, Ad, Bd, Ad_aug, Bd_aug, eig = design_gains(self._M, self._D, params)
        self.params = params
        self._gains = LQGGains(
            K_x=K_x,
            K_e=K_e,
            K=K,
            L=self.estimator.L_steady,
            Ad=Ad,
            Bd=Bd,
            Ad_aug=Ad_aug,
            Bd_aug=Bd_aug,
            closed_loop_eigenvalues=eig,
        )
        self._Kfull = np.hstack([K_x, K_e])
        if params.reference_omega is None:
            self._reference = None
        elif self._reference is None:
            self._reference = ReferenceFilter(params.reference_omega, params.reference_zeta, params.dt)
        else:  # a re-design keeps the reference where it is
            self._reference.redesign(params.reference_omega, params.reference_zeta, params.dt)
        self._Iz = np.hstack([Ad_aug[6:9, 0:6], Bd_aug[6:9, :]])  # z[k+1] - z[k] from [x, tau]
        self._WG = self._Minv @ (-K_e)
        # exact ZOH discretisation of 1 / (T s + 1): y += a (u - y), a = 1 - exp(-dt / T)
        self._lp_alpha = np.array(
            [1.0 if T == 0.0 else -math.expm1(-params.dt / T) for T in params.command_filter_time.tolist()]
        )

    def redesign(self, params: LQGParams) -> None:
        """Recompute all gains for new ``params``; estimate and integral state are kept.

        A changed wind feed-forward setting starts the feed-forward afresh.
        """
        if not isinstance(params, LQGParams):
            raise ValueError(f"params must be LQGParams, got {type(params).__name__}")
        self._redesign_observer(params.estimator, params.wind_feedforward, params.dt)
        self._design(params)

    @property
    def gains(self) -> LQGGains:
        """The current discrete gains."""
        return self._gains

    @property
    def integral_state(self) -> np.ndarray:
        """Integral ``z`` of the body-frame error (m*s, m*s, rad*s)."""
        return self._z.copy()

    @property
    def reference(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Reference-filter output ``(eta_d, eta_d_dot, eta_d_ddot)`` (NED), or None without one."""
        return None if self._reference is None else self._reference.output

    def _law(self, nd: float, ed: float, psid: float) -> np.ndarray:
        est = self.estimator
        c, s = math.cos(est._psi), math.sin(est._psi)
        xz = self._xz
        if self._reference is None:
            vn = ve = rd = 0.0
        else:
            ref = self._reference.step((est._n, est._e, est._psi), (nd, ed, psid))
            nd, ed, psid, vn, ve, rd = ref[0:6].tolist()
        dn, de, dpsi = self._error_ned(nd, ed, psid)
        xz[0:3] = (c * dn + s * de, -s * dn + c * de, dpsi)  # e_b = R(psi_hat)^T (eta_hat - eta_d)
        xz[3:6] = est._s[0:3]
        xz[3:6] -= (c * vn + s * ve, -s * vn + c * ve, rd)  # nu_hat - R^T eta_d_dot
        xz[6:9] = self._z
        self._xu[0:6] = xz[0:6]
        lp = self._tau_lp
        lp += self._lp_alpha * (-(self._Kfull @ xz) - lp)
        return lp.copy()

    def _end_of_period(self) -> None:
        if not self.params.integral:
            return
        xu = self._xu
        xu[6:9] = self._tau_applied
        dz = self._Iz @ xu
        if self._saturated and self.params.anti_windup:
            conditional_integration(dz, self._WG, self._tau_d - self._tau_applied)
        self._z += dz
