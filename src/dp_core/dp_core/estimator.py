"""Kalman estimator of the DP controllers (thesis eq. 29-32), shared by the LQG and the PID.

About 620 lines: the linear model, the wave model and the parameters exist for the
filter and are read only by it.

* :func:`linear_model` -- the plant linearised at nu = 0 (eq. 28-29).
* :class:`WaveModelParams` -- Fossen's linear wave-frequency motion model (wave filtering).
* :class:`EstimatorParams` -- process and measurement noise (eq. 30, 32), bias states,
  start-up, rate of turn; the ``estimator:`` section of the controller files.
* :class:`KalmanEstimator` -- the discrete multi-rate filter.

*Estimator with a bias state.*  The thesis integrates the measured error
(eq. 35, ``e = ybar - y``).  With GPS at 1 Hz, gyro at 10 Hz and control at
10 Hz there is no measurement at most control steps, so the integrator acts
on the estimated error.  A Kalman filter of eq. 29 alone is biased under a
constant environmental force (in continuous-time terms its steady-state position
error is ``(D L_1 + M L_2)^-1 d``), and integral action on a biased estimate leaves
the real vessel off its set point.  The estimator therefore carries three slowly
varying force states (a random-walk "bias" as in DP observers, Fossen 2011 ch. 11),
which makes the estimate unbiased under constant loads.

*Multi-rate fusion.*  A covariance-propagating (time-varying) Kalman filter,
started from the steady-state covariance that ``dp_core.lq_design.dlqe`` returns for the
discretised model.  Fixed steady-state gains per measurement subset would each be
designed as if that subset arrived at every control step, which gives the 1 Hz
GPS too little weight; the optimal filter for 1 Hz GPS and 10 Hz gyro is
periodic, and during a sensor dropout the uncertainty should grow so that the
first fix afterwards is trusted more.  The propagating filter does both.

*Any heading.*  Eq. 29 writes eta_dot = nu, which is the kinematics only at
heading 0; the estimator propagates the NED position with ``R(psi_hat)`` times the
body-frame displacement of the linear model, which is the exact linearisation at
nu = 0 for every heading.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.config import Section, load_yaml
from dp_core.frames import wrap_angle as _wrap
from dp_core.gating import ReferenceGate
from dp_core.kalman_update import fuse, fuse_consider, gain1, gain2, predicted, propagate, symmetrise
from dp_core.lq_design import dlqe, zoh
from dp_core.memo import memoize

__all__ = [
    "DeadReckoningParams",
    "EstimatorParams",
    "KalmanEstimator",
    "WaveModelParams",
    "estimator_section",
    "linear_model",
]

DOF = ("surge", "sway", "yaw")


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


# ---------------------------------------------------------------------------
# linear model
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

    The rest of the outage handling keys on the same :attr:`KalmanEstimator.outage`:
    while the GPS is out, headings and rates correct only the yaw states (a consider
    update, :func:`dp_core.kalman_update.fuse_consider`); the controllers hold the
    integral of the axes in outage (:func:`dp_core.observer.hold_in_outage`); and while
    the reference is re-acquired (:attr:`KalmanEstimator.reacquiring`) the set-point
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


# ---------------------------------------------------------------------------
# estimator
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


@memoize
def _filter_design(M: np.ndarray, D: np.ndarray, params: EstimatorParams, dt: float) -> tuple:
    """ZOH model, noise matrices and the ``dp_core.lq_design.dlqe`` steady state of the filter.

    Returns ``(Phi, Gamma, C, G, Qn, L, P, A_w)`` (``A_w`` None without the wave model);
    pure in its arguments, computed once per distinct design (:mod:`dp_core.memo`).
    """
    A6, B6, _ = linear_model(M, D)
    Minv = np.linalg.inv(M)
    wave = params.wave_model
    nw = 0 if wave is None else 6
    n = 9 + nw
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
    Phi, Gam_all = zoh(A, B, dt)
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
    L, P, _ = dlqe(Phi, G, C, Qn, Rn)
    return Phi, Gam, C, G, Qn, L, P, (None if wave is None else A_w)


def _warm_kernels(n: int, H2: np.ndarray, H1: np.ndarray, Fs: np.ndarray) -> None:
    """Compile (or load) the update kernels on scratch arrays: a controller node's first
    cycle is then as fast as the rest."""
    P, PHt2, K2, PHt1, K1, dx = (
        np.eye(n),
        np.zeros((n, 2)),
        np.zeros((n, 2)),
        np.zeros((n, 1)),
        np.zeros(n),
        np.zeros(n),
    )
    s = np.zeros(n)
    gain2(P, H2, 1.0, 0.0, 1.0, 0.0, 0.0, PHt2, K2, dx)
    fuse(P, K2, PHt2, s, dx, 1.0)
    gain1(P, H1, 1.0, 0.0, PHt1, K1, dx)
    fuse(P, K1, PHt1, s, dx, 1.0)
    predicted(H1, s)
    symmetrise(P)
    propagate(np.eye(n), 1.0, 0.0, P, np.zeros((n, n)), np.zeros((n, n)), Fs, s, np.zeros(n))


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

    discretised with a zero-order hold (``dp_core.lq_design.zoh``).  The bias
    is carried as the acceleration ``a_b = M^-1 b`` so that the covariance is
    well scaled.  The covariance starts from the steady-state solution of
    ``dp_core.lq_design.dlqe`` (all three measurements every step) and is then propagated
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
    gate : ReferenceGate or None, optional
        Innovation gating, freeze detection and bounded re-acquisition of the GPS and
        heading (:mod:`dp_core.gating`); default a gate with its default settings,
        None = every reading fused as it comes.
    """

    def __init__(
        self, M: Any, D: Any, params: EstimatorParams, dt: float, gate: ReferenceGate | None = ...
    ) -> None:
        self._M, self._D = _check_plant(M, D)
        self._design(params, dt)
        self.gate: ReferenceGate | None = ReferenceGate() if gate is ... else gate
        self.initial_fixes = params.initial_fixes  # fixes averaged at the start (take_over: 1)
        self.time = 0.0  # filter time since the start (s): predictions times dt
        self._P = self.P_steady.copy()
        self._n = self._e = self._psi = 0.0  # eta_hat (NED, m, m, rad)
        self._s = np.zeros(self._n_states)  # [nu_hat (3), a_b (3), xi (0 or 6), tau_applied (3)]
        # sums before the start: [north, east, fixes, cos psi, sin psi, headings]
        self._pending = np.zeros(6)
        self.initialised = False
        self._reset_dead_reckoning()

    # -- design ----------------------------------------------------------------
    def _design(self, params: EstimatorParams, dt: float) -> None:
        if not isinstance(params, EstimatorParams):
            raise ValueError(f"params must be EstimatorParams, got {type(params).__name__}")
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be finite and > 0 s, got {dt}")
        wave = params.wave_model
        nw = 0 if wave is None else 6
        n = 9 + nw
        if getattr(self, "_n_states", n) != n:
            raise ValueError("redesign cannot switch the wave model on or off (state dimension changes)")
        Phi, Gam, C, G, Qn, L, P, A_w = _filter_design(self._M, self._D, params, dt)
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
        self._work, self._new = np.zeros((n, n)), np.zeros(n)
        self._sig2 = (float(params.sigma[0]) ** 2, float(params.sigma[1]) ** 2, float(params.sigma[2]) ** 2)
        # rate of turn: r plus the WF yaw rate d/dt xi2 = -w0^2 xi1 - 2 zeta w0 xi2 (noise-free part)
        h = np.zeros(n)
        h[5] = 1.0
        if wave is not None:
            h[9:] = A_w[5]
        # measurement rows in x = [p, nu, a_b, xi] and work arrays of dp_core.kalman_update
        self._H_gps = np.zeros((2, n))
        self._H_gps[0, 0] = self._H_gps[1, 1] = 1.0
        self._H_heading = np.zeros((1, n))
        self._H_heading[0, 2] = 1.0
        if wave is not None:  # y = p + eta_w: the WF position states xi2 (9 + 3 .. 9 + 5)
            self._H_gps[0, 12] = self._H_gps[1, 13] = 1.0
            self._H_heading[0, 14] = 1.0
        self._H_rate = h[None, :].copy()
        self._PHt2, self._K2 = np.zeros((n, 2)), np.zeros((n, 2))
        self._PHt1, self._K1 = np.zeros((n, 1)), np.zeros(n)
        self._dx = np.zeros(n)
        self._Minv = np.linalg.inv(self._M)
        self._dr = params.dead_reckoning
        if self._dr is not None:  # the force-balance low-pass's weight per period
            self._balance_alpha = 1.0 - math.exp(-dt / self._dr.balance_time)
        # the yaw states (heading, r, yaw bias, yaw WF states): what a heading corrects
        # while the GPS is in outage
        self._keep_yaw = np.zeros(n)
        self._keep_yaw[[2, 5, 8] + ([11, 14] if wave is not None else [])] = 1.0
        _warm_kernels(n, self._H_gps, self._H_heading, self._Fs)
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
        self._reset_dead_reckoning()

    @property
    def outage_age(self) -> tuple[float, float]:
        """Filter time (s) since the last fused GPS fix and heading (0 before the start)."""
        return self._since[0], self._since[1]

    @property
    def outage(self) -> tuple[bool, bool]:
        """Whether the GPS and the heading are in outage (no fused fix for
        ``dead_reckoning.outage_after``); always False without dead reckoning."""
        dr = self._dr
        if dr is None:
            return False, False
        return self._since[0] >= dr.outage_after, self._since[1] >= dr.outage_after

    @property
    def reacquiring(self) -> tuple[bool, bool]:
        """GPS and heading being re-acquired: from the first fix fused after an outage
        until a fix is fused without the gate bounding its step (:mod:`dp_core.gating`)."""
        return self._reacq[0], self._reacq[1]

    @property
    def force_balance(self) -> np.ndarray:
        """Low-passed ``-tau`` (3,) (N, N, N*m, body frame): the mean environmental force
        the thrust balanced on station (:class:`DeadReckoningParams`); zeros without it."""
        return np.array(self._balance)

    # -- dead reckoning (DeadReckoningParams) ------------------------------------------
    def _reset_dead_reckoning(self) -> None:
        self._since = [0.0, 0.0]  # filter time since the last fused GPS fix, heading
        self._anchored = [False, False]  # bias re-anchored in the current outage
        self._reacq = [False, False]  # re-acquiring: the corrections still bounded
        self._balance = [0.0, 0.0, 0.0]  # low-passed -tau (N, N, N*m)
        self._balance_weight = 0.0  # sum of the low-pass weights so far (unbiased start)

    def _dead_reckoning(self, tau: np.ndarray) -> None:
        # tau: the period's applied force; floats, not arrays: this runs every period
        dr = self._dr
        a = self._balance_alpha
        w = self._balance_weight
        self._balance_weight = w = w + a * (1.0 - w)
        c = a / w  # bias-corrected exponential mean of b = -tau (the model at rest)
        t = tau.tolist()
        bal = self._balance
        since = self._since
        for k, idx in ((0, (0, 1)), (1, (2,))):
            since[k] += self.dt
            if since[k] < dr.outage_after:
                for i in idx:
                    bal[i] -= c * (t[i] + bal[i])
            elif not self._anchored[k]:  # the outage starts: the bias to the balance
                # (the balance stays frozen on this axis: there tau answers the model)
                b = self._M @ self._s[3:6]
                for i in idx:
                    b[i] = bal[i]
                self._s[3:6] = self._Minv @ b
                self._anchored[k] = True

    def _fused(self, k: int, scale: float) -> None:
        # scale: the gate's step factor of the correction (< 1: the step was bounded)
        if self._anchored[k]:
            self._reacq[k] = True  # the first fix after an outage
        if self._reacq[k] and scale >= 1.0:
            self._reacq[k] = False
        self._since[k] = 0.0
        self._anchored[k] = False

    # -- filter --------------------------------------------------------------------
    def predict(self, tau: np.ndarray) -> None:
        """Propagate one period with the force ``tau`` (3,) applied over it (ZOH)."""
        if not self.initialised:
            return
        s = self._s
        n = self._n_states
        s[n - 3 :] = tau
        if self._dr is not None:
            self._dead_reckoning(s[n - 3 :])
        # new = Fs s: body-aligned displacement, new nu, new a_b, new xi; the frame
        # rotation of the covariance since the last step folded into F = Phi J
        da = self._psi - self._frame
        new = self._new
        propagate(self._F, math.cos(da), math.sin(da), self._P, self.Qd, self._work, self._Fs, s, new)
        dn, de, dpsi = new[0:3].tolist()
        self.time += self.dt
        if self.gate is not None:
            self.gate.new_cycle()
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
            if acc[2] >= self.initial_fixes and acc[5] > 0.0:
                self._n, self._e = float(acc[0] / acc[2]), float(acc[1] / acc[2])
                self._psi = _wrap(math.atan2(acc[4], acc[3]))
                self._frame = self._psi
                self._s[:] = 0.0
                self._P = self.P_steady.copy()
                self.initialised = True
            return
        if xy is None and psi is None and rate is None:
            return
        P = self._P  # updated in place (dp_core.kalman_update)
        gate = self.gate
        dx = self._dx
        if xy is not None:
            c, sn = math.cos(self._frame), math.sin(self._frame)
            inn_n, inn_e = xy[0] - self._n, xy[1] - self._e
            i0, i1 = c * inn_n + sn * inn_e, -sn * inn_n + c * inn_e
            if self._nw:  # y = p + eta_w
                i0 -= self._s[9]
                i1 -= self._s[10]
            s2n, s2e, _ = self._sig2
            r00 = c * c * s2n + sn * sn * s2e
            r11 = sn * sn * s2n + c * c * s2e
            r01 = c * sn * (s2e - s2n)
            PHt, K = self._PHt2, self._K2
            d2 = gain2(P, self._H_gps, r00, r01, r11, i0, i1, PHt, K, dx)
            # dp_core.gating: frozen output, Mahalanobis gate (d2 = i' S^-1 i), bounded step
            if gate is None or (not gate.frozen("gps", xy) and gate.accept("gps", d2, self.time)):
                k = 1.0 if gate is None else gate.step_scale("gps", math.hypot(dx[0], dx[1]))
                self._move(fuse(P, K, PHt, self._s, dx, k), c, sn)
                if self._dr is not None:
                    self._fused(0, k)
        if psi is not None:
            if self._nw:
                inn = _wrap(psi - self._psi - self._s[11])
            else:
                inn = _wrap(psi - self._psi)
            PHt, K = self._PHt1, self._K1
            d2 = gain1(P, self._H_heading, self._sig2[2], inn, PHt, K, dx)
            if gate is None or (not gate.frozen("heading", (psi,)) and gate.accept("heading", d2, self.time)):
                k = 1.0
                if gate is not None:  # bounded in heading and in the position it moves too
                    k = min(
                        gate.step_scale("heading", abs(dx[2])),
                        gate.step_scale("gps", math.hypot(dx[0], dx[1])),
                    )
                self._fuse1(P, K, PHt, self._H_heading, self._sig2[2], dx, k)
                if self._dr is not None:
                    self._fused(1, k)
        if rate is not None and self.params.rate_sigma is not None:
            inn = rate - predicted(self._H_rate, self._s)
            PHt, K = self._PHt1, self._K1
            gain1(P, self._H_rate, self.params.rate_sigma**2, inn, PHt, K, dx)
            k = 1.0 if gate is None else gate.step_scale("gps", math.hypot(dx[0], dx[1]))
            self._fuse1(P, K, PHt, self._H_rate, self.params.rate_sigma**2, dx, k)
        symmetrise(P)

    def _fuse1(
        self, P: np.ndarray, K: np.ndarray, PHt: np.ndarray, H: np.ndarray, r: float, dx: np.ndarray, k: float
    ) -> None:
        # a heading or rate correction; with the GPS in outage it corrects the yaw states only
        # (Schmidt-Kalman, dp_core.kalman_update.fuse_consider): through the model's sway-yaw
        # coupling a 2 deg noisy heading would otherwise walk a position no fix anchors
        if self.outage[0]:
            d = fuse_consider(P, K, PHt, H, np.array([[r]]), self._s, dx, k, self._keep_yaw)
        else:
            d = fuse(P, K, PHt, self._s, dx, k)
        self._move(d, math.cos(self._frame), math.sin(self._frame))

    def _move(self, d: tuple[float, float, float], c: float, sn: float) -> None:
        """Add a heading-aligned correction ``d`` (north, east, heading) to eta_hat in NED."""
        d0, d1, d2 = d
        self._n += c * d0 - sn * d1
        self._e += sn * d0 + c * d1
        self._psi = _wrap(self._psi + d2)
