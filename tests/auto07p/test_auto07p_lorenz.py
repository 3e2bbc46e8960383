"""Lorenz (sigma = 10, beta = 8/3, parameter rho) through AUTO-07p and wingrock.

The pitchfork of the origin at rho = 1, the Hopf points of C+- at rho = 470/19, and the branch
of (unstable) periodic orbits born there, whose period grows without bound as rho falls to the
first homoclinic orbit near rho = 13.926. AUTO runs compiled (transpile=True).
"""

import math

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

import auto_oracle as ao
import problems as P
import wingrock_side as W

pytestmark = pytest.mark.auto07p

needs_wingrock = pytest.mark.skipif(not W.available(),
                                    reason="wingrock's equilibrium engine is not importable")
needs_wingrock_periodic = pytest.mark.skipif(
    not W.periodic_available(), reason="wingrock's periodic-orbit engine is not importable")

PERIOD_MAX = 30.0  # stop the periodic branch there (the period grows like -log(rho - rho_h))


@pytest.fixture(scope="module")
def lorenz_auto():
    pb = P.lorenz()
    m = pb.auto_model()
    origin = ao.equilibria(m, [0.0, 0.0, 0.0], 0.0, p_min=-1.0, p_max=30.0, ds=0.1, dsmax=0.5,
                           nmx=300)
    bp = origin.labels("BP")[0]
    cplus = ao.switch_branch(m, origin, bp, ds=0.1)
    hb = cplus.labels("HB")[0]
    orbits = ao.periodic_from_hopf(m, cplus, hb, ds=-0.1, dsmax=0.5, p_min=10.0, p_max=30.0,
                                   ntst=50, ncol=4, nmx=300, period_max=PERIOD_MAX)
    return origin, cplus, orbits


def test_lorenz_auto_exact(lorenz_auto):
    origin, cplus, orbits = lorenz_auto
    bp = origin.labels("BP")
    assert len(bp) == 1 and abs(bp[0].p - 1.0) < 1e-6
    hb = cplus.labels("HB")
    assert len(hb) == 1, cplus.summary()
    x_h, rho_h, w_h = P.lorenz_hopf_point()
    assert abs(hb[0].p - rho_h) < 1e-6
    assert abs(abs(hb[0].x[0]) - x_h[0]) < 1e-6 and abs(hb[0].x[2] - x_h[2]) < 1e-6
    assert abs(hb[0].omega - w_h) < 1e-4  # fort.9 prints eigenvalues to 6 digits
    # C+ is stable between the pitchfork and the Hopf point, unstable beyond
    assert cplus.stable[(cplus.p > 1.5) & (cplus.p < rho_h - 0.1)].all()
    assert not cplus.stable[cplus.p > rho_h + 0.1].any()


def test_lorenz_orbits_auto(lorenz_auto):
    origin, cplus, orbits = lorenz_auto
    x_h, rho_h, w_h = P.lorenz_hopf_point()
    T, rho = orbits.period, orbits.p
    # born at the Hopf point with period 2 pi / omega, subcritical (rho < rho_h), unstable
    assert abs(T[1] - 2 * math.pi / w_h) < 1e-2
    assert np.all(rho[1:] < rho_h) and not orbits.stable[1:].any()
    # the period grows to PERIOD_MAX while rho settles on the homoclinic value
    assert T.max() > PERIOD_MAX - 1e-3
    assert np.all(np.diff(T[1:]) > 0)
    assert abs(rho[-1] - P.LORENZ_HOMOCLINIC_RHO) < 2e-3
    assert np.all(np.abs(rho[T > 10.0] - rho[-1]) < 1e-3)


@needs_wingrock
def test_lorenz_equilibria_wingrock_vs_auto(lorenz_auto):
    origin, cplus, orbits = lorenz_auto
    pb = P.lorenz()
    br = W.equilibria(pb, [0.0, 0.0, 0.0], 0.0, +1, ds=0.1, ds_max=0.5, p_min=-1.0,
                      p_max=30.0, max_points=500)
    bps = W.specials(br, "BP")
    assert len(bps) == 1
    assert abs(bps[0].parameter - origin.labels("BP")[0].p) < 1e-6
    c = W.switch(pb, bps[0], +1, ds=0.1, ds_max=0.5, p_min=-1.0, p_max=30.0, max_points=500)
    hs = W.specials(c, "HB")
    assert len(hs) == 1, c.special_points
    a = cplus.labels("HB")[0]
    assert abs(hs[0].parameter - a.p) < 1e-6
    assert np.max(np.abs(np.abs(hs[0].state) - np.abs(a.x))) < 1e-6
    assert abs(hs[0].data["omega"] - a.omega) < 1e-4
    assert hs[0].data["lyapunov1"] > 0  # subcritical, as AUTO's unstable orbits at rho < rho_h


@needs_wingrock
@needs_wingrock_periodic
def test_lorenz_orbits_wingrock_vs_auto(lorenz_auto):
    origin, cplus, orbits = lorenz_auto
    pb = P.lorenz()
    br = W.equilibria(pb, [0.0, 0.0, 0.0], 0.0, +1, ds=0.1, ds_max=0.5, p_min=-1.0,
                      p_max=30.0, max_points=500)
    c = W.switch(pb, W.specials(br, "BP")[0], +1, ds=0.1, ds_max=0.5, p_min=-1.0,
                 p_max=30.0, max_points=500)
    hb = W.specials(c, "HB")[0]
    wr = W.periodic_from_hopf(pb, hb, ntst=50, ncol=4, ds=0.1, ds_max=0.5, p_min=10.0,
                              p_max=30.0, max_points=300, period_max=PERIOD_MAX)
    T = np.asarray(wr.extra["period"])
    assert T.max() > 0.9 * PERIOD_MAX
    # same homoclinic limit as AUTO
    assert abs(wr.parameter[-1] - orbits.p[-1]) < 2e-3
    # same period-vs-rho curve where the period is moderate (T <= 5, off the vertical part)
    sel_a = (orbits.period > 1.0) & (orbits.period < 5.0)
    Ta = orbits.period[sel_a]
    sel_w = (T >= Ta.min()) & (T <= Ta.max())  # interpolate, never extrapolate
    order = np.argsort(orbits.period[sel_a])
    rho_a = PchipInterpolator(Ta[order], orbits.p[sel_a][order])(T[sel_w])
    # (both NTST = 50; what is left is discretisation and interpolation between AUTO's points)
    assert np.max(np.abs(rho_a - wr.parameter[sel_w])) < 1e-3
    # every orbit of the family is a saddle cycle (AUTO: one multiplier > 1 throughout);
    # wingrock agrees while the period is moderate (and beyond: the test below)
    assert not wr.stable[T < 10.0].any()


def _wingrock_lorenz_orbits():
    pb = P.lorenz()
    br = W.equilibria(pb, [0.0, 0.0, 0.0], 0.0, +1, ds=0.1, ds_max=0.5, p_min=-1.0,
                      p_max=30.0, max_points=500)
    c = W.switch(pb, W.specials(br, "BP")[0], +1, ds=0.1, ds_max=0.5, p_min=-1.0,
                 p_max=30.0, max_points=500)
    return W.periodic_from_hopf(pb, W.specials(c, "HB")[0], ntst=50, ncol=4, ds=0.1,
                                ds_max=0.5, p_min=10.0, p_max=30.0, max_points=300,
                                period_max=PERIOD_MAX)


@needs_wingrock
@needs_wingrock_periodic
def test_lorenz_orbit_stability_near_homoclinic_wingrock_vs_auto(lorenz_auto):
    origin, cplus, orbits = lorenz_auto
    wr = _wingrock_lorenz_orbits()
    assert not orbits.stable[1:].any()
    assert not wr.stable.any()
    assert not [sp for sp in wr.special_points if sp.kind not in ("start", "end")]
