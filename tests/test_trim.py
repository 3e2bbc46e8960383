"""Wings-level trim against published AUTO equilibria (Baumann 1989, Table VII)."""

import math

import numpy as np
import pytest

from wingrock.dynamics.trim import TrimError, trim_at_alpha, trim_at_stabilator


@pytest.mark.parametrize("stab, alpha, theta, V", [
    (-9.923545, 13.43360, 15.38, 338.4),
    (-17.30722, 19.18532, 13.92, 288.7),
])
def test_published_trims_to_printed_digits(eom, stab, alpha, theta, V):
    tp = trim_at_stabilator(eom, math.radians(stab))
    d = tp.as_dict_deg()
    assert round(d["alpha_deg"], 5) == alpha
    assert round(d["theta_deg"], 2) == theta
    assert round(d["V_ft_s"], 1) == V
    assert tp.residual < 1e-12


def test_trim_at_alpha_inverts_trim_at_stabilator(eom):
    tp = trim_at_alpha(eom, math.radians(13.43360168474033))
    assert math.degrees(tp.stabilator) == pytest.approx(-9.923545, abs=1e-9)
    f = eom(tp.x, tp.u)
    assert np.max(np.abs(f)) < 1e-12


def test_table1_condition(eom):
    """Paper Table 1 (α 21.5°): θ 13°, V 275 ft/s."""
    d = trim_at_alpha(eom, math.radians(21.5)).as_dict_deg()
    assert round(d["theta_deg"]) == 13
    assert abs(d["V_ft_s"] - 275) < 1.0


@pytest.mark.parametrize("call, match", [
    (lambda e: trim_at_alpha(e, float("nan")), "not a finite number"),
    (lambda e: trim_at_alpha(e, math.radians(95)), "outside the aerodynamic data"),
    (lambda e: trim_at_alpha(e, math.radians(40)), "no stabilator in"),
    (lambda e: trim_at_stabilator(e, math.radians(-45)), "outside the control range"),
    (lambda e: trim_at_stabilator(e, math.radians(25)), "trims at no alpha"),
    (lambda e: trim_at_alpha(e, math.radians(40), (-1.0, 0.5)), "no equilibrium"),
])
def test_clear_errors(eom, call, match):
    with pytest.raises(TrimError, match=match):
        call(eom)


def test_all_solutions_are_equilibria(eom):
    sols = trim_at_stabilator(eom, math.radians(-15.0), all_solutions=True)
    assert len(sols) >= 1
    for tp in sols:
        assert np.max(np.abs(eom(tp.x, tp.u))) < 1e-10


def test_trim_stays_inside_the_requested_stabilator_range(eom):
    """α 29.9° needs about −29.0° of stabilator: a bracket ending at −28.9° must refuse it,
    whatever the Newton polish converges to."""
    tp = trim_at_alpha(eom, math.radians(29.9))
    assert -30.0 < math.degrees(tp.stabilator) < -28.0
    with pytest.raises(TrimError):
        trim_at_alpha(eom, math.radians(29.9), (math.radians(-28.9), math.radians(30.0)))
