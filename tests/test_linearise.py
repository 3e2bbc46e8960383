"""Complex-step Jacobian against central finite differences, and the StateSpace object."""

import math

import numpy as np

from wr_testing import random_controls, random_states
from wingrock.dynamics.linearise import complex_step_jacobian, linearise
from wingrock.dynamics.trim import trim_at_alpha


def central_difference(eom, x, u, h):
    n, m = len(x), len(u)
    J = np.empty((n, n + m))
    z = np.concatenate([x, u])
    for k in range(n + m):
        e = np.zeros(n + m)
        e[k] = h * max(1.0, abs(z[k]))
        zp, zm = z + e, z - e
        J[:, k] = (eom(zp[:n], zp[n:]) - eom(zm[:n], zm[n:])) / (2 * e[k])
    return J


def test_complex_step_matches_finite_differences_step_study(eom, rng):
    """The FD error falls as h^2 toward the complex-step value until round-off takes over."""
    x = random_states(rng, 1, beta_deg=(2, 8))[0]  # |β| > 1°: away from the smoother's kink
    u = random_controls(rng, 1)[0]
    A, B = complex_step_jacobian(eom, x, u)
    J = np.hstack([A, B])
    errors = {h: np.max(np.abs(central_difference(eom, x, u, h) - J) / np.maximum(np.abs(J), 1))
              for h in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6)}
    # second order: each tenfold smaller step divides the error by about 100, so the two
    # methods agree to the truncation error of FD (round-off limits FD near h = 1e-6)
    for h in (1e-2, 1e-3, 1e-4):
        assert 50 < errors[h] / errors[h / 10] < 200
    assert min(errors.values()) < 5e-9


def test_batched_jacobian_equals_pointwise(eom, rng):
    x = random_states(rng, 5)
    u = random_controls(rng, 5)
    A, B = complex_step_jacobian(eom, x, u)
    A2, B2 = complex_step_jacobian(eom, x[3], u[3])
    np.testing.assert_array_equal(A[3], A2)
    np.testing.assert_array_equal(B[3], B2)


def test_state_space_object(eom):
    tp = trim_at_alpha(eom, math.radians(10))
    lm = linearise(eom, tp.x, tp.u)
    ss = lm.state_space()
    assert ss.nstates == 8 and ss.ninputs == 4
    np.testing.assert_allclose(np.sort_complex(ss.poles()), np.sort_complex(np.linalg.eigvals(lm.A)),
                               rtol=1e-10)
