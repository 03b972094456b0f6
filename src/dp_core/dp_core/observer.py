"""Observer-based DP controller base: what the LQG and the PID share.

:class:`ObserverController` runs the loop around a control law: input
validation, the start-up (zero force until the estimator has started), the
:class:`dp_core.estimator.KalmanEstimator` (prediction with the force the
thrusters achieved, correction with whatever arrived), the set-point reference
filter (:mod:`dp_core.reference`), the optional command low-pass, the wind
feed-forward (:mod:`dp_core.feedforward`), the integral state with conditional
integration (anti-windup), and re-design.  A subclass supplies only its control
law (:meth:`ObserverController._law`), its integral update
(:meth:`ObserverController._end_of_period`) and its gain design
(:meth:`ObserverController._design`).

*Command low-pass.*  Optionally (``command_filter`` in the controller YAML) each
DOF of tau_d passes a first-order low-pass ``1 / (T s + 1)`` (exact ZOH recursion)
before it leaves the controller, so that sensor noise and first-order wave
motion that the estimator lets through do not reach the thruster commands
(Fossen 2011 ch. 11-12).  The law is designed without it; the estimator is
driven by the force the allocation achieved from the filtered demand.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from dp_core.config import Section
from dp_core.estimator import KalmanEstimator, _check_plant, _finite, _vector3
from dp_core.estimator_params import DOF, EstimatorParams, _dof_quantities, estimator_section
from dp_core.feedforward import (
    WindFeedForward,
    WindFeedForwardParams,
    make_wind_feedforward,
    wind_feedforward_section,
)
from dp_core.frames import wrap_angle as _wrap
from dp_core.reference import ReferenceFilter

__all__ = [
    "SHARED_KEYS",
    "GpsFix",
    "GyroFix",
    "ObserverController",
    "WindFix",
    "command_filter_section",
    "command_filter_times",
    "conditional_integration",
    "hold_in_outage",
    "reference_filter_section",
    "shared_params_section",
    "yaw_moment_limit_section",
]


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


def reference_filter_section(sec: Section) -> tuple[np.ndarray, np.ndarray]:
    """``(omega (rad/s), zeta)`` per DOF from a ``reference_filter:`` mapping (dp_core.reference)."""
    sec.reject_unknown({"omega", "zeta"})
    return (
        _dof_quantities(sec, "omega", ("angular_rate",) * 3),
        _dof_quantities(sec, "zeta", ("dimensionless",) * 3),
    )


def command_filter_section(sec: Section) -> np.ndarray:
    """Time constants (3,) (s) of the command low-pass from an optional ``command_filter:`` mapping.

    ``command_filter: {time_constant: {surge: q, sway: q, yaw: q}}``; a missing DOF or
    mapping is 0 (no filter).
    """
    cf = sec.section("command_filter", optional=True)
    cf.reject_unknown({"time_constant"})
    tc = cf.section("time_constant", optional=True)
    tc.reject_unknown(DOF)
    return np.array([tc.quantity(n, "time", 0.0, ge=0.0, le=60.0) for n in DOF])


def heading_error_limit_section(sec: Section) -> float | None:
    """The optional ``heading_error_limit:`` quantity (rad), or None (no limit).

    The heading error fed to the control law is limited to +-this value
    (:meth:`ObserverController._error_ned`); see the controller files for the value's
    argument.
    """
    if "heading_error_limit" not in sec:
        return None
    return sec.quantity("heading_error_limit", "angle", gt=0.0, le=math.pi)


def yaw_moment_limit_section(sec: Section) -> float | None:
    """The optional ``yaw_moment_limit:`` quantity (N*m), or None (no limit).

    The yaw moment of the law's feedback (its integral excluded) is limited to
    +-this value (:meth:`ObserverController._limit_feedback_moment`); see the controller
    files for the value's argument.
    """
    if "yaw_moment_limit" not in sec:
        return None
    return sec.quantity("yaw_moment_limit", "moment", gt=0.0, le=1e9)


#: Keys of a controller file that every controller reads (:func:`shared_params_section`);
#: each controller adds the keys of its own law.
SHARED_KEYS = frozenset(
    {
        "dt",
        "integral",
        "anti_windup",
        "command_filter",
        "estimator",
        "estimator_file",
        "wind_feedforward",
        "heading_error_limit",
        "yaw_moment_limit",
    }
)


def shared_params_section(sec: Section) -> dict[str, Any]:
    """The fields every controller's parameters share, read from a controller file.

    Returns the keyword arguments ``estimator``, ``integral``, ``dt``, ``anti_windup``,
    ``heading_error_limit``, ``yaw_moment_limit``, ``wind_feedforward`` and
    ``command_filter_time`` of the parameter dataclasses, from the keys in
    :data:`SHARED_KEYS` (validated by :func:`check_shared_params` when the dataclass is built).
    """
    return {
        "estimator": estimator_section(sec),
        "integral": sec.boolean("integral", True),
        "dt": sec.quantity("dt", "time", default=0.1, gt=0.0, le=10.0),
        "anti_windup": sec.boolean("anti_windup", True),
        "heading_error_limit": heading_error_limit_section(sec),
        "yaw_moment_limit": yaw_moment_limit_section(sec),
        "wind_feedforward": wind_feedforward_section(sec),
        "command_filter_time": command_filter_section(sec),
    }


def command_filter_times(value: Any) -> np.ndarray:
    """Validated read-only (3,) array of command-filter time constants (s, >= 0; 0 = off)."""
    tf = np.array(value, dtype=float)
    if tf.shape != (3,) or not np.all(np.isfinite(tf)) or np.any(tf < 0.0):
        raise ValueError(f"command_filter_time must be 3 finite numbers >= 0 s, got {value}")
    tf.setflags(write=False)
    return tf


# ---------------------------------------------------------------------------
# anti-windup
# ---------------------------------------------------------------------------
def check_shared_params(params: Any) -> None:
    """Validate, in place, the fields every controller's parameters share.

    ``estimator`` (EstimatorParams), ``wind_feedforward`` (WindFeedForwardParams or
    None), ``dt`` (finite, > 0 s), ``command_filter_time``,
    ``heading_error_limit`` (rad in (0, pi], or None), ``yaw_moment_limit`` (N*m,
    finite and > 0, or None) and the ``integral`` /
    ``anti_windup`` flags; called by the frozen parameter
    dataclasses' ``__post_init__`` (hence ``object.__setattr__``).

    Raises
    ------
    ValueError
        Naming the field and what is allowed.
    """
    if not isinstance(params.estimator, EstimatorParams):
        raise ValueError(f"estimator must be EstimatorParams, got {type(params.estimator).__name__}")
    ff = params.wind_feedforward
    if ff is not None and not isinstance(ff, WindFeedForwardParams):
        raise ValueError(f"wind_feedforward must be WindFeedForwardParams or None, got {ff!r}")
    dt = float(params.dt)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt must be finite and > 0 s, got {params.dt}")
    object.__setattr__(params, "dt", dt)
    object.__setattr__(params, "command_filter_time", command_filter_times(params.command_filter_time))
    for name in ("integral", "anti_windup"):
        if not isinstance(getattr(params, name), bool):
            raise ValueError(f"{name} must be a bool, got {getattr(params, name)!r}")
    limit = params.heading_error_limit
    if limit is not None:
        limit = float(limit)
        if not (math.isfinite(limit) and 0.0 < limit <= math.pi):
            got = params.heading_error_limit
            raise ValueError(f"heading_error_limit must be in (0, pi] rad or None, got {got!r}")
        object.__setattr__(params, "heading_error_limit", limit)
    moment = params.yaw_moment_limit
    if moment is not None:
        moment = float(moment)
        if not (math.isfinite(moment) and moment > 0.0):
            got = params.yaw_moment_limit
            raise ValueError(f"yaw_moment_limit must be finite and > 0 N*m or None, got {got!r}")
        object.__setattr__(params, "yaw_moment_limit", moment)


def hold_in_outage(dz: np.ndarray, outage: tuple[bool, bool]) -> np.ndarray:
    """Zero the integral increments of the axes whose reference is in outage.

    In dead reckoning the estimated error is the model's own prediction, not a
    measurement: integrating it would unwind the integral that holds the load.

    Parameters
    ----------
    dz : numpy.ndarray, shape (3,)
        Proposed increment of the integral state, [position (2), heading] (modified in
        place and returned).
    outage : (bool, bool)
        GPS and heading in outage (:attr:`dp_core.estimator.KalmanEstimator.outage`).
    """
    gps, heading = outage
    if gps:
        dz[0:2] = 0.0
    if heading:
        dz[2] = 0.0
    return dz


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


class ObserverController:
    """Common loop of the observer-based DP controllers (see the module docstring).

    Call :meth:`step` once per control period ``params.dt`` with the newest GPS
    and gyro readings (or None), then :meth:`report_applied` with what the thrust
    allocation achieved.

    Parameters
    ----------
    M, D : array_like, shape (3, 3)
        Mass matrix M_RB + M_A (symmetric positive definite) and linear damping.
    params : object
        The subclass's parameters (:attr:`PARAMS`), with at least ``estimator``
        (:class:`EstimatorParams`), ``dt`` (s), ``wind_feedforward`` and
        ``command_filter_time``.
    windage : object, optional
        The vessel's windage (``area_frontal_wind``, ``area_lateral_wind``, ``loa``),
        e.g. :class:`dp_core.vessel_params.VesselParams`; required with a wind feed-forward.
    """

    #: The parameter class of the subclass.
    PARAMS: type = object

    def __init__(self, M: Any, D: Any, params: Any, windage: Any = None) -> None:
        self._check_params(params)
        self._M, self._D = _check_plant(M, D)
        self._Minv = np.linalg.inv(self._M)
        self.estimator = KalmanEstimator(self._M, self._D, params.estimator, params.dt)
        self._windage = windage
        self._ff_setting: tuple[WindFeedForwardParams | None, float] = (params.wind_feedforward, params.dt)
        self.wind_feedforward: WindFeedForward | None = make_wind_feedforward(
            params.wind_feedforward, windage, params.dt
        )
        self._ff = np.zeros(3)  # feed-forward estimate of the wind load of this period
        self._tau_d = np.zeros(3)  # last demand (after the command low-pass)
        self._tau_applied = np.zeros(3)  # what the thrusters achieved (estimator input)
        self._saturated = False
        # the integral's yaw moment per unit of its yaw state, signed as the feedback moment
        # cut by yaw_moment_limit this period; 0: not cut (_limit_feedback_moment)
        self._moment_cut = 0.0
        self._have_prev = False  # a demand was computed in the previous period
        self._z = np.zeros(3)  # integral state (the subclass's coordinates)
        self._reference: ReferenceFilter | None = None
        self._tau_lp = np.zeros(3)  # state of the command low-pass (N, N, N*m)
        self._lp_alpha = np.ones(3)
        self._lp_on = False
        self._hold: np.ndarray | None = None  # first estimate, the set point until one is given
        self._takeover: np.ndarray | None = None  # take_over: thrust to start from (bumpless)
        self._free_heading = False  # release_heading: the heading weathervanes (one azimuth left)
        self._psi_prev: float | None = None  # heading estimate of the previous law (free heading)
        self._design(params)

    def release_heading(self) -> None:
        """Stop controlling the heading for good (a failed azimuth, dp_core.thruster_monitor).

        From the next period the law's heading reference is the heading estimate and its
        rate zero (no heading error, the yaw rate damped), the yaw integral is frozen and
        the position integral is kept fixed in NED as the vessel turns
        (:meth:`_turn_integral`): a body-frame integral that held the environment's load
        at the old heading would push with it, not against it, after a large turn.
        """
        self._free_heading = True

    @property
    def heading_released(self) -> bool:
        """True after :meth:`release_heading`."""
        return self._free_heading

    def _turn_integral(self, dpsi: float) -> None:
        """Keep the integral state fixed in NED over a heading change ``dpsi`` (rad): a
        subclass with a body-frame integral (the LQG's) turns it; a NED integral needs nothing."""

    def take_over(self, tau_thrusters: Any) -> None:
        """Start bumplessly on a vessel already on station (a restart after a crash).

        ``tau_thrusters`` (3,) is the generalized force the thrusters deliver now (their
        actual state; ``/dp/thrusters/state`` in the graph).  At the start of the estimate
        the environment is taken to balance it: the bias estimate starts at
        ``-tau_thrusters``, and the integral state and the command low-pass start where
        they give ``tau_thrusters`` at zero error, so the first commands continue the old
        ones instead of ramping up from zero.  The estimate starts on the first fix
        (no averaging: the thrusters are not waiting idle).
        """
        self._takeover = np.array(_vector3("tau_thrusters", tau_thrusters))
        self.estimator.initial_fixes = 1

    def _start_from_thrust(self, tau: np.ndarray) -> None:
        """Bias, integral and command filter consistent with ``tau`` held at zero error."""
        self.estimator._s[3:6] = -(self._Minv @ tau)
        self._tau_lp[:] = tau
        self._integral_for(tau)

    def _integral_for(self, tau: np.ndarray) -> None:
        """Set the integral state so that the law gives ``tau`` at zero error (subclass)."""

    def _check_params(self, params: Any) -> None:
        if not isinstance(params, self.PARAMS):
            raise ValueError(f"params must be {self.PARAMS.__name__}, got {type(params).__name__}")

    # -- properties -------------------------------------------------------------------
    @property
    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        """``(eta_hat (3,), nu_hat (3,))`` from the Kalman estimator."""
        return self.estimator.estimate

    @property
    def initialised(self) -> bool:
        """True once the estimator has started (its first GPS and gyro fixes)."""
        return self.estimator.initialised

    @property
    def held_setpoint(self) -> np.ndarray | None:
        """The pose of the first estimate (the set point while none is given), or None before it."""
        return None if self._hold is None else self._hold.copy()

    @property
    def gains(self) -> Any:
        """The current gains (the subclass's gains dataclass)."""
        return self._gains

    @property
    def position_gain(self) -> np.ndarray:
        """Feedback (3, 3) of the law on the body-frame pose error (N/m, N/m, N*m/rad)."""
        raise NotImplementedError

    @property
    def integral_state(self) -> np.ndarray:
        """The integral state (3,) (m*s, m*s, rad*s; body frame for the LQG, NED for the PID)."""
        return self._z.copy()

    @property
    def reference(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Reference-filter output ``(eta_d, eta_d_dot, eta_d_ddot)`` (NED), or None without one."""
        return None if self._reference is None else self._reference.output

    # -- design -------------------------------------------------------------------------
    def redesign(self, params: Any) -> None:
        """New parameters: all gains recomputed; estimate, integral and reference state kept.

        A changed wind feed-forward setting starts the feed-forward afresh.
        """
        self._check_params(params)
        self.estimator.redesign(params.estimator, params.dt)
        if (params.wind_feedforward, params.dt) != self._ff_setting:
            self.wind_feedforward = make_wind_feedforward(params.wind_feedforward, self._windage, params.dt)
            self._ff_setting = (params.wind_feedforward, params.dt)
        self._design(params)

    def _set_reference(self, omega: Any, zeta: Any, dt: float) -> None:
        """Set-point reference filter (None = the law acts on the set point itself)."""
        if omega is None:
            self._reference = None
        elif self._reference is None:
            self._reference = ReferenceFilter(omega, zeta, dt)
        else:  # a re-design keeps the reference where it is
            self._reference.redesign(omega, zeta, dt)

    def _set_command_filter(self, times: np.ndarray, dt: float) -> None:
        """Command low-pass: exact ZOH discretisation of 1 / (T s + 1), y += a (u - y)."""
        self._lp_alpha = np.array([1.0 if T == 0.0 else -math.expm1(-dt / T) for T in times.tolist()])
        self._lp_on = bool(np.any(times > 0.0))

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
        setpoint : array_like, shape (3,), or None
            eta_d = [north (m), east (m), heading (rad)]; None = hold the pose of the
            first estimate (:attr:`held_setpoint`).
        wind : object with ``.speed`` (m/s), ``.angle`` (rad), or None
            Newest apparent wind (``dp_core.sensors.WindReading``) since the previous
            call; used by the wind feed-forward (ignored without one).

        Returns
        -------
        numpy.ndarray, shape (3,)
            Demanded tau_d = [X (N), Y (N), N (N*m)] in the body frame; zero until
            the estimator has started.

        Raises
        ------
        ValueError
            On a non-finite or malformed setpoint or reading.
        """
        sp = None if setpoint is None else _vector3("setpoint", setpoint)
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
        if self._hold is None:
            self._hold = np.array([est._n, est._e, est._psi])
            if self._takeover is not None:
                self._start_from_thrust(self._takeover)
        nd, ed, psid = sp if sp is not None else self._hold.tolist()
        if self._reference is None:
            vn = ve = rd = 0.0
        else:
            pos, head = est.reacquiring
            if pos or head:
                self._reference.hold((est._n, est._e, est._psi), pos, head)
            ref = self._reference.step((est._n, est._e, est._psi), (nd, ed, psid))
            nd, ed, psid, vn, ve, rd = ref[0:6].tolist()
        if self._free_heading:
            psid, rd = est._psi, 0.0
            if self._psi_prev is not None:
                self._turn_integral(_wrap(est._psi - self._psi_prev))
            self._psi_prev = est._psi
        tau = self._law(nd, ed, psid, vn, ve, rd)
        if self._lp_on:
            lp = self._tau_lp
            lp += self._lp_alpha * (tau - lp)
            tau = lp.copy()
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

    # -- subclass hooks ----------------------------------------------------------------
    def _design(self, params: Any) -> None:
        """Compute the gains for ``params``; set ``self.params``, ``self._gains``, the
        reference filter and the command filter (:meth:`_set_reference`,
        :meth:`_set_command_filter`)."""
        raise NotImplementedError

    def _law(self, nd: float, ed: float, psid: float, vn: float, ve: float, rd: float) -> np.ndarray:
        """The control law at the current estimate: reference pose (NED) and its velocity."""
        raise NotImplementedError

    def _end_of_period(self) -> None:
        """Advance the integral state over the period that just ended."""
        raise NotImplementedError

    def _limit_feedback_moment(self, tau: np.ndarray, integral_gain: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Limit, in place, the yaw moment of the law's output ``tau`` less its integral part
        ``-integral_gain @ z`` to +-``params.yaw_moment_limit`` when set; returns ``tau``.

        The two azimuths make a yaw moment beyond what one of them gives on its arm only
        as a couple, pushing opposite ways; a demand that keeps swinging past that turns
        each unit through 180 deg (15 s at 12 deg/s) at every reversal, and that lag can
        sustain a large yaw oscillation (``docs/decisions.md``).  The integral, which holds
        the mean environmental moment, is not limited (a mean load beyond the limit is
        still held), but while the feedback is cut it does not integrate against it
        (:meth:`_hold_against_cut`).
        """
        self._moment_cut = 0.0
        limit = self.params.yaw_moment_limit
        if limit is not None:
            integral = -float(integral_gain @ z)
            feedback = float(tau[2]) - integral
            if abs(feedback) > limit:
                self._moment_cut = math.copysign(1.0, feedback) * -float(integral_gain[2])
                tau[2] = integral + math.copysign(limit, feedback)
        return tau

    def _hold_against_cut(self, dz: np.ndarray) -> np.ndarray:
        """Zero, in place, the yaw integral increment ``dz[2]`` when the feedback moment was
        cut (:meth:`_limit_feedback_moment`) and the increment's moment opposes the cut
        feedback; returns ``dz``.

        Without it a fast integral winds up against a cut braking moment and overrules
        it; holding the other way too (classical conditional integration) would leave a
        load beyond the limit never taken up (``docs/decisions.md``).
        """
        if self._moment_cut * float(dz[2]) < 0.0:
            dz[2] = 0.0
        return dz

    def _error_ned(self, nd: float, ed: float, psid: float) -> tuple[float, float, float]:
        """``eta_hat - eta_d`` with the heading error wrapped (m, m, rad).

        The heading error is limited to +-``params.heading_error_limit`` when set: a large
        heading error (after a gyro outage, say) then asks for a bounded yaw moment
        instead of one that saturates the azimuths, whose slewing under saturation
        otherwise sustains a growing yaw oscillation (``docs/decisions.md``, 2026-12-20).
        """
        est = self.estimator
        ep = _wrap(est._psi - psid)
        limit = self.params.heading_error_limit
        if limit is not None:
            ep = min(limit, max(-limit, ep))
        return est._n - nd, est._e - ed, ep
