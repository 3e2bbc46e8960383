"""Second and third derivatives of a vectorised vector field by finite differences.

For ``G(u) = f(u[:n], u[n])`` on ``u = (x, p)`` in R^(n+1), the symmetric multilinear forms
``B(v, w) = d^2 G(u)[v, w]`` and ``C(v, w, z) = d^3 G(u)[v, w, z]`` are obtained from
polarised stencils, all points of one request in ONE batched call of ``f``:

    B(v, w) ~ [G(u+h(v+w)) - G(u+h(v-w)) - G(u-h(v-w)) + G(u-h(v+w))] / (4 h^2)
    C(v, w, z) ~ sum_{e in {+-1}^3} e1 e2 e3 G(u + h(e1 v + e2 w + e3 z)) / (8 h^3)

Both are exact for polynomials of degree 3 (up to rounding); the truncation error is O(h^2).
Each direction is first normalised so that its largest component, relative to the
characteristic size ``max(1, |u_i|)`` of that coordinate, is 1; the step ``h`` is then
``eps^(1/4)`` (B) or ``eps^(1/5)`` (C), the optimum of truncation against rounding.
Complex directions are handled by (multi)linearity over their real and imaginary parts.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["MultilinearForms"]

_EPS = float(np.finfo(float).eps)
_H2 = _EPS ** 0.25
_H3 = _EPS ** 0.2


class MultilinearForms:
    """Batched finite-difference evaluator of B and C at a fixed point ``(x, p)``.

    step_factor multiplies the default steps (used to check that results do not depend on
    the step, i.e. that f is smooth enough there).

    Usage: queue requests with :meth:`bilinear` / :meth:`trilinear` (real (n+1)-vectors or
    (n,)-vectors, the latter meaning ``dp = 0``), then :meth:`evaluate` makes one call of
    ``f`` and returns the list of results (each (n,), units of f per unit of each argument).
    """

    def __init__(self, f: Callable, x: np.ndarray, p: float, step_factor: float = 1.0):
        self.f = f
        self.h2 = _H2 * step_factor
        self.h3 = _H3 * step_factor
        self.x = np.asarray(x, dtype=float)
        self.p = float(p)
        self.n = self.x.size
        self.u = np.append(self.x, self.p)
        self.size = np.maximum(1.0, np.abs(self.u))
        self._requests: list[tuple[str, tuple[np.ndarray, ...], float]] = []

    def _direction(self, v: np.ndarray) -> tuple[np.ndarray, float]:
        v = np.asarray(v, dtype=float)
        if v.size == self.n:
            v = np.append(v, 0.0)
        s = float(np.max(np.abs(v) / self.size))
        if s == 0.0:
            return v, 0.0
        return v / s, s

    def bilinear(self, v: np.ndarray, w: np.ndarray) -> int:
        """Queue B(v, w); returns the index of the result in :meth:`evaluate`."""
        (v, sv), (w, sw) = self._direction(v), self._direction(w)
        self._requests.append(("B", (v, w), sv * sw))
        return len(self._requests) - 1

    def trilinear(self, v: np.ndarray, w: np.ndarray, z: np.ndarray) -> int:
        """Queue C(v, w, z); returns the index of the result in :meth:`evaluate`."""
        (v, sv), (w, sw), (z, sz) = self._direction(v), self._direction(w), self._direction(z)
        self._requests.append(("C", (v, w, z), sv * sw * sz))
        return len(self._requests) - 1

    def evaluate(self) -> list[np.ndarray]:
        """Evaluate all queued requests with one batched call of f; clears the queue."""
        pts = []
        for kind, dirs, _ in self._requests:
            if kind == "B":
                v, w = dirs
                h = self.h2
                pts += [h * (v + w), h * (v - w), -h * (v - w), -h * (v + w)]
            else:
                v, w, z = dirs
                h = self.h3
                for e1 in (1.0, -1.0):
                    for e2 in (1.0, -1.0):
                        for e3 in (1.0, -1.0):
                            pts.append(h * (e1 * v + e2 * w + e3 * z))
        if not pts:
            return []
        U = self.u + np.array(pts)
        F = np.asarray(self.f(U[:, :self.n], U[:, self.n]), dtype=float)
        out = []
        k = 0
        signs3 = np.array([e1 * e2 * e3 for e1 in (1, -1) for e2 in (1, -1) for e3 in (1, -1)],
                          dtype=float)
        for kind, _, scale in self._requests:
            if kind == "B":
                r = (F[k] - F[k + 1] - F[k + 2] + F[k + 3]) / (4.0 * self.h2 ** 2)
                k += 4
            else:
                r = signs3 @ F[k:k + 8] / (8.0 * self.h3 ** 3)
                k += 8
            out.append(r * scale if scale != 0.0 else np.zeros(self.n))
        self._requests = []
        return out


def complex_bilinear_requests(forms: MultilinearForms, v: np.ndarray, w: np.ndarray):
    """Queue the real requests for B(v, w) with complex v, w; returns a combiner."""
    vr, vi = np.real(v), np.imag(v)
    wr, wi = np.real(w), np.imag(w)
    i1 = forms.bilinear(vr, wr)
    i2 = forms.bilinear(vi, wi)
    i3 = forms.bilinear(vr, wi)
    i4 = forms.bilinear(vi, wr)

    def combine(res: list[np.ndarray]) -> np.ndarray:
        return (res[i1] - res[i2]) + 1j * (res[i3] + res[i4])

    return combine
