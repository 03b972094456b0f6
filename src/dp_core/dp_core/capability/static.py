"""Level 1 (static) DP capability in the manner of DNV-ST-0111 Level 1.

For each environment direction (wind, waves and current co-linear, coming from
``direction`` relative to the bow) and each case (intact, one azimuth failed) it finds
the strongest Beaufort environment in which the mean environmental load can be
balanced by the thrusters within their limits:

* mean loads at wind speed ``V`` (the Beaufort table interpolated linearly in ``V``
  gives ``Hs(V), Tp(V), V_c(V)``): wind from the Blendermann coefficients of
  :mod:`dp_core.environment.wind` (``q C A``, the same code as the simulator), mean
  wave drift ``2 int S(omega) D(omega, beta) d omega`` (long-crested JONSWAP, the
  chosen wave-load model's drift coefficients), current load of the vessel model
  (:meth:`dp_core.vessel.Vessel.current_load` at rest, or the cross-flow drag alone);
* what the thrusters can deliver: the largest ``s`` such that thruster forces
  ``F_i`` inside their thrust discs (inscribed 72-gons, conservative by at most
  0.1 %) produce ``-s tau_env`` (a linear programme, :func:`scipy.optimize.linprog`);
  the environment is held when ``s >= 1``.  Without interaction the same question is
  answered exactly and faster by the allocation's feasibility test
  (:meth:`dp_core.allocation.Allocator.feasible`, exact discs), and for a single
  remaining unit in closed form;
* thruster-thruster interaction (:mod:`dp_core.thruster_interaction`), intact case:
  if the unconstrained optimum points a unit's jet at the other (within the forbidden
  sector), the best of {jet kept outside the sector on either side, downstream unit
  at its in-jet thrust ratio} is taken per unit pair (conservative);
* the limiting wind speed per direction by bisection on ``V`` between the last held
  and the first failed Beaufort level; the limiting Beaufort number is the highest
  level held.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from dp_core.allocation import Allocator
from dp_core.capability.spec import CapabilitySpec
from dp_core.environment.spectra import jonswap
from dp_core.environment.waves import relative_wave_heading
from dp_core.environment.wind import Wind, WindParams
from dp_core.thrusters import THRUSTER_NAMES
from dp_core.vessel import Vessel, rotation

__all__ = ["Level1Result", "StaticCapability", "level1"]

#: Edges of the polygon inscribed in each thrust disc.
N_EDGES = 72
#: Bisection steps on the wind speed (2^-12 of the bracket between two levels: < 2 mm/s).
BISECTION_STEPS = 12
#: Tolerance of the force balance in LP units (sum of the maximum thrusts): ~1e-6, about 1 N.
EQ_TOL = 1e-6
#: Frequency grid of the mean drift integral (rad/s).
OMEGA = np.linspace(0.05, 3.5, 700)


@dataclass(frozen=True)
class Level1Result:
    """Limit in one direction for one case."""

    direction_deg: float
    wind_speed_m_s: float
    beaufort: int
    above_table: bool
    tau_env: tuple[float, float, float]  # environmental load at the limit (N, N, N*m)


class StaticCapability:
    """Mean environmental loads and the static thrust balance of a spec.

    Parameters
    ----------
    spec : CapabilitySpec
    wave_model : object, optional
        Load model with ``drift(omega, beta)``; default from ``spec.waves``.
    """

    def __init__(self, spec: CapabilitySpec, wave_model: object | None = None) -> None:
        self.spec = spec
        vp, tp = spec.vessel, spec.thrusters
        if wave_model is None:
            from dp_core.environment import wave_load_model

            wave_model = wave_load_model(spec.waves["model"], spec.waves["file"], vp)
        self.wave_model = wave_model
        self.vessel = Vessel(vp)
        self._phi = 2.0 * math.pi * np.arange(N_EDGES) / N_EDGES
        self._cos_edge = math.cos(math.pi / N_EDGES)
        self._scale = float(np.sum(tp.max_thrust))  # force unit of the LP
        self._arm = float(np.max(np.abs(tp.l_x))) or 1.0
        lx, ly = tp.l_x / self._arm, tp.l_y / self._arm
        self._a_eq = np.array(
            [[1.0, 0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 1.0, 0.0], [-ly[0], lx[0], -ly[1], lx[1], 0.0]]
        )
        self._edges = []
        for i in range(2):
            e = np.zeros((N_EDGES, 5))
            e[:, 2 * i], e[:, 2 * i + 1] = np.cos(self._phi), np.sin(self._phi)
            self._edges.append(e)
        self._c = np.array([0.0, 0.0, 0.0, 0.0, -1.0])
        self._allocator = Allocator(tp)

    # -- loads -----------------------------------------------------------
    def wind_per_v2(self, direction: float) -> np.ndarray:
        """Wind load (N, N, N*m) per (m/s)^2 of wind from ``direction`` (rad, relative to the bow)."""
        psi = self.spec.heading
        params = WindParams(
            mean_speed=1.0,
            direction_from=psi + direction,
            gusts=False,
            vessel_type=self.spec.wind_vessel_type,
        )
        return Wind(params, self.spec.vessel).force(0.0, np.array([0.0, 0.0, psi]), np.zeros(3))

    def drift_density(self, direction: float) -> np.ndarray:
        """Drift coefficients (3, n_omega) for waves from ``direction`` on :data:`OMEGA`."""
        beta = relative_wave_heading(self.spec.heading + direction, self.spec.heading)
        return np.asarray(self.wave_model.drift(OMEGA, np.full_like(OMEGA, beta)))

    def mean_drift(self, density: np.ndarray, hs: float, tp: float) -> np.ndarray:
        """``2 int S D d omega`` (N, N, N*m) for a long-crested JONSWAP sea."""
        if hs <= 0.0:
            return np.zeros(3)
        s = jonswap(OMEGA, hs, tp, self.spec.table.gamma)
        return 2.0 * np.trapezoid(s * density, OMEGA, axis=-1)

    def current_load(self, direction: float, speed: float) -> np.ndarray:
        """Load (N, N, N*m) of a current coming from ``direction`` on the vessel at rest."""
        psi = self.spec.heading
        to = psi + direction + math.pi
        vc = (speed * math.cos(to), speed * math.sin(to))
        eta = np.array([0.0, 0.0, psi])
        if self.spec.current_load == "vessel":
            return self.vessel.current_load(eta, np.zeros(3), vc)
        nu_r = -(rotation(psi).T @ np.array([vc[0], vc[1], 0.0]))
        return -self.vessel.crossflow_drag(nu_r)

    def environment_load(self, direction: float, wind: float, parts: tuple | None = None) -> np.ndarray:
        """Total mean load at wind speed ``wind`` (m/s) with the table's sea and current."""
        w2, dens = (
            parts if parts is not None else (self.wind_per_v2(direction), self.drift_density(direction))
        )
        hs, tp, cur = self.spec.table.at_wind(wind)
        return wind * wind * w2 + self.mean_drift(dens, hs, tp) + self.current_load(direction, cur)

    # -- thrust balance -------------------------------------------------------
    def _lp(self, tau: np.ndarray, cap: tuple[float, float], half_planes: list) -> tuple[float, np.ndarray]:
        """Largest s with feasible forces producing ``-s tau``; ``half_planes`` = [(unit, n)], n . F <= 0.

        The balance ``B F + s tau = 0`` is met to ``EQ_TOL`` (scaled units, about 1 N): exact
        equality would make a single centreline unit infeasible against rounding-level
        sway and yaw loads (a lone unit can only produce ``N = l_x Y``).
        """
        f = self._scale
        t = np.asarray(tau, dtype=float) / np.array([f, f, f * self._arm])
        a_eq = self._a_eq.copy()
        a_eq[:, 4] = t
        rows = [a_eq, -a_eq]
        rhs = [np.full(3, EQ_TOL), np.full(3, EQ_TOL)]
        bounds = [(None, None)] * 4 + [(0.0, 1e3)]
        for i in range(2):
            c = cap[i] / f
            if c <= 0.0:
                bounds[2 * i] = bounds[2 * i + 1] = (0.0, 0.0)
                continue
            rows.append(self._edges[i])
            rhs.append(np.full(N_EDGES, c * self._cos_edge))
        for unit, (nx, ny) in half_planes:
            r = np.zeros((1, 5))
            r[0, 2 * unit], r[0, 2 * unit + 1] = nx, ny
            rows.append(r)
            rhs.append(np.zeros(1))
        res = linprog(
            c=self._c, A_ub=np.vstack(rows), b_ub=np.concatenate(rhs), bounds=bounds, method="highs"
        )
        if res.status != 0:
            return 0.0, np.zeros(4)
        return float(res.x[4]), res.x[:4] * f

    def scale(self, tau: np.ndarray, failed: str | None = None) -> float:
        """Largest factor ``s`` of ``tau_env`` the thrusters can balance (>= 1: held)."""
        tp = self.spec.thrusters
        cap = [float(tp.max_thrust[0]), float(tp.max_thrust[1])]
        if failed is not None:
            cap[THRUSTER_NAMES.index(failed)] = 0.0
        s, forces = self._lp(tau, (cap[0], cap[1]), [])
        inter = tp.interaction
        if inter is None or failed is not None or s <= 0.0:
            return s
        # (upstream unit, thrust direction that puts its jet on the other unit, downstream unit)
        pairs = [(1, 0.0, 0), (0, math.pi, 1)]
        w = inter.sector_half_width
        hit = []
        for up, d, _down in pairs:
            fx, fy = forces[2 * up], forces[2 * up + 1]
            mag = math.hypot(fx, fy)
            hit.append(mag > 0.01 * cap[up] and abs(math.remainder(math.atan2(fy, fx) - d, 2 * math.pi)) < w)
        if not any(hit):
            return s
        t0 = inter.ratio_loss_at_zero()  # (aft in fwd's jet, fwd in aft's jet)
        options = []
        for k, (up, d, down) in enumerate(pairs):
            if not hit[k]:
                options.append([("none", up, d, down)])
            else:
                options.append([("plus", up, d, down), ("minus", up, d, down), ("degrade", up, d, down)])
        best = 0.0
        for combo in itertools.product(*options):
            c = list(cap)
            planes = []
            for kind, up, d, down in combo:
                if kind == "degrade":
                    c[down] *= t0[down]
                elif kind == "plus":  # angle in [d + w, d + w + pi]: n = (sin(d+w), -cos(d+w)), n.F <= 0
                    planes.append((up, (math.sin(d + w), -math.cos(d + w))))
                elif kind == "minus":  # angle in [d - w - pi, d - w]: n = (-sin(d-w), cos(d-w))
                    planes.append((up, (-math.sin(d - w), math.cos(d - w))))
            best = max(best, self._lp(tau, (c[0], c[1]), planes)[0])
        return best

    def held(self, tau: np.ndarray, failed: str | None = None) -> bool:
        """True if the thrusters can balance ``tau_env`` (same answer as ``scale(tau) >= 1``).

        Fast paths: a single remaining unit on its own (it can only produce ``N = l_x Y
        - l_y X`` within its disc); intact, the allocation's exact disc feasibility
        (:meth:`dp_core.allocation.Allocator.feasible`), then the linear programme only
        when the thrusters interact.
        """
        tp = self.spec.thrusters
        x, y, n = (-float(v) for v in tau)
        if failed is not None:
            j = 1 - THRUSTER_NAMES.index(failed)
            arm = self._arm * self._scale
            ok_moment = abs(n - (tp.l_x[j] * y - tp.l_y[j] * x)) <= EQ_TOL * arm
            return bool(ok_moment and math.hypot(x, y) <= float(tp.max_thrust[j]))
        if not self._allocator.feasible((x, y, n)):
            return False
        return tp.interaction is None or self.scale(tau) >= 1.0

    def limit(self, direction: float, failed: str | None = None) -> Level1Result:
        """Limiting wind speed and Beaufort number for one direction (rad)."""
        table = self.spec.table
        parts = (self.wind_per_v2(direction), self.drift_density(direction))

        def held(v: float) -> bool:
            return self.held(self.environment_load(direction, v, parts), failed)

        lo = 0.0
        for v in table.wind:
            if not held(float(v)):
                hi = float(v)
                break
            lo = float(v)
        else:
            tau = self.environment_load(direction, lo, parts)
            return Level1Result(math.degrees(direction), lo, table.beaufort(lo), True, tuple(tau.tolist()))
        for _ in range(BISECTION_STEPS):
            mid = 0.5 * (lo + hi)
            if held(mid):
                lo = mid
            else:
                hi = mid
        tau = self.environment_load(direction, lo, parts)
        return Level1Result(math.degrees(direction), lo, table.beaufort(lo), False, tuple(tau.tolist()))


def level1(spec: CapabilitySpec) -> dict[str, list[Level1Result]]:
    """Level 1 limits of every case and direction of ``spec``."""
    cap = StaticCapability(spec)
    out = {}
    for case in spec.cases:
        failed = None if case == "intact" else case.removesuffix("_failed")
        out[case] = [cap.limit(float(d), failed) for d in spec.directions]
    return out
