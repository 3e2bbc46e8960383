"""The problems run through both AUTO-07p and wingrock, each written once.

Every problem gives
  * ``f(X, P)``: vectorised right-hand side (X (..., n), P (...)) accepting complex input, the
    form wingrock's engine takes;
  * ``jac(x, p) -> (A, dfdp)``: exact (complex-step) Jacobian at one point;
  * for the analytic ones and Lorenz, ``traceable(u, par)``: the same right-hand side in plain
    arithmetic for bifpy's transpile=True (AUTO compiled to Fortran with a symbolic Jacobian).

The F-15 problem uses the stabilator in DEGREES as the continuation parameter (so a step
limit reads in degrees of stabilator, as in the issue) and wingrock's own equations of motion
with states x = (alpha, beta, V, p, q, r, phi, theta) in rad, rad, ft/s, rad/s, rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np

from auto_oracle import GuardedModel, complex_step_jacobian

DEG = math.pi / 180.0


@dataclass
class Problem:
    name: str
    n: int
    f: Callable  # vectorised f(X (..., n), P (...)) -> (..., n)
    traceable: Callable | None = None
    state_names: tuple[str, ...] = ()
    parameter_name: str = "p"

    def point(self, x, p) -> np.ndarray:
        return np.asarray(self.f(np.asarray(x, float), np.float64(p)), dtype=float)

    @property
    def jac(self) -> Callable:
        return complex_step_jacobian(self.f, self.n)

    def auto_model(self, compiled: bool = True) -> GuardedModel:
        """The model for AUTO: compiled (transpile) where the problem allows it, else Python
        callbacks with the exact Jacobian."""
        if compiled and self.traceable is not None:
            return GuardedModel(self.point, self.n, name=self.name, traceable=self.traceable)
        return GuardedModel(self.point, self.n, jac=self.jac, name=self.name)


# -- analytic normal forms --------------------------------------------------------------------
def fold() -> Problem:
    """x' = p - x^2: folds (limit point) at p = 0, x = 0."""
    return Problem("fold", 1, lambda X, P: (P - X[..., 0] ** 2)[..., None],
                   traceable=lambda u, par: [par[0] - u[0] ** 2])


def pitchfork() -> Problem:
    """x' = p x - x^3: pitchfork at p = 0; the bifurcating branch is x = +-sqrt(p)."""
    return Problem("pitchfork", 1, lambda X, P: (P * X[..., 0] - X[..., 0] ** 3)[..., None],
                   traceable=lambda u, par: [par[0] * u[0] - u[0] ** 3])


def hopf(sign: int, omega: float = 2.0) -> Problem:
    """z' = (mu + i omega) z + sign |z|^2 z in real form (x, y); sign -1 supercritical (stable
    orbits of radius sqrt(mu) for mu > 0), +1 subcritical (unstable orbits, radius sqrt(-mu),
    for mu < 0). Period 2 pi / omega at every amplitude; first Lyapunov coefficient
    l1 = sign (up to the positive normalisation of the convention)."""
    def f(X, P):
        x, y = X[..., 0], X[..., 1]
        r2 = x * x + y * y
        return np.stack([P * x - omega * y + sign * x * r2, omega * x + P * y + sign * y * r2],
                        axis=-1)

    def t(u, par):
        r2 = u[0] * u[0] + u[1] * u[1]
        return [par[0] * u[0] - omega * u[1] + sign * u[0] * r2,
                omega * u[0] + par[0] * u[1] + sign * u[1] * r2]
    return Problem(f"hopf{'+' if sign > 0 else '-'}", 2, f, traceable=t)


# -- Lorenz -----------------------------------------------------------------------------------
LORENZ_SIGMA, LORENZ_BETA = 10.0, 8.0 / 3.0
LORENZ_HOPF_RHO = 470.0 / 19.0  # sigma (sigma + beta + 3) / (sigma - beta - 1)
LORENZ_HOMOCLINIC_RHO = 13.926  # first homoclinic explosion (Sparrow: 13.926...)


def lorenz() -> Problem:
    s, b = LORENZ_SIGMA, LORENZ_BETA

    def f(X, P):
        x, y, z = X[..., 0], X[..., 1], X[..., 2]
        return np.stack([s * (y - x), P * x - y - x * z, x * y - b * z], axis=-1)

    def t(u, par):
        return [s * (u[1] - u[0]), par[0] * u[0] - u[1] - u[0] * u[2], u[0] * u[1] - b * u[2]]
    return Problem("lorenz", 3, f, traceable=t, state_names=("x", "y", "z"),
                   parameter_name="rho")


def lorenz_hopf_point() -> tuple[np.ndarray, float, float]:
    """(x, rho, omega) of the Hopf point on C+ (exact)."""
    r = LORENZ_HOPF_RHO
    c = math.sqrt(LORENZ_BETA * (r - 1.0))
    # there the characteristic polynomial is (l + sigma + beta + 1)(l^2 + w^2)
    w = math.sqrt(LORENZ_BETA * (r + LORENZ_SIGMA))
    return np.array([c, c, r - 1.0]), r, w


# -- F-15 -------------------------------------------------------------------------------------
F15_STATES = ("alpha", "beta", "V", "p", "q", "r", "phi", "theta")

# Reference values (issue #3 item 5; an independent implementation), stabilator in degrees
F15_REF = {
    "pitchfork": {"stab": -6.4939, "alpha_deg": 10.5866, "V": 377.4},
    "hopf_long_1": {"stab": -6.96},
    "hopf_long_2": {"stab": -10.88},
    "hopf_lateral": {"stab": -19.33, "alpha_deg": 20.82, "V": 278.4, "omega": 2.563},
}


@lru_cache(maxsize=1)
def _eom():
    from wingrock.aircraft import f15
    from wingrock.dynamics.eom import EquationsOfMotion
    return EquationsOfMotion(f15())


def f15_problem() -> Problem:
    eom = _eom()

    def f(X, P):
        X = np.asarray(X)
        P = np.asarray(P)
        U = np.zeros(X.shape[:-1] + (4,), dtype=np.result_type(X, P, float))
        U[..., 0] = P * DEG
        return eom(X, U)
    return Problem("f15", 8, f, state_names=F15_STATES, parameter_name="stabilator_deg")


def f15_trim(stab_deg: float):
    """Wings-level trim at a stabilator (deg): (x (8,), stab_deg)."""
    from wingrock.dynamics.trim import trim_at_stabilator
    tp = trim_at_stabilator(_eom(), math.radians(stab_deg))
    return np.asarray(tp.x, dtype=float), float(stab_deg)


# AUTO's arclength weights (THU) that take V (ft/s) out of the step norm: a step of DSMAX is
# then DSMAX degrees of stabilator (the other states, in rad, add < 1 %). The wingrock
# equivalent: scale V by a large magnitude.
F15_THU_NO_V = {3: 0.0}
F15_WINGROCK_SCALE_NO_V = (1.0, 1.0, 1.0e6, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
