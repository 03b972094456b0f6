"""Two azimuth thrusters on the centreline: thrust model and actuator limits.

Thesis eq. 26-27: with the cartesian commands ``u_a = [u_x1, u_y1, u_x2, u_y2]``
(fractions of the maximum thrust ``K_i``) the generalized force on the vessel is
``tau_a = T_a K_a u_a`` with ``K_a = diag(K_1, K_1, K_2, K_2)`` and::

          [   1     0     1     0  ]
    T_a = [   0     1     0     1  ]
          [ -l_y1  l_x1 -l_y2  l_x2 ]

The thesis has ``l_y = 0`` (both units on the centreline); the ``-l_y`` terms
(moment of a surge force applied off the centreline) are kept for generality.
Lever arms are measured from the body origin, the point the equations of motion
are written about (``dp_core.vessel``: midships, ``Lpp/2``; the CG is at
``x_g`` from it).  The thesis measures them from the CG, which is the same thing
for a model written about the CG.

Commands are polar, as in the thesis: thrust fraction ``f_i`` in [0, 1] and angle
``alpha_i`` (rad, from the bow towards starboard, i.e. about body z down), so
``u_xi = f_i cos(alpha_i)``, ``u_yi = f_i sin(alpha_i)``.  On top of the thesis
model, :class:`AzimuthThrusters` applies what a real azimuth has: a limited rate
of change of thrust and a limited slewing (azimuth turning) rate.

The hot path (:meth:`AzimuthThrusters.step`, :meth:`AzimuthThrusters.force`) is
called every plant step in long batch runs, so it works on plain Python floats.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dp_core._jit import jit, py_max, py_min
from dp_core.config import Section, load_yaml
from dp_core.frames import wrap_angle, wrap_scalar
from dp_core.thruster_interaction import ThrusterInteraction, interaction_factors

__all__ = [
    "THRUSTER_NAMES",
    "AzimuthThrusters",
    "ThrusterParams",
    "configuration_matrix",
    "load_thrusters",
    "slew_toward",
    "toward",
]

#: Names of the two units, in the order of every (2,) array in this module.
THRUSTER_NAMES: tuple[str, str] = ("azimuth_aft", "azimuth_fwd")


# Relative tolerance for the |l_x1| != |l_x2| check (lever arms equal to within
# 1 mm on a ~30 m arm count as equal).
_LEVER_ARM_EQUAL_TOL = 1e-3


def _pair(x: Any, what: str) -> tuple[float, float]:
    """Two finite floats from a (2,) array or a length-2 sequence, else ValueError."""
    if isinstance(x, np.ndarray):
        if x.shape != (2,):
            raise ValueError(f"{what} must have shape (2,), got {x.shape}")
        a, b = x.tolist()
    else:
        try:
            a, b = x
            a, b = float(a), float(b)
        except (TypeError, ValueError):
            raise ValueError(f"{what} must be two numbers, got {x!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"{what} must be finite, got [{a}, {b}]")
    return a, b


def _readonly(x: Any, shape: tuple[int, ...], what: str) -> np.ndarray:
    arr = np.array(x, dtype=float)
    if arr.shape != shape:
        raise ValueError(f"{what} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite, got {arr}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class ThrusterParams:
    """Geometry and limits of the two azimuth thrusters.

    Parameters
    ----------
    l_x : array_like, shape (2,)
        Longitudinal positions (m) from the body origin, positive forward:
        aft unit < 0, forward unit > 0, ``|l_x[0]| != |l_x[1]|`` (thesis eq. 26).
    l_y : array_like, shape (2,)
        Transverse positions (m), positive to starboard (0 on the centreline).
    max_thrust : array_like, shape (2,)
        Maximum thrust ``K_i`` (N) of each unit, > 0.
    max_thrust_rate : float
        Largest rate of change of the thrust fraction (1/s): ``1 / max_thrust_rate``
        seconds from zero to full thrust.
    max_slew_rate : float
        Largest azimuth turning rate (rad/s).
    names : tuple of str
        Unit names, fixed to :data:`THRUSTER_NAMES` (the JointState names on
        ``/dp/thrusters/command`` and ``/dp/thrusters/state``).
    power : array_like, shape (2,), optional
        Rated (drive) power of each unit (W), > 0; given in a rated file
        (``config/thrusters/supply_rated.yaml``), where ``max_thrust`` is the bollard
        thrust that power delivers.  Informational (reports, capability).
    interaction : ThrusterInteraction, optional
        Thrust loss of a unit in the other's jet (:mod:`dp_core.thruster_interaction`),
        applied by :class:`AzimuthThrusters`; None = no interaction (thesis model).
    allocation_bias : float
        Opposing surge thrust (fraction of the aft unit's maximum, in [0, 0.5]; the
        forward unit takes the same force the other way) that the allocation adds
        through its null space so that neither unit idles near zero thrust, where
        sensor noise in the demand swings its angle
        (:class:`dp_core.allocation.Allocator`). 0 (default) disables it.

    Raises
    ------
    ValueError
        On wrong shapes, non-finite values or values outside the ranges above.
    """

    l_x: np.ndarray
    l_y: np.ndarray
    max_thrust: np.ndarray
    max_thrust_rate: float
    max_slew_rate: float
    names: tuple[str, str] = field(default=THRUSTER_NAMES)
    allocation_bias: float = 0.0
    power: np.ndarray | None = None
    interaction: ThrusterInteraction | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "l_x", _readonly(self.l_x, (2,), "l_x"))
        set_(self, "l_y", _readonly(self.l_y, (2,), "l_y"))
        set_(self, "max_thrust", _readonly(self.max_thrust, (2,), "max_thrust"))
        set_(self, "max_thrust_rate", float(self.max_thrust_rate))
        set_(self, "max_slew_rate", float(self.max_slew_rate))
        if tuple(self.names) != THRUSTER_NAMES:
            raise ValueError(f"names must be {THRUSTER_NAMES}, got {self.names!r}")
        if not (self.l_x[0] < 0.0 < self.l_x[1]):
            raise ValueError(f"l_x must be [aft < 0, forward > 0], got {self.l_x}")
        if _equal_arms(self.l_x[0], self.l_x[1]):
            raise ValueError(f"|l_x[0]| and |l_x[1]| must differ (eq. 26), got {self.l_x}")
        if not np.all(self.max_thrust > 0.0):
            raise ValueError(f"max_thrust must be > 0 N, got {self.max_thrust}")
        for name in ("max_thrust_rate", "max_slew_rate"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0, got {value}")
        set_(self, "allocation_bias", float(self.allocation_bias))
        if not (0.0 <= self.allocation_bias <= 0.5):
            raise ValueError(f"allocation_bias must be in [0, 0.5], got {self.allocation_bias}")
        if self.power is not None:
            set_(self, "power", _readonly(self.power, (2,), "power"))
            if not np.all(self.power > 0.0):
                raise ValueError(f"power must be > 0 W, got {self.power}")

    @classmethod
    def from_section(cls, sec: Section) -> ThrusterParams:
        """Build from the ``thrusters:`` mapping of a YAML file.

        The mapping holds one sub-mapping per unit (``azimuth_aft``,
        ``azimuth_fwd``, each with ``l_x``, ``l_y``, ``max_thrust``) and the
        shared ``max_thrust_rate`` (1/s) and ``max_slew_rate`` (angular rate),
        and optionally ``allocation_bias`` (dimensionless, default 0).

        Raises
        ------
        dp_core.config.ConfigError
            Naming the file and key of the first invalid entry.
        """
        sec.reject_unknown(
            {*THRUSTER_NAMES, "max_thrust_rate", "max_slew_rate", "allocation_bias", "thrust_interaction"}
        )
        units = [sec.section(name) for name in THRUSTER_NAMES]
        for unit in units:
            unit.reject_unknown({"l_x", "l_y", "max_thrust", "power"})
        power = _ratings(units)
        aft, fwd = units
        l_x = [aft.quantity("l_x", "length", lt=0.0), fwd.quantity("l_x", "length", gt=0.0)]
        if _equal_arms(l_x[0], l_x[1]):
            raise fwd.error(
                "l_x",
                f"|l_x| of the two azimuths must differ (thesis eq. 26: sway and yaw couple), "
                f"got {l_x[0]:g} m and {l_x[1]:g} m",
            )
        return cls(
            l_x=np.array(l_x),
            l_y=np.array([u.quantity("l_y", "length", default=0.0) for u in units]),
            max_thrust=np.array([u.quantity("max_thrust", "force", gt=0.0) for u in units]),
            max_thrust_rate=sec.quantity("max_thrust_rate", "rate", gt=0.0),
            max_slew_rate=sec.quantity("max_slew_rate", "angular_rate", gt=0.0),
            allocation_bias=sec.number("allocation_bias", 0.0, ge=0.0, le=0.5),
            power=power,
            interaction=(
                ThrusterInteraction.from_section(sec.section("thrust_interaction"), (l_x[0], l_x[1]))
                if "thrust_interaction" in sec
                else None
            ),
        )


#: Plausible bollard thrust per unit of drive power of a ducted azimuth (N/W = kN/kW):
#: open propellers give about 0.10, well-designed ducted ones up to about 0.20.
BOLLARD_THRUST_PER_POWER = (0.08, 0.25)


def _ratings(units: list[Section]) -> np.ndarray | None:
    """Per-unit rated power (W) when the file gives ratings (all units or none)."""
    rated = [u for u in units if "power" in u]
    if not rated:
        return None
    power = []
    for u in units:
        if "power" not in u:
            raise u.error("power", "missing rating: every unit needs power (W, kW, MW) when one has it")
        p = u.quantity("power", "power", gt=0.0)
        ratio = u.quantity("max_thrust", "force", gt=0.0) / p
        lo, hi = BOLLARD_THRUST_PER_POWER
        if not lo <= ratio <= hi:
            raise u.error(
                "max_thrust",
                f"bollard thrust per power {ratio:.3f} kN/kW is outside {lo}..{hi} kN/kW (ducted azimuths)",
            )
        power.append(p)
    return np.array(power)


def _equal_arms(a: float, b: float) -> bool:
    return abs(abs(a) - abs(b)) <= _LEVER_ARM_EQUAL_TOL * max(abs(a), abs(b))


def load_thrusters(path: str | Path) -> ThrusterParams:
    """Load :class:`ThrusterParams` from the ``thrusters:`` key of a YAML file.

    The default file is ``config/thrusters/azimuths.yaml``.
    """
    return ThrusterParams.from_section(load_yaml(path).section("thrusters"))


def configuration_matrix(params: ThrusterParams) -> np.ndarray:
    """Thrust configuration matrix ``T_a`` (3, 4) of thesis eq. 27 (with ``-l_y`` in N)."""
    lx, ly = params.l_x, params.l_y
    return np.array(
        [
            [1.0, 0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0, 1.0],
            [-ly[0], lx[0], -ly[1], lx[1]],
        ]
    )


class AzimuthThrusters:
    """The two azimuths as actuators: actual state, limits and resulting force.

    Parameters
    ----------
    params : ThrusterParams

    Attributes
    ----------
    fraction : numpy.ndarray, shape (2,)
        Actual thrust fractions in [0, 1] (read-only copy).
    angle : numpy.ndarray, shape (2,)
        Actual azimuth angles (rad) in (-pi, pi] (read-only copy).
    """

    def __init__(self, params: ThrusterParams) -> None:
        self.params = params
        k1, k2 = params.max_thrust.tolist()
        lx1, lx2 = params.l_x.tolist()
        ly1, ly2 = params.l_y.tolist()
        inter = params.interaction
        # Float vector of the step kernel (layout _T_*): K_i and the K_i-scaled lever arms
        # of T_a K_a, the rate limits, the failure codes, the interaction's geometry.
        k = np.zeros(_T_SIZE)
        k[0:2] = k1, k2
        k[2:4] = k1 * lx1, k2 * lx2
        k[4:6] = k1 * ly1, k2 * ly2
        k[_T_RATE], k[_T_SLEW] = params.max_thrust_rate, params.max_slew_rate
        if inter is not None:
            k[_T_INTER : _T_INTER + 4] = (1.0, inter.distance, *inter.diameter)
        self._kv = k
        self._k = (k1, k2)
        self._x = np.zeros(4)  # actual state [f1, f2, a1, a2]
        self._failure: list[str | None] = [None, None]  # set_failure (dp_core.faults)

    # -- state ---------------------------------------------------------------
    @property
    def fraction(self) -> np.ndarray:
        return self._x[0:2].copy()

    @property
    def angle(self) -> np.ndarray:
        return self._x[2:4].copy()

    @property
    def thrust(self) -> np.ndarray:
        """Actual thrust of each unit (N), ``fraction * max_thrust``."""
        x = self._x
        return np.array((x[0] * self._k[0], x[1] * self._k[1]))

    def reset(self, fraction: Any = (0.0, 0.0), angle: Any = (0.0, 0.0)) -> None:
        """Set the actual state (fractions must be in [0, 1]; angles are wrapped)."""
        f1, f2 = _pair(fraction, "fraction")
        a1, a2 = _pair(angle, "angle")
        if not (0.0 <= f1 <= 1.0 and 0.0 <= f2 <= 1.0):
            raise ValueError(f"fraction must be in [0, 1], got [{f1}, {f2}]")
        self._x[:] = (f1, f2, wrap_angle(a1), wrap_angle(a2))

    @property
    def failure(self) -> tuple[str | None, str | None]:
        """Failure mode of each unit (None, ``"zero_thrust"`` or ``"stuck_angle"``)."""
        return self._failure[0], self._failure[1]

    def set_failure(self, unit: int, mode: str | None) -> None:
        """Fail (or, with None, repair) ``unit`` (0 aft, 1 forward).

        ``zero_thrust``: its thrust drops to zero at once and stays there whatever the
        command; ``stuck_angle``: its azimuth stays where it is, its thrust still follows
        the command.  The plant stays honest: :meth:`step` and the state report what
        the failed unit really does.
        """
        if unit not in (0, 1):
            raise ValueError(f"unit must be 0 or 1, got {unit!r}")
        if mode not in (None, "zero_thrust", "stuck_angle"):
            raise ValueError(f"mode must be None, 'zero_thrust' or 'stuck_angle', got {mode!r}")
        self._failure[unit] = mode
        self._kv[_T_FAIL + unit] = _FAILURE_CODES[mode]
        if mode == "zero_thrust":
            self._x[unit] = 0.0

    def configuration_matrix(self) -> np.ndarray:
        """``T_a`` (3, 4) of thesis eq. 27."""
        return configuration_matrix(self.params)

    # -- model ---------------------------------------------------------------
    def force(self, fraction: Any, angle: Any) -> np.ndarray:
        """Generalized force ``tau = T_a K_a u_a`` (thesis eq. 26-27) of a polar state.

        Parameters
        ----------
        fraction : array_like, shape (2,)
            Thrust fractions in [0, 1].
        angle : array_like, shape (2,)
            Azimuth angles (rad), 0 = thrust towards the bow, pi/2 = towards starboard.

        Returns
        -------
        numpy.ndarray, shape (3,)
            ``[X, Y, N]`` (N, N, N*m) about the body origin.

        Raises
        ------
        ValueError
            Wrong shape, non-finite values, or a fraction outside [0, 1].
        """
        f1, f2 = _pair(fraction, "fraction")
        a1, a2 = _pair(angle, "angle")
        if not (0.0 <= f1 <= 1.0 and 0.0 <= f2 <= 1.0):
            raise ValueError(f"fraction must be in [0, 1], got [{f1}, {f2}]")
        return self._tau(f1, a1, f2, a2)

    def _tau(self, f1: float, a1: float, f2: float, a2: float) -> np.ndarray:
        return np.array(_tau(self._kv, f1, a1, f2, a2))

    def step(self, cmd_fraction: Any, cmd_angle: Any, dt: float) -> np.ndarray:
        """Move the actual state towards a command over ``dt`` and return the force.

        The commanded fraction is clipped to [0, 1]; the actual fraction then
        moves towards it by at most ``max_thrust_rate * dt`` and the actual angle
        turns towards the (wrapped) commanded angle the shortest way round by at
        most ``max_slew_rate * dt``.  Thrust is produced along the actual angle
        while the unit slews.

        Parameters
        ----------
        cmd_fraction : array_like, shape (2,)
            Commanded thrust fractions (clipped to [0, 1]).
        cmd_angle : array_like, shape (2,)
            Commanded azimuth angles (rad), any value (wrapped).
        dt : float
            Time step (s), > 0.

        Returns
        -------
        numpy.ndarray, shape (3,)
            ``tau`` of the state at the end of the step (hold it over the next
            plant step).

        Raises
        ------
        ValueError
            Wrong shapes, non-finite commands (nodes never pass NaN), dt <= 0.
        """
        c1, c2 = _pair(cmd_fraction, "cmd_fraction")
        ca1, ca2 = _pair(cmd_angle, "cmd_angle")
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f"dt must be finite and > 0 s, got {dt}")
        return np.array(_step(self._x, self._kv, c1, c2, ca1, ca2, dt))


def toward(x: float, target: float, max_step: float) -> float:
    """``x`` moved towards ``target`` by at most ``max_step`` (the thrust ramp; also the
    allocation's prediction of it)."""
    return _toward(x, target, max_step)


def slew_toward(angle: float, target: float, max_step: float) -> float:
    """``angle`` turned towards ``target`` the shortest way by at most ``max_step`` (rad):
    the azimuth slew of :meth:`AzimuthThrusters.step`, also the allocation's prediction."""
    return _slew(angle, target, max_step)


@jit
def _toward(x: float, target: float, max_step: float) -> float:
    """``x`` moved towards ``target`` by at most ``max_step`` (lands on it exactly)."""
    d = target - x
    if d > max_step:
        return x + max_step
    if d < -max_step:
        return x - max_step
    return target


@jit
def _slew(angle: float, target: float, max_step: float) -> float:
    """Turn ``angle`` towards ``target`` the shortest way by at most ``max_step`` (rad)."""
    d = wrap_scalar(target - angle)
    if d > max_step:
        return wrap_scalar(angle + max_step)
    if d < -max_step:
        return wrap_scalar(angle - max_step)
    return wrap_scalar(target)


# Layout of AzimuthThrusters' float vector: K (2), K l_x (2), K l_y (2), max thrust rate,
# max slew rate, failure codes (2: _FAILURE_CODES), interaction (on, distance, diameters).
_T_RATE, _T_SLEW, _T_FAIL, _T_INTER, _T_SIZE = 6, 7, 8, 10, 14
_FAILURE_CODES = {None: 0.0, "zero_thrust": 1.0, "stuck_angle": 2.0}


@jit
def _tau(k: np.ndarray, f1: float, a1: float, f2: float, a2: float):
    """``T_a K_a u_a`` of the polar state (eq. 26-27), cartesian fractions ``u_a``."""
    ux1 = f1 * math.cos(a1)
    uy1 = f1 * math.sin(a1)
    ux2 = f2 * math.cos(a2)
    uy2 = f2 * math.sin(a2)
    return (
        k[0] * ux1 + k[1] * ux2,
        k[0] * uy1 + k[1] * uy2,
        k[2] * uy1 + k[3] * uy2 - k[4] * ux1 - k[5] * ux2,
    )


@jit
def _step(x: np.ndarray, k: np.ndarray, c1: float, c2: float, ca1: float, ca2: float, dt: float):
    """:meth:`AzimuthThrusters.step` on the state ``x = [f1, f2, a1, a2]`` (in place)."""
    df = k[_T_RATE] * dt
    da = k[_T_SLEW] * dt
    f1 = _toward(x[0], py_min(py_max(c1, 0.0), 1.0), df)
    f2 = _toward(x[1], py_min(py_max(c2, 0.0), 1.0), df)
    a1 = _slew(x[2], ca1, da)
    a2 = _slew(x[3], ca2, da)
    fail1, fail2 = k[_T_FAIL], k[_T_FAIL + 1]
    if fail1 == 1.0:
        f1 = 0.0
    elif fail1 == 2.0:
        a1 = x[2]
    if fail2 == 1.0:
        f2 = 0.0
    elif fail2 == 2.0:
        a2 = x[3]
    x[0], x[1], x[2], x[3] = f1, f2, a1, a2
    if k[_T_INTER] != 0.0:  # thrust lost in the other unit's jet
        g1, g2 = interaction_factors(a1, a2, k[_T_INTER + 1], k[_T_INTER + 2], k[_T_INTER + 3])
        return _tau(k, g1 * f1, a1, g2 * f2, a2)
    return _tau(k, f1, a1, f2, a2)
