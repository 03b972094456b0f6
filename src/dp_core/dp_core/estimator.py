"""Kalman estimator of the DP controllers (thesis eq. 29-32), shared by the LQG and the PID.

The linear model and the filter; the wave model and the parameters, which exist for the
filter, are in :mod:`dp_core.estimator_params` with their YAML reading.

* :func:`linear_model` -- the plant linearised at nu = 0 (eq. 28-29).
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
from collections import deque
from typing import Any

import numpy as np

from dp_core.estimator_params import EstimatorParams
from dp_core.frames import wrap_angle as _wrap
from dp_core.gating import ReferenceGate
from dp_core.kalman_update import fuse, fuse_consider, gain1, gain2, predicted, propagate, symmetrise
from dp_core.lq_design import dlqe, zoh
from dp_core.memo import memoize

__all__ = [
    "START_WINDOW_S",
    "KalmanEstimator",
    "linear_model",
]

#: Before the start, headings older than this (s) before the oldest GPS fix the estimate
#: starts from are dropped: longer than a GPS period, so the order in which two working
#: sensors first report does not matter; far shorter than an outage at start-up.
START_WINDOW_S = 2.0


class _StartWindow:
    """The readings an estimate starts from (:meth:`KalmanEstimator.correct`): the last
    ``n`` GPS fixes and the headings from :data:`START_WINDOW_S` before the oldest of
    them on (with no fix yet, those of the last START_WINDOW_S), one :meth:`add` a cycle."""

    def __init__(self, dt: float) -> None:
        self.late = START_WINDOW_S / dt  # in cycles
        self.clear()

    def clear(self) -> None:
        self.k = 0  # cycles so far
        self.fixes: deque[tuple[float, float, int]] = deque()
        self.headings: deque[tuple[float, float, int]] = deque()

    def add(self, xy: tuple[float, float] | None, psi: float | None, n: int) -> None:
        self.k += 1
        if xy is not None:
            self.fixes.append((xy[0], xy[1], self.k))
            while len(self.fixes) > n:
                self.fixes.popleft()
        if psi is not None:
            self.headings.append((math.cos(psi), math.sin(psi), self.k))
        oldest = self.fixes[0][2] if self.fixes else self.k
        while self.headings and self.headings[0][2] < oldest - self.late:
            self.headings.popleft()

    def ready(self, n: int) -> bool:
        return len(self.fixes) >= n and len(self.headings) > 0

    def means(self) -> tuple[float, float, float]:
        """Mean north, east (m) of the fixes, circular mean heading (rad) of the headings."""
        sn = se = sc = ss = 0.0
        for n_, e_, _ in self.fixes:  # in arrival order
            sn += n_
            se += e_
        for c, s_, _ in self.headings:
            sc += c
            ss += s_
        m = float(len(self.fixes))
        return float(sn / m), float(se / m), math.atan2(ss, sc)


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
# estimator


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
    (:class:`dp_core.estimator_params.WaveModelParams`, Fossen 2011 sec. 11.2) with the measurement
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
        self._window = _StartWindow(dt)  # the readings before the start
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
        self._window.clear()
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
        the thrust balanced on station (:class:`dp_core.estimator_params.DeadReckoningParams`);
        zeros without it."""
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

        Before the estimator is initialised it starts as soon as it holds
        ``params.initial_fixes`` GPS fixes and a heading, at the mean of the last
        ``initial_fixes`` fixes and the circular mean of the headings from
        :data:`START_WINDOW_S` before the oldest of them on (one call a control cycle;
        :class:`_StartWindow`), with zero velocity and bias: a reference that comes up
        minutes after the other starts the estimate on readings of the vessel as it is
        then, not on the mean of minutes of drifting or turning.  A rate is used only
        when the noise model has a ``rate_sigma``; it measures ``r + d/dt eta_w,yaw``
        (the WF yaw rate too).
        """
        if not self.initialised:
            win = self._window
            win.add(xy, psi, self.initial_fixes)
            if win.ready(self.initial_fixes):
                self._n, self._e, psi0 = win.means()
                self._psi = _wrap(psi0)
                self._frame = self._psi
                self._s[:] = 0.0
                self._P = self.P_steady.copy()
                self.initialised = True
                if self.gate is not None:
                    self.gate.started(self.time)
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
