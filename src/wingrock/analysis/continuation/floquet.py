"""Floquet multipliers of a collocated periodic orbit.

The linearised collocation equations of one mesh interval,
    C_j [dU_j0; dU_j1 .. dU_j(m-1); dU_jm] = 0       (C_j: (m n) x ((m+1) n)),
are condensed (the interior nodes eliminated) into a transfer matrix dU_jm = M_j dU_j0, the
discrete counterpart of the fundamental matrix over [t_j, t_j+1] of  y' = T A(u(t)) y.
The monodromy matrix is M_N-1 ... M_0 (time 0 to 1, i.e. one period T).

To stay accurate when the orbit is strongly unstable (large multipliers, e.g. close to a
homoclinic orbit) the product is never formed when its norm would grow large: consecutive
transfer matrices are grouped into K factors P_g of moderate norm, and the multipliers are
obtained from the eigenvalues of the lifted cyclic matrix (periodic eigenvalue problem

    P_K-1 x_K-1 = lambda x_0,   P_g-1 x_g-1 = lambda x_g   (g = 1..K-1),  mu = lambda**K).

The trivial multiplier (eigenvector: the flow direction f(u(t_g)) at the factor boundaries)
is deflated exactly with an orthogonal transformation before the eigenvalues are computed, so
it is identified by its eigenvector, not by its closeness to 1 (robust near folds, where a
second multiplier is 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def transfer_matrices(blocks: np.ndarray, n: int) -> np.ndarray:
    """Per-interval transfer matrices (N, n, n) from the collocation blocks (N, m n, (m+1) n)."""
    C0 = blocks[:, :, :n]
    rest = blocks[:, :, n:]
    Y = np.linalg.solve(rest, -C0)
    return Y[:, -n:, :]


@dataclass
class FloquetResult:
    multipliers: np.ndarray  # (n,) complex; [0] is the trivial multiplier
    defect: float  # |(A - B) z| / |z|: how far the flow direction is from an exact eigenvector
    n_factors: int  # K, number of factors of the cyclic pencil


def _householder_with_first(v: np.ndarray) -> np.ndarray:
    """Orthogonal matrix whose first column is v / |v|."""
    Q, _ = np.linalg.qr(v[:, None], mode="complete")
    if Q[:, 0] @ v < 0:
        Q = -Q
    return Q


def floquet_multipliers(
    transfers: np.ndarray, flow: np.ndarray, max_factor_norm: float = 1e3
) -> FloquetResult:
    """Multipliers from transfer matrices (N, n, n) and flow directions at the mesh points.

    flow: (N+1, n) (or (N, n)), f(u(t_j), p) at mesh point j (any nonzero scaling).
    Returns the n multipliers, the trivial one first, the others by decreasing modulus.

    The transfer matrices are grouped into K factors P_g of norm <= max_factor_norm (K = 1
    for mildly unstable orbits: then this is just the eigenvalue problem of the monodromy
    matrix).  For K > 1 the multipliers are obtained from the lifted cyclic matrix C (block
    P_g-1 in block row g, P_K-1 in block row 0), whose eigenvalues are the K-th roots of the
    multipliers: C has entries of moderate size, so multipliers of very different magnitudes
    (1e-30 and 1e+20, near a homoclinic orbit) are all obtained to good relative accuracy
    (this is the idea of the periodic Schur decomposition).  One root per multiplier is kept:
    the one in the sector |arg| <= pi / K.
    """
    N, n, _ = transfers.shape
    flow = np.asarray(flow, float)
    bounds = [0]
    factors = []
    P = np.eye(n)
    for j in range(N):
        Q = transfers[j] @ P
        if j > bounds[-1] and np.linalg.norm(Q, 2) > max_factor_norm:
            factors.append(P)
            bounds.append(j)
            P = transfers[j].copy()
        else:
            P = Q
    factors.append(P)
    K = len(factors)
    nK = n * K
    C = np.zeros((nK, nK))
    C[:n, (K - 1) * n :] = factors[K - 1]
    for g in range(1, K):
        C[g * n : (g + 1) * n, (g - 1) * n : g * n] = factors[g - 1]
    z = np.concatenate([flow[b] for b in bounds])
    znorm = np.linalg.norm(z)
    if znorm == 0 or not np.isfinite(znorm):
        # degenerate orbit (an equilibrium): no deflation possible
        lam = np.linalg.eigvals(C)
        mu = _roots_to_multipliers(lam, K, n)
        if mu is None:
            mu = np.linalg.eigvals(_product(factors))
        mu = mu[np.argsort(np.abs(mu - 1.0))]
        return FloquetResult(multipliers=mu.astype(complex), defect=np.nan, n_factors=K)
    defect = float(np.linalg.norm(C @ z - z) / znorm)
    V = _householder_with_first(z)
    Ct = V.T @ C @ V
    trivial = complex(Ct[0, 0] ** K)
    if n == 1:
        return FloquetResult(np.array([trivial], complex), defect, K)
    lam = np.linalg.eigvals(Ct[1:, 1:])
    mu = _roots_to_multipliers(lam, K, n - 1)
    if mu is None:  # root selection failed: fall back to the product (less accurate)
        M = _product(factors)
        ev = np.linalg.eigvals(M)
        k = int(np.argmin(np.abs(ev - 1.0)))
        trivial = complex(ev[k])
        mu = np.delete(ev, k)
    mu = mu[np.lexsort((-mu.imag, -np.abs(mu)))]
    return FloquetResult(
        multipliers=np.concatenate([[trivial], mu]).astype(complex),
        defect=defect,
        n_factors=K,
    )


def _product(factors: list[np.ndarray]) -> np.ndarray:
    M = np.eye(factors[0].shape[0])
    for P in factors:
        M = P @ M
    return M


def _roots_to_multipliers(lam: np.ndarray, K: int, count: int) -> np.ndarray | None:
    """Multipliers mu = lam**K, one K-th root per multiplier (None if the count fails)."""
    lam = np.asarray(lam, complex)
    if K == 1:
        mu = lam
    else:
        arg = np.angle(lam)
        edge = np.pi / K
        tol = 1e-7
        inside = np.abs(arg) < edge - tol
        # roots on the sector edge come in conjugate pairs (negative real multiplier) or as
        # the two roots of a conjugate pair close to the negative axis: keep arg > 0 ones
        border = (np.abs(np.abs(arg) - edge) <= tol) & (arg > 0)
        sel = lam[inside | border]
        if len(sel) != count:
            return None
        mu = sel**K
        # real roots give real multipliers exactly; edge pairs give negative real ones
        is_edge = np.abs(np.abs(np.angle(sel)) - edge) <= tol
        near_real = np.abs(mu.imag) <= 1e-12 * K * np.abs(mu)
        mu = np.where(is_edge & near_real, mu.real + 0j, mu)
        mu = np.where(sel.imag == 0, mu.real + 0j, mu)
    return mu
