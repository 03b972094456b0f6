"""Thrust loss when one azimuth's jet hits the other (thruster-thruster interaction).

Both azimuths sit on the centreline, so the jet of one can run straight into the
other: the forward unit pushing the vessel ahead (thrust angle near 0) sends its jet
aft onto the aft unit; the aft unit pushing astern (angle near pi) sends its jet
forward onto the forward unit.  The downstream unit then works in the upstream one's
slipstream and delivers less thrust.

Model (the tandem-thruster relations of Dang & Laheij 2004, "Hydrodynamic aspects of
steerable thrusters", MTS Dynamic Positioning Conference, sec. 5.2, as used for
DP capability analyses; relations as commonly quoted, recalled here, not checked
against the paper in this project)::

    t0  = 1 - 0.8 ** ((x / D) ** (2 / 3))                       thrust ratio at phi = 0
    t   = t0 + (1 - t0) * phi**3 / (130 / t0**3 + phi**3)        phi in degrees

with ``x`` the distance between the units, ``D`` the upstream unit's propeller
diameter and ``phi`` the angle between the upstream jet and the line to the
downstream unit.  It is applied to the actual thrust of the downstream unit in
:class:`dp_core.thrusters.AzimuthThrusters` (the allocation does not know it: the
controller's integral action absorbs the loss), and the capability analysis
(:mod:`dp_core.capability`) treats ``phi < sector_half_width`` as a forbidden
sector of the upstream unit or, alternatively, the downstream unit at ``t0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from dp_core._jit import jit
from dp_core.config import Section
from dp_core.frames import wrap_scalar

__all__ = ["ThrusterInteraction", "interaction_factors", "tandem_ratio"]


def tandem_ratio(distance: float, diameter: float, phi_deg: float = 0.0) -> float:
    """Downstream thrust ratio ``T / T0`` (module docstring) at jet offset ``phi_deg`` (deg)."""
    if not (distance > 0.0 and diameter > 0.0):
        raise ValueError(f"distance and diameter must be > 0, got {distance}, {diameter}")
    return _tandem_ratio(float(distance), float(diameter), float(phi_deg))


@jit
def _tandem_ratio(distance: float, diameter: float, phi_deg: float) -> float:
    """:func:`tandem_ratio` without the argument check (compiled)."""
    t0 = 1.0 - 0.8 ** ((distance / diameter) ** (2.0 / 3.0))
    p3 = abs(phi_deg) ** 3
    return t0 + (1.0 - t0) * p3 / (130.0 / t0**3 + p3)


@jit
def interaction_factors(
    angle_aft: float, angle_fwd: float, distance: float, diameter_aft: float, diameter_fwd: float
):
    """:meth:`ThrusterInteraction.factors` on floats (compiled; the plant's thruster step).

    The forward unit's jet points at the aft unit when its thrust angle is 0 (thrust
    ahead, jet astern); the aft unit's when its thrust angle is pi.
    """
    phi_fwd = math.degrees(abs(wrap_scalar(angle_fwd)))  # offset of fwd jet from aft line
    phi_aft = math.degrees(abs(wrap_scalar(angle_aft - math.pi)))
    return (
        _tandem_ratio(distance, diameter_fwd, phi_fwd),
        _tandem_ratio(distance, diameter_aft, phi_aft),
    )


@dataclass(frozen=True)
class ThrusterInteraction:
    """Interaction between the aft (index 0) and forward (index 1) unit on the centreline.

    Attributes
    ----------
    distance : float
        Distance between the two units (m).
    diameter : tuple of float
        Propeller diameters (m) of the aft and forward unit.
    sector_half_width : float
        Half-width (rad) of the forbidden sector around each unit's "jet on the other"
        thrust direction (used by the capability analysis).
    """

    distance: float
    diameter: tuple[float, float]
    sector_half_width: float

    def ratio_loss_at_zero(self) -> tuple[float, float]:
        """``t0`` of the aft unit (in the forward unit's jet) and of the forward unit."""
        return (tandem_ratio(self.distance, self.diameter[1]), tandem_ratio(self.distance, self.diameter[0]))

    def factors(self, angle_aft: float, angle_fwd: float) -> tuple[float, float]:
        """Thrust factors (aft, forward) in [t0, 1] for the actual azimuth angles (rad)
        (:func:`interaction_factors`)."""
        return interaction_factors(
            float(angle_aft), float(angle_fwd), self.distance, self.diameter[0], self.diameter[1]
        )

    @classmethod
    def from_section(cls, sec: Section, l_x: tuple[float, float]) -> ThrusterInteraction:
        """Read ``thrust_interaction: {diameter_aft, diameter_fwd, sector_half_width}``."""
        sec.reject_unknown({"diameter_aft", "diameter_fwd", "sector_half_width"})
        return cls(
            distance=abs(l_x[1] - l_x[0]),
            diameter=(
                sec.quantity("diameter_aft", "length", gt=0.0, le=10.0),
                sec.quantity("diameter_fwd", "length", gt=0.0, le=10.0),
            ),
            sector_half_width=sec.quantity("sector_half_width", "angle", gt=0.0, le=math.radians(60.0)),
        )
