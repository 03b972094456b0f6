"""Wind: slowly varying mean, gusts and slowly varying direction; loads by eq. 23-25.

Wind field (Fossen 2011, sec. 8.1; the MSS wind block the thesis used has the same
structure)::

    V(t)     = U10 + dU(t) + u_g(t)          speed at 10 m (m/s), held >= 0
    beta(t)  = direction_from + dbeta(t)     where the wind comes FROM, clockwise from north

``dU`` and ``dbeta`` are first-order Gauss-Markov processes (std, time constant),
``u_g`` the longitudinal gust component with a Harris or NORSOK spectrum
(:data:`dp_core.environment.spectra.GUST_SPECTRA`).  All three are deterministic
sums of harmonics drawn from the seed, so ``Wind(p, v, seed)`` is a pure function
of time.

Loads (thesis eq. 23-25, Fossen 2011 eq. 8.22-8.25), with the RELATIVE wind::

    [u_rw, v_rw] = [u, v] - R(psi)^T V_air        vessel velocity relative to the air (body)
    V_rw         = sqrt(u_rw^2 + v_rw^2)
    gamma_rw     = -atan2(v_rw, u_rw)             relative angle of attack (eq. 25)
    tau_wind     = 1/2 rho_air V_rw^2 [C_X A_Fw, C_Y A_Lw, C_N A_Lw L_oa]

``gamma_rw = 0`` is a head wind (from ahead), ``+pi/2`` a wind from PORT,
``-pi/2`` from starboard, ``+-pi`` from astern (Fossen's convention; for a vessel
at rest ``gamma_rw = psi - beta_to - pi`` with ``beta_to`` the direction the air
moves to, i.e. thesis eq. 25).  A wind from the north pushes a north-facing vessel
astern (``X < 0``); a wind from the east (starboard beam) pushes it to port (``Y < 0``).

Coefficients: Blendermann (1994), "Parameter identification of wind loads on
ships", J. Wind Eng. Ind. Aerodyn. 51, 339-351, as tabulated in Fossen (2021),
*Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Table 10.1::

    C_X = -CD_lAF(gamma) cos(gamma) / den
    C_Y =  CD_t sin(gamma) / den
    C_N = (s_L / L_oa - 0.18 (|gamma| - pi/2)) C_Y
    den = 1 - delta/2 (1 - CD_l / CD_t) sin^2(2 gamma),  CD_l = CD_lAF(gamma) A_Fw / A_Lw

with ``CD_lAF = CD_lAF(0)`` for ``|gamma| <= pi/2`` (wind from ahead) and
``CD_lAF(pi)`` otherwise.  Blendermann's C_N relation is stated for
``0 <= gamma <= pi``; it is used here with ``|gamma|`` so that C_N is odd in
gamma like C_Y (port/starboard symmetry).  ``s_L`` is the longitudinal position
of the centroid of the lateral windage area ahead of midships.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dp_core._jit import jit
from dp_core.config import Section
from dp_core.environment.spectra import GUST_SPECTRA, Harmonics, gauss_markov_harmonics, realise

__all__ = [
    "BLENDERMANN",
    "BlendermannCoefficients",
    "Wind",
    "WindParams",
]


@dataclass(frozen=True)
class BlendermannCoefficients:
    """One row of Blendermann's (1994) wind-load parameter table.

    Attributes
    ----------
    cd_t : float
        Transverse (beam-wind) drag coefficient CD_t.
    cd_l_bow, cd_l_stern : float
        Longitudinal drag coefficients CD_lAF(0) (head wind) and CD_lAF(pi)
        (following wind), referred to the frontal area.
    delta : float
        Cross-force parameter delta.
    kappa : float
        Rolling-moment factor (not used in 3 DOF; kept so the table row is complete).
    """

    cd_t: float
    cd_l_bow: float
    cd_l_stern: float
    delta: float
    kappa: float

    def coefficients(
        self, gamma: float, area_frontal: float, area_lateral: float, centroid_ratio: float
    ) -> tuple[float, float, float]:
        """``(C_X, C_Y, C_N)`` at relative wind angle ``gamma`` (rad, Fossen's convention)."""
        return _blendermann(
            float(gamma), self.cd_t, self.cd_l_bow, self.cd_l_stern, self.delta,
            float(area_frontal), float(area_lateral), float(centroid_ratio),
        )  # fmt: skip


@jit
def _blendermann(
    gamma: float, cd_t: float, cd_l_bow: float, cd_l_stern: float, delta: float,
    area_frontal: float, area_lateral: float, centroid_ratio: float,
) -> tuple[float, float, float]:  # fmt: skip
    """:meth:`BlendermannCoefficients.coefficients` on floats (compiled)."""
    cd_laf = cd_l_bow if abs(gamma) <= 0.5 * math.pi else cd_l_stern
    cd_l = cd_laf * area_frontal / area_lateral
    den = 1.0 - 0.5 * delta * (1.0 - cd_l / cd_t) * math.sin(2.0 * gamma) ** 2
    cx = -cd_laf * math.cos(gamma) / den
    cy = cd_t * math.sin(gamma) / den
    cn = (centroid_ratio - 0.18 * (abs(gamma) - 0.5 * math.pi)) * cy
    return cx, cy, cn


@jit
def _relative_wind(vn: float, ve: float, psi: float, u: float, v: float) -> tuple[float, float]:
    """``(V_rw, gamma_rw)`` of eq. 25 from the air velocity ``(vn, ve)`` over ground (NED)."""
    c, s = math.cos(psi), math.sin(psi)
    u_air, v_air = c * vn + s * ve, -s * vn + c * ve
    u_rw = u - u_air
    v_rw = v - v_air
    return math.hypot(u_rw, v_rw), -math.atan2(v_rw, u_rw)


@jit
def _wind_load(speed: float, beta: float, psi: float, u: float, v: float, k: np.ndarray):
    """Wind load ``[X, Y, N]`` (eq. 23-25) of the wind ``speed`` from ``beta`` (NED) on a
    vessel at heading ``psi`` moving at ``(u, v)``; ``k`` = [CD_t, CD_lAF(0), CD_lAF(pi),
    delta, A_F, A_L, centroid ratio, rho_air, L_oa]."""
    # air velocity in NED: -speed [cos beta, sin beta] (it blows away from beta)
    v_rw, gamma = _relative_wind(-speed * math.cos(beta), -speed * math.sin(beta), psi, u, v)
    cx, cy, cn = _blendermann(gamma, k[0], k[1], k[2], k[3], k[4], k[5], k[6])
    q = 0.5 * k[7] * v_rw * v_rw
    return q * cx * k[4], q * cy * k[5], q * cn * k[5] * k[8]


#: Blendermann (1994) parameters [CD_t, CD_lAF(0), CD_lAF(pi), delta, kappa] for a few
#: ship types (numbers from Fossen 2021, Table 10.1; row numbers of that table in comments).
BLENDERMANN: dict[str, BlendermannCoefficients] = {
    "car_carrier": BlendermannCoefficients(0.95, 0.55, 0.60, 0.80, 1.2),  # 1
    "cargo_loaded": BlendermannCoefficients(0.85, 0.65, 0.55, 0.40, 1.7),  # 2
    "container_ship_loaded": BlendermannCoefficients(0.90, 0.55, 0.55, 0.40, 1.4),  # 4
    "diving_support_vessel": BlendermannCoefficients(0.90, 0.60, 0.80, 0.55, 1.7),  # 6
    "ferry": BlendermannCoefficients(0.90, 0.45, 0.50, 0.80, 1.1),  # 8
    "offshore_supply": BlendermannCoefficients(0.90, 0.55, 0.80, 0.55, 1.2),  # 11
    "research_vessel": BlendermannCoefficients(0.85, 0.55, 0.65, 0.60, 1.4),  # 13
    "tanker_loaded": BlendermannCoefficients(0.70, 0.90, 0.55, 0.40, 3.1),  # 15
    "tanker_ballast": BlendermannCoefficients(0.70, 0.75, 0.55, 0.40, 2.2),  # 16
}

#: Lateral-windage centroid ahead of midships as a fraction of L_oa for the default
#: supply vessel. Estimate, not a measurement: an offshore supply vessel carries its
#: accommodation and bridge over roughly the forward 40 % of the hull and a low open
#: cargo deck aft, which puts the centroid of the side profile about 0.1 L_oa forward.
DEFAULT_CENTROID_RATIO = 0.1


@dataclass(frozen=True)
class WindParams:
    """Wind parameters (SI).

    Attributes
    ----------
    mean_speed : float
        Mean wind speed at 10 m, U10 (m/s), >= 0.
    direction_from : float
        Mean direction the wind comes FROM, clockwise from north (rad).
    spectrum : str
        Gust spectrum, a key of :data:`~dp_core.environment.spectra.GUST_SPECTRA`.
    gusts : bool
        Add the gust component (needs ``mean_speed > 0``).
    n_components : int
        Number of gust harmonics (log-spaced in ``[gust_omega_min, gust_omega_max]``).
    gust_omega_min, gust_omega_max : float
        Band of the realised gusts (rad/s).  Harris puts ~5 % of its variance below
        0.005 rad/s at 10 m/s and ~15 % above 3 rad/s; those are left out.
    speed_std, speed_time_constant : float
        Slowly varying mean speed: Gauss-Markov std (m/s) and time constant (s).
    direction_std, direction_time_constant : float
        Slowly varying direction: Gauss-Markov std (rad) and time constant (s).
    rho_air : float
        Air density (kg/m^3); 1.226 is the ISA sea-level value at 15 C.
    vessel_type : str
        Row of :data:`BLENDERMANN`.
    centroid_ratio : float
        ``s_L / L_oa``: lateral windage centroid ahead of midships over L_oa.
    """

    mean_speed: float
    direction_from: float = 0.0
    spectrum: str = "harris"
    gusts: bool = True
    n_components: int = 100
    gust_omega_min: float = 0.005
    gust_omega_max: float = 3.0
    speed_std: float = 0.0
    speed_time_constant: float = 300.0
    direction_std: float = 0.0
    direction_time_constant: float = 300.0
    rho_air: float = 1.226
    vessel_type: str = "offshore_supply"
    centroid_ratio: float = DEFAULT_CENTROID_RATIO

    def __post_init__(self) -> None:
        floats = (
            "mean_speed",
            "direction_from",
            "gust_omega_min",
            "gust_omega_max",
            "speed_std",
            "speed_time_constant",
            "direction_std",
            "direction_time_constant",
            "rho_air",
            "centroid_ratio",
        )
        for key in floats:
            if not math.isfinite(getattr(self, key)):
                raise ValueError(f"wind {key} must be finite, got {getattr(self, key)}")
        if self.mean_speed < 0.0:
            raise ValueError(f"wind mean_speed must be >= 0 m/s, got {self.mean_speed}")
        if self.spectrum not in GUST_SPECTRA:
            raise ValueError(f"unknown gust spectrum {self.spectrum!r}; known: {', '.join(GUST_SPECTRA)}")
        if self.vessel_type not in BLENDERMANN:
            raise ValueError(f"unknown vessel_type {self.vessel_type!r}; known: {', '.join(BLENDERMANN)}")
        if self.n_components < 1:
            raise ValueError(f"wind n_components must be >= 1, got {self.n_components}")
        if not 0.0 < self.gust_omega_min < self.gust_omega_max:
            raise ValueError("need 0 < gust_omega_min < gust_omega_max")
        if self.speed_std < 0.0 or self.direction_std < 0.0:
            raise ValueError("wind speed_std and direction_std must be >= 0")
        if not (self.speed_time_constant > 0.0 and self.direction_time_constant > 0.0):
            raise ValueError("wind time constants must be > 0 s")
        if not self.rho_air > 0.0:
            raise ValueError(f"rho_air must be > 0, got {self.rho_air}")

    @classmethod
    def from_section(cls, sec: Section) -> WindParams:
        """Read a ``wind:`` mapping (``enabled`` is handled by the caller)."""
        d = cls.__dataclass_fields__
        sec.reject_unknown({"enabled", *d})
        values = dict(
            mean_speed=sec.quantity("mean_speed", "speed", ge=0.0),
            direction_from=sec.quantity("direction_from", "angle", 0.0),
            spectrum=sec.string("spectrum", d["spectrum"].default, choices=list(GUST_SPECTRA)),
            gusts=sec.boolean("gusts", d["gusts"].default),
            n_components=sec.integer("n_components", d["n_components"].default, min=1, max=2000),
            gust_omega_min=sec.quantity(
                "gust_omega_min", "angular_rate", d["gust_omega_min"].default, gt=0.0
            ),
            gust_omega_max=sec.quantity(
                "gust_omega_max", "angular_rate", d["gust_omega_max"].default, gt=0.0
            ),
            speed_std=sec.quantity("speed_std", "speed", 0.0, ge=0.0),
            speed_time_constant=sec.quantity(
                "speed_time_constant", "time", d["speed_time_constant"].default, gt=0.0
            ),
            direction_std=sec.quantity("direction_std", "angle", 0.0, ge=0.0),
            direction_time_constant=sec.quantity(
                "direction_time_constant", "time", d["direction_time_constant"].default, gt=0.0
            ),
            rho_air=sec.quantity("rho_air", "density", d["rho_air"].default, gt=0.0),
            vessel_type=sec.string("vessel_type", d["vessel_type"].default, choices=list(BLENDERMANN)),
            centroid_ratio=sec.number("centroid_ratio", d["centroid_ratio"].default, gt=-0.5, lt=0.5),
        )
        try:
            return cls(**values)
        except ValueError as exc:  # the one cross-field check: the gust band
            raise sec.error("gust_omega_max", str(exc)) from None


class Wind:
    """Wind velocity and wind loads on the vessel, deterministic in time.

    Parameters
    ----------
    params : WindParams
        Wind field and coefficient choice.
    vessel_params : object
        Anything with ``area_frontal_wind``, ``area_lateral_wind`` (m^2) and
        ``loa`` (m), e.g. :class:`dp_core.vessel_params.VesselParams`.
    seed : int
        Seed of the gust and slow-variation realisations.
    """

    def __init__(self, params: WindParams, vessel_params: Any, seed: int = 0) -> None:
        self.params = params
        self.area_frontal = float(vessel_params.area_frontal_wind)
        self.area_lateral = float(vessel_params.area_lateral_wind)
        self.loa = float(vessel_params.loa)
        for name, value in (
            ("area_frontal_wind", self.area_frontal),
            ("area_lateral_wind", self.area_lateral),
        ):
            if not value > 0.0:
                raise ValueError(f"vessel {name} must be > 0 m^2, got {value}")
        if not self.loa > 0.0:
            raise ValueError(f"vessel loa must be > 0 m, got {self.loa}")
        self.coefficients = BLENDERMANN[params.vessel_type]
        c = self.coefficients
        self._k = np.array(
            [c.cd_t, c.cd_l_bow, c.cd_l_stern, c.delta, self.area_frontal, self.area_lateral,
             params.centroid_ratio, params.rho_air, self.loa]
        )  # fmt: skip
        _wind_load(0.0, 0.0, 0.0, 0.0, 0.0, self._k)  # compile (or load) the kernel now

        # independent random streams: switching one part off leaves the others unchanged
        rng_gust, rng_speed, rng_dir = (
            np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3)
        )
        self.gust: Harmonics | None = None
        if params.gusts and params.mean_speed > 0.0:
            spec = GUST_SPECTRA[params.spectrum]
            u10 = params.mean_speed
            self.gust = realise(
                lambda w: spec(w, u10),
                params.gust_omega_min,
                params.gust_omega_max,
                params.n_components,
                rng_gust,
            )
        self.slow_speed = gauss_markov_harmonics(params.speed_std, params.speed_time_constant, rng_speed)
        self.slow_direction = gauss_markov_harmonics(
            params.direction_std, params.direction_time_constant, rng_dir
        )

        # all harmonics in one array; row k of _amp selects signal k (gust, dU, dbeta)
        parts = [self.gust, self.slow_speed, self.slow_direction]
        present = [h for h in parts if h is not None]
        if present:
            self._omega = np.concatenate([h.omega for h in present])
            self._phase = np.concatenate([h.phase for h in present])
            self._amp = np.zeros((3, self._omega.size))
            i = 0
            for row, h in enumerate(parts):
                if h is not None:
                    self._amp[row, i : i + h.omega.size] = h.amplitude
                    i += h.omega.size
        else:
            self._omega = None
        self._t_cache: float | None = None
        self._state_cache = (params.mean_speed, params.direction_from)

    # -- wind field ----------------------------------------------------------
    def speed_direction(self, t: float) -> tuple[float, float]:
        """Wind speed at 10 m (m/s, >= 0) and direction FROM (rad, clockwise from north)."""
        if self._omega is None:
            return self._state_cache
        if t != self._t_cache:
            g, du, db = _harmonic_sum(float(t), self._omega, self._phase, self._amp)
            p = self.params
            self._state_cache = (max(0.0, p.mean_speed + du + g), p.direction_from + db)
            self._t_cache = t
        return self._state_cache

    def velocity_ned(self, t: float) -> np.ndarray:
        """Air velocity over ground ``[V_north, V_east]`` (m/s), direction of motion."""
        speed, beta = self.speed_direction(t)
        return np.array([-speed * math.cos(beta), -speed * math.sin(beta)])

    # -- loads ---------------------------------------------------------------
    def relative_wind(self, t: float, eta: np.ndarray, nu: np.ndarray) -> tuple[float, float]:
        """Relative wind speed ``V_rw`` (m/s) and angle of attack ``gamma_rw`` (rad, eq. 25).

        ``gamma_rw = 0`` head wind, ``+pi/2`` from port, ``-pi/2`` from starboard.
        """
        if len(eta) != 3 or len(nu) != 3:
            raise ValueError(f"eta and nu must have 3 elements, got {len(eta)} and {len(nu)}")
        speed, beta = self.speed_direction(t)
        # air velocity in NED: -speed [cos beta, sin beta] (it blows away from beta)
        air = (-speed * math.cos(beta), -speed * math.sin(beta))
        return self.relative_wind_from_air(air, float(eta[2]), nu)

    @staticmethod
    def relative_wind_from_air(air_ned: Any, psi: float, nu: Any) -> tuple[float, float]:
        """``(V_rw, gamma_rw)`` of eq. 25 from the air velocity over ground ``[V_n, V_e]`` (m/s).

        The same relation as :meth:`relative_wind`, for a given air velocity (what an
        anemometer sees, e.g. in the anemometer node from the published wind field).
        """
        return _relative_wind(float(air_ned[0]), float(air_ned[1]), float(psi), float(nu[0]), float(nu[1]))

    def force(self, t: float, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
        """Wind load ``[X, Y, N]`` (N, N, N*m) in the body frame (eq. 23-24)."""
        if len(eta) != 3 or len(nu) != 3:
            raise ValueError(f"eta and nu must have 3 elements, got {len(eta)} and {len(nu)}")
        speed, beta = self.speed_direction(t)
        return np.array(_wind_load(speed, beta, float(eta[2]), float(nu[0]), float(nu[1]), self._k))


@jit
def _harmonic_sum(
    t: float, omega: np.ndarray, phase: np.ndarray, amp: np.ndarray
) -> tuple[float, float, float]:
    """``amp @ cos(omega t + phase)`` for the three wind signals (gust, dU, dbeta)."""
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    for c in range(omega.shape[0]):
        x = math.cos(omega[c] * t + phase[c])
        s0 += amp[0, c] * x
        s1 += amp[1, c] * x
        s2 += amp[2, c] * x
    return s0, s1, s2
