"""Fixed-gain lateral feedback to the aileron (paper §11) as a closed-loop model.

`FeedbackGains` holds the gains and their units (Kp in degrees of aileron per unit p b/2V,
or per rad/s; Kβ in degrees per radian of sideslip; docs/trigger.md explains the choice).
`ClosedLoop(eom, gains)` is an equations-of-motion object like `EquationsOfMotion`: it adds
δa = −Kp·p̂ − Kβ·β to the aileron command. Everything built on an equations-of-motion object — trim, linearisation,
modes, root locus, continuation and periodic orbits — then analyses the closed loop, nonlinear
terms included. At a wings-level trim β = p = 0, so the trim itself is unchanged. The aileron
is not limited (no saturation): closed-loop results far from trim assume the aileron has the
authority the law asks for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dynamics.eom import EquationsOfMotion


class GainError(ValueError):
    """A feedback gain that is not a finite number, or unknown gain units."""


@dataclass(frozen=True)
class FeedbackGains:
    """δa = −Kp·p − Kβ·β (paper eqs 11.1, 11.3), aileron in degrees.

    kp_deg: the roll-rate gain, degrees of aileron per unit of p b/2V (kp_units="p_hat", the
        default, the convention of docs/trigger.md) or per rad/s of p (kp_units="rad_s");
    kbeta_deg_per_rad: degrees of aileron per radian of sideslip.
    The paper's values: Kp = 50, Kβ = 20.
    """

    kp_deg: float = 0.0
    kbeta_deg_per_rad: float = 0.0
    kp_units: str = "p_hat"

    def __post_init__(self):
        for name in ("kp_deg", "kbeta_deg_per_rad"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise GainError(f"feedback gain {name}={v!r}: expected a finite number")
        if self.kp_units not in KP_UNITS:
            raise GainError(f"kp_units={self.kp_units!r}: expected one of {KP_UNITS}")

    def kp_rad_per_phat(self, V, b_ft):
        """Radians of aileron per unit p b/2V at airspeed V (ft/s), span b (ft)."""
        k = math.radians(self.kp_deg)
        return k if self.kp_units == "p_hat" else k * 2.0 * np.asarray(V) / b_ft

    @property
    def kbeta_rad(self) -> float:
        """rad of aileron per rad of sideslip."""
        return math.radians(self.kbeta_deg_per_rad)

    @property
    def active(self) -> bool:
        return self.kp_deg != 0.0 or self.kbeta_deg_per_rad != 0.0

    def label(self) -> str:
        if not self.active:
            return "open loop"
        parts = []
        if self.kp_deg:
            unit = "" if self.kp_units == "p_hat" else " (per rad/s)"
            parts.append(f"Kp={self.kp_deg:g}{unit}")
        if self.kbeta_deg_per_rad:
            parts.append(f"Kβ={self.kbeta_deg_per_rad:g}")
        return ", ".join(parts)


KP_UNITS = ("p_hat", "rad_s")
PAPER_FEEDBACK = {"p": FeedbackGains(50.0, 0.0), "beta": FeedbackGains(0.0, 20.0),
                  "p+beta": FeedbackGains(50.0, 20.0)}


class ClosedLoop:
    """ẋ = f(x, u + Δu(x)) with Δu = (0, −Kp·p̂ − Kβ·β, 0, 0) in rad; batched, complex-safe."""

    def __init__(self, eom: EquationsOfMotion, gains: FeedbackGains):
        if not isinstance(gains, FeedbackGains):
            raise TypeError(f"gains must be a FeedbackGains, got {gains!r}")
        self.open_loop = eom
        self.gains = gains
        self.aircraft = eom.aircraft
        self.par = eom.par

    def feedback(self, x) -> np.ndarray:
        """Aileron increment (rad) for states x (..., 8), internal units."""
        x = np.asarray(x)
        V, p, beta = x[..., 2], x[..., 3], x[..., 1]
        b = self.par.b_ft
        kp = self.gains.kp_rad_per_phat(V, b)  # rad of aileron per unit p b/2V
        return -kp * p * b / (2.0 * V) - self.gains.kbeta_rad * beta

    def _controls(self, x, u):
        x, u = np.asarray(x), np.asarray(u)
        batch = np.broadcast_shapes(x.shape[:-1], u.shape[:-1])
        uc = np.array(np.broadcast_to(u, batch + u.shape[-1:]),
                      dtype=np.result_type(x, u, float))
        uc[..., 1] = uc[..., 1] + self.feedback(x)
        return uc

    def coefficients(self, x, u) -> np.ndarray:
        return self.open_loop.coefficients(x, self._controls(x, u))

    def __call__(self, x, u) -> np.ndarray:
        return self.open_loop(x, self._controls(x, u))
