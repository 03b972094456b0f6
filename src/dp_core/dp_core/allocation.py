"""Thrust allocation for the two azimuths: tau_desired -> (fraction_i, angle_i).

Method (extended thrust formulation, Fossen 2011 section 12.3):

1. Cartesian problem.  With ``B = T_a K_a`` (3, 4) from thesis eq. 27 the
   cartesian commands ``u_a = [u_x1, u_y1, u_x2, u_y2]`` (fractions of ``K_i``)
   must satisfy ``B u_a = tau_d``.  ``B`` has rank 3, so the solutions are
   ``u_a = u_0 + t n`` with the minimum-norm solution ``u_0 = B^+ tau_d``
   (pseudo-inverse precomputed) and the one-dimensional null space ``n``; with
   both units on the centreline ``n`` is the surge split between them
   (``K_1 du_x1 = -K_2 du_x2``).
2. Feasibility.  Each unit must stay inside its thrust circle,
   ``|u_0,i + t n_i| <= 1``: a closed interval of ``t`` per unit (a line through a
   disc).  ``tau_d`` is feasible exactly when the two intervals intersect.  The
   ``t`` chosen is the one closest to ``t_b`` in the intersection, so the result
   is the biased solution (below) whenever that is feasible, and otherwise the
   exact solution with the least departure from it (surge moved to the unit that
   has room).  Either way ``B u_a = tau_d`` exactly (to rounding), and which
   ``t`` is chosen never changes which ``tau_d`` are feasible.
   Bias: ``t_b`` is the smallest null-space step from the minimum-norm solution
   (``t_b >= 0``; 0 without bias: minimum norm) after which the aft unit pushes
   forward and the forward unit aft by at least ``allocation_bias`` of their
   maxima each (a floor on the opposing surge components).  An earlier form
   added the bias on top of the minimum-norm split, which left the forward unit
   at zero surge thrust whenever the demanded surge force was about twice the
   bias: its angle then swung round with the sign of its sway demand (exp6
   seed 30, see step 5); with the floor neither unit's surge component crosses
   zero while the demand is feasible, so neither swings round.  A unit
   demanded near zero thrust points wherever the (noisy) demand points, so its
   angle command swings with the sensor noise; the opposing pair of surge forces
   cancels in ``tau`` but keeps both thrust vectors long, so the same force
   noise turns them through a smaller angle (Fossen 2011 section 12.3: biasing).
   The price is thrust: ``allocation_bias * K_i`` per unit at zero demand.
3. Saturation (``tau_d`` infeasible).  The yaw moment is kept first, because it
   holds the heading and a heading error swings the vessel into larger wind and
   wave loads: the horizontal force ``(X, Y)`` is scaled by the largest factor
   ``s`` in [0, 1) that is feasible with ``N`` kept (bisection; the feasible set
   is convex, so feasibility along the segment is monotone).  If ``N`` alone is
   infeasible, ``X = Y = 0`` and ``N`` is scaled the same way.  The achieved
   ``tau`` is returned and ``saturated`` is set.
4. Polar form.  ``fraction_i = |u_i|``, ``angle_i = atan2(u_yi, u_xi)``.  A unit
   whose demanded fraction is below ``deadband`` (default 0.5 % of maximum) keeps
   its current angle (when one is given) and produces the component of its
   small demand along that angle (never negative), instead of swinging round
   (up to 180 degrees) for a tiny demand reversal.  This costs at most
   ``deadband * K_i`` of force per unit, which the returned achieved ``tau``
   includes.  The null space is not used to choose angles.
5. Actuator rates (``period`` given).  An azimuth slews at ``max_slew_rate``
   (12 deg/s) and ramps its thrust at ``max_thrust_rate``, and it produces
   thrust along its *actual* angle while it slews.  Steps 1-4 assume both units
   are already where they are sent; a unit whose demanded vector swings round
   (its demand passing near zero thrust flips the angle by up to 180 degrees)
   would push at full thrust in the wrong direction for the ten or more seconds
   of the slew, and a controller told that the ideal force was achieved
   integrates the difference and diverges (exp6 seed 30: lost in two minutes;
   with instant slewing the same seed holds; docs/decisions.md).  So, with the
   present actual state of the units, each unit's commanded thrust is cut to
   ``fraction_i * max(0, cos(e_i))**slew_exponent``, ``e_i`` the angle still to
   go at the middle of the coming period (what the slew limit reaches in half a
   period), and the returned ``tau`` is the force the units are predicted to
   deliver on average over that period (mean angle along the slew, mean fraction
   along the thrust ramp): the honest value for the estimator and the
   anti-windup.  The commanded angle is the full target (the unit slews there
   at its own rate).  Without a measured state the allocator uses its own
   prediction of the state at the end of the previous call.

:meth:`Allocator.allocate` runs compiled (numba) on plain floats: it is called at the
control rate in long batch runs.  The geometry is held in one float vector (``_k`` of
:class:`Allocator`; layout ``_K_*`` below).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from dp_core._jit import jit, py_max, py_min
from dp_core.frames import wrap_scalar
from dp_core.thrusters import ThrusterParams, _slew, _toward, configuration_matrix

__all__ = ["Allocation", "Allocator"]

# Bisection on the scale factor s in [0, 1]: 2**-40 ~ 1e-12.
_BISECTION_STEPS = 40
# Slack on the interval intersection test (t is in units of the unit-norm null vector, i.e.
# fractions); absorbs rounding when the two intervals just touch.
_FEASIBILITY_SLACK = 1e-12
#: Default exponent of the thrust cut while a unit slews (tuned on exp6 seeds 1-50,
#: docs/decisions.md).
SLEW_EXPONENT = 2.0

# Layout of the allocator's float vector: B^+ (4 x 3), the null vector (4), per unit
# (qx/|q|^2, qy/|q|^2, e_x, e_y, 1/|q|^2) (2 x 5), B (3 x 4), the bias step t_b, the bias
# floor (on, b, 1/n_x1, 1/n_x2), deadband, slew exponent, max slew rate, max thrust rate.
_K_PINV, _K_NULL, _K_UNITS, _K_B, _K_TBIAS, _K_FLOOR = 0, 12, 16, 26, 38, 39
_K_DEADBAND, _K_EXPONENT, _K_SLEW, _K_RAMP, _K_SIZE = 43, 44, 45, 46, 47


@jit
def _min_norm(k: np.ndarray, X: float, Y: float, N: float):
    """Minimum-norm cartesian solution ``B^+ tau`` (step 1)."""
    return (
        k[0] * X + k[1] * Y + k[2] * N,
        k[3] * X + k[4] * Y + k[5] * N,
        k[6] * X + k[7] * Y + k[8] * N,
        k[9] * X + k[10] * Y + k[11] * N,
    )


@jit
def _interval(k: np.ndarray, u0: float, u1: float, u2: float, u3: float):
    """Null-space coordinates ``[lo, hi]`` keeping both units in their circles (step 2);
    ``ok`` False when there are none."""
    lo, hi = -math.inf, math.inf
    for unit in range(2):
        j = _K_UNITS + 5 * unit
        px, py = (u0, u1) if unit == 0 else (u2, u3)
        r = px * k[j + 2] + py * k[j + 3]
        w2 = (1.0 - r * r) * k[j + 4]
        if w2 < 0.0:
            return False, lo, hi
        m = -(px * k[j] + py * k[j + 1])
        w = math.sqrt(w2)
        lo = py_max(lo, m - w)
        hi = py_min(hi, m + w)
    if lo > hi + _FEASIBILITY_SLACK:
        return False, lo, hi
    return True, lo, hi


@jit
def _bias_step(k: np.ndarray, u0: float, u2: float) -> float:
    """Null-space step of the thruster bias for the minimum-norm solution (step 2)."""
    if k[_K_FLOOR] == 0.0:
        return k[_K_TBIAS]
    b, inv1, inv2 = k[_K_FLOOR + 1], k[_K_FLOOR + 2], k[_K_FLOOR + 3]
    return py_max(py_max(0.0, (b - u0) * inv1), (-b - u2) * inv2)


@jit
def _solve(k: np.ndarray, X: float, Y: float, N: float):
    """Exact cartesian solution closest to the biased one; ``ok`` False if infeasible."""
    u0, u1, u2, u3 = _min_norm(k, X, Y, N)
    ok, lo, hi = _interval(k, u0, u1, u2, u3)
    if not ok:
        return False, u0, u1, u2, u3
    t = py_min(py_max(_bias_step(k, u0, u2), lo), hi)
    if t != 0.0:
        n = _K_NULL
        u0, u1, u2, u3 = u0 + t * k[n], u1 + t * k[n + 1], u2 + t * k[n + 2], u3 + t * k[n + 3]
    return True, u0, u1, u2, u3


@jit
def _largest_scale(k: np.ndarray, X: float, Y: float, N: float, bX: float, bY: float, bN: float) -> float:
    """Largest s in [0, 1] with ``base + s * (X, Y, N)`` feasible (``base`` feasible).

    Bisection; the minimum-norm solution is linear in s, so m_i and the perpendicular
    offsets r_i are too, and each step costs a few flops.
    """
    a0, a1, a2, a3 = _min_norm(k, bX, bY, bN)
    d0, d1, d2, d3 = _min_norm(k, X, Y, N)
    j1, j2 = _K_UNITS, _K_UNITS + 5
    qx, qy, ex, ey, iqq1 = k[j1], k[j1 + 1], k[j1 + 2], k[j1 + 3], k[j1 + 4]
    sx, sy, fx, fy, iqq2 = k[j2], k[j2 + 1], k[j2 + 2], k[j2 + 3], k[j2 + 4]
    r1, dr1 = a0 * ex + a1 * ey, d0 * ex + d1 * ey
    r2, dr2 = a2 * fx + a3 * fy, d2 * fx + d3 * fy
    # m_1 - m_2 = dm0 + s * dm1
    dm0 = -(a0 * qx + a1 * qy) + (a2 * sx + a3 * sy)
    dm1 = -(d0 * qx + d1 * qy) + (d2 * sx + d3 * sy)
    lo, hi = 0.0, 1.0
    for _ in range(_BISECTION_STEPS):
        s = 0.5 * (lo + hi)
        a = r1 + s * dr1
        b = r2 + s * dr2
        w1 = (1.0 - a * a) * iqq1
        w2 = (1.0 - b * b) * iqq2
        if w1 >= 0.0 and w2 >= 0.0 and abs(dm0 + s * dm1) <= math.sqrt(w1) + math.sqrt(w2):
            lo = s
        else:
            hi = s
    return lo


@jit
def _polar(k: np.ndarray, ux: float, uy: float, has_hold: bool, hold: float):
    """Polar form of one unit's cartesian command (step 4), deadband holding ``hold``."""
    f = math.hypot(ux, uy)
    if has_hold and f < k[_K_DEADBAND]:
        a = hold if -math.pi < hold <= math.pi else wrap_scalar(hold)
        return py_max(0.0, ux * math.cos(a) + uy * math.sin(a)), a
    a = math.atan2(uy, ux)
    return py_min(f, 1.0), (math.pi if a == -math.pi else a)


@jit
def _allocate(k: np.ndarray, X: float, Y: float, N: float, has_hold: bool, h0: float, h1: float):
    """Steps 1-4: ``(ok, saturated, f1, a1, f2, a2)``; ``ok`` False if no feasible point
    was found (never expected)."""
    saturated = False
    ok, u0, u1, u2, u3 = _solve(k, X, Y, N)
    if not ok:
        saturated = True
        alone, _, _ = _interval(k, *_min_norm(k, 0.0, 0.0, N))
        if alone:
            scale_xy = _largest_scale(k, X, Y, 0.0, 0.0, 0.0, N)
            scale_n = 1.0
        else:
            scale_xy = 0.0
            scale_n = _largest_scale(k, 0.0, 0.0, N, 0.0, 0.0, 0.0)
        # The bisection's feasibility test and _interval's slack can disagree in the
        # last bits at the boundary: back off by a relative hair until exact.
        for margin in (0.0, 1e-12, 1e-9, 1e-6, 1e-3):
            c = 1.0 - margin
            cn = c if scale_xy == 0.0 else 1.0  # N is kept whole unless it alone saturates
            ok, u0, u1, u2, u3 = _solve(k, c * scale_xy * X, c * scale_xy * Y, cn * scale_n * N)
            if ok:
                break
        if not ok:
            return False, True, 0.0, 0.0, 0.0, 0.0
    f1, a1 = _polar(k, u0, u1, has_hold, h0)
    f2, a2 = _polar(k, u2, u3, has_hold, h1)
    return True, saturated, f1, a1, f2, a2


@jit
def _force(k: np.ndarray, u0: float, u1: float, u2: float, u3: float):
    """``B @ [ux1, uy1, ux2, uy2]``."""
    b = _K_B
    return (
        k[b] * u0 + k[b + 1] * u1 + k[b + 2] * u2 + k[b + 3] * u3,
        k[b + 4] * u0 + k[b + 5] * u1 + k[b + 6] * u2 + k[b + 7] * u3,
        k[b + 8] * u0 + k[b + 9] * u1 + k[b + 10] * u2 + k[b + 11] * u3,
    )


@jit
def _force_polar(k: np.ndarray, f1: float, a1: float, f2: float, a2: float):
    """``B u`` of polar commands."""
    return _force(k, f1 * math.cos(a1), f1 * math.sin(a1), f2 * math.cos(a2), f2 * math.sin(a2))


@jit
def _rate_aware(
    k: np.ndarray, f1: float, f2: float, a1: float, a2: float,
    f01: float, f02: float, a01: float, a02: float, period: float,
):  # fmt: skip
    """Step 5: thrust cut while slewing and the predicted mean force over ``period``.

    Returns ``(cmd1, cmd2, X, Y, N, limited, f_end1, f_end2, a_end1, a_end2)``.
    """
    half_slew = 0.5 * k[_K_SLEW] * period
    ramp = k[_K_RAMP] * period
    limited = False
    out = np.empty(8)  # cmd, f_end, a_end (both units), then ua (4) below
    ua = np.empty(4)
    for i in range(2):
        f, a, f0, a0 = (f1, a1, f01, a01) if i == 0 else (f2, a2, f02, a02)
        a_mid = _slew(a0, a, half_slew)
        c = math.cos(a - a_mid)
        g = py_max(0.0, c) ** k[_K_EXPONENT] if c < 1.0 - 1e-12 else 1.0
        limited = limited or g < 1.0
        cmd = f * g
        fe = _toward(f0, cmd, ramp)
        fm = 0.5 * (f0 + fe)
        ua[2 * i] = fm * math.cos(a_mid)
        ua[2 * i + 1] = fm * math.sin(a_mid)
        out[i] = cmd
        out[2 + i] = fe
        out[4 + i] = _slew(a0, a, 2.0 * half_slew)
    X, Y, N = _force(k, ua[0], ua[1], ua[2], ua[3])
    return out[0], out[1], X, Y, N, limited, out[2], out[3], out[4], out[5]


class Allocation(NamedTuple):
    """Result of :meth:`Allocator.allocate`.

    Attributes
    ----------
    fraction : numpy.ndarray, shape (2,)
        Thrust fractions in [0, 1] (aft, forward).
    angle : numpy.ndarray, shape (2,)
        Azimuth angles (rad) in (-pi, pi].
    tau : numpy.ndarray, shape (3,)
        The generalized force ``T_a K_a u_a`` these commands produce (N, N, N*m).
    saturated : bool
        True when ``tau_d`` was infeasible and had to be reduced.
    slew_limited : bool
        True when a unit's thrust was cut because it is still slewing towards
        its commanded angle (rate-aware allocation only).
    """

    fraction: np.ndarray
    angle: np.ndarray
    tau: np.ndarray
    saturated: bool
    slew_limited: bool = False


def _vector(x: Any, n: int, what: str) -> list[float]:
    """``n`` finite floats from an (n,) array or a sequence, else ValueError."""
    if isinstance(x, np.ndarray):
        if x.shape != (n,):
            raise ValueError(f"{what} must have shape ({n},), got {x.shape}")
        values = x.tolist()
    else:
        try:
            values = [float(v) for v in x]
        except (TypeError, ValueError):
            raise ValueError(f"{what} must be {n} numbers, got {x!r}") from None
        if len(values) != n:
            raise ValueError(f"{what} must have {n} elements, got {len(values)}")
    for v in values:
        if not math.isfinite(v):
            raise ValueError(f"{what} must be finite, got {values}")
    return values


class Allocator:
    """Allocate a demanded generalized force to the two azimuths.

    Parameters
    ----------
    params : ThrusterParams
    deadband : float, optional
        Fraction (of each unit's maximum) below which a unit holds its current
        angle; in [0, 0.1].  0 disables it.
    slew_exponent : float, optional
        ``n`` of the thrust cut ``max(0, cos(e))**n`` while a unit slews (module
        doc, step 5), in [1, 20]; only used when :meth:`allocate` gets a ``period``.
    """

    def __init__(
        self, params: ThrusterParams, deadband: float = 0.005, slew_exponent: float = SLEW_EXPONENT
    ) -> None:
        if not (0.0 <= deadband <= 0.1):
            raise ValueError(f"deadband must be in [0, 0.1], got {deadband}")
        if not (1.0 <= slew_exponent <= 20.0):
            raise ValueError(f"slew_exponent must be in [1, 20], got {slew_exponent}")
        self.params = params
        self._deadband = float(deadband)
        self._slew_exponent = float(slew_exponent)
        # predicted actual state (fractions, angles) at the end of the last rate-aware call
        self._predicted = ((0.0, 0.0), (0.0, 0.0))
        self._failed: int | None = None  # set_failed: the unit taken out of the allocation
        B = configuration_matrix(params) @ np.diag(np.repeat(params.max_thrust, 2))
        if np.linalg.matrix_rank(B) != 3:
            raise ValueError("thruster configuration matrix T_a K_a must have rank 3")
        self.B = B
        self.B.setflags(write=False)
        pinv = np.linalg.pinv(B)  # (4, 3), B^+ = B^T (B B^T)^-1
        null = np.linalg.svd(B)[2][-1]  # unit vector, B @ null = 0
        if null[0] < 0.0:
            null = -null  # t > 0 moves the aft unit forward (x) and, opposite, the forward unit
        # Bias step: aft unit +bias (fraction) in x, so t_b = bias / n_x1.
        self._t_bias = params.allocation_bias / float(null[0]) if params.allocation_bias > 0.0 else 0.0
        # Bias as a floor (step 2): t >= (b - u_x1) / n_x1 keeps the aft unit's surge component
        # >= b, t >= (-b - u_x2) / n_x2 the forward unit's <= -b (n_x2 < 0 for any geometry where
        # the null vector splits surge between the units, which is every centreline pair).
        b = params.allocation_bias
        self._bias_floor = (
            (b, 1.0 / float(null[0]), 1.0 / float(null[2])) if b > 0.0 and null[2] < -1e-9 else None
        )
        # Per unit i the null vector has a 2-D part q_i; it is never zero (each unit's two
        # columns of B are independent, so the other unit cannot absorb the whole null
        # vector).  Along the line p + t q_i, |.| <= 1 is t in m_i -+ w_i with
        # m_i = -(p . q_i) / |q_i|^2 and w_i^2 = (1 - (p . e_i)^2) / |q_i|^2, e_i = q_i
        # turned 90 degrees and normalised.
        self._units = []
        for i in (0, 2):
            qx, qy = float(null[i]), float(null[i + 1])
            qq = qx * qx + qy * qy
            if qq < 1e-12:
                raise ValueError("degenerate thruster geometry: a unit has no null-space freedom")
            norm = math.sqrt(qq)
            self._units.append((i, qx / qq, qy / qq, -qy / norm, qx / norm, 1.0 / qq))
        k = np.zeros(_K_SIZE)
        k[_K_PINV : _K_PINV + 12] = pinv.ravel()
        k[_K_NULL : _K_NULL + 4] = null
        for n, (_, *unit) in enumerate(self._units):
            k[_K_UNITS + 5 * n : _K_UNITS + 5 * n + 5] = unit
        k[_K_B : _K_B + 12] = B.ravel()
        k[_K_TBIAS] = self._t_bias
        if self._bias_floor is not None:
            k[_K_FLOOR : _K_FLOOR + 4] = (1.0, *self._bias_floor)
        k[_K_SLEW], k[_K_RAMP] = params.max_slew_rate, params.max_thrust_rate
        self._k = k
        self._set_tuning()
        # compile (or load) the kernels now (pure functions): a controller node's first
        # cycle is then as fast as the rest
        _allocate(k, 0.0, 0.0, 0.0, True, 0.0, 0.0)
        _rate_aware(k, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1)
        _force_polar(k, 0.0, 0.0, 0.0, 0.0)

    def _set_tuning(self) -> None:
        self._k[_K_DEADBAND], self._k[_K_EXPONENT] = self._deadband, self._slew_exponent

    @property
    def deadband(self) -> float:
        """Fraction below which a unit holds its current angle (step 4)."""
        return self._deadband

    @property
    def slew_exponent(self) -> float:
        """``n`` of the thrust cut ``max(0, cos(e))**n`` while a unit slews (step 5)."""
        return self._slew_exponent

    # -- public --------------------------------------------------------------
    def feasible(self, tau: Any) -> bool:
        """True if ``tau`` (3,) is attainable within both thrust circles."""
        X, Y, N = _vector(tau, 3, "tau")
        return bool(_interval(self._k, *_min_norm(self._k, X, Y, N))[0])

    def max_force(self, direction: float, moment: float = 0.0) -> float:
        """Largest horizontal force (N) attainable in a body direction with yaw moment kept.

        Parameters
        ----------
        direction : float
            Direction of ``(X, Y)`` (rad, 0 = forward, pi/2 = starboard).
        moment : float, optional
            Yaw moment ``N`` (N*m) that must be produced at the same time.

        Returns
        -------
        float
            The magnitude; ``nan`` if ``moment`` alone is not attainable.
        """
        if not (math.isfinite(direction) and math.isfinite(moment)):
            raise ValueError(f"direction and moment must be finite, got {direction}, {moment}")
        if not _interval(self._k, *_min_norm(self._k, 0.0, 0.0, moment))[0]:
            return math.nan
        reach = 2.0 * float(np.sum(self.params.max_thrust))  # strictly beyond attainable
        cx, cy = math.cos(direction), math.sin(direction)
        s = _largest_scale(self._k, reach * cx, reach * cy, 0.0, 0.0, 0.0, moment)
        return s * reach

    @property
    def predicted_state(self) -> tuple[np.ndarray, np.ndarray]:
        """``(fraction (2,), angle (2,))`` the units are predicted to have at the end of the
        period of the last rate-aware :meth:`allocate` (zeros before the first)."""
        f, a = self._predicted
        return np.array(f), np.array(a)

    def reset_state(self, fraction: Any = (0.0, 0.0), angle: Any = (0.0, 0.0)) -> None:
        """Set the predicted actual state (e.g. from a thruster state message)."""
        f = _vector(fraction, 2, "fraction")
        a = _vector(angle, 2, "angle")
        self._predicted = ((f[0], f[1]), (a[0], a[1]))

    @property
    def failed(self) -> int | None:
        """The unit taken out of the allocation (0 aft, 1 forward), or None."""
        return self._failed

    def set_failed(self, unit: int | None) -> None:
        """Take ``unit`` out (None: both in).  With one unit the allocation commands the
        failed one to zero thrust and gives the demanded horizontal force (X, Y) to the
        other, scaled into its thrust circle (position first); the demanded yaw moment N
        is then added to the moment of that side force, ``l_x * Y``, with the thrust left
        in the circle: the unit's side force becomes ``Y + N / l_x``, clipped to the circle
        (dp_core.thruster_monitor)."""
        if unit not in (None, 0, 1):
            raise ValueError(f"unit must be None, 0 or 1, got {unit!r}")
        self._failed = unit

    def _single(self, X: float, Y: float, N: float, hold: list[float] | None) -> tuple[list, list, bool]:
        j = 1 - self._failed
        k = float(self.params.max_thrust[j])
        ux, uy = X / k, Y / k
        f = math.hypot(ux, uy)
        saturated = f > 1.0  # position first: (X, Y) scaled into the thrust circle
        if saturated:
            ux, uy = ux / f, uy / f
        # N on top of the side force's own moment, from the thrust left over (position first)
        room = math.sqrt(max(0.0, 1.0 - ux * ux))
        uy += max(-room - uy, min(room - uy, N / float(self.params.l_x[j]) / k))
        fr, ang = [0.0, 0.0], [0.0, 0.0] if hold is None else list(hold)
        fr[j], ang[j] = _polar(self._k, ux, uy, hold is not None, 0.0 if hold is None else hold[j])
        return fr, ang, saturated

    def allocate(
        self,
        tau_d: Any,
        current_angle: Any = None,
        current_fraction: Any = None,
        period: float | None = None,
    ) -> Allocation:
        """Thruster commands producing ``tau_d`` (or the nearest attainable, see module doc).

        Parameters
        ----------
        tau_d : array_like, shape (3,)
            Demanded ``[X, Y, N]`` (N, N, N*m), body frame.
        current_angle : array_like, shape (2,), optional
            Present (actual) azimuth angles (rad); a unit with a demand below the
            deadband keeps its angle.  None: always point along the demand, or, with
            ``period``, the allocator's own prediction of the angles.
        current_fraction : array_like, shape (2,), optional
            Present (actual) thrust fractions; with ``period`` only (None: the
            allocator's prediction).
        period : float, optional
            The control period (s) the commands hold for.  Given: rate-aware
            allocation (module doc, step 5): thrust cut while a unit slews and
            ``tau`` the predicted mean force over the period.  None: the units are
            assumed to reach their commands at once.

        Returns
        -------
        Allocation

        Raises
        ------
        ValueError
            Wrong shapes or non-finite input.
        """
        X, Y, N = _vector(tau_d, 3, "tau_d")
        if period is not None:
            if not (math.isfinite(period) and period > 0.0):
                raise ValueError(f"period must be finite and > 0 s, got {period}")
            f0, a0 = self._predicted
            if current_angle is not None:
                a0 = tuple(_vector(current_angle, 2, "current_angle"))
            if current_fraction is not None:
                f0 = tuple(_vector(current_fraction, 2, "current_fraction"))
            hold = list(a0)
        else:
            hold = None if current_angle is None else _vector(current_angle, 2, "current_angle")
        if self._failed is not None:
            fr, ang, saturated = self._single(X, Y, N, hold)
            if period is not None:
                return self._rate_aware(tuple(fr), tuple(ang), f0, a0, period, saturated)
            tau = np.array(_force_polar(self._k, fr[0], ang[0], fr[1], ang[1]))
            return Allocation(np.array(fr), np.array(ang), tau, saturated)
        has_hold = hold is not None
        ok, saturated, f1, a1, f2, a2 = _allocate(
            self._k, X, Y, N, has_hold, hold[0] if has_hold else 0.0, hold[1] if has_hold else 0.0
        )
        if not ok:
            raise RuntimeError(f"allocation found no feasible point for tau_d = {tau_d!r}")
        if period is not None:
            return self._rate_aware((f1, f2), (a1, a2), f0, a0, period, saturated)
        # achieved force of the polar commands actually returned
        tau = np.array(_force_polar(self._k, f1, a1, f2, a2))
        return Allocation(np.array((f1, f2)), np.array((a1, a2)), tau, saturated)

    def _rate_aware(
        self,
        f: tuple[float, float],
        a: tuple[float, float],
        f0: tuple[float, float],
        a0: tuple[float, float],
        period: float,
        saturated: bool,
    ) -> Allocation:
        """Thrust cut while slewing and the predicted mean force over ``period`` (step 5)."""
        c1, c2, X, Y, N, limited, fe1, fe2, ae1, ae2 = _rate_aware(
            self._k, f[0], f[1], a[0], a[1], f0[0], f0[1], a0[0], a0[1], period
        )
        self._predicted = ((fe1, fe2), (ae1, ae2))
        return Allocation(np.array((c1, c2)), np.array(a), np.array((X, Y, N)), saturated, bool(limited))
