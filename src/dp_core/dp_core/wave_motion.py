"""First-order (wave-frequency) motion, superposed on the low-frequency vessel model.

Why a separate model
--------------------
The manoeuvring model of eq. 20 uses the low-frequency added mass ``A(w_min)`` and
the low-frequency damping.  At wave frequencies a ship's added mass is about twice
as large in sway and yaw, and the radiation damping is ten times the viscous one:
for the MSS supply vessel, ``A22`` is 2.8e6 kg at 0.1 rad/s and 6.5e6 kg at
0.63 rad/s, ``A66`` 1.2e9 and 2.5e9 kg*m^2, and ``B22`` 8.3e4 and 1.5e6 N*s/m.
Driving eq. 20 with the first-order wave force therefore overstates the
wave-frequency motion: with the parametric force RAOs, 1.1-1.7 times ShipX's
motion RAOs in sway (bow-quartering and beam seas) and 1.6-1.8 times in yaw
(bow-quartering) on 0.5-1.0 rad/s, against 0.7-1.2 and 1.1-1.3 times with this
model (``test_wave_motion.py`` prints the tables).

As in the superposition of wave-frequency and low-frequency motion of Fossen (2011,
*Handbook of Marine Craft Hydrodynamics and Motion Control*), the total motion is
split::

    eta = eta_LF + [R(psi_LF) xi[0:2], xi[2]],      nu = nu_LF + xi_dot

``eta_LF, nu_LF`` from eq. 20 driven by thrust, wind, current and the second-order
wave load, and ``xi`` (body-frame surge, sway, yaw displacements) from the linear
wave-frequency model::

    (M_RB + A_w) xi_ddot + B_w xi_dot + K_c xi = tau_wave1

with ``A_w``, ``B_w`` the added mass and damping at a representative wave frequency
(the peak of the design sea state, from the same hydrodynamic data set) and
``K_c = diag(M_RB + A_w) w_c^2`` a weak restoring term, corner ``w_c`` (default
0.05 rad/s) far below the wave band, that keeps ``xi`` a zero-mean wave-frequency
motion (without it a start-up transient would leave a permanent offset; at
0.4 rad/s it changes the response by 1.6 %).  The model is linear and time
invariant, so it is discretised exactly by zero-order hold of the force.

The constant ``A_w``, ``B_w`` are an approximation: over 0.5-0.9 rad/s the ShipX
``A22`` falls from 6.5e6 to 4.4e6 kg while ``B22`` rises from 0.8e6 to 3.8e6 N*s/m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from dp_core._jit import jit
from dp_core.config import Section
from dp_core.frames import wrap_scalar

__all__ = ["DEFAULT_CORNER_FREQUENCY", "WaveFrequencyMotion", "WaveFrequencyParams"]

#: Corner of the weak restoring term (rad/s): far below the 0.3-2 rad/s wave band.
DEFAULT_CORNER_FREQUENCY = 0.05


@dataclass(frozen=True, eq=False)
class WaveFrequencyParams:
    """Added mass and damping of the vessel at a wave frequency (3 DOF, SI).

    Attributes
    ----------
    frequency : float
        The wave frequency the data belong to (rad/s), > 0.
    M_A : numpy.ndarray
        (3, 3) added mass at ``frequency`` (kg, kg*m, kg*m^2), surge, sway, yaw.
    D : numpy.ndarray
        (3, 3) damping at ``frequency`` (potential plus viscous; N*s/m, N*s, N*m*s).
    """

    frequency: float
    M_A: np.ndarray
    D: np.ndarray

    def __post_init__(self) -> None:
        f = self.frequency
        if isinstance(f, bool) or not isinstance(f, int | float | np.floating | np.integer):
            raise ValueError(f"frequency must be a number, got {f!r}")
        if not (math.isfinite(f) and f > 0.0):
            raise ValueError(f"frequency must be finite and > 0 rad/s, got {f}")
        object.__setattr__(self, "frequency", float(f))
        for key in ("M_A", "D"):
            arr = np.array(getattr(self, key), dtype=float)
            if arr.shape != (3, 3):
                raise ValueError(f"{key} must have shape (3, 3), got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{key} must be finite")
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)

    @classmethod
    def from_section(cls, sec: Section, m_rb: np.ndarray) -> WaveFrequencyParams:
        """Build and validate from a ``wave_frequency:`` mapping of a vessel YAML.

        ``M_RB + M_A`` must be symmetric positive definite and ``D`` symmetric
        positive semi-definite with a positive diagonal (the motion is damped);
        errors name the file and the key.
        """
        sec.reject_unknown(["frequency", "M_A", "D"])
        freq = sec.quantity("frequency", "angular_rate", gt=0.0)
        m_a = sec.quantity("M_A", "si_matrix", shape=(3, 3))
        damping = sec.quantity("D", "si_matrix", shape=(3, 3))
        for key, mat in (("M_A", m_a), ("D", damping)):
            scale = np.sqrt(np.outer(np.abs(np.diag(mat)), np.abs(np.diag(mat)))) + 1e-300
            if np.any(np.abs(mat - mat.T) > 1e-6 * scale):
                raise sec.error(key, "must be symmetric (to 1e-6 relative)")
        if np.linalg.eigvalsh(np.asarray(m_rb) + m_a)[0] <= 0.0:
            raise sec.error("M_A", "M_RB + M_A must be positive definite")
        if np.any(np.diag(damping) <= 0.0):
            raise sec.error("D", f"diagonal must be > 0, got {np.diag(damping).tolist()}")
        if np.linalg.eigvalsh(0.5 * (damping + damping.T))[0] < -1e-9 * np.max(np.diag(damping)):
            raise sec.error("D", "must be positive semi-definite (the motion must not gain energy)")
        return cls(frequency=freq, M_A=0.5 * (m_a + m_a.T), D=0.5 * (damping + damping.T))


class WaveFrequencyMotion:
    """Linear wave-frequency motion ``xi`` driven by the first-order wave load.

    ``(M_RB + A_w) xi_ddot + B_w xi_dot + K_c xi = tau1`` in body axes (see the
    module docstring), advanced exactly for a force held over each step (ZOH).

    Parameters
    ----------
    m_rb : array_like, shape (3, 3)
        Rigid-body inertia M_RB (kg, kg*m, kg*m^2).
    params : WaveFrequencyParams
        Added mass and damping at the wave frequency.
    dt : float
        Step (s), > 0.
    corner_frequency : float
        ``w_c`` of the weak restoring term (rad/s), in (0, 0.2].
    """

    def __init__(
        self,
        m_rb: Any,
        params: WaveFrequencyParams,
        dt: float,
        corner_frequency: float = DEFAULT_CORNER_FREQUENCY,
    ) -> None:
        m_rb = np.array(m_rb, dtype=float)
        if m_rb.shape != (3, 3) or not np.all(np.isfinite(m_rb)):
            raise ValueError(f"m_rb must be a finite (3, 3) array, got shape {m_rb.shape}")
        if not isinstance(params, WaveFrequencyParams):
            raise ValueError(f"params must be WaveFrequencyParams, got {type(params).__name__}")
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be finite and > 0 s, got {dt}")
        if not (math.isfinite(corner_frequency) and 0.0 < corner_frequency <= 0.2):
            raise ValueError(f"corner_frequency must be in (0, 0.2] rad/s, got {corner_frequency}")
        self.params = params
        self.dt = float(dt)
        self.corner_frequency = float(corner_frequency)
        self.M = m_rb + params.M_A
        if np.linalg.eigvalsh(0.5 * (self.M + self.M.T))[0] <= 0.0:
            raise ValueError("M_RB + M_A of the wave-frequency model must be positive definite")
        self.K = np.diag(np.diag(self.M)) * self.corner_frequency**2
        minv = np.linalg.inv(self.M)
        a = np.block([[np.zeros((3, 3)), np.eye(3)], [-minv @ self.K, -minv @ params.D]])
        b = np.vstack([np.zeros((3, 3)), minv])
        # exact ZOH: expm([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]
        big = np.zeros((9, 9))
        big[:6, :6], big[:6, 6:] = a, b
        e = scipy.linalg.expm(big * self.dt)
        self._ad, self._bd = e[:6, :6], e[:6, 6:]
        if np.max(np.abs(np.linalg.eigvals(self._ad))) >= 1.0:
            raise ValueError("wave-frequency model is not stable (check D)")
        self._x = np.zeros(6)

    @property
    def xi(self) -> np.ndarray:
        """Wave-frequency displacement ``[x (m), y (m), psi (rad)]`` in body axes."""
        return self._x[:3].copy()

    @property
    def xi_dot(self) -> np.ndarray:
        """Wave-frequency velocity ``[u (m/s), v (m/s), r (rad/s)]``."""
        return self._x[3:].copy()

    def reset(self) -> None:
        """Back to rest (``xi = xi_dot = 0``)."""
        self._x[:] = 0.0

    def step(self, tau1: Any) -> None:
        """Advance one ``dt`` with the first-order wave load ``tau1`` (3,) held over it."""
        tau1 = np.asarray(tau1, dtype=float)
        if tau1.shape != (3,):
            raise ValueError(f"tau1 must have shape (3,), got {tau1.shape}")
        if not _zoh_step(self._ad, self._bd, self._x, tau1):
            raise ValueError(f"tau1 must be finite, got {tau1}")

    def total(self, eta_lf: Any, nu_lf: Any) -> tuple[np.ndarray, np.ndarray]:
        """Total pose and velocity: the low-frequency state plus the wave-frequency motion.

        ``eta = eta_LF + [R(psi_LF) xi[0:2], xi[2]]`` (NED), ``nu = nu_LF + xi_dot``.
        """
        eta_lf = np.asarray(eta_lf, dtype=float)
        nu_lf = np.asarray(nu_lf, dtype=float)
        if eta_lf.shape != (3,) or nu_lf.shape != (3,):
            raise ValueError(f"eta_lf and nu_lf must have shape (3,), got {eta_lf.shape}, {nu_lf.shape}")
        out = np.empty(6)
        _superpose(np.concatenate((eta_lf, nu_lf)), self._x, out)
        return out[0:3], out[3:6]

    def response(self, omega: Any) -> np.ndarray:
        """Continuous-time transfer ``xi / tau1`` at ``omega`` (rad/s), shape ``(*S, 3, 3)``.

        ``[K_c - omega^2 (M_RB + A_w) + j omega B_w]^-1``: the motion RAO this model gives
        for a complex force RAO ``F`` is ``response(omega) @ F``.
        """
        w = np.asarray(omega, dtype=float)[..., None, None]
        return np.linalg.inv(self.K - w**2 * self.M + 1j * w * self.params.D)


@jit
def _superpose(lf: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    """``out = [eta_LF + [R(psi_LF) xi[0:2], xi[2]], nu_LF + xi_dot]`` for
    ``lf = [eta_LF, nu_LF]``, ``x = [xi, xi_dot]`` (heading wrapped, :func:`wrap_scalar`)."""
    c, s = math.cos(lf[2]), math.sin(lf[2])
    out[0] = lf[0] + c * x[0] - s * x[1]
    out[1] = lf[1] + s * x[0] + c * x[1]
    out[2] = wrap_scalar(lf[2] + x[2])
    for i in range(3):
        out[3 + i] = lf[3 + i] + x[3 + i]


@jit
def _zoh_step(ad: np.ndarray, bd: np.ndarray, x: np.ndarray, u: np.ndarray) -> bool:
    """``x <- ad @ x + bd @ u`` in place; False (``x`` untouched) when ``u`` is not finite."""
    for j in range(u.shape[0]):
        if not math.isfinite(u[j]):
            return False
    n = x.shape[0]
    new = np.empty(n)
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += ad[i, j] * x[j]
        acc2 = 0.0
        for j in range(u.shape[0]):
            acc2 += bd[i, j] * u[j]
        new[i] = acc + acc2
    x[:] = new
    return True
