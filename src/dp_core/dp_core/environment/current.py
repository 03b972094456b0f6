"""Ocean current (thesis sec. 2.2.1, eq. 21).

The current is a horizontal water velocity over ground, uniform in space.  The
thesis uses a constant speed and direction; optionally both vary slowly as
first-order Gauss-Markov processes (Fossen 2011, sec. 8.3), realised here as a
deterministic sum of harmonics so that the same seed and time always give the
same value, whatever the caller's step size.

Direction convention: ``direction_to`` is where the water flows TOWARDS
(oceanographic "set"), clockwise from north (rad).  The vessel model turns the
NED velocity into the relative velocity of eq. 21.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dp_core.config import Section
from dp_core.environment.spectra import gauss_markov_harmonics

__all__ = ["Current", "CurrentParams"]


@dataclass(frozen=True)
class CurrentParams:
    """Current parameters (SI).

    Attributes
    ----------
    speed : float
        Mean speed (m/s), >= 0.
    direction_to : float
        Direction the current flows towards, clockwise from north (rad).
    speed_std : float
        Standard deviation of the slow speed variation (m/s), >= 0; 0 = constant.
    direction_std : float
        Standard deviation of the slow direction variation (rad), >= 0; 0 = constant.
    time_constant : float
        Time constant of both Gauss-Markov variations (s), > 0.
    """

    speed: float
    direction_to: float = 0.0
    speed_std: float = 0.0
    direction_std: float = 0.0
    time_constant: float = 600.0

    def __post_init__(self) -> None:
        for key in ("speed", "direction_to", "speed_std", "direction_std", "time_constant"):
            if not math.isfinite(getattr(self, key)):
                raise ValueError(f"current {key} must be finite, got {getattr(self, key)}")
        if self.speed < 0.0:
            raise ValueError(f"current speed must be >= 0 m/s, got {self.speed}")
        if self.speed_std < 0.0 or self.direction_std < 0.0:
            raise ValueError("current speed_std and direction_std must be >= 0")
        if not self.time_constant > 0.0:
            raise ValueError(f"current time_constant must be > 0 s, got {self.time_constant}")

    @classmethod
    def from_section(cls, sec: Section) -> CurrentParams:
        """Read a ``current:`` mapping (keys: speed, direction_to, speed_std,
        direction_std, time_constant; ``enabled`` is handled by the caller)."""
        sec.reject_unknown(
            {"enabled", "speed", "direction_to", "speed_std", "direction_std", "time_constant"}
        )
        return cls(
            speed=sec.quantity("speed", "speed", ge=0.0),
            direction_to=sec.quantity("direction_to", "angle", 0.0),
            speed_std=sec.quantity("speed_std", "speed", 0.0, ge=0.0),
            direction_std=sec.quantity("direction_std", "angle", 0.0, ge=0.0),
            time_constant=sec.quantity("time_constant", "time", 600.0, gt=0.0),
        )


class Current:
    """Current velocity over ground as a deterministic function of time.

    Parameters
    ----------
    params : CurrentParams
        Mean speed/direction and optional slow variation.
    seed : int
        Seed of the slow variation (unused when it is off).
    """

    def __init__(self, params: CurrentParams, seed: int = 0) -> None:
        self.params = params
        # independent streams, so switching one variation off leaves the other unchanged
        ss_speed, ss_dir = np.random.SeedSequence(seed).spawn(2)
        self._speed = gauss_markov_harmonics(
            params.speed_std, params.time_constant, np.random.default_rng(ss_speed)
        )
        self._direction = gauss_markov_harmonics(
            params.direction_std, params.time_constant, np.random.default_rng(ss_dir)
        )
        self._constant = self._speed is None and self._direction is None
        self._v0 = self._vector(params.speed, params.direction_to)

    @staticmethod
    def _vector(speed: float, direction: float) -> np.ndarray:
        return np.array([speed * math.cos(direction), speed * math.sin(direction)])

    def speed_direction(self, t: float) -> tuple[float, float]:
        """Speed (m/s, >= 0) and direction towards (rad) at time ``t`` (s).

        A slowly varying speed that would go negative is held at 0.
        """
        p = self.params
        speed = p.speed if self._speed is None else max(0.0, p.speed + self._speed(t))
        direction = p.direction_to if self._direction is None else p.direction_to + self._direction(t)
        return speed, direction

    def velocity_ned(self, t: float) -> np.ndarray:
        """Water velocity over ground ``[V_north, V_east]`` (m/s) at time ``t`` (s)."""
        if self._constant:
            return self._v0.copy()
        return self._vector(*self.speed_direction(t))
