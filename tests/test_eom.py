"""Equations of motion: exact mirror symmetry and an independent body-axis derivation."""

import numpy as np

from wr_testing import random_controls, random_states
from wingrock.dynamics.states import mirror


def test_mirror_symmetry_is_exact(eom, rng):
    x = random_states(rng, 1000)
    u = random_controls(rng, 1000, rudder=False)
    f = eom(x, u)
    xm, um = mirror(x, u)
    fm = eom(xm, um)
    longitudinal, lateral = [0, 2, 4, 7], [1, 3, 5, 6]
    assert np.array_equal(f[:, longitudinal], fm[:, longitudinal])
    assert np.array_equal(f[:, lateral], -fm[:, lateral])


def body_axis_derivative(eom, x, u):
    """ẋ from u, v, w and the full inertia tensor: an independent derivation of eqs 2.1–2.8."""
    par = eom.par
    c = eom.coefficients(x, u)  # the same aerodynamics (thrust included)
    out = np.empty_like(x)
    inertia = np.array([[par.Ix, 0, -par.Ixz], [0, par.Iy, 0], [-par.Ixz, 0, par.Iz]])
    for k, (al, be, V, p, q, r, ph, th) in enumerate(x):
        uu, vv, ww = V * np.cos(al) * np.cos(be), V * np.sin(be), V * np.sin(al) * np.cos(be)
        qbar_s = 0.5 * par.rho_slug_ft3 * V**2 * par.S_ft2
        m, g = par.mass_slug, par.g_ft_s2
        force = qbar_s * c[k, :3] / m
        grav = g * np.array([-np.sin(th), np.cos(th) * np.sin(ph), np.cos(th) * np.cos(ph)])
        omega = np.array([p, q, r])
        vel = np.array([uu, vv, ww])
        vel_dot = force + grav - np.cross(omega, vel)
        Vd = vel @ vel_dot / V
        al_d = (uu * vel_dot[2] - ww * vel_dot[0]) / (uu**2 + ww**2)
        be_d = (V * vel_dot[1] - vv * Vd) / (V**2 * np.cos(be))
        moment = qbar_s * np.array([par.b_ft * c[k, 3], par.cbar_ft * c[k, 4], par.b_ft * c[k, 5]])
        omega_dot = np.linalg.solve(inertia, moment - np.cross(omega, inertia @ omega))
        # Euler-angle rates from ω = E(φ, θ) (φ̇, θ̇, ψ̇)
        E = np.array([[1, 0, -np.sin(th)], [0, np.cos(ph), np.sin(ph) * np.cos(th)],
                      [0, -np.sin(ph), np.cos(ph) * np.cos(th)]])
        euler_dot = np.linalg.solve(E, omega)
        out[k] = [al_d, be_d, Vd, *omega_dot, euler_dot[0], euler_dot[1]]
    return out


def test_wind_axis_equations_match_body_axis_derivation(eom, rng):
    x = random_states(rng, 200)
    u = random_controls(rng, 200)
    f = eom(x, u)
    g = body_axis_derivative(eom, x, u)
    scale = np.maximum(np.abs(f), 1.0)
    assert np.max(np.abs(f - g) / scale) < 1e-12


def test_batch_shapes(eom, rng):
    x = random_states(rng, 12).reshape(3, 4, 8)
    u = random_controls(rng, 12).reshape(3, 4, 4)
    f = eom(x, u)
    assert f.shape == (3, 4, 8)
    # same numbers to round-off (BLAS may sum in another order for another batch size)
    np.testing.assert_allclose(f[1, 2], eom(x[1, 2], u[1, 2]), rtol=1e-13, atol=1e-15)
