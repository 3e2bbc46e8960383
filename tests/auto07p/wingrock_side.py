"""wingrock's side of the comparison: the same problems through wingrock's own engine.

The engine (src/wingrock/analysis/continuation) is written by other engineers; this module
only calls its public functions and translates the labels. Where a part of the engine is not
there yet, `available()` / `periodic_available()` say so and the tests fall back to the
reference values of the issue.
"""

from __future__ import annotations

import numpy as np

# AUTO-07p's labels -> wingrock's SpecialPoint.kind
EQ_KIND = {"LP": "fold", "BP": "bp", "HB": "hopf"}
PO_KIND = {"LP": "fold_cycle", "BP": "bp_cycle", "PD": "period_doubling", "TR": "torus"}


def _api():
    from wingrock.analysis import continuation as c
    return c


def available() -> bool:
    try:
        c = _api()
        return all(hasattr(c, n) for n in ("EquilibriumProblem", "ContinuationSettings",
                                            "continue_equilibria", "switch_branch"))
    except Exception:
        return False


def _periodic():
    c = _api()
    if hasattr(c, "continue_periodic_from_hopf"):
        return c.continue_periodic_from_hopf, c.PeriodicSettings
    from wingrock.analysis.continuation import periodic as m  # not exported yet
    return m.continue_periodic_from_hopf, m.PeriodicSettings


def periodic_available() -> bool:
    try:
        _periodic()
        return True
    except Exception:
        return False


def problem(pb, x0, p0):
    c = _api()
    return c.EquilibriumProblem(f=pb.f, x0=np.asarray(x0, float), p0=float(p0), jacobian=pb.jac,
                                state_names=pb.state_names or None,
                                parameter_name=pb.parameter_name)


def equilibria(pb, x0, p0, direction: int, **settings):
    """wingrock's branch from (x0, p0); settings are ContinuationSettings fields."""
    c = _api()
    return c.continue_equilibria(problem(pb, x0, p0), c.ContinuationSettings(**settings),
                                 direction=direction)


def switch(pb, bp, direction: int, **settings):
    c = _api()
    return c.switch_branch(problem(pb, bp.state, bp.parameter), bp,
                           c.ContinuationSettings(**settings), direction=direction)


def periodic_from_hopf(pb, hopf, **settings):
    cont, PS = _periodic()
    return cont(pb.f, hopf, PS(**settings), jacobian=pb.jac,
                state_names=pb.state_names or (), parameter_name=pb.parameter_name)


def specials(branch, kind: str) -> list:
    """wingrock's special points of one kind (wingrock's names, or AUTO's two letters)."""
    table = PO_KIND if branch.kind == "periodic" else EQ_KIND
    kind = table.get(kind, kind)
    return [sp for sp in branch.special_points if sp.kind == kind]


def stability_changes(branch) -> int:
    n = np.asarray(branch.n_unstable)
    return int(np.count_nonzero(n[1:] != n[:-1]))
