"""A second aerodynamic model plugs into the dynamics without touching it."""

import math

import numpy as np
import pytest

from wingrock.aircraft import Aircraft, AircraftParameters
from wingrock.dynamics.eom import EquationsOfMotion
from wingrock.dynamics.linearise import linearise
from wingrock.dynamics.trim import trim_at_alpha


class LinearAero:
    """Textbook linear aerodynamics (stability axes → body axes), complex-safe."""

    name = "linear test model"
    alpha_range_rad = (math.radians(-5), math.radians(20))
    beta_range_rad = (math.radians(-10), math.radians(10))
    control_range_rad = (math.radians(-25), math.radians(25))

    def coefficients(self, alpha, beta, p_hat, q_hat, r_hat, controls):
        de, da, dr = controls[..., 0], controls[..., 1], controls[..., 2]
        CL = 0.2 + 4.5 * alpha + 0.4 * de
        CD = 0.02 + 0.05 * CL * CL
        Cm = 0.02 - 0.6 * alpha - 1.2 * de - 12.0 * q_hat
        CY = -0.8 * beta + 0.15 * dr
        Cl = -0.08 * beta - 0.4 * p_hat + 0.1 * r_hat + 0.05 * da
        Cn = 0.1 * beta - 0.02 * p_hat - 0.15 * r_hat - 0.06 * dr
        sa, ca = np.sin(alpha), np.cos(alpha)
        return np.stack(np.broadcast_arrays(CL * sa - CD * ca, CY, -CL * ca - CD * sa,
                                            Cl, Cm, Cn), axis=-1)


@pytest.fixture
def toy():
    par = AircraftParameters(weight_lbf=20000.0, g_ft_s2=32.174, S_ft2=300.0, b_ft=30.0,
                             cbar_ft=10.0, Ix=10000.0, Iy=50000.0, Iz=55000.0, Ixz=500.0,
                             thrust_lbf=3000.0, thrust_arm_ft=0.0, rho_slug_ft3=0.002)
    return EquationsOfMotion(Aircraft("toy", par, LinearAero()))


def test_trim_and_linearise_a_user_model(toy):
    tp = trim_at_alpha(toy, math.radians(5.0))
    assert np.max(np.abs(toy(tp.x, tp.u))) < 1e-12
    # trim from the closed form: Cm = 0 gives the stabilator
    assert math.degrees(tp.stabilator) == pytest.approx(
        math.degrees((0.02 - 0.6 * math.radians(5.0)) / 1.2), rel=1e-9)
    A = linearise(toy, tp.x, tp.u).A
    # decoupled symmetric model: no lateral-longitudinal coupling at wings-level trim
    assert np.max(np.abs(A[np.ix_([0, 2, 4, 7], [1, 3, 5, 6])])) < 1e-12


def test_object_without_the_interface_is_refused():
    par = AircraftParameters(weight_lbf=1.0, g_ft_s2=32.174, S_ft2=1.0, b_ft=1.0, cbar_ft=1.0,
                             Ix=1.0, Iy=1.0, Iz=1.0, Ixz=0.0, thrust_lbf=0.0,
                             thrust_arm_ft=0.0, rho_slug_ft3=0.002)
    with pytest.raises(TypeError, match="does not implement AeroModel"):
        Aircraft("bad", par, object())


@pytest.mark.parametrize("field, value, match", [
    ("Ix", -1.0, "must be > 0"), ("S_ft2", float("nan"), "must be finite"),
    ("Ixz", 10.0, "positive definite"), ("thrust_lbf", "x", "expected a number"),
])
def test_bad_parameters_are_named(field, value, match):
    kw = dict(weight_lbf=1.0, g_ft_s2=32.174, S_ft2=1.0, b_ft=1.0, cbar_ft=1.0, Ix=1.0,
              Iy=1.0, Iz=1.0, Ixz=0.0, thrust_lbf=0.0, thrust_arm_ft=0.0, rho_slug_ft3=0.002)
    kw[field] = value
    with pytest.raises((ValueError, TypeError), match=match) as info:
        AircraftParameters(**kw)
    assert field in str(info.value)
