"""Closed-loop model against the linear closed loop A − B K and the paper's convention."""

import math

import numpy as np
import pytest

from wingrock.analysis.feedback import ClosedLoop, FeedbackGains, GainError
from wingrock.analysis.rootlocus import root_locus
from wingrock.analysis.trigger import full_model_hopf
from wingrock.dynamics.linearise import linearise
from wingrock.dynamics.trim import trim_at_alpha


@pytest.mark.parametrize("units", ["p_hat", "rad_s"])
def test_linearised_closed_loop_is_a_minus_bk(eom, units):
    gains = FeedbackGains(50.0, 20.0, units)
    cl = ClosedLoop(eom, gains)
    tp = trim_at_alpha(eom, math.radians(21.0))
    assert np.max(np.abs(cl(tp.x, tp.u))) < 1e-12  # the trim is unchanged
    A_cl = linearise(cl, tp.x, tp.u).A
    lm = linearise(eom, tp.x, tp.u)
    K = np.zeros(8)
    b, V = eom.par.b_ft, tp.V
    K[3] = math.radians(50.0) * (b / (2 * V) if units == "p_hat" else 1.0)
    K[1] = math.radians(20.0)
    np.testing.assert_allclose(A_cl, lm.A - np.outer(lm.B[:, 1], K), rtol=1e-12, atol=1e-14)


def test_closed_loop_root_locus_crossing_matches_trigger_module(eom, aircraft):
    """Two routes to the closed-loop Hopf: root locus of the nonlinear closed-loop model and
    the trigger module's bisection on A − B K."""
    gains = FeedbackGains(50.0, 20.0)
    locus = root_locus(ClosedLoop(eom, gains), np.radians([18.0, 25.0]), tol_deg=1e-7)
    (crossing,) = [c for c in locus.crossings if c.direction == "destabilising"]
    hopf = full_model_hopf(aircraft, feedback=gains)
    assert abs(math.degrees(crossing.alpha) - math.degrees(hopf.alpha)) < 1e-5


def test_bad_gains_are_refused(eom):
    with pytest.raises(TypeError, match="FeedbackGains"):
        ClosedLoop(eom, (50, 20))
    with pytest.raises(GainError, match="kp_deg=inf"):
        FeedbackGains(float("inf"), 0.0)
    with pytest.raises(GainError, match="kp_units='deg_s'"):
        FeedbackGains(50.0, 0.0, "deg_s")
