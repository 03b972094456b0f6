"""Set-point reference filter shared by the DP controllers (Fossen 2011, sec. 10.2.1).

A step in the set point (a new position or heading on ``/dp/setpoint``, or the
offset start of thesis experiment 2) is turned into a smooth, critically damped
trajectory ``eta_d(t)`` with its rate ``eta_d_dot``.  The regulator then acts on the
error to that trajectory, so its gains can be chosen for disturbance rejection
without the step response overshooting through the thrusters' slew and rate limits.
Once the reference has reached a fixed set point it stays there: station keeping is
unchanged by the filter.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dp_core.frames import wrap_angle
from dp_core.lq_design import zoh

__all__ = ["ReferenceFilter", "reference_filter"]


def reference_filter(omega: float, zeta: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold third-order reference filter of one DOF (Fossen 2011, 10.2.1).

    State ``[x_d, x_d_dot, x_d_ddot]``, input the set point r::

        x_d''' = omega^3 (r - x_d) - (2 zeta + 1) omega^2 x_d' - (2 zeta + 1) omega x_d''

    Returns
    -------
    Ad : numpy.ndarray, shape (3, 3)
    Bd : numpy.ndarray, shape (3, 1)
    """
    w, z = float(omega), float(zeta)
    if not (math.isfinite(w) and w > 0 and math.isfinite(z) and z > 0 and math.isfinite(dt) and dt > 0):
        raise ValueError(f"omega, zeta and dt must be finite and > 0, got {omega}, {zeta}, {dt}")
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-(w**3), -(2 * z + 1) * w**2, -(2 * z + 1) * w]])
    B = np.array([[0.0], [0.0], [w**3]])
    Ad, Bd = zoh(A, B, dt)
    return Ad, Bd


class ReferenceFilter:
    """Third-order reference filter of north, east and heading (NED).

    Parameters
    ----------
    omega : array_like, shape (3,)
        Natural frequency per DOF (rad/s), > 0.
    zeta : array_like, shape (3,)
        Relative damping per DOF, > 0 (1 = critically damped, no overshoot).
    dt : float
        Step (s), the control period.

    Notes
    -----
    The filter starts at the pose handed to the first :meth:`step` (the vessel's first
    estimate), at rest.  The heading is filtered unwrapped and the set point's heading
    taken the short way round from the filter's own heading.
    """

    def __init__(self, omega: Any, zeta: Any, dt: float) -> None:
        self._state = np.zeros(9)  # [eta_d (3), eta_d_dot (3), eta_d_ddot (3)], heading unwrapped
        self._started = False
        self._input = np.zeros(12)  # [state (9), set point (3)]
        self.redesign(omega, zeta, dt)

    def redesign(self, omega: Any, zeta: Any, dt: float) -> None:
        """New frequencies, damping or period; the filter state is kept."""
        w = np.asarray(omega, dtype=float)
        z = np.asarray(zeta, dtype=float)
        if w.shape != (3,) or z.shape != (3,):
            raise ValueError(f"omega and zeta must have shape (3,), got {w.shape} and {z.shape}")
        Ar, Br = np.zeros((9, 9)), np.zeros((9, 3))
        for i in range(3):
            Ad, Bd = reference_filter(w[i], z[i], dt)
            idx = [i, 3 + i, 6 + i]
            Ar[np.ix_(idx, idx)] = Ad
            Br[idx, i] = Bd[:, 0]
        self._ArBr = np.hstack([Ar, Br])
        self.omega, self.zeta, self.dt = w.copy(), z.copy(), float(dt)

    @property
    def started(self) -> bool:
        """True once the first :meth:`step` has set the starting pose."""
        return self._started

    @property
    def state(self) -> np.ndarray:
        """``[eta_d, eta_d_dot, eta_d_ddot]`` (9,), NED, heading unwrapped (a view)."""
        return self._state

    @property
    def output(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(eta_d, eta_d_dot, eta_d_ddot)`` in NED with the heading wrapped (copies)."""
        eta_d = self._state[0:3].copy()
        eta_d[2] = wrap_angle(float(eta_d[2]))
        return eta_d, self._state[3:6].copy(), self._state[6:9].copy()

    def reset(self) -> None:
        """Forget the state: the next :meth:`step` starts again at the pose it is given."""
        self._state[:] = 0.0
        self._started = False

    def hold(self, eta: Any, position: bool, heading: bool) -> None:
        """Put the reference at rest at the pose ``eta`` (3,) in position and/or heading.

        Used while a reference is re-acquired after an outage
        (:attr:`dp_core.estimator.KalmanEstimator.reacquiring`): the regulator then damps
        the motion without pulling towards a set point the estimate has not found yet,
        and the filter brings the vessel back from where it is once the estimate has
        settled.  No effect before the first :meth:`step`.
        """
        if not self._started:
            return
        st = self._state
        if position:
            st[0], st[1] = float(eta[0]), float(eta[1])
            st[3:5] = 0.0
            st[6:8] = 0.0
        if heading:
            st[2] += wrap_angle(float(eta[2]) - st[2])
            st[5] = st[8] = 0.0

    def step(self, eta_start: Any, setpoint: Any) -> np.ndarray:
        """Advance one period towards ``setpoint``; returns the state (a view).

        Parameters
        ----------
        eta_start : array_like, shape (3,)
            Pose (m, m, rad) the filter starts from on its first call (ignored after).
        setpoint : array_like, shape (3,)
            eta_d = [north (m), east (m), heading (rad)].
        """
        st = self._state
        if not self._started:
            st[:] = 0.0
            st[0:3] = eta_start
            self._started = True
            return st
        nd, ed, psid = (float(v) for v in setpoint)
        ri = self._input
        ri[0:9] = st
        ri[9:12] = (nd, ed, st[2] + wrap_angle(psid - st[2]))
        st[:] = self._ArBr @ ri
        return st
