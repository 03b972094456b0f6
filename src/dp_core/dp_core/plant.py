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

import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from dp_core._jit import jit
from dp_core.config import ConfigError
from dp_core.environment import WaveParams
from dp_core.frames import wrap_angle, wrap_scalar
from dp_core.rao_motion import RaoWaveMotion
from dp_core.thrusters import AzimuthThrusters, ThrusterParams, _pair
from dp_core.thrusters import _step as _thruster_step
from dp_core.vessel import LinearVessel, Vessel, _rk4_step, _vec
from dp_core.vessel_params import VesselParams
from dp_core.wave_motion import WaveFrequencyMotion, _superpose, _zoh_step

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
    wave_params: WaveParams | None,
    vessel_params: Any,
    dt: float,
    vessel_file: Any = "vessel",
    environment: Any = None,
) -> WaveFrequencyMotion | RaoWaveMotion | None:
    """The first-order wave-motion model of a run, or None when it has no first-order waves.

    ``wave_params`` is the run's sea state (``Environment.wave_params`` of its scenario).
    ``environment`` (the run's :class:`dp_core.environment.Environment` with its waves):
    when it carries motion RAOs (``first_order_motion: rao``) the motion comes from them
    (:class:`dp_core.rao_motion.RaoWaveMotion`, same sea, same start-up ramp).

    Raises
    ------
    ConfigError
        If there are first-order waves but the vessel lacks ``wave_frequency``.
    """
    if wave_params is None or not wave_params.include_first_order:
        return None
    if environment is not None and getattr(environment, "motion_rao", None) is not None:
        if environment.waves is None:
            raise ValueError("environment has motion RAOs but no waves (build it with its waves)")
        return RaoWaveMotion(
            environment.waves, environment.motion_rao, environment.ramp, environment.ramp_rate
        )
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
    wave_motion : WaveFrequencyMotion or RaoWaveMotion, optional
        First-order wave motion: driven by the first-order load of each step, or from
        motion RAOs (:mod:`dp_core.rao_motion`, which ignores the load); None without
        first-order waves (then ``eta`` is the low-frequency pose).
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
        wave_motion: WaveFrequencyMotion | RaoWaveMotion | None = None,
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
        self._rao = wave_motion if isinstance(wave_motion, RaoWaveMotion) else None
        if self._rao is not None:
            wave_motion = None  # the step kernel integrates no load-driven motion
        elif wave_motion is not None and not isinstance(wave_motion, WaveFrequencyMotion):
            raise ValueError(
                f"wave_motion must be a WaveFrequencyMotion or RaoWaveMotion, got {wave_motion!r}"
            )
        #: True when the first-order wave load drives the motion (the step reads it)
        self.wave_load_driven = wave_motion is not None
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
        if self._rao is not None:
            self._superpose_rao()
        self.tau_thrusters = np.zeros(3)  # thrust of the last step
        self._out = np.zeros(15)
        if wave_motion is None:
            self._wm_ad, self._wm_bd, self._wm_x = np.zeros((6, 6)), np.zeros((6, 3)), np.zeros(6)
        else:  # the wave-motion model's own matrices and state, stepped in place
            self._wm_ad, self._wm_bd, self._wm_x = wave_motion._ad, wave_motion._bd, wave_motion._x
        # compile (or load) the step kernel now, on copies of the state: a node's first step
        # is then as fast as the rest
        thr = self.thrusters
        _plant_step(
            thr._x.copy(), thr._kv, 0.0, 0.0, 0.0, 0.0, self.dt, 0.0, 0.0, 0.0, self.vessel._fast_step.coef,
            self.eta_lf.copy(), self.nu_lf.copy(), 0.0, 0.0, wave_motion is not None, self._wm_ad,
            self._wm_bd, self._wm_x.copy(), 0.0, 0.0, 0.0, np.zeros(15),
        )  # fmt: skip

    def _superpose_rao(self) -> None:
        """``eta, nu`` from the low-frequency state and the motion RAOs at the present time."""
        lf = np.concatenate([self.eta_lf, self.nu_lf])
        out = np.empty(6)
        _superpose(lf, self._rao.at(self.k * self.dt, self.eta_lf), out)
        self.eta, self.nu = out[0:3], out[3:6]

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
        if self._rao is not None:
            self._superpose_rao()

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
        c1, c2 = _pair(cmd_fraction, "cmd_fraction")
        ca1, ca2 = _pair(cmd_angle, "cmd_angle")
        w0, w1, w2 = _vec(loads.low_frequency, 3, "loads.low_frequency")
        t0, t1, t2 = _vec(loads.wave_first, 3, "loads.wave_first")
        vn, ve = self.current_velocity().tolist()
        thr, v, driven = self.thrusters, self.vessel, self.wave_load_driven
        out = self._out
        ok = _plant_step(
            thr._x, thr._kv, c1, c2, ca1, ca2, self.dt, w0, w1, w2, v._fast_step.coef,
            self.eta_lf, self.nu_lf, vn, ve, driven, self._wm_ad, self._wm_bd, self._wm_x,
            t0, t1, t2, out,
        )  # fmt: skip
        if not ok:
            raise ValueError(f"loads.wave_first must be finite, got {loads.wave_first}")
        new = out.copy()  # the new state's arrays: views of one fresh copy
        self.eta_lf, self.nu_lf = new[0:3], new[3:6]
        if driven:
            self.eta, self.nu = new[6:9], new[9:12]
        else:
            self.eta, self.nu = self.eta_lf, self.nu_lf
        self.k += 1
        if self._rao is not None:
            self._superpose_rao()
        self._stepped = True
        self.tau_thrusters = new[12:15]
        return self.tau_thrusters


@jit
def _plant_step(
    thr_x, thr_k, c1, c2, ca1, ca2, dt, w0, w1, w2, vcoef, eta_lf, nu_lf, vn, ve,
    wave_motion, ad, bd, xi, t0, t1, t2, out,
):  # fmt: skip
    """:meth:`Plant.step` in one call of the parts' kernels: the thrusters
    (``dp_core.thrusters._step``), the vessel's RK4 step (``dp_core.vessel._rk4_step``),
    the wave-frequency ZOH step (``dp_core.wave_motion._zoh_step``) and their sum.

    ``out`` = [eta_lf, nu_lf, eta, nu, thrust X, Y, N] (15,); returns ``ok``, False
    (nothing changed) for a non-finite first-order wave load.
    """
    tau1 = np.empty(3)
    tau1[0], tau1[1], tau1[2] = t0, t1, t2
    if wave_motion:
        for j in range(3):
            if not math.isfinite(tau1[j]):
                return False
    X, Y, N = _thruster_step(thr_x, thr_k, c1, c2, ca1, ca2, dt)
    n, e, p = eta_lf[0], eta_lf[1], eta_lf[2]
    x, y, psi, u, v, r = _rk4_step(
        n, e, p, nu_lf[0], nu_lf[1], nu_lf[2], X + w0, Y + w1, N + w2, dt, vn, ve, vcoef
    )
    if not -math.pi < psi <= math.pi:
        psi = wrap_scalar(psi)
    out[0], out[1], out[2], out[3], out[4], out[5] = x, y, psi, u, v, r
    if wave_motion:
        _zoh_step(ad, bd, xi, tau1)
        _superpose(out[0:6], xi, out[6:12])
    out[12], out[13], out[14] = X, Y, N
    return True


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
    environment: Any = None,
) -> Plant:
    """A :class:`Plant` of model ``plant`` ("nonlinear" or "linear") for a scenario's files
    (``environment``: see :func:`make_wave_motion`).

    Raises
    ------
    ConfigError
        First-order waves without the vessel's ``wave_frequency`` data.
    """
    wave_motion = make_wave_motion(wave_params, vessel_params, dt, vessel_file, environment)
    return Plant(
        PLANTS[plant](vessel_params),
        AzimuthThrusters(thruster_params),
        dt,
        wave_motion=wave_motion,
        current_ned=current_ned,
        eta0=eta0,
        nu0=nu0,
    )
