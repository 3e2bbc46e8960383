"""Fixed-gain lateral feedback to the aileron (paper §11) as a closed-loop model.

`ClosedLoop(eom, gains)` is an equations-of-motion object like `EquationsOfMotion`: it adds
δa = −Kp·p̂ − Kβ·β to the aileron command (gains and their units as `FeedbackGains` in
`analysis.trigger`: Kp in degrees of aileron per unit p b/2V, or per rad/s; Kβ in degrees per
radian of sideslip). Everything built on an equations-of-motion object — trim, linearisation,
modes, root locus, continuation and periodic orbits — then analyses the closed loop, nonlinear
terms included. At a wings-level trim β = p = 0, so the trim itself is unchanged. The aileron
is not limited (no saturation): closed-loop results far from trim assume the aileron has the
authority the law asks for.
"""

from __future__ import annotations

import numpy as np

from ..dynamics.eom import EquationsOfMotion
from .trigger import FeedbackGains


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
        if self.gains.kp_units == "p_hat":
            kp_term = np.radians(self.gains.kp_deg) * p * b / (2.0 * V)
        else:
            kp_term = np.radians(self.gains.kp_deg) * p
        return -kp_term - self.gains.kbeta_rad * beta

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
