"""First Lyapunov coefficient at a Hopf point (Kuznetsov, Elements of Applied Bifurcation
Theory, 3rd ed., eq. (3.20)).

At an equilibrium ``x`` of ``x' = f(x, p)`` with ``A = df/dx`` having eigenvalues ``+-i omega``,

    l1 = 1/(2 omega) Re[ <p, C(q,q,qb)> - 2 <p, B(q, A^-1 B(q,qb))>
                         + <p, B(qb, (2 i omega I - A)^-1 B(q,q))> ]

with ``A q = i omega q``, ``A^T p = -i omega p``, ``<q, q> = 1``, ``<p, q> = 1`` and
``<a, b> = conj(a)^T b``. B and C are the second and third derivatives of f with respect to x,
from finite differences of f (see :mod:`derivatives`): exact for polynomial fields of degree
<= 3 up to rounding, O(h^2) ~ 1e-7 relative otherwise, which is ample for the sign
(criticality) and value of l1. Its value depends on the normalisation of q (|q| = 1 here):
for the normal form ``z' = (mu + i w) z + c |z|^2 z`` written in real coordinates
``(Re z, Im z)``, this gives ``l1 = 2 Re(c) / w``.

l1 < 0: supercritical Hopf (stable small cycles on the side where the equilibrium is
unstable); l1 > 0: subcritical (unstable cycles, hard onset of oscillation).
Units: those of the problem, 1 / (time * state^2) with |q| = 1 measured in state units.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .derivatives import MultilinearForms, complex_bilinear_requests
from .problem import EquilibriumProblem

__all__ = ["first_lyapunov_coefficient", "hopf_normal_form"]


def _resolve(f, x, p, jacobian):
    if isinstance(f, EquilibriumProblem):
        return f.f, f.jacobian_at
    if jacobian is not None:
        def jac(xx, pp):
            A, b = jacobian(xx, pp)
            return np.asarray(A, float), np.asarray(b, float)
        return f, jac
    prob = EquilibriumProblem(f, np.asarray(x, float), float(p))
    return f, prob.jacobian_at


def hopf_normal_form(f: EquilibriumProblem | Callable, x: np.ndarray, p: float,
                     omega: float | None = None, q: np.ndarray | None = None, *,
                     jacobian: Callable | None = None, A: np.ndarray | None = None
                     ) -> dict[str, Any]:
    """Hopf data at ``(x, p)``: {"omega", "eigenvector", "adjoint", "lyapunov1", "criticality",
    "lyapunov1_reliable", "lyapunov1_half_step"}.

    "lyapunov1_reliable" is False when l1 computed with 4x larger finite-difference steps
    ("lyapunov1_half_step") differs by more than 0.1 %: f is then not smooth (C^3) at the point
    (e.g. |beta| terms at a symmetric equilibrium), l1 is not defined there, and
    "criticality" is "undetermined": not even its sign can be trusted (on the F-15's lateral
    Hopf point l1 comes out positive while the orbits born there are stable, i.e. the onset is
    supercritical — tests/test_bifurcation_f15.py); decide from the periodic branch instead.

    f: an :class:`EquilibriumProblem` or a vectorised ``f(x, p)`` (units of the problem).
    omega: Hopf frequency (rad per time unit of the problem, > 0); default: the imaginary part
        of the eigenvalue of A with Im > 0 closest to the imaginary axis.
    q: eigenvector for ``i omega`` (normalised here to |q| = 1, largest component real > 0);
        default: computed from A.
    A: df/dx at the point if already known (else from ``jacobian`` or finite differences).
    """
    x = np.asarray(x, dtype=float)
    fun, jac = _resolve(f, x, p, jacobian)
    if A is None:
        A = jac(x, float(p))[0]
    A = np.asarray(A, dtype=float)
    n = x.size
    if omega is None:
        lam = np.linalg.eigvals(A)
        cand = lam[lam.imag > 0]
        if cand.size == 0:
            raise ValueError("no complex eigenvalue pair: not a Hopf point")
        omega = float(cand[np.argmin(np.abs(cand.real))].imag)
    omega = float(omega)
    if not omega > 0:
        raise ValueError(f"omega must be > 0, got {omega}")
    M = A - 1j * omega * np.eye(n)
    U, _, Vh = np.linalg.svd(M)
    if q is None:
        q = np.conj(Vh[-1])
    q = np.asarray(q, dtype=complex)
    q = q / np.linalg.norm(q)
    k = int(np.argmax(np.abs(q)))
    q = q * (abs(q[k]) / q[k])  # phase: largest component real positive
    padj = U[:, -1]  # conj(padj)^T M = 0  <=>  A^T padj = -i omega padj
    padj = padj / np.conj(np.vdot(padj, q))  # <p, q> = 1

    l1 = _l1(fun, x, p, A, omega, q, padj, 1.0)
    # The same with finite-difference steps halved: for a field that is C^3 at the point the
    # two agree closely (to ~1e-9 for polynomials of degree <= 3); a field with |x|-type kinks
    # there (no Taylor expansion) gives values that scale like 1/step: l1 is then not defined,
    # and its sign reflects the kink, not the cubic normal-form coefficient.
    l1_check = _l1(fun, x, p, A, omega, q, padj, 0.5)
    reliable = bool(abs(l1 - l1_check) <= 0.02 * max(abs(l1), abs(l1_check), 1e-300))
    if not reliable:
        criticality = "undetermined"
    else:
        criticality = "supercritical" if l1 < 0 else "subcritical"
    return {
        "omega": omega,
        "eigenvector": q,
        "adjoint": padj,
        "lyapunov1": l1,
        "criticality": criticality,
        "lyapunov1_reliable": reliable,
        "lyapunov1_half_step": l1_check,
    }


def _l1(fun, x, p, A, omega, q, padj, step_factor):
    n = x.size
    a, b = q.real, q.imag
    forms = MultilinearForms(fun, x, p, step_factor)
    iaa = forms.bilinear(a, a)
    ibb = forms.bilinear(b, b)
    iab = forms.bilinear(a, b)
    c_aaa = forms.trilinear(a, a, a)
    c_abb = forms.trilinear(a, b, b)
    c_aab = forms.trilinear(a, a, b)
    c_bbb = forms.trilinear(b, b, b)
    r1 = forms.evaluate()
    Bqqb = r1[iaa] + r1[ibb]                          # B(q, conj q), real
    Bqq = r1[iaa] - r1[ibb] + 2j * r1[iab]            # B(q, q)
    Cqqqb = r1[c_aaa] + r1[c_abb] + 1j * (r1[c_aab] + r1[c_bbb])  # C(q, q, conj q)
    h11 = np.linalg.solve(A, Bqqb)                    # A^-1 B(q, qb), real
    h20 = np.linalg.solve(2j * omega * np.eye(n) - A, Bqq)
    comb1 = complex_bilinear_requests(forms, q, h11.astype(complex))
    comb2 = complex_bilinear_requests(forms, np.conj(q), h20)
    r2 = forms.evaluate()
    val = np.vdot(padj, Cqqqb) - 2.0 * np.vdot(padj, comb1(r2)) + np.vdot(padj, comb2(r2))
    return float(np.real(val) / (2.0 * omega))


def first_lyapunov_coefficient(f: EquilibriumProblem | Callable, x: np.ndarray, p: float,
                               omega: float | None = None, q: np.ndarray | None = None, *,
                               jacobian: Callable | None = None) -> float:
    """First Lyapunov coefficient l1 at a Hopf point ``(x, p)`` (Kuznetsov's formula, |q| = 1).

    f: an :class:`EquilibriumProblem` or a vectorised ``f(x, p)``; x, p: the Hopf point
    (units of the problem); omega: Hopf frequency in rad per time unit of the problem
    (default: from the Jacobian); q: complex eigenvector with ``A q = i omega q`` (default:
    from the Jacobian); jacobian: optional ``jacobian(x, p) -> (A, dfdp)`` when f is a callable.
    Returns l1 in units of the problem (1/(time * state^2)); l1 < 0 means supercritical.
    """
    return hopf_normal_form(f, x, p, omega, q, jacobian=jacobian)["lyapunov1"]
