"""The simulated vessel as one object: one plant step, called by the batch simulator and the node.

:class:`Plant` owns the low-frequency vessel state (thesis eq. 20, or the linear
eq. 28-29), the first-order wave-frequency motion superposed on it
(:mod:`dp_core.wave_motion`) and the two azimuths with their rate limits
(:mod:`dp_core.thrusters`).  :meth:`Plant.step` advances them by one fixed
``dt`` with zero-order-hold inputs: the thruster command, the load on the
low-frequency model (wind and second-order wave drift) and the first-order wave
load.  The current is not an input load: the plant evaluates the current
velocity at the start of every step and the vessel model applies it through the
relative velocity (eq. 21), because the current load depends on the plant's own
velocity, which changes within a step; a load computed elsewhere and held would
lag it.

The batch simulator (:mod:`dp_core.simulate`) and the ``vessel_plant`` node both
construct it with :func:`make_plant` and call :meth:`Plant.step`; they differ only
in where the loads come from (in process, or the newest wrench messages).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from dp_core.config import ConfigError
from dp_core.environment import WaveParams
from dp_core.frames import wrap_angle
from dp_core.thrusters import AzimuthThrusters, ThrusterParams
from dp_core.vessel import LinearVessel, Vessel, VesselParams
from dp_core.wave_motion import WaveFrequencyMotion

__all__ = ["PLANTS", "Plant", "PlantLoads", "make_plant", "make_wave_motion"]

#: Plant models by the scenario's ``plant:`` name.
PLANTS = {"nonlinear": Vessel, "linear": LinearVessel}

_ZERO3 = np.zeros(3)
_ZERO3.setflags(write=False)


class PlantLoads(NamedTuple):
    """Loads held over one plant step (body frame, N, N, N*m).

    Attributes
    ----------
    low_frequency : (3,) array
        Load on the low-frequency model besides thrust and current: wind plus
        second-order wave drift.
    wave_first : (3,) array
        First-order wave load, which drives the wave-frequency motion.
    """

    low_frequency: Any = _ZERO3
    wave_first: Any = _ZERO3


_NO_LOADS = PlantLoads()


def make_wave_motion(
    wave_params: WaveParams | None, vessel_params: Any, dt: float, vessel_file: Any = "vessel"
) -> WaveFrequencyMotion | None:
    """The first-order wave-motion model of a run, or None when it has no first-order waves.

    ``wave_params`` is the run's sea state (``Environment.wave_params`` of its scenario).

    Raises
    ------
    ConfigError
        If there are first-order waves but the vessel lacks ``wave_frequency``.
    """
    if wave_params is None or not wave_params.include_first_order:
        return None
    if vessel_params.wave_frequency is None:
        raise ConfigError(
            f"{vessel_file}: vessel.wave_frequency: missing; the scenario has first-order waves, "
            "whose motion needs the added mass and damping at a wave frequency"
        )
    return WaveFrequencyMotion(vessel_params.M_RB, vessel_params.wave_frequency, dt)


class Plant:
    """Vessel, wave-frequency motion and thrusters, stepped at a fixed ``dt``.

    Parameters
    ----------
    vessel : Vessel or LinearVessel
        The low-frequency model.
    thrusters : AzimuthThrusters
        The actuators (their state is the plant's).
    dt : float
        Step (s); the wave-frequency model, if any, must be discretised at it.
    wave_motion : WaveFrequencyMotion, optional
        First-order wave motion; None without first-order waves (then ``eta`` is the
        low-frequency pose).
    current_ned : callable, optional
        ``current_ned(t) -> (2,)`` current velocity over ground (m/s, NED), e.g.
        ``Environment.current_ned``; None = still water.
    eta0, nu0 : (3,) array, optional
        Initial low-frequency pose and velocity (default zero).

    Attributes
    ----------
    eta_lf, nu_lf : (3,) array
        Low-frequency state.
    eta, nu : (3,) array
        True motion: low-frequency plus wave-frequency.
    k : int
        Steps done; sim time ``t = k * dt``.
    """

    def __init__(
        self,
        vessel: Vessel | LinearVessel,
        thrusters: AzimuthThrusters,
        dt: float,
        wave_motion: WaveFrequencyMotion | None = None,
        current_ned: Callable[[float], np.ndarray] | None = None,
        eta0: Any = None,
        nu0: Any = None,
    ) -> None:
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0 s, got {dt}")
        self.vessel = vessel
        self.thrusters = thrusters
        self.dt = float(dt)
        self.wave_motion = wave_motion
        self._current = current_ned
        self.eta_lf = np.zeros(3) if eta0 is None else np.array(eta0, dtype=float)
        self.nu_lf = np.zeros(3) if nu0 is None else np.array(nu0, dtype=float)
        if self.eta_lf.shape != (3,) or self.nu_lf.shape != (3,):
            raise ValueError("eta0 and nu0 must have shape (3,)")
        self.eta, self.nu = self.eta_lf.copy(), self.nu_lf.copy()
        # Compile the vessel's (and wave motion's) kernels now, not inside the first step:
        # a node's first steps are then as fast as the rest, and a Ctrl-C right after start
        # never lands in the compiler. Both calls leave the state as it is.
        self.vessel.step(self.eta_lf, self.nu_lf, np.zeros(3), self.dt)
        if wave_motion is not None and not (np.any(wave_motion.xi) or np.any(wave_motion.xi_dot)):
            wave_motion.step(np.zeros(3))  # at rest with no load: stays at rest
        self.k = 0
        self._stepped = False
        self.tau_thrusters = np.zeros(3)  # thrust of the last step

    @property
    def t(self) -> float:
        """Sim time (s)."""
        return self.k * self.dt

    def start_at(self, k: int) -> None:
        """Start the clock at step ``k`` instead of 0 (a plant joining another's sim time).

        Only before the first step (it may be called again while waiting): the state is
        the initial one, its time is ``k * dt``.
        """
        if self._stepped:
            raise RuntimeError(f"start_at: the plant has already stepped (k = {self.k})")
        if isinstance(k, bool) or not isinstance(k, int) or k < 0:
            raise ValueError(f"k must be an integer >= 0, got {k!r}")
        self.k = k

    def current_velocity(self) -> np.ndarray:
        """Current velocity over ground at the present time (m/s, NED)."""
        return np.zeros(2) if self._current is None else self._current(self.t)

    def current_load(self) -> np.ndarray:
        """Load the current exerts now (``Vessel.current_load`` at the low-frequency state).

        For recording and plots only: the step applies the current through the relative
        velocity, not through this wrench.
        """
        return self.vessel.current_load(self.eta_lf, self.nu_lf, self.current_velocity())

    @property
    def wave_offset(self) -> np.ndarray:
        """Wave-frequency part of ``eta`` (north, east, heading wrapped)."""
        e, lf = self.eta, self.eta_lf
        return np.array((e[0] - lf[0], e[1] - lf[1], wrap_angle(e[2] - lf[2])))

    def step(self, cmd_fraction: Any, cmd_angle: Any, loads: PlantLoads | None = None) -> np.ndarray:
        """Advance one ``dt`` with the inputs held (zero-order hold).

        Parameters
        ----------
        cmd_fraction, cmd_angle : (2,) array_like
            Thruster command: thrust fractions in [0, 1] and azimuth angles (rad).
        loads : PlantLoads, optional
            Wind + wave drift on the low-frequency model, first-order wave load (default
            none).

        Returns
        -------
        numpy.ndarray, shape (3,)
            Thrust the azimuths delivered over the step (after rate limits).
        """
        if loads is None:
            loads = _NO_LOADS
        tau_thr = self.thrusters.step(cmd_fraction, cmd_angle, self.dt)
        w = loads.low_frequency
        tau = (tau_thr[0] + w[0], tau_thr[1] + w[1], tau_thr[2] + w[2])
        current = self.current_velocity()
        self.eta_lf, self.nu_lf = self.vessel.step(self.eta_lf, self.nu_lf, tau, self.dt, current)
        wm = self.wave_motion
        if wm is None:
            self.eta, self.nu = self.eta_lf, self.nu_lf
        else:
            wm.step(loads.wave_first)
            self.eta, self.nu = wm.total(self.eta_lf, self.nu_lf)
        self.k += 1
        self._stepped = True
        self.tau_thrusters = tau_thr
        return tau_thr


def make_plant(
    plant: str,
    vessel_params: VesselParams,
    thruster_params: ThrusterParams,
    dt: float,
    wave_params: WaveParams | None = None,
    current_ned: Callable[[float], np.ndarray] | None = None,
    eta0: Any = None,
    nu0: Any = None,
    vessel_file: Any = "vessel",
) -> Plant:
    """A :class:`Plant` of model ``plant`` ("nonlinear" or "linear") for a scenario's files.

    Raises
    ------
    ConfigError
        First-order waves without the vessel's ``wave_frequency`` data.
    """
    wave_motion = make_wave_motion(wave_params, vessel_params, dt, vessel_file)
    return Plant(
        PLANTS[plant](vessel_params),
        AzimuthThrusters(thruster_params),
        dt,
        wave_motion=wave_motion,
        current_ned=current_ned,
        eta0=eta0,
        nu0=nu0,
    )
