"""First-order (wave-frequency) motion from motion RAOs, superposed on the low-frequency model.

The alternative to :mod:`dp_core.wave_motion` (a linear model driven by the first-order
force) when the vessel's seakeeping data carry motion RAOs, as ShipX's do: the
wave-frequency displacement is the superposition, over the sea's regular components,
of each component's amplitude times the motion RAO at its frequency and at its
direction relative to the vessel (as MSS does), so it matches ShipX's motion by
construction, including the couplings (roll into yaw) a 3-DOF model lacks::

    xi_k(t) = r(t) Re sum_c A_c H_k(omega_c, beta_c) exp(j theta_c),
    theta_c = omega_c t - k_c . x + eps_c,

with ``H`` the complex motion RAO (surge, sway in m/m, yaw in rad/m), ``x`` the
low-frequency position, ``r(t)`` the environment's start-up ramp, and ``xi_dot`` its
time derivative (the ``j omega_c`` RAO plus the ramp's rate).  The components, the
heading grid and the summation are those of the wave loads
(:class:`dp_core.environment.waves.Waves` with the same sea state and seed), so the
motion and the loads of a run come from the same sea; one kernel sums the one row table
against each component's phasor and against its rate for the displacement and its rate.

Selected with ``first_order_motion: rao`` next to ``model: shipx`` in a scenario's
``waves:`` (or a vessel file's ``wave_loads:``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import numpy as np

from dp_core._jit import jit
from dp_core.environment.wave_loads import MssWaveLoads
from dp_core.environment.waves import Waves, grid_weight, interpolated_sum

__all__ = ["RaoWaveMotion"]


def motion_rao_model(motion: Any) -> MssWaveLoads:
    """The motion RAOs of ``motion`` (``dp_core.mss.MssMotionData``) as a table model:
    interpolated, mirrored and closed in heading exactly as the force RAOs are."""
    zeros = np.zeros_like(np.asarray(motion.motion_amp, dtype=float))
    tables = SimpleNamespace(
        freqs=motion.freqs,
        headings=motion.headings,
        force_amp=motion.motion_amp,
        force_phase=motion.motion_phase,
        drift=zeros,
    )
    return MssWaveLoads(tables)


class RaoWaveMotion:
    """Wave-frequency motion of a sea from motion RAOs (module docstring).

    Parameters
    ----------
    waves : Waves
        The run's sea (its parameters and seed give the same components).
    motion : object
        Motion RAOs with the fields of ``dp_core.mss.MssMotionData`` (``freqs``,
        ``headings``, ``motion_amp``, ``motion_phase``).
    ramp, ramp_rate : callable, optional
        Start-up factor ``r(t)`` in [0, 1] and its rate (1/s): ``Environment.ramp`` and
        ``Environment.ramp_rate``; default none (factor 1).
    """

    def __init__(
        self,
        waves: Waves,
        motion: Any,
        ramp: Callable[[float], float] | None = None,
        ramp_rate: Callable[[float], float] | None = None,
    ) -> None:
        if not isinstance(waves, Waves):
            raise ValueError(f"waves must be a Waves, got {type(waves).__name__}")
        if (ramp is None) != (ramp_rate is None):
            raise ValueError("ramp and ramp_rate go together")
        params = dataclasses.replace(waves.params, include_first_order=True, include_second_order=False)
        rao = motion_rao_model(motion)
        self._disp = Waves(params, rao, waves.seed, heading_step=waves.heading_step)
        mine, theirs = self._disp.phasor_cache, waves.phasor_cache
        if not (np.array_equal(mine.kmat, theirs.kmat) and np.array_equal(mine.eps, theirs.eps)):
            raise ValueError("the motion's sea differs from the loads' (same parameters and seed expected)")
        self._omega = np.ascontiguousarray(self._disp.components.omega, dtype=float)
        # the loads' phasors: the plant asks at the instant and pose the loads are evaluated at
        self._phasors = waves.phasor_cache
        self._ramp, self._ramp_rate = ramp, ramp_rate

    def at(self, t: float, eta_lf: np.ndarray) -> np.ndarray:
        """``[xi, xi_dot]`` (6,): body-frame surge, sway (m), yaw (rad) and their rates at
        time ``t`` (s) for the low-frequency pose ``eta_lf = [north, east, psi]``."""
        if len(eta_lf) != 3:
            raise ValueError(f"eta_lf must have 3 elements, got {len(eta_lf)}")
        psi = float(eta_lf[2])
        rows, inv_step, n_grid = self._disp.first_order_tables(psi)
        er, ei = self._phasors.at(float(t), float(eta_lf[0]), float(eta_lf[1]))
        x = _first_order_pair(er, ei, self._omega, psi, rows, inv_step, n_grid)
        if self._ramp is not None:
            r = self._ramp(t)
            x[3:] = r * x[3:] + self._ramp_rate(t) * x[:3]
            x[:3] *= r
        return x


@jit
def _first_order_pair(
    er: np.ndarray,
    ei: np.ndarray,
    omega: np.ndarray,
    psi: float,
    rows: np.ndarray,
    inv_step: float,
    n_grid: int,
) -> np.ndarray:
    """The displacement and its rate from one row table, ``[xi (3), xi_dot (3)]``: the
    wave-load kernel's first-order sum of ``rows`` against the phasors ``e_c = er_c + j
    ei_c`` (:func:`dp_core.environment.waves.phasors`), and against their time derivative
    ``j omega_c e_c`` (the position a constant: the low-frequency pose moves slowly)."""
    g0, w = grid_weight(psi, inv_step, n_grid)
    n = er.shape[0]
    dr = np.empty(n)
    di = np.empty(n)
    for c in range(n):
        dr[c] = -omega[c] * ei[c]
        di[c] = omega[c] * er[c]
    out = np.empty(6)
    for i in range(3):
        out[i] = interpolated_sum(rows, g0, w, i, er, ei)
        out[3 + i] = interpolated_sum(rows, g0, w, i, dr, di)
    return out
