"""LQG dynamic-positioning controller (thesis chapter 3, eq. 28-38).

The pieces, in the order the thesis introduces them:

* :func:`dp_core.estimator.linear_model` -- the plant linearised at nu = 0 (eq. 28-29).
* :func:`table1_eigenvalues` -- the untuned continuous design of thesis Table 1
  (``dp_core.lq_design.lqr`` / ``dp_core.lq_design.lqe`` with Q = R = Qn = Rn = I).
* :class:`LQGParams` -- LQR weights (eq. 31, written by Bryson's rule in
  ``config/controller/lqg.yaml``), integral weight (eq. 36), LQE noise (eq. 32,
  :class:`dp_core.estimator_params.EstimatorParams`), control period and anti-windup switch.
* :class:`LQGController` -- observer-based regulator with integral action
  (eq. 33-38), discretised with a zero-order hold and designed with
  ``dp_core.lq_design.dlqr``; the loop around it (estimator, reference filter, command
  low-pass, feed-forward, anti-windup) is :class:`dp_core.observer.ObserverController`.

Where this departs from the thesis, and why
-------------------------------------------
*Any heading.*  The regulator works in vessel-parallel coordinates: the position
error is rotated into the body frame, ``e_b = R(psi)^T (eta - eta_d)`` with the
heading error wrapped to (-pi, pi]; in those coordinates eq. 29 is the exact
linearisation at nu = 0 for every heading.

*Sign convention.*  python-control returns K for ``u = -K x``; the thesis writes
``K = -lqr(...)`` and ``u = K x``.  Here ``tau = -K_x x - K_e z`` with
``z = integral of e_b dt`` (the thesis integrates ``ybar - y`` = -e, eq. 35, so its
K_e has the other sign; the closed loop is the same).

*Bias states, multi-rate fusion.*  See :mod:`dp_core.estimator`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.config import ConfigError, Section, load_yaml
from dp_core.estimator import linear_model
from dp_core.estimator_params import EstimatorParams, _dof_quantities, _positive
from dp_core.feedforward import WindFeedForwardParams
from dp_core.lq_design import dlqr, lqe, lqr, zoh
from dp_core.memo import memoize
from dp_core.observer import (
    SHARED_KEYS,
    ObserverController,
    check_shared_params,
    conditional_integration,
    hold_in_outage,
    reference_filter_section,
    shared_params_section,
)

__all__ = [
    "LQGController",
    "LQGGains",
    "LQGParams",
    "bryson",
    "design_gains",
    "load_lqg",
    "table1_eigenvalues",
]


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
# the untuned design of Table 1
# ---------------------------------------------------------------------------
def _sorted_eig(e: np.ndarray) -> np.ndarray:
    e = np.asarray(e, dtype=complex)
    return e[np.lexsort((e.imag, e.real))]


def table1_eigenvalues(M: Any, D: Any) -> dict[str, np.ndarray]:
    """Eigenvalues of thesis Table 1: plant, and untuned regulator and estimator.

    Continuous design with Q = I (6x6), R = I (3x3) for ``dp_core.lq_design.lqr`` and
    Qn = I, Rn = I for ``dp_core.lq_design.lqe``.  As in eq. 32 (Qn = B_w B_w'), the process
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
    K, _, _ = lqr(A, B, np.eye(6), np.eye(3))
    L, _, _ = lqe(A, B, C, np.eye(3), np.eye(3))
    return {
        "plant": _sorted_eig(np.linalg.eigvals(A)),
        "regulator": _sorted_eig(np.linalg.eigvals(A - B @ K)),
        "estimator": _sorted_eig(np.linalg.eigvals(A - L @ C)),
    }


# ---------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------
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
    heading_error_limit : float or None
        Limit (rad) of the heading error the law acts on (None = none; shared with the
        other controller, :func:`dp_core.observer.heading_error_limit_section`).
    yaw_moment_limit : float or None
        Limit (N*m) of the yaw moment of the law's feedback, its integral excluded (None =
        none; shared, :func:`dp_core.observer.yaw_moment_limit_section`).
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
    heading_error_limit: float | None = None
    yaw_moment_limit: float | None = None
    reference_omega: Any = None
    reference_zeta: Any = None

    def __post_init__(self) -> None:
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
        check_shared_params(self)

    @classmethod
    def from_section(cls, sec: Section) -> LQGParams:
        """Read the LQG mapping (layout of ``config/controller/lqg.yaml``).

        The regulator weights are given as Bryson limits: ``max_error``,
        ``max_velocity``, ``max_force`` and ``integral_time`` per DOF, giving
        ``Q = 1/max^2``, ``R = 1/max_force^2`` and
        ``Qi = 1/(max_error * integral_time)^2``.
        """
        sec.reject_unknown(SHARED_KEYS | {"regulator", "reference_filter"})
        reg = sec.section("regulator")
        reg.reject_unknown({"max_error", "max_velocity", "max_force", "integral_time"})
        max_error = _dof_quantities(reg, "max_error", ("length", "length", "angle"))
        max_velocity = _dof_quantities(reg, "max_velocity", ("speed", "speed", "angular_rate"))
        max_force = _dof_quantities(reg, "max_force", ("force", "force", "moment"))
        integral_time = _dof_quantities(reg, "integral_time", ("time", "time", "time"))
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
                reference_omega=ref_omega,
                reference_zeta=ref_zeta,
                **shared_params_section(sec),
            )
        except ConfigError:
            raise
        except ValueError as exc:  # a cross-field check the per-key bounds did not catch
            raise sec.error("regulator", str(exc)) from None


def load_lqg(path: str | Path) -> LQGParams:
    """Load :class:`LQGParams` from a YAML file such as ``config/controller/lqg.yaml``."""
    return LQGParams.from_section(load_yaml(path))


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
        Steady-state predictor gain from ``dp_core.lq_design.dlqe`` (estimator with bias
        states and, n = 15, WF states; GPS and heading every period, without the rate of
        turn); the running filter starts from its covariance.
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


@memoize
def design_gains(M: Any, D: Any, params: LQGParams) -> tuple[np.ndarray, ...]:
    """Discrete regulator design: ZOH plant and augmentation, ``dp_core.lq_design.dlqr``.

    Returns ``(K_x, K_e, K, Ad, Bd, Ad_aug, Bd_aug, eig)`` where ``eig`` are the
    closed-loop eigenvalues of the design actually used (augmented if
    ``params.integral``).
    """
    A, B, C = linear_model(M, D)
    dt = params.dt
    Ad, Bd = zoh(A, B, dt)
    K, _, eig = dlqr(Ad, Bd, np.diag(params.Q), np.diag(params.R))
    # eq. 36 with z_dot = +e_b (the thesis integrates ybar - y = -e_b)
    A_aug = np.block([[A, np.zeros((6, 3))], [C, np.zeros((3, 3))]])
    B_aug = np.vstack([B, np.zeros((3, 3))])
    Ad_aug, Bd_aug = zoh(A_aug, B_aug, dt)
    if params.integral:
        Q_aug = np.diag(np.concatenate([params.Q, params.Qi]))
        K_aug, _, eig = dlqr(Ad_aug, Bd_aug, Q_aug, np.diag(params.R))
        K_x, K_e = np.asarray(K_aug[:, :6]), np.asarray(K_aug[:, 6:])
    else:
        K_x, K_e = np.asarray(K), np.zeros((3, 3))
    return K_x, K_e, np.asarray(K), Ad, Bd, Ad_aug, Bd_aug, np.asarray(eig)


class LQGController(ObserverController):
    """Discrete observer-based LQG DP controller with integral action (eq. 33-38).

    The regulator is ``tau = -K_x [e_b, nu_hat - R^T eta_d_dot] - K_e z`` with
    ``e_b = R(psi_hat)^T (eta_hat - eta_d)`` and ``z`` the integral of e_b,
    advanced with the zero-order-hold augmentation of eq. 36.  Interface: see
    :class:`dp_core.observer.ObserverController`.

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
        (e.g. :class:`dp_core.vessel_params.VesselParams`); required when
        ``params.wind_feedforward`` is set.
    """

    PARAMS = LQGParams

    def __init__(self, M: Any, D: Any, params: LQGParams, windage: Any = None) -> None:
        self._xu = np.zeros(9)  # [e_b, nu_hat, tau] of the last period
        self._xz = np.zeros(9)  # [e_b, nu_hat, z] regulator input
        super().__init__(M, D, params, windage)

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
        self._set_reference(params.reference_omega, params.reference_zeta, params.dt)
        self._set_command_filter(params.command_filter_time, params.dt)
        self._Iz = np.hstack([Ad_aug[6:9, 0:6], Bd_aug[6:9, :]])  # z[k+1] - z[k] from [x, tau]
        self._WG = self._Minv @ (-K_e)

    @property
    def position_gain(self) -> np.ndarray:
        """``K_x[:, :3]``: the regulator's feedback on the body-frame pose error."""
        return self._gains.K_x[:, :3].copy()

    def _law(self, nd: float, ed: float, psid: float, vn: float, ve: float, rd: float) -> np.ndarray:
        est = self.estimator
        c, s = math.cos(est._psi), math.sin(est._psi)
        xz = self._xz
        dn, de, dpsi = self._error_ned(nd, ed, psid)
        xz[0:3] = (c * dn + s * de, -s * dn + c * de, dpsi)  # e_b = R(psi_hat)^T (eta_hat - eta_d)
        xz[3:6] = est._s[0:3]
        xz[3:6] -= (c * vn + s * ve, -s * vn + c * ve, rd)  # nu_hat - R^T eta_d_dot
        xz[6:9] = self._z
        self._xu[0:6] = xz[0:6]
        return self._limit_feedback_moment(-(self._Kfull @ xz), self._Kfull[2, 6:9], xz[6:9])

    def _integral_for(self, tau: np.ndarray) -> None:
        # tau = -K_e z at zero error (least squares: K_e is singular without integral action)
        K_e = self._gains.K_e
        if np.any(K_e):
            self._z[:] = np.linalg.lstsq(-K_e, tau, rcond=None)[0]

    def _end_of_period(self) -> None:
        if not self.params.integral:
            return
        xu = self._xu
        xu[6:9] = self._tau_applied
        dz = self._Iz @ xu
        if self._saturated and self.params.anti_windup:
            conditional_integration(dz, self._WG, self._tau_d - self._tau_applied)
        self._hold_against_cut(dz)
        hold_in_outage(dz, self.estimator.outage)
        if self._free_heading:
            dz[2] = 0.0
        self._z += dz

    def _turn_integral(self, dpsi: float) -> None:
        # body-frame integral: a NED-fixed vector seen from a frame turned by dpsi
        c, s = math.cos(dpsi), math.sin(dpsi)
        z0, z1 = float(self._z[0]), float(self._z[1])
        self._z[0], self._z[1] = c * z0 + s * z1, -s * z0 + c * z1
