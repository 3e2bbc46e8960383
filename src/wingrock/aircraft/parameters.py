"""Mass, inertia, geometry, thrust and atmosphere of an aircraft: one validated object.

Units as in the source data: feet, slugs, seconds, pounds-force; inertia in slug*ft^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields


@dataclass(frozen=True)
class AircraftParameters:
    """Physical data of a rigid aircraft flying in still air of fixed density.

    weight_lbf: weight W (lbf); mass = W / g (slug).
    g_ft_s2: gravitational acceleration (ft/s^2).
    S_ft2, b_ft, cbar_ft: wing reference area (ft^2), span (ft), mean aerodynamic chord (ft).
    Ix, Iy, Iz, Ixz: body-axis moments and product of inertia (slug*ft^2); Ixz enters the
        rolling and yawing equations as in eqs 2.4 and 2.6 of Liebst (1998).
    thrust_lbf: fixed thrust along the body x axis (lbf).
    thrust_arm_ft: thrust line offset below the centre of gravity (ft); positive gives a
        nose-up moment thrust*arm.
    rho_slug_ft3: air density (slug/ft^3), fixed (no altitude change in the model).
    """

    weight_lbf: float
    g_ft_s2: float
    S_ft2: float
    b_ft: float
    cbar_ft: float
    Ix: float
    Iy: float
    Iz: float
    Ixz: float
    thrust_lbf: float
    thrust_arm_ft: float
    rho_slug_ft3: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                raise TypeError(f"aircraft parameter {f.name}={value!r}: expected a number")
            if not math.isfinite(value):
                raise ValueError(f"aircraft parameter {f.name}={value!r}: must be finite")
        for name in ("weight_lbf", "g_ft_s2", "S_ft2", "b_ft", "cbar_ft", "Ix", "Iy", "Iz",
                     "rho_slug_ft3"):
            if getattr(self, name) <= 0:
                raise ValueError(f"aircraft parameter {name}={getattr(self, name)!r}: must be > 0")
        if self.thrust_lbf < 0:
            raise ValueError(f"aircraft parameter thrust_lbf={self.thrust_lbf!r}: must be >= 0")
        if self.Ix * self.Iz - self.Ixz**2 <= 0:
            raise ValueError(
                f"inertia Ix={self.Ix}, Iz={self.Iz}, Ixz={self.Ixz}: the rolling/yawing inertia "
                "matrix must be positive definite (Ix*Iz > Ixz^2)")
        # Triangle inequalities of a physical rigid body (principal moments); keep it loose.
        if self.Ix + self.Iy < self.Iz * (1 - 1e-9) - 2 * abs(self.Ixz):
            raise ValueError(
                f"inertia Ix={self.Ix}, Iy={self.Iy}, Iz={self.Iz}: Ix + Iy < Iz is not a rigid body")

    @property
    def mass_slug(self) -> float:
        return self.weight_lbf / self.g_ft_s2

    def dynamic_pressure(self, V):
        """q̄ = ½ρV² (lbf/ft²) for airspeed V (ft/s)."""
        return 0.5 * self.rho_slug_ft3 * V * V
