"""Normal forms through AUTO-07p and wingrock: fold, pitchfork, Hopf (super- and subcritical).

Each special point is checked against the exact answer and the two programs against each
other. AUTO runs compiled here (bifpy transpile=True: the model is traced to Fortran with an
exact Jacobian), so these runs take well under a second each.
"""

import math

import numpy as np
import pytest

import auto_oracle as ao
import problems as P
import wingrock_side as W

pytestmark = pytest.mark.auto07p

needs_wingrock = pytest.mark.skipif(not W.available(),
                                    reason="wingrock's equilibrium engine is not importable")
needs_wingrock_periodic = pytest.mark.skipif(
    not W.periodic_available(), reason="wingrock's periodic-orbit engine is not importable")

# AUTO locates special points by secant iteration on its test functions to EPSS (relative,
# here 1e-7) and solves the branch to EPSL = EPSU = 1e-9: parameters of located points agree
# with the exact values to ~1e-7 and better. A fold's state is only ~sqrt(parameter error)
# accurate (the branch is a parabola there), hence the looser state tolerance.
P_TOL = 1e-6
X_TOL_FOLD = 1e-4


@pytest.fixture(scope="module")
def fold_auto():
    pb = P.fold()
    return ao.equilibria(pb.auto_model(), [1.0], 1.0, p_min=-1.0, p_max=2.0, ds=-0.01,
                         dsmax=0.05, nmx=300)


def test_fold_auto_exact(fold_auto):
    lp = fold_auto.labels("LP")
    assert len(lp) == 1, fold_auto.summary()
    assert abs(lp[0].p) < P_TOL
    assert abs(lp[0].x[0]) < X_TOL_FOLD
    # AUTO's stability flag: stable on x > 0, unstable on x < 0
    assert fold_auto.stable[0] and not fold_auto.stable[-1]


@needs_wingrock
def test_fold_wingrock_vs_auto(fold_auto):
    pb = P.fold()
    br = W.equilibria(pb, [1.0], 1.0, -1, ds=0.01, ds_max=0.05, p_min=-1.0, p_max=2.0,
                      max_points=500)
    wf = W.specials(br, "LP")
    assert len(wf) == 1, br.special_points
    a = fold_auto.labels("LP")[0]
    assert abs(wf[0].parameter - a.p) < P_TOL
    assert abs(wf[0].state[0] - a.x[0]) < X_TOL_FOLD


@pytest.fixture(scope="module")
def pitchfork_auto():
    pb = P.pitchfork()
    m = pb.auto_model()
    trivial = ao.equilibria(m, [0.0], -1.0, p_min=-1.0, p_max=1.0, ds=0.01, dsmax=0.05,
                            nmx=300)
    bp = trivial.labels("BP")
    if not bp:
        return trivial, None
    # AUTO (ISW = -1, MXBF = 0) follows the new branch in the sense of the sign of DS
    plus = ao.switch_branch(m, trivial, bp[0], ds=0.01)
    minus = ao.switch_branch(m, trivial, bp[0], ds=-0.01)
    return trivial, ao.concat(plus, minus)


def test_pitchfork_auto_exact(pitchfork_auto):
    trivial, up = pitchfork_auto
    bp = trivial.labels("BP")
    assert len(bp) == 1, trivial.summary()
    assert abs(bp[0].p) < P_TOL and abs(bp[0].x[0]) < 1e-9
    # the switched branch is x = +-sqrt(p) (AUTO follows it both ways from the BP)
    assert up is not None and len(up.p) > 10
    assert np.max(np.abs(up.x[:, 0] ** 2 - up.p)) < 1e-7
    assert up.x[:, 0].max() > 0.9 and up.x[:, 0].min() < -0.9
    # stability: trivial branch stable below p = 0, unstable above; x = +-sqrt(p) stable
    assert trivial.stable[trivial.p < -1e-3].all() and not trivial.stable[trivial.p > 1e-3].any()
    assert up.stable[up.p > 1e-3].all()


@needs_wingrock
def test_pitchfork_wingrock_vs_auto(pitchfork_auto):
    trivial, up = pitchfork_auto
    pb = P.pitchfork()
    br = W.equilibria(pb, [0.0], -1.0, +1, ds=0.01, ds_max=0.05, p_min=-1.0, p_max=1.0,
                      max_points=500)
    bps = W.specials(br, "BP")
    assert len(bps) == 1, br.special_points
    assert abs(bps[0].parameter - trivial.labels("BP")[0].p) < P_TOL
    for direction in (+1, -1):
        new = W.switch(pb, bps[0], direction, ds=0.01, ds_max=0.05, p_min=-1.0, p_max=1.0,
                       max_points=500)
        x, p = new.states[:, 0], new.parameter
        assert np.max(np.abs(x ** 2 - p)) < 1e-7
        assert np.sign(x[-1]) == direction
        # same branch as AUTO's: at AUTO's points of that sign, wingrock's x(p) agrees
        side = (np.sign(up.x[:, 0]) == direction) & (up.p <= p.max())
        order = np.argsort(p)
        xi = np.interp(up.p[side], p[order], x[order])
        assert np.max(np.abs(xi - up.x[side, 0])) < 1e-3


@pytest.fixture(scope="module", params=[-1, +1], ids=["supercritical", "subcritical"])
def hopf_auto(request):
    sign = request.param
    pb = P.hopf(sign)
    m = pb.auto_model()
    eq = ao.equilibria(m, [0.0, 0.0], -0.5, p_min=-1.0, p_max=1.0, ds=0.01, dsmax=0.05,
                       nmx=200)
    hb = eq.labels("HB")
    po = ao.periodic_from_hopf(m, eq, hb[0], ds=0.01, dsmax=0.05, p_min=-0.5, p_max=0.5,
                               ntst=20, nmx=60) if hb else None
    return sign, pb, eq, po


def test_hopf_auto_exact(hopf_auto):
    sign, pb, eq, po = hopf_auto
    hb = eq.labels("HB")
    assert len(hb) == 1, eq.summary()
    assert abs(hb[0].p) < P_TOL
    assert abs(hb[0].omega - 2.0) < 1e-5
    assert abs(hb[0].period - math.pi) < 1e-6  # AUTO's period estimate 2 pi / omega
    # the periodic branch: on the side mu * sign < 0, radius sqrt(|mu|), period pi throughout
    assert po is not None and len(po.p) > 10
    mu = po.p[1:]
    assert np.all(np.sign(mu) == -sign), "orbits on the wrong side of the Hopf point"
    amp = po.x[1:, 0]  # max of x over the orbit = radius
    assert np.max(np.abs(amp - np.sqrt(np.abs(mu))) / np.sqrt(np.abs(mu))) < 1e-3
    assert np.max(np.abs(po.period - math.pi)) < 1e-6
    # supercritical: stable orbits; subcritical: unstable
    assert np.all(po.stable[1:] == (sign < 0))


@needs_wingrock
def test_hopf_wingrock_vs_auto(hopf_auto):
    sign, pb, eq, po = hopf_auto
    br = W.equilibria(pb, [0.0, 0.0], -0.5, +1, ds=0.01, ds_max=0.05, p_min=-1.0, p_max=1.0,
                      max_points=300)
    hs = W.specials(br, "HB")
    assert len(hs) == 1, br.special_points
    a = eq.labels("HB")[0]
    assert abs(hs[0].parameter - a.p) < P_TOL
    assert abs(hs[0].data["omega"] - a.omega) < 1e-5
    # the criticality AUTO shows by the side and stability of its orbits, wingrock by l1
    assert np.sign(hs[0].data["lyapunov1"]) == sign


@needs_wingrock
@needs_wingrock_periodic
def test_hopf_periodic_wingrock_vs_auto(hopf_auto):
    sign, pb, eq, po = hopf_auto
    br = W.equilibria(pb, [0.0, 0.0], -0.5, +1, ds=0.01, ds_max=0.05, p_min=-1.0, p_max=1.0,
                      max_points=300)
    orbits = W.periodic_from_hopf(pb, W.specials(br, "HB")[0], ntst=20, ncol=4, ds=0.01,
                                  ds_max=0.05, p_min=-0.5, p_max=0.5, max_points=60)
    mu = orbits.parameter
    assert np.all(np.sign(mu) == -sign)
    period = np.asarray(orbits.extra["period"])
    amp = np.asarray(orbits.extra["state_max"])[:, 0]
    assert np.max(np.abs(period - math.pi)) < 1e-6
    # the radius law amplitude^2 / |mu| = 1 holds for both to the same accuracy (AUTO's
    # point 1 is its Hopf-point guess, not a converged orbit, and is left out)
    ratio_w = amp ** 2 / np.abs(mu)
    ratio_a = po.x[1:, 0] ** 2 / np.abs(po.p[1:])
    assert np.max(np.abs(ratio_w - 1.0)) < 2e-3
    assert abs(np.median(ratio_w) - np.median(ratio_a)) < 2e-3
    assert np.all(orbits.stable == (sign < 0))
