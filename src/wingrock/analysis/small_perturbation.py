"""The analytic small-perturbation model about a wings-level trim (paper eqs 5.1–5.8).

Built from stability derivatives (see `derivatives.py` for the convention: per rad, rate
derivatives per unit of p b/2V, q c̄/2V, r b/2V, thrust excluded from the coefficients) and the
trim values α0, θ0, V0 — no small-angle assumption: sines and cosines of α0, θ0 keep their
values. State order as everywhere in wingrock: α, β, V, p, q, r, φ, θ (rad, rad, ft/s, rad/s,
rad/s, rad/s, rad, rad); controls stabilator, aileron, rudder, differential tail (rad).

Three forms (`form=`):

"exact"            every term of the linearised eqs 2.1–2.8 at a wings-level state (β = p = q
                   = r = φ = 0), with the trim's own force balance: the specific forces
                   ax0 = (q̄S·CX0 + T)/m − g sinθ0 and az0 = q̄S·CZ0/m + g cosθ0 (zero at a trim)
                   are kept, so the aerodynamic forces CX0, CZ0 cancel the gravity terms.
                   This must equal the complex-step Jacobian of the equations of motion to
                   round-off (tests/test_trigger.py checks every entry).
"paper"            eqs 5.1–5.9 exactly as printed, under the paper's assumption
                   C_x0 = C_y0 = C_z0 = 0, with its omissions and misprints (listed below).
"paper-corrected"  the paper's equations with the misprints corrected but its assumption and
                   omissions kept, to separate the two kinds of difference.

The only liberty taken with the printed equations is the unit convention of the rate
derivatives: a derivative per unit p b/2V enters a dimensional equation multiplied by b/(2V0)
(c̄/(2V0) for q); without it eqs 5.2–5.5 are dimensionally inconsistent.

How the printed equations differ from the exact linearisation, entry by entry
(see docs/trigger.md for the measured table):
  assumption C_x0 = C_z0 = 0  (the aerodynamic force at trim is dropped, gravity kept)
    α̇/α, β̇/β: the paper has g/V0·sin(θ0 − α0); exactly, −(ax0 cosα0 + az0 sinα0)/V0 = 0 at
        trim: the aerodynamic force balances gravity, so the term is spurious;
    V̇/α: the paper has g cos(θ0 − α0); exactly 0 at trim for the same reason;
    α̇/V, V̇/V: the paper has none; exactly, ρS·CX0, ρS·CZ0 terms (speed stability, phugoid).
  omitted terms
    α̇/p, α̇/r, V̇/q, … (CX, CZ rate derivatives; zero for the F-15 data);
    β̇/r: the paper has −cosα0 only, exactly −cosα0 + q̄S/(mV0)·CY_r·b/(2V0);
    φ̇/r: the paper has 0 (eq. 5.7 Δφ̇ = Δp), exactly tanθ0 (from φ̇ = p + r tanθ cosφ + …);
    q̇/V: the paper's C_mV term is exact only if C_mV includes thrust (used so here).
  misprints (corrected in "paper-corrected")
    5.3: B should be Ixz/Iz (the printed 5.9 gives Ixz/Ix);
    5.4: the printed Iz should be Iy;
    5.5: A should carry Iz: q̄Sb/(Iz(1 − Ixz²/(Ix Iz))) (the printed A has Ix), B = Ixz/Ix;
    5.8: the aerodynamic term is q̄S/m·(…) (the printed q̄S/(mV0) is not an acceleration).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.states import ALPHA, BETA, N_STATES, P, PHI, Q, R, THETA, V

FORMS = ("exact", "paper", "paper-corrected")
LATERAL_ORDER = (BETA, P, R, PHI)  # the lateral sub-block used by the Hurwitz criterion
STATE_VARIABLES = {ALPHA: "alpha", BETA: "beta", P: "p", Q: "q", R: "r"}
CONTROL_VARIABLES = ("de", "da", "dr", "dt")


def _get(d, name: str, n: int) -> np.ndarray:
    """Derivative `name` from a mapping-like source, zero (n,) when the source has none."""
    try:
        v = d[name]
    except KeyError:
        return np.zeros(n)
    v = np.asarray(v)
    return v if v.shape == (n,) else np.broadcast_to(v, (n,))


@dataclass(frozen=True)
class Trim:
    """Trim values for the analytic model (arrays (N,) or scalars): α0, θ0 (rad), V0 (ft/s)."""

    alpha: np.ndarray
    theta: np.ndarray
    V: np.ndarray


def inertia_factors(par) -> dict[str, float]:
    """Coefficients of L = q̄Sb·Cl and N = q̄Sb·Cn in ṗ and ṙ (eqs 2.4, 2.6):
    ṗ = PL·L + PN·N, ṙ = RL·L + RN·N (1/(slug ft²))."""
    gam = 1.0 - par.Ixz**2 / (par.Ix * par.Iz)
    return {"PL": 1.0 / (par.Ix * gam), "PN": par.Ixz / (par.Ix * par.Iz * gam),
            "RL": par.Ixz / (par.Ix * par.Iz * gam), "RN": 1.0 / (par.Iz * gam)}


def _coefficient_partials(d, coef: str, n: int, V, par) -> np.ndarray:
    """(N, 8) ∂coefficient/∂state (per rad, per rad/s; per ft/s is 0: no Mach effect)."""
    out = np.zeros((n, N_STATES))
    half_b, half_c = par.b_ft / (2 * V), par.cbar_ft / (2 * V)
    out[:, ALPHA] = _get(d, f"{coef}_alpha", n)
    out[:, BETA] = _get(d, f"{coef}_beta", n)
    out[:, P] = _get(d, f"{coef}_p", n) * half_b
    out[:, Q] = _get(d, f"{coef}_q", n) * half_c
    out[:, R] = _get(d, f"{coef}_r", n) * half_b
    return out


def _control_partials(d, coef: str, n: int) -> np.ndarray:
    return np.stack([_get(d, f"{coef}_{v}", n) for v in CONTROL_VARIABLES], axis=-1)


def exact_model(d, trim: Trim, par) -> tuple[np.ndarray, np.ndarray]:
    """(A (N, 8, 8), B (N, 8, 4)) of the exact linearisation at wings-level states.

    d: derivatives and coefficient values (mapping: "CX", "CZ", "Cm", "Cl_beta", … arrays
    (N,); absent names are zero), e.g. a `StabilityDerivatives` or `DerivativeTables.evaluate`.
    """
    alpha, theta, Vt = (np.atleast_1d(np.asarray(v, dtype=float)) for v in
                        (trim.alpha, trim.theta, trim.V))
    alpha, theta, Vt = np.broadcast_arrays(alpha, theta, Vt)
    n = len(alpha)
    m, g, S, rho = par.mass_slug, par.g_ft_s2, par.S_ft2, par.rho_slug_ft3
    qs = 0.5 * rho * Vt**2 * S
    drho = rho * Vt * S  # ∂(q̄S)/∂V
    sa, ca, st, ct = np.sin(alpha), np.cos(alpha), np.sin(theta), np.cos(theta)
    c0 = {c: _get(d, c, n) for c in ("CX", "CY", "CZ", "Cl", "Cm", "Cn")}
    # specific-force partials (N, 8) and residual specific forces at the state
    ax = qs[:, None] / m * _coefficient_partials(d, "CX", n, Vt, par)
    ay = qs[:, None] / m * _coefficient_partials(d, "CY", n, Vt, par)
    az = qs[:, None] / m * _coefficient_partials(d, "CZ", n, Vt, par)
    ax[:, V] += drho * c0["CX"] / m
    ay[:, V] += drho * c0["CY"] / m
    az[:, V] += drho * c0["CZ"] / m
    ax[:, THETA] += -g * ct
    az[:, THETA] += -g * st
    ay[:, PHI] += g * ct
    ax0 = (qs * c0["CX"] + par.thrust_lbf) / m - g * st
    ay0 = qs * c0["CY"] / m
    az0 = qs * c0["CZ"] / m + g * ct
    moments = {}
    for coef, arm in (("Cl", par.b_ft), ("Cm", par.cbar_ft), ("Cn", par.b_ft)):
        mk = (qs * arm)[:, None] * _coefficient_partials(d, coef, n, Vt, par)
        mk[:, V] += drho * arm * c0[coef]
        moments[coef] = mk
    inert = inertia_factors(par)
    A = np.zeros((n, N_STATES, N_STATES))
    Vc = Vt[:, None]
    A[:, ALPHA] = (-ax * sa[:, None] + az * ca[:, None]) / Vc
    A[:, ALPHA, Q] += 1.0
    A[:, ALPHA, ALPHA] += (-ax0 * ca - az0 * sa) / Vt
    A[:, ALPHA, V] += -(-ax0 * sa + az0 * ca) / Vt**2
    A[:, BETA] = ay / Vc
    A[:, BETA, BETA] += (-ax0 * ca - az0 * sa) / Vt
    A[:, BETA, V] += -ay0 / Vt**2
    A[:, BETA, P] += sa
    A[:, BETA, R] += -ca
    A[:, V] = ax * ca[:, None] + az * sa[:, None]
    A[:, V, ALPHA] += -ax0 * sa + az0 * ca
    A[:, V, BETA] += ay0
    A[:, P] = inert["PL"] * moments["Cl"] + inert["PN"] * moments["Cn"]
    A[:, Q] = moments["Cm"] / par.Iy
    A[:, R] = inert["RL"] * moments["Cl"] + inert["RN"] * moments["Cn"]
    A[:, PHI, P] = 1.0
    A[:, PHI, R] = np.tan(theta)
    A[:, THETA, Q] = 1.0
    # controls
    cu = {c: _control_partials(d, c, n) for c in ("CX", "CY", "CZ", "Cl", "Cm", "Cn")}
    qsm = (qs / m)[:, None]
    B = np.zeros((n, N_STATES, 4))
    B[:, ALPHA] = qsm * (-cu["CX"] * sa[:, None] + cu["CZ"] * ca[:, None]) / Vc
    B[:, BETA] = qsm * cu["CY"] / Vc
    B[:, V] = qsm * (cu["CX"] * ca[:, None] + cu["CZ"] * sa[:, None])
    Lu, Mu, Nu = ((qs * arm)[:, None] * cu[c] for c, arm in
                  (("Cl", par.b_ft), ("Cm", par.cbar_ft), ("Cn", par.b_ft)))
    B[:, P] = inert["PL"] * Lu + inert["PN"] * Nu
    B[:, Q] = Mu / par.Iy
    B[:, R] = inert["RL"] * Lu + inert["RN"] * Nu
    return A, B


def paper_model(d, trim: Trim, par, corrected: bool = False) -> np.ndarray:
    """A (N, 8, 8) of eqs 5.1–5.8 with A, B of eq. 5.9 (C_x0 = C_y0 = C_z0 = 0).

    corrected=False: as printed; True: misprints corrected (see the module docstring).
    C_lV, C_nV are ∂Cl/∂V, ∂Cn/∂V (zero: the data have no Mach effect and Cl0 = Cn0 = 0);
    C_mV = ∂Cm/∂V with the thrust moment T·z_T/(q̄Sc̄) included (the only V dependence).
    """
    alpha, theta, Vt = (np.atleast_1d(np.asarray(v, dtype=float)) for v in
                        (trim.alpha, trim.theta, trim.V))
    alpha, theta, Vt = np.broadcast_arrays(alpha, theta, Vt)
    n = len(alpha)
    m, g, S = par.mass_slug, par.g_ft_s2, par.S_ft2
    qs = 0.5 * par.rho_slug_ft3 * Vt**2 * S
    sa, ca, st, ct = np.sin(alpha), np.cos(alpha), np.sin(theta), np.cos(theta)
    hb, hc = par.b_ft / (2 * Vt), par.cbar_ft / (2 * Vt)
    gam = 1.0 - par.Ixz**2 / (par.Ix * par.Iz)
    A59 = qs * par.b_ft / par.Ix / gam
    B59 = par.Ixz / par.Ix
    if corrected:
        Ap, Bp = A59, par.Ixz / par.Iz
        Ar, Br = qs * par.b_ft / par.Iz / gam, par.Ixz / par.Ix
        I_pitch, v_factor = par.Iy, qs / m
    else:
        Ap, Bp, Ar, Br = A59, B59, A59, B59
        I_pitch, v_factor = par.Iz, qs / (m * Vt)

    def D(name):
        return _get(d, name, n)

    Cm_V = -2.0 * par.thrust_lbf * par.thrust_arm_ft / (qs * par.cbar_ft * Vt)
    A = np.zeros((n, N_STATES, N_STATES))
    gv = g / Vt
    A[:, ALPHA, ALPHA] = gv * (st * ca - ct * sa) + qs / (m * Vt) * (D("CZ_alpha") * ca
                                                                    - D("CX_alpha") * sa)
    A[:, ALPHA, Q] = 1.0
    A[:, ALPHA, THETA] = gv * ct * sa - gv * st * ca
    A[:, BETA, BETA] = gv * (st * ca - sa * ct) + qs / (m * Vt) * D("CY_beta")
    A[:, BETA, P] = qs / (m * Vt) * D("CY_p") * hb + sa
    A[:, BETA, R] = -ca
    A[:, BETA, PHI] = gv * ct
    for var, k, scale in (("alpha", ALPHA, 1.0), ("beta", BETA, 1.0), ("p", P, hb),
                          ("r", R, hb)):
        A[:, P, k] = Ap * (D(f"Cl_{var}") + Bp * D(f"Cn_{var}")) * scale
    A[:, P, V] = Ap * (D("Cl_V") + Bp * D("Cn_V"))
    A[:, Q, ALPHA] = qs * par.cbar_ft / I_pitch * D("Cm_alpha")
    A[:, Q, Q] = qs * par.cbar_ft / I_pitch * D("Cm_q") * hc
    A[:, Q, V] = qs * par.cbar_ft / I_pitch * Cm_V
    for var, k, scale in (("beta", BETA, 1.0), ("p", P, hb), ("r", R, hb)):
        A[:, R, k] = Ar * (Br * D(f"Cl_{var}") + D(f"Cn_{var}")) * scale
    A[:, R, V] = Ar * (Br * D("Cl_V") + D("Cn_V"))
    A[:, THETA, Q] = 1.0
    A[:, PHI, P] = 1.0
    A[:, V, ALPHA] = (g * st * sa + g * ct * ca) + v_factor * (D("CX_alpha") * ca
                                                               + D("CZ_alpha") * sa)
    A[:, V, THETA] = -g * ct * ca - g * sa * st
    return A


def small_perturbation_model(d, trim: Trim, par, form: str = "exact") -> np.ndarray:
    """A (N, 8, 8) of the chosen form ("exact", "paper", "paper-corrected")."""
    if form == "exact":
        return exact_model(d, trim, par)[0]
    if form == "paper":
        return paper_model(d, trim, par, corrected=False)
    if form == "paper-corrected":
        return paper_model(d, trim, par, corrected=True)
    raise ValueError(f"form={form!r}: expected one of {FORMS}")


def lateral_block(A: np.ndarray) -> np.ndarray:
    """(..., 4, 4) lateral sub-block (β, p, r, φ) of (..., 8, 8) state matrices."""
    idx = np.array(LATERAL_ORDER)
    return A[..., idx[:, None], idx[None, :]]


def exact_lateral_matrix(d, trim: Trim, par) -> tuple[np.ndarray, np.ndarray]:
    """Lateral block (N, 4, 4) in (β, p, r, φ) of the exact model, and its control columns
    (N, 4, 4: stabilator, aileron, rudder, differential tail) — the same entries as
    `lateral_block(exact_model(...))`, built directly (the prediction procedure's fast path)."""
    alpha, theta, Vt = (np.atleast_1d(np.asarray(v)) for v in (trim.alpha, trim.theta, trim.V))
    alpha, theta, Vt = np.broadcast_arrays(alpha, theta, Vt)
    n = len(alpha)
    m, g = par.mass_slug, par.g_ft_s2
    qs = 0.5 * par.rho_slug_ft3 * Vt * Vt * par.S_ft2
    hb = par.b_ft / (2 * Vt)
    sa, ca, st, ct = np.sin(alpha), np.cos(alpha), np.sin(theta), np.cos(theta)
    ax0 = (qs * _get(d, "CX", n) + par.thrust_lbf) / m - g * st
    az0 = qs * _get(d, "CZ", n) / m + g * ct
    y = qs / (m * Vt)
    inert = inertia_factors(par)
    qsb = qs * par.b_ft
    M = np.zeros((n, 4, 4), dtype=np.result_type(alpha, theta, Vt, _get(d, "Cl_p", n)))
    Bm = np.zeros((n, 4, 4), dtype=M.dtype)
    for k, (var, scale) in enumerate((("beta", 1.0), ("p", hb), ("r", hb))):
        L = qsb * _get(d, f"Cl_{var}", n) * scale
        N = qsb * _get(d, f"Cn_{var}", n) * scale
        M[:, 0, k] = y * _get(d, f"CY_{var}", n) * scale
        M[:, 1, k] = inert["PL"] * L + inert["PN"] * N
        M[:, 2, k] = inert["RL"] * L + inert["RN"] * N
    M[:, 0, 0] += (-ax0 * ca - az0 * sa) / Vt
    M[:, 0, 1] += sa
    M[:, 0, 2] += -ca
    M[:, 0, 3] = g * ct / Vt
    M[:, 3, 1] = 1.0
    M[:, 3, 2] = np.tan(theta)
    for k, var in enumerate(CONTROL_VARIABLES):
        L = qsb * _get(d, f"Cl_{var}", n)
        N = qsb * _get(d, f"Cn_{var}", n)
        Bm[:, 0, k] = y * _get(d, f"CY_{var}", n)
        Bm[:, 1, k] = inert["PL"] * L + inert["PN"] * N
        Bm[:, 2, k] = inert["RL"] * L + inert["RN"] * N
    return M, Bm
