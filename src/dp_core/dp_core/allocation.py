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

:meth:`Allocator.allocate` runs on plain floats (it is called at the control rate
in long batch runs).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from dp_core.frames import wrap_angle
from dp_core.thrusters import ThrusterParams, configuration_matrix, slew_toward, toward

__all__ = ["Allocation", "Allocator"]

# Bisection on the scale factor s in [0, 1]: 2**-40 ~ 1e-12.
_BISECTION_STEPS = 40
# Slack on the interval intersection test (t is in units of the unit-norm null vector, i.e.
# fractions); absorbs rounding when the two intervals just touch.
_FEASIBILITY_SLACK = 1e-12
#: Default exponent of the thrust cut while a unit slews (tuned on exp6 seeds 1-50,
#: docs/decisions.md).
SLEW_EXPONENT = 2.0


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
        self.deadband = float(deadband)
        self.slew_exponent = float(slew_exponent)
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
        # floats for the hot path
        self._pinv = [tuple(row) for row in pinv.tolist()]
        self._null = tuple(null.tolist())
        self._rows = [tuple(row) for row in B.tolist()]

    # -- cartesian core ----------------------------------------------------
    def _min_norm(self, X: float, Y: float, N: float) -> list[float]:
        (a0, b0, c0), (a1, b1, c1), (a2, b2, c2), (a3, b3, c3) = self._pinv
        return [a0 * X + b0 * Y + c0 * N, a1 * X + b1 * Y + c1 * N, a2 * X + b2 * Y + c2 * N,
                a3 * X + b3 * Y + c3 * N]  # fmt: skip

    def _interval(self, u: list[float]) -> tuple[float, float] | None:
        """Null-space coordinates t keeping both units in their circles, or None."""
        lo, hi = -math.inf, math.inf
        for i, qx, qy, ex, ey, iqq in self._units:
            px, py = u[i], u[i + 1]
            r = px * ex + py * ey
            w2 = (1.0 - r * r) * iqq
            if w2 < 0.0:
                return None
            m = -(px * qx + py * qy)
            w = math.sqrt(w2)
            lo = max(lo, m - w)
            hi = min(hi, m + w)
        if lo > hi + _FEASIBILITY_SLACK:
            return None
        return lo, hi

    def _solve(self, X: float, Y: float, N: float) -> list[float] | None:
        """Exact cartesian solution closest to minimum norm, or None if infeasible."""
        u = self._min_norm(X, Y, N)
        iv = self._interval(u)
        if iv is None:
            return None
        t = min(max(self._bias_step(u), iv[0]), iv[1])
        if t != 0.0:
            n0, n1, n2, n3 = self._null
            u = [u[0] + t * n0, u[1] + t * n1, u[2] + t * n2, u[3] + t * n3]
        return u

    def _bias_step(self, u: list[float]) -> float:
        """Null-space step of the thruster bias for the minimum-norm solution ``u`` (step 2)."""
        floor = self._bias_floor
        if floor is None:
            return self._t_bias
        b, inv1, inv2 = floor
        return max(0.0, (b - u[0]) * inv1, (-b - u[2]) * inv2)

    def _largest_scale(self, X: float, Y: float, N: float, base: tuple[float, float, float]) -> float:
        """Largest s in [0, 1] with ``base + s * (X, Y, N)`` feasible (``base`` feasible).

        Bisection; the minimum-norm solution is linear in s, so m_i and the
        perpendicular offsets r_i are too, and each step costs a few flops.
        """
        u0 = self._min_norm(*base)
        du = self._min_norm(X, Y, N)
        (i, qx, qy, ex, ey, iqq1), (j, sx, sy, fx, fy, iqq2) = self._units
        r1, dr1 = u0[i] * ex + u0[i + 1] * ey, du[i] * ex + du[i + 1] * ey
        r2, dr2 = u0[j] * fx + u0[j + 1] * fy, du[j] * fx + du[j + 1] * fy
        # m_1 - m_2 = dm0 + s * dm1
        dm0 = -(u0[i] * qx + u0[i + 1] * qy) + (u0[j] * sx + u0[j + 1] * sy)
        dm1 = -(du[i] * qx + du[i + 1] * qy) + (du[j] * sx + du[j + 1] * sy)
        sqrt = math.sqrt
        lo, hi = 0.0, 1.0
        for _ in range(_BISECTION_STEPS):
            s = 0.5 * (lo + hi)
            a = r1 + s * dr1
            b = r2 + s * dr2
            w1 = (1.0 - a * a) * iqq1
            w2 = (1.0 - b * b) * iqq2
            if w1 >= 0.0 and w2 >= 0.0 and abs(dm0 + s * dm1) <= sqrt(w1) + sqrt(w2):
                lo = s
            else:
                hi = s
        return lo

    # -- public --------------------------------------------------------------
    def feasible(self, tau: Any) -> bool:
        """True if ``tau`` (3,) is attainable within both thrust circles."""
        X, Y, N = _vector(tau, 3, "tau")
        return self._interval(self._min_norm(X, Y, N)) is not None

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
        if self._interval(self._min_norm(0.0, 0.0, moment)) is None:
            return math.nan
        reach = 2.0 * float(np.sum(self.params.max_thrust))  # strictly beyond attainable
        cx, cy = math.cos(direction), math.sin(direction)
        s = self._largest_scale(reach * cx, reach * cy, 0.0, (0.0, 0.0, moment))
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
        fr[j], ang[j] = self._polar(ux, uy, None if hold is None else hold[j])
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
            ua = (fr[0] * math.cos(ang[0]), fr[0] * math.sin(ang[0]), fr[1] * math.cos(ang[1]),
                  fr[1] * math.sin(ang[1]))  # fmt: skip
            tau = self._force(ua)
            return Allocation(np.array(fr), np.array(ang), tau, saturated)
        saturated = False
        u = self._solve(X, Y, N)
        if u is None:
            saturated = True
            if self._interval(self._min_norm(0.0, 0.0, N)) is not None:
                s = self._largest_scale(X, Y, 0.0, (0.0, 0.0, N))
                scale_xy, scale_n = s, 1.0
            else:
                scale_xy = 0.0
                scale_n = self._largest_scale(0.0, 0.0, N, (0.0, 0.0, 0.0))
            # The bisection's feasibility test and _interval's slack can disagree in the
            # last bits at the boundary: back off by a relative hair until exact.
            u = None
            for margin in (0.0, 1e-12, 1e-9, 1e-6, 1e-3):
                k = 1.0 - margin
                kn = k if scale_xy == 0.0 else 1.0  # N is kept whole unless it alone saturates
                Xs, Ys, Ns = k * scale_xy * X, k * scale_xy * Y, kn * scale_n * N
                u = self._solve(Xs, Ys, Ns)
                if u is not None:
                    X, Y, N = Xs, Ys, Ns
                    break
            if u is None:
                raise RuntimeError(f"allocation found no feasible point for tau_d = {tau_d!r}")
        f1, a1 = self._polar(u[0], u[1], None if hold is None else hold[0])
        f2, a2 = self._polar(u[2], u[3], None if hold is None else hold[1])
        if period is not None:
            return self._rate_aware((f1, f2), (a1, a2), f0, a0, period, saturated)
        # achieved force of the polar commands actually returned
        ua = (f1 * math.cos(a1), f1 * math.sin(a1), f2 * math.cos(a2), f2 * math.sin(a2))
        tau = self._force(ua)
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
        p = self.params
        half_slew = 0.5 * p.max_slew_rate * period
        ramp = p.max_thrust_rate * period
        fc, ua, f_end, a_end = [], [], [], []
        limited = False
        for i in (0, 1):
            a_mid = slew_toward(a0[i], a[i], half_slew)
            c = math.cos(a[i] - a_mid)
            g = max(0.0, c) ** self.slew_exponent if c < 1.0 - 1e-12 else 1.0
            limited = limited or g < 1.0
            cmd = f[i] * g
            fe = toward(f0[i], cmd, ramp)
            fm = 0.5 * (f0[i] + fe)
            fc.append(cmd)
            ua += [fm * math.cos(a_mid), fm * math.sin(a_mid)]
            f_end.append(fe)
            a_end.append(slew_toward(a0[i], a[i], 2.0 * half_slew))
        self._predicted = ((f_end[0], f_end[1]), (a_end[0], a_end[1]))
        tau = self._force(ua)
        return Allocation(np.array(fc), np.array(a), tau, saturated, limited)

    def _force(self, ua: Any) -> np.ndarray:
        """``B @ ua`` for the cartesian fractions ``ua = [ux1, uy1, ux2, uy2]`` (floats)."""
        u0, u1, u2, u3 = ua
        (b00, b01, b02, b03), (b10, b11, b12, b13), (b20, b21, b22, b23) = self._rows
        return np.array(
            (
                b00 * u0 + b01 * u1 + b02 * u2 + b03 * u3,
                b10 * u0 + b11 * u1 + b12 * u2 + b13 * u3,
                b20 * u0 + b21 * u1 + b22 * u2 + b23 * u3,
            )
        )

    def _polar(self, ux: float, uy: float, hold: float | None) -> tuple[float, float]:
        f = math.hypot(ux, uy)
        if hold is not None and f < self.deadband:
            a = hold if -math.pi < hold <= math.pi else wrap_angle(hold)
            return max(0.0, ux * math.cos(a) + uy * math.sin(a)), a
        a = math.atan2(uy, ux)
        return min(f, 1.0), (math.pi if a == -math.pi else a)
