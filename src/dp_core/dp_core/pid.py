"""Baseline nonlinear MIMO PID DP controller (Fossen 2011, section 12.2).

The comparison the thesis proposes as further work (chapter 4).  Same interface
as :class:`dp_core.lqg.LQGController`: ``step(gps, gyro, setpoint) -> tau_d``,
``report_applied(tau_achieved, saturated)``, ``.estimate``, ``redesign(params)``,
and the same loop (:class:`dp_core.observer.ObserverController`: Kalman estimator,
reference filter, optional command low-pass, wind feed-forward, anti-windup), so
the two controllers differ only in the control law.

Control law (nonlinear MIMO PID, error in NED)::

    e     = eta_hat - eta_d                  (heading wrapped to (-pi, pi])
    e_dot = R(psi_hat) nu_hat - eta_d_dot
    z     = integral of e dt                 (NED: an earth-fixed load, e.g. a
                                              current, stays put when the vessel turns)
    tau   = -R(psi_hat)^T (Kp' e + Kd' e_dot + Ki' z),  X' = R(psi_hat) X R(psi_hat)^T
          = -(Kp e_b + Kd (nu_hat - R^T eta_d_dot) + Ki R^T z)

with body-frame gains from pole placement on the mass-damper(-spring) model
``M e_b_ddot + (D + Kd) e_b_dot + Kp e_b = 0`` (no restoring force in DP)::

    Kp = M Omega^2,   Kd = 2 M Z Omega - D,   Ki = Kp T_i^-1
    omega_n = omega_b / sqrt(1 - 2 zeta^2 + sqrt(4 zeta^4 - 4 zeta^2 + 2))

so that on the linear model each DOF has ``s^2 + 2 zeta omega_n s + omega_n^2``
(Fossen's rule of thumb for the integral: ``1/T_i ~ omega_n / 10``).  eta_d
and its derivative come from a third-order reference filter (Fossen 2011,
section 10.2.1), a first-order low-pass in cascade with a mass-damper-spring::

    eta_d / r = omega^3 / ((s + omega)(s^2 + 2 zeta omega s + omega^2))

discretised with a zero-order hold and started at the first estimate, so a new
set point is approached smoothly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dp_core.config import ConfigError, Section, load_yaml
from dp_core.estimator import _check_plant
from dp_core.estimator_params import EstimatorParams, _dof_quantities, _positive
from dp_core.feedforward import WindFeedForwardParams
from dp_core.observer import (
    SHARED_KEYS,
    ObserverController,
    check_shared_params,
    conditional_integration,
    hold_in_outage,
    reference_filter_section,
    shared_params_section,
)
from dp_core.reference import reference_filter

__all__ = [
    "PIDController",
    "PIDGains",
    "PIDParams",
    "load_pid",
    "natural_frequency",
    "pid_gains",
    "reference_filter",
]


def natural_frequency(bandwidth: Any, zeta: Any) -> np.ndarray:
    """Natural frequency of a second-order loop with closed-loop bandwidth ``bandwidth``.

    ``omega_n = omega_b / sqrt(1 - 2 zeta^2 + sqrt(4 zeta^4 - 4 zeta^2 + 2))``
    (Fossen 2011, section 12.2), the omega_n for which
    ``|omega_n^2 / ((j w)^2 + 2 zeta omega_n j w + omega_n^2)| = 1/sqrt(2)`` at
    ``w = omega_b``.

    Parameters
    ----------
    bandwidth : array_like
        Closed-loop bandwidth omega_b (rad/s), > 0.
    zeta : array_like
        Relative damping ratio, > 0.
    """
    wb = np.asarray(bandwidth, dtype=float)
    z = np.asarray(zeta, dtype=float)
    if np.any(~np.isfinite(wb)) or np.any(wb <= 0) or np.any(~np.isfinite(z)) or np.any(z <= 0):
        raise ValueError(f"bandwidth and zeta must be finite and > 0, got {wb}, {z}")
    return wb / np.sqrt(1.0 - 2.0 * z**2 + np.sqrt(4.0 * z**4 - 4.0 * z**2 + 2.0))


def pid_gains(
    M: Any, D: Any, omega_n: Any, zeta: Any, integral_time: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Body-frame PID gains by pole placement (Fossen 2011, section 12.2).

    Parameters
    ----------
    M, D : array_like, shape (3, 3)
        Mass matrix M_RB + M_A and linear damping.
    omega_n, zeta, integral_time : array_like, shape (3,)
        Natural frequency (rad/s), relative damping and integral time (s) per DOF.

    Returns
    -------
    Kp, Kd, Ki : numpy.ndarray, shape (3, 3)
        ``M Omega^2``, ``2 M Z Omega - D``, ``Kp diag(1/T_i)``.
    """
    M, D = _check_plant(M, D)
    wn = _positive("omega_n", omega_n, (3,))
    z = _positive("zeta", zeta, (3,))
    ti = _positive("integral_time", integral_time, (3,))
    Kp = M @ np.diag(wn**2)
    Kd = 2.0 * M @ np.diag(z * wn) - D
    Ki = Kp @ np.diag(1.0 / ti)
    return Kp, Kd, Ki


@dataclass(frozen=True)
class PIDParams:
    """Tuning of the PID controller (see ``config/controller/pid.yaml``).

    Attributes
    ----------
    bandwidth : numpy.ndarray, shape (3,)
        Closed-loop bandwidth omega_b per DOF [surge, sway, yaw] (rad/s).
    zeta : numpy.ndarray, shape (3,)
        Relative damping ratio per DOF.
    integral_time : numpy.ndarray, shape (3,)
        Integral time T_i per DOF (s), Ki = Kp / T_i.
    ref_omega : numpy.ndarray, shape (3,)
        Reference-filter natural frequency per DOF (rad/s).
    ref_zeta : numpy.ndarray, shape (3,)
        Reference-filter relative damping per DOF.
    estimator : EstimatorParams
        Noise model of the shared Kalman estimator.
    integral : bool
        Use integral action.
    dt : float
        Control period (s).
    anti_windup : bool
        Conditional integration while the thrusters saturate.
    heading_error_limit : float or None
        Limit (rad) of the heading error the law acts on (None = none; shared with the
        other controller, :func:`dp_core.observer.heading_error_limit_section`).
    yaw_moment_limit : float or None
        Limit (N*m) of the yaw moment of the law's feedback, its integral excluded (None =
        none; shared, :func:`dp_core.observer.yaw_moment_limit_section`).
    wind_feedforward : WindFeedForwardParams or None
        The same wind feed-forward as the LQG's (:mod:`dp_core.feedforward`); None = off.
    command_filter_time : numpy.ndarray, shape (3,)
        Time constants (s) of the command low-pass on [X, Y, N], 0 = off
        (:mod:`dp_core.observer`).
    """

    bandwidth: np.ndarray
    zeta: np.ndarray
    integral_time: np.ndarray
    ref_omega: np.ndarray
    ref_zeta: np.ndarray
    estimator: EstimatorParams
    integral: bool = True
    dt: float = 0.1
    anti_windup: bool = True
    wind_feedforward: WindFeedForwardParams | None = None
    heading_error_limit: float | None = None
    yaw_moment_limit: float | None = None
    command_filter_time: Any = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("bandwidth", "zeta", "integral_time", "ref_omega", "ref_zeta"):
            object.__setattr__(self, name, _positive(name, getattr(self, name), (3,)))
        check_shared_params(self)

    @property
    def omega_n(self) -> np.ndarray:
        """Natural frequency per DOF from the bandwidth and damping (rad/s)."""
        return natural_frequency(self.bandwidth, self.zeta)

    @classmethod
    def from_section(cls, sec: Section) -> PIDParams:
        """Read the PID mapping (layout of ``config/controller/pid.yaml``)."""
        sec.reject_unknown(SHARED_KEYS | {"pid", "reference_filter"})
        pid = sec.section("pid")
        pid.reject_unknown({"bandwidth", "zeta", "integral_time"})
        ref_omega, ref_zeta = reference_filter_section(sec.section("reference_filter"))
        rate3, num3 = ("angular_rate",) * 3, ("dimensionless",) * 3
        try:
            return cls(
                bandwidth=_dof_quantities(pid, "bandwidth", rate3),
                zeta=_dof_quantities(pid, "zeta", num3),
                integral_time=_dof_quantities(pid, "integral_time", ("time",) * 3),
                ref_omega=ref_omega,
                ref_zeta=ref_zeta,
                **shared_params_section(sec),
            )
        except ConfigError:
            raise
        except ValueError as exc:
            raise sec.error("pid", str(exc)) from None


def load_pid(path: str | Path) -> PIDParams:
    """Load :class:`PIDParams` from a YAML file such as ``config/controller/pid.yaml``."""
    return PIDParams.from_section(load_yaml(path))


@dataclass(frozen=True)
class PIDGains:
    """Body-frame PID gains (``tau = -(Kp e_b + Kd e_b_dot + Ki R^T z)``), each (3, 3)."""

    Kp: np.ndarray
    Kd: np.ndarray
    Ki: np.ndarray
    omega_n: np.ndarray


class PIDController(ObserverController):
    """Nonlinear MIMO PID DP controller with reference filter and anti-windup.

    Parameters
    ----------
    M : array_like, shape (3, 3)
        Mass matrix M_RB + M_A, symmetric positive definite.
    D : array_like, shape (3, 3)
        Linear damping.
    params : PIDParams
        Tuning.
    windage : object, optional
        The vessel's windage (``area_frontal_wind``, ``area_lateral_wind``, ``loa``),
        required when ``params.wind_feedforward`` is set.
    """

    PARAMS = PIDParams

    def __init__(self, M: Any, D: Any, params: PIDParams, windage: Any = None) -> None:
        self._e = np.zeros(3)  # NED error of the last period
        self._x = np.zeros(9)  # [e_b, e_b_dot, R^T z] control-law input
        super().__init__(M, D, params, windage)  # self._z: integral of the NED error

    def _design(self, params: PIDParams) -> None:
        wn = params.omega_n
        Kp, Kd, Ki = pid_gains(self._M, self._D, wn, params.zeta, params.integral_time)
        self.params = params
        self._gains = PIDGains(Kp=Kp, Kd=Kd, Ki=Ki, omega_n=wn)
        self._set_reference(params.ref_omega, params.ref_zeta, params.dt)
        self._set_command_filter(params.command_filter_time, params.dt)
        self._K = np.hstack([Kp, Kd, Ki])

    @property
    def position_gain(self) -> np.ndarray:
        """``Kp``: the proportional feedback on the body-frame pose error."""
        return self._gains.Kp.copy()

    def _law(self, xd: float, yd: float, pd: float, vxd: float, vyd: float, rd: float) -> np.ndarray:
        est = self.estimator
        en, ee, epsi = self._error_ned(xd, yd, pd)
        self._e[:] = (en, ee, epsi)
        c, s = math.cos(est._psi), math.sin(est._psi)
        u, v, r = est._s[0:3].tolist()
        zn, ze, zp = self._z.tolist()
        x = self._x
        x[:] = (
            c * en + s * ee,  # e_b = R^T e
            -s * en + c * ee,
            epsi,
            u - (c * vxd + s * vyd),  # e_b_dot = nu_hat - R^T eta_d_dot
            v - (-s * vxd + c * vyd),
            r - rd,
            c * zn + s * ze,  # R^T z
            -s * zn + c * ze,
            zp,
        )
        return self._limit_feedback_moment(-(self._K @ x), self._K[2, 6:9], x[6:9])

    def _end_of_period(self) -> None:
        if not self.params.integral:
            return
        dz = self.params.dt * self._e
        if self._saturated and self.params.anti_windup:
            # d tau / d z = -Ki R(psi)^T
            psi = self.estimator._psi
            c, s = math.cos(psi), math.sin(psi)
            Rt = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
            conditional_integration(dz, self._Minv @ (-self._gains.Ki @ Rt), self._tau_d - self._tau_applied)
        self._hold_against_cut(dz)
        hold_in_outage(dz, self.estimator.outage)
        if self._free_heading:
            dz[2] = 0.0
        self._z += dz
