"""One control cycle, called by the batch simulator and by the controller nodes alike.

A cycle takes the newest readings since the previous cycle, runs the
observer-controller (:class:`dp_core.observer.ObserverController`: Kalman
prediction and correction, control law), allocates the demand to the azimuths
(:class:`dp_core.allocation.Allocator`) and reports what the allocation
achieved back to the controller (anti-windup, the estimator's input).

Two rules live here and nowhere else:

* **Set point.**  Until one is given (:meth:`ControlCycle.set_setpoint`), the
  vessel holds the pose of its first estimate (the controller's start-up
  estimate from its first GPS fixes).  The batch simulator gives the scenario's
  set point at the start; the node gives the newest ``/dp/setpoint``.
* **Azimuth state of the allocation.**  The allocation is rate-aware
  (:mod:`dp_core.allocation`, step 5: thrust cut while a unit slews, the force
  reported to the controller predicted from the units' state); the state it uses
  is its own prediction from its previous commands with the plant's rate and
  slew limits, and a unit whose demand falls inside the deadband keeps its
  predicted angle.  That needs no thruster feedback, whose arrival in the node
  graph races the sensor sample of the same instant (``docs/decisions.md``,
  2026-12-15), so the batch and the graph allocate alike.

No command is produced before the estimator has started (:meth:`run` returns
None): the plant's thrusters then stay at zero.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from dp_core.allocation import Allocator
from dp_core.thruster_monitor import SingleUnitStrategy, ThrusterMonitor

__all__ = ["ControlCycle", "CycleOutput"]


class CycleOutput(NamedTuple):
    """What one control cycle produced.

    Attributes
    ----------
    tau_demand : (3,) array
        Controller output [X, Y, N] (N, N, N*m), body frame.
    fraction : (2,) array
        Thrust command, fractions of each unit's maximum in [0, 1].
    angle : (2,) array
        Azimuth angle command (rad).
    thrust : (2,) array
        Thrust command (N).
    tau_achieved : (3,) array
        Force the commands produce (what the controller was told).
    saturated : bool
        The demand was infeasible and reduced.
    """

    tau_demand: np.ndarray
    fraction: np.ndarray
    angle: np.ndarray
    thrust: np.ndarray
    tau_achieved: np.ndarray
    saturated: bool


class ControlCycle:
    """Controller + allocation at the control instants; see the module docstring.

    Parameters
    ----------
    controller : ObserverController
        LQG or PID (anything with ``step``, ``report_applied``, ``estimate``, ``initialised``).
    allocator : Allocator
        Thrust allocation of the vessel's azimuths.
    setpoint : (3,) array_like, optional
        eta_d = [north (m), east (m), heading (rad)]; None = hold the first estimate.
    period : float, optional
        Control period (s) for the rate-aware allocation; default the controller's
        (``controller.estimator.dt``); None there too: the allocation assumes the
        units reach their commands at once.
    """

    def __init__(
        self, controller: Any, allocator: Allocator, setpoint: Any = None, period: float | None = None
    ) -> None:
        self.controller = controller
        self.allocator = allocator
        if period is None:  # the controller's period (its estimator's prediction step)
            period = getattr(getattr(controller, "estimator", None), "dt", None)
        self.period = None if period is None else float(period)
        self.monitor = ThrusterMonitor()  # failed-azimuth detection (dp_core.thruster_monitor)
        self.single_unit = SingleUnitStrategy()  # yaw moment with one unit left (same module)
        self.failure_message = ""
        self._max_thrust = np.asarray(allocator.params.max_thrust, dtype=float)
        self._setpoint: np.ndarray | None = None
        if setpoint is not None:
            self.set_setpoint(setpoint)
        self.last_angle = np.zeros(2)  # last commanded azimuth angles (rad)
        self.cycles = 0

    @property
    def setpoint(self) -> np.ndarray | None:
        """The set point in force: the given one, else the held first estimate (None before it)."""
        if self._setpoint is not None:
            return self._setpoint.copy()
        return self.controller.held_setpoint

    def set_setpoint(self, setpoint: Any) -> None:
        """A new set point (3,) [north (m), east (m), heading (rad)], from the next cycle on."""
        sp = np.array(setpoint, dtype=float)
        if sp.shape != (3,) or not np.all(np.isfinite(sp)):
            raise ValueError(f"setpoint must be 3 finite numbers, got {setpoint!r}")
        self._setpoint = sp

    def start_from_thrusters(
        self, fraction: Any, angle: Any, tau: Any = None, take_over: bool = True
    ) -> None:
        """Start on thrusters already in a state: a controller restarted after a crash.

        The allocation's predicted state becomes the units' actual ``fraction`` (2,) and
        ``angle`` (2,) (rad), so the rate-aware allocation and the failure monitor start
        from where the units are, not from zero.  With ``take_over`` the controller starts
        bumplessly from the force they deliver
        (:meth:`dp_core.observer.ObserverController.take_over`): ``tau`` (3,) when known
        (the batch: the plant's, interaction losses included), else ``T_a K_a u`` of the
        state (the graph: ``/dp/thrusters/state`` carries no interaction loss).

        Raises
        ------
        ValueError
            Malformed state, or the controller has already started (too late to take over).
        """
        if self.controller.initialised:
            raise ValueError("start_from_thrusters: the controller has already started")
        f = np.array(fraction, dtype=float)
        a = np.array(angle, dtype=float)
        if f.shape != (2,) or a.shape != (2,) or not (np.all(np.isfinite(f)) and np.all(np.isfinite(a))):
            raise ValueError(f"fraction and angle must be 2 finite numbers each, got {fraction!r}, {angle!r}")
        self.allocator.reset_state(f, a)
        self.last_angle = a.copy()
        if take_over:
            if tau is None:
                u = np.stack([f * np.cos(a), f * np.sin(a)], axis=1).ravel()  # [ux1, uy1, ux2, uy2]
                tau = self.allocator.B @ u
            self.controller.take_over(tau)

    def run(self, gps: Any, gyro: Any, wind: Any = None, thruster_state: Any = None) -> CycleOutput | None:
        """One cycle with the newest readings since the previous one (each may be None).

        ``thruster_state``, the units' actual ``(fraction (2,), angle (2,))`` when known
        (the plant's in the batch, ``/dp/thrusters/state`` in the graph), is compared with
        the allocation's prediction to detect a failed azimuth; once one is detected the
        other holds position alone and the heading weathervanes
        (:mod:`dp_core.thruster_monitor`).

        Returns
        -------
        CycleOutput or None
            None until the estimator has started (no command then).

        Raises
        ------
        ValueError, FloatingPointError
            A malformed reading, or a non-finite controller output.
        """
        ctrl = self.controller
        alloc_ = self.allocator
        if thruster_state is not None and self.period is not None and ctrl.initialised:
            for i in self.monitor.update(self.period, alloc_.predicted_state, thruster_state):
                if alloc_.failed is None:
                    alloc_.set_failed(i)
                    ctrl.release_heading()
                    name = ("azimuth_aft", "azimuth_fwd")[i]
                    self.failure_message = (
                        f"{name} failed ({self.monitor.reason[i]}): holding position on the other "
                        "azimuth, heading weathervaning"
                    )
        setpoint = self._setpoint
        if alloc_.failed is not None and ctrl.initialised:
            # one unit: the heading is not controlled; its set point follows the estimate
            eta_hat, _ = ctrl.estimate
            sp = self.setpoint if self.setpoint is not None else eta_hat
            setpoint = np.array([sp[0], sp[1], eta_hat[2]])
        if ctrl.initialised and self.period is not None and wind is not None:
            # the weather direction, the single-unit strategy's heading target
            self.single_unit.update(self.period, float(ctrl.estimate[0][2]), float(wind.angle))
        tau_d = ctrl.step(gps, gyro, setpoint, wind)
        if not ctrl.initialised:
            return None
        tau_a = tau_d
        if alloc_.failed is not None:  # the remaining unit's yaw moment (dp_core.thruster_monitor)
            eta_hat, nu_hat = ctrl.estimate
            n = self.single_unit.yaw_moment(float(eta_hat[2]), float(nu_hat[2]), 1 - alloc_.failed)
            tau_a = np.array([tau_d[0], tau_d[1], n])
        if self.period is not None:
            alloc = self.allocator.allocate(tau_a, period=self.period)
        else:
            alloc = self.allocator.allocate(tau_a, self.last_angle)
        saturated = bool(alloc.saturated)
        ctrl.report_applied(alloc.tau, saturated)
        self.last_angle = np.asarray(alloc.angle, dtype=float)
        self.cycles += 1
        fraction = np.asarray(alloc.fraction, dtype=float)
        return CycleOutput(
            tau_demand=tau_d,
            fraction=fraction,
            angle=self.last_angle.copy(),
            thrust=fraction * self._max_thrust,
            tau_achieved=np.asarray(alloc.tau, dtype=float),
            saturated=saturated,
        )
