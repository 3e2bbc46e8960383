"""Rigid-body equations of motion in wind-axis variables (paper eqs 2.1–2.8), vectorised.

Two misprints of the paper are corrected here (checked against an independent body-axis
derivation in tests/test_eom.py): in eq. 2.2 the gravity term inside the last bracket is
+g/V cosθ cosφ (the body-z acceleration), and eq. 2.8 is θ̇ = q cosφ − r sinφ.
"""

from __future__ import annotations

import numpy as np

from ..aircraft.aero import N_CONTROLS
from ..aircraft.model import Aircraft
from .states import N_STATES


class EquationsOfMotion:
    """ẋ = f(x, u) for an `Aircraft`.

    x: (..., 8) states α, β (rad), V (ft/s), p, q, r (rad/s), φ, θ (rad).
    u: (..., 4) controls (rad): stabilator, aileron, rudder, differential tail.
    Works with complex inputs (complex-step derivatives) and any leading batch shape.
    """

    def __init__(self, aircraft: Aircraft):
        self.aircraft = aircraft
        par = aircraft.parameters
        self.par = par
        Ix, Iy, Iz, Ixz = par.Ix, par.Iy, par.Iz, par.Ixz
        gamma = 1.0 - Ixz**2 / (Ix * Iz)
        # eq 2.4 and 2.6 coefficients, divided by (1 - Ixz^2/(Ix Iz))
        self._p_qr = -((Iz - Iy) / Ix + Ixz**2 / (Ix * Iz)) / gamma
        self._p_pq = (1.0 - (Iy - Ix) / Iz) * Ixz / Ix / gamma
        self._p_l, self._p_n = 1.0 / (Ix * gamma), Ixz / (Ix * Iz * gamma)
        self._r_pq = (Ixz**2 / (Ix * Iz) - (Iy - Ix) / Iz) / gamma
        self._r_qr = -(1.0 + (Iz - Iy) / Ix) * Ixz / Iz / gamma
        self._r_l, self._r_n = Ixz / (Ix * Iz * gamma), 1.0 / (Iz * gamma)
        self._q_pr, self._q_rp2 = (Iz - Ix) / Iy, Ixz / Iy

    def coefficients(self, x, u) -> np.ndarray:
        """Body-axis coefficients (..., 6) CX, CY, CZ, Cl, Cm, Cn with thrust included."""
        x, u = np.asarray(x), np.asarray(u)
        par = self.par
        alpha, beta, V = x[..., 0], x[..., 1], x[..., 2]
        half_b, half_c = par.b_ft / (2.0 * V), par.cbar_ft / (2.0 * V)
        c = self.aircraft.aero.coefficients(alpha, beta, x[..., 3] * half_b, x[..., 4] * half_c,
                                            x[..., 5] * half_b, u)
        qbar_s = par.dynamic_pressure(V) * par.S_ft2
        thrust_cx = par.thrust_lbf / qbar_s
        return np.concatenate([
            (c[..., 0] + thrust_cx)[..., None], c[..., 1:4],
            (c[..., 4] + thrust_cx * par.thrust_arm_ft / par.cbar_ft)[..., None],
            c[..., 5:6]], axis=-1)

    CHUNK = 4096  # states per pass: keeps the aerodynamic work arrays in cache

    def __call__(self, x, u) -> np.ndarray:
        x, u = np.asarray(x), np.asarray(u)
        if x.shape[-1] != N_STATES or u.shape[-1] != N_CONTROLS:
            raise ValueError(f"expected x (..., {N_STATES}) and u (..., {N_CONTROLS}), "
                             f"got {x.shape} and {u.shape}")
        batch = np.broadcast_shapes(x.shape[:-1], u.shape[:-1])
        n = int(np.prod(batch))
        if n > self.CHUNK:
            xf = np.broadcast_to(x, batch + x.shape[-1:]).reshape(n, N_STATES)
            uf = np.broadcast_to(u, batch + u.shape[-1:]).reshape(n, N_CONTROLS)
            out = np.empty((n, N_STATES), dtype=np.result_type(xf, uf, float))
            for i in range(0, n, self.CHUNK):
                out[i: i + self.CHUNK] = self._derivative(xf[i: i + self.CHUNK],
                                                          uf[i: i + self.CHUNK])
            return out.reshape(batch + (N_STATES,))
        return self._derivative(x, u)

    def _derivative(self, x, u) -> np.ndarray:
        par = self.par
        alpha, beta, V, p, q, r, phi, theta = (x[..., i] for i in range(N_STATES))
        # the aerodynamic coefficients with thrust, as in `coefficients` (not called, to
        # spare its copy of the six coefficients)
        half_b, half_c = par.b_ft / (2.0 * V), par.cbar_ft / (2.0 * V)
        c = self.aircraft.aero.coefficients(alpha, beta, p * half_b, q * half_c, r * half_b, u)
        qbar_s = par.dynamic_pressure(V) * par.S_ft2
        thrust_cx = par.thrust_lbf / qbar_s
        m, g = par.mass_slug, par.g_ft_s2
        # body-axis specific forces including gravity (ft/s^2)
        st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
        ax = qbar_s * (c[..., 0] + thrust_cx) / m - g * st
        ay = qbar_s * c[..., 1] / m + g * ct * sp
        az = qbar_s * c[..., 2] / m + g * ct * cp
        sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
        alpha_dot = q + (-(ax / V + r * sb) * sa + (az / V - p * sb) * ca) / cb
        beta_dot = (-(ax / V * sb + r) * ca + ay / V * cb - (az / V * sb - p) * sa)
        V_dot = ax * ca * cb + ay * sb + az * sa * cb
        L = qbar_s * par.b_ft * c[..., 3]
        M = qbar_s * par.cbar_ft * (c[..., 4] + thrust_cx * par.thrust_arm_ft / par.cbar_ft)
        N = qbar_s * par.b_ft * c[..., 5]
        p_dot = self._p_qr * q * r + self._p_pq * p * q + self._p_l * L + self._p_n * N
        q_dot = M / par.Iy + self._q_pr * p * r + self._q_rp2 * (r * r - p * p)
        r_dot = self._r_pq * p * q + self._r_qr * q * r + self._r_l * L + self._r_n * N
        tt = np.tan(theta)
        phi_dot = p + (q * sp + r * cp) * tt
        theta_dot = q * cp - r * sp
        parts = (alpha_dot, beta_dot, V_dot, p_dot, q_dot, r_dot, phi_dot, theta_dot)
        out = np.empty(np.broadcast_shapes(alpha_dot.shape, theta_dot.shape) + (N_STATES,),
                       dtype=np.result_type(alpha_dot, theta_dot))
        for i, d in enumerate(parts):
            out[..., i] = d
        return out
