"""Piecewise polynomial fits in angle of attack, evaluated over a batch.

The AFIT F-15 data (and any similar data base) is a set of fits: for each, a list of segments in
angle of attack, each a polynomial in alpha (possibly shifted) times monomials of other
variables. A `FitSet` compiles many fits into one matrix per distinct shift, so that evaluating
all of them at a batch of N points costs one matrix product (rows: polynomial groups, columns:
points) plus one multiply per non-alpha monomial — a few hundred numpy operations in total,
whatever N.

Everything accepts complex arrays (for complex-step differentiation): segment selection and
absolute values use the real part only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ALPHA = "ral"

Monomial = tuple[tuple[str, int], ...]


@dataclass(frozen=True)
class Segment:
    alpha_min: float  # rad, -inf for unbounded
    alpha_max: float  # rad, +inf for unbounded
    min_inclusive: bool
    max_inclusive: bool
    shift: float  # powers of the principal variable mean powers of (variable - shift)
    # (monomial of the other variables, coefficients by power of the principal variable)
    groups: tuple[tuple[Monomial, np.ndarray], ...]

    def contains(self, alpha_real: np.ndarray) -> np.ndarray:
        lo = alpha_real >= self.alpha_min if self.min_inclusive else alpha_real > self.alpha_min
        hi = alpha_real <= self.alpha_max if self.max_inclusive else alpha_real < self.alpha_max
        return lo & hi


@dataclass(frozen=True)
class PiecewiseFit:
    """One fitted coefficient: segments in alpha (rad) tiling the whole real line.

    `principal` is the variable whose powers form the polynomial of each group: alpha ("ral")
    for nearly every fit; the low-alpha drag fit is a polynomial in the lift coefficient.
    """

    name: str
    meaning: str
    variables: tuple[str, ...]
    principal: str
    segments: tuple[Segment, ...]

    @classmethod
    def from_spec(cls, name: str, spec: dict) -> "PiecewiseFit":
        """Build from the JSON layout of `f15-afit-aero.json` (see its `segments_semantics`)."""
        try:
            variables = tuple(spec["variables"])
            principal = ALPHA if ALPHA in variables or len(variables) != 1 else variables[0]
            segments = []
            for seg in spec["segments"]:
                groups: dict[Monomial, dict[int, float]] = {}
                for coef, powers in seg["terms"]:
                    unknown = set(powers) - set(variables)
                    if unknown:
                        raise ValueError(f"term uses variables {sorted(unknown)} not in {variables}")
                    other = tuple(sorted((v, int(p)) for v, p in powers.items()
                                         if v != principal and p))
                    by_power = groups.setdefault(other, {})
                    pw = int(powers.get(principal, 0))
                    by_power[pw] = by_power.get(pw, 0.0) + float(coef)
                packed = []
                for other, by_power in groups.items():
                    c = np.zeros(max(by_power) + 1)
                    for pw, val in by_power.items():
                        c[pw] = val
                    packed.append((other, c))
                lo, hi = seg["alpha_rad_min"], seg["alpha_rad_max"]
                segments.append(Segment(
                    alpha_min=-np.inf if lo is None else float(lo),
                    alpha_max=np.inf if hi is None else float(hi),
                    min_inclusive=bool(seg["min_inclusive"]),
                    max_inclusive=bool(seg["max_inclusive"]),
                    shift=float(seg.get("shift_alpha_rad") or 0.0),
                    groups=tuple(packed),
                ))
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"malformed fit {name!r}: {exc}") from exc
        if not segments:
            raise ValueError(f"malformed fit {name!r}: no segments")
        fit = cls(name, spec.get("meaning", ""), variables, principal, tuple(segments))
        fit._check_coverage()
        return fit

    def _check_coverage(self) -> None:
        """The segments must tile the alpha axis with no gap (else some alpha has no value)."""
        segs = sorted(self.segments, key=lambda s: (s.alpha_min, not s.min_inclusive))
        if segs[0].alpha_min != -np.inf or segs[-1].alpha_max != np.inf:
            raise ValueError(f"fit {self.name}: segments do not cover all alpha")
        for a, b in zip(segs, segs[1:]):
            if a.alpha_max != b.alpha_min or not (a.max_inclusive or b.min_inclusive):
                raise ValueError(
                    f"fit {self.name}: gap in alpha between segments at {a.alpha_max} rad")


class FitSet:
    """Many fits sharing one principal variable, evaluated together in a few array operations.

    At construction every segment's groups become rows of one coefficient matrix acting on a
    stacked table of powers of (principal - shift) for all shifts; monomials of the other
    variables, segment sums and the choice of segment by alpha are matrix operations too. So
    one evaluation costs about twenty numpy calls whatever the number of fits or points.
    """

    def __init__(self, fits: list[PiecewiseFit]):
        principals = {f.principal for f in fits}
        if len(principals) != 1:
            raise ValueError(f"a FitSet needs one principal variable, got {sorted(principals)}")
        self.principal = principals.pop()
        self.fits = list(fits)
        self.names = [f.name for f in self.fits]
        segments = [(i, seg) for i, f in enumerate(self.fits) for seg in f.segments]
        # groups: (segment index, shift, coefficients, monomial)
        groups = [(k, seg.shift, c, m) for k, (_, seg) in enumerate(segments)
                  for m, c in seg.groups]
        monomials = sorted({g[3] for g in groups if g[3]})
        mono_row = {m: r for r, m in enumerate(monomials, start=1)}
        # unshifted groups first (one power table, one matrix product), shifted ones (few) by
        # Horner; the groups with a monomial other than 1 contiguous in the middle, so that
        # one multiply covers them and the others are not touched
        groups.sort(key=lambda g: (g[1] != 0.0, (g[1] != 0.0) == (not g[3]),
                                   mono_row.get(g[3], 0), g[0]))
        self._n_plain = sum(1 for g in groups if g[1] == 0.0)
        self._degree = max(len(g[2]) for g in groups)
        self._variables = sorted({v for m in monomials for v, _ in m})
        self._max_power = max((pw for m in monomials for _, pw in m), default=0)
        # exponents of each monomial by variable; the empty monomial (1) is row 0
        self._mono_exp = np.zeros((len(monomials) + 1, max(len(self._variables), 1)), int)
        for r, m in enumerate(monomials, start=1):
            for v, pw in m:
                self._mono_exp[r, self._variables.index(v)] = pw
        self._coef = np.zeros((len(groups), self._degree))
        for j, g in enumerate(groups):
            self._coef[j, : len(g[2])] = g[2]
        self._shift = np.array([g[1] for g in groups])[self._n_plain:, None]
        group_mono = np.array([mono_row.get(g[3], 0) for g in groups])
        with_mono = np.nonzero(group_mono)[0]
        self._mono_lo = int(with_mono[0]) if with_mono.size else 0
        self._mono_hi = int(with_mono[-1]) + 1 if with_mono.size else 0
        self._group_mono = group_mono[self._mono_lo: self._mono_hi]
        # fit sums as one 0/1 matrix product: exactly one segment of a fit is active at any
        # alpha, the groups of the others are zeroed by the mask of their segment
        self._fit_sum = np.zeros((len(self.fits), len(groups)))
        for j, g in enumerate(groups):
            self._fit_sum[segments[g[0]][0], j] = 1.0
        self._single = all(len(f.segments) == 1 for f in self.fits)
        # segment of each group, as closed bounds: an open bound b is the closed bound one
        # ulp inside (a > b exactly when a >= nextafter(b, +inf) in floating point)
        lo, hi = [], []
        for g in groups:
            fi, seg = segments[g[0]]
            b_lo, b_hi, lo_inc, hi_inc = _disjoint_bounds(seg, self.fits[fi].segments)
            lo.append(b_lo if lo_inc else np.nextafter(b_lo, np.inf))
            hi.append(b_hi if hi_inc else np.nextafter(b_hi, -np.inf))
        self._lo = np.array(lo, float)[:, None]
        self._hi = np.array(hi, float)[:, None]

    def evaluate(self, principal: np.ndarray, alpha: np.ndarray,
                 others: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Values of every fit. principal and alpha (rad) share one batch shape; `others` maps
        variable names to arrays of that shape. Returns {fit name: array}."""
        values = self.evaluate_array(principal, alpha, others)
        shape = np.shape(principal)
        return {n: values[i].reshape(shape) for i, n in enumerate(self.names)}

    def evaluate_array(self, principal, alpha, others) -> np.ndarray:
        """Values as one (n_fits, N) array, N the flattened batch size."""
        x = np.ravel(principal)
        dtype = np.result_type(x, *(others[v] for v in self._variables), float)
        table = np.empty((self._degree, x.size), dtype=dtype)
        table[0] = 1.0
        for j in range(1, self._degree):
            np.multiply(table[j - 1], x, out=table[j])
        groups = np.empty((len(self._coef), x.size), dtype=dtype)
        np.matmul(self._coef[: self._n_plain], table, out=groups[: self._n_plain])
        if self._n_plain < len(self._coef):
            shifted = x[None, :] - self._shift
            c = self._coef[self._n_plain:]
            acc = np.broadcast_to(c[:, -1:], shifted.shape).astype(dtype)
            for j in range(self._degree - 2, -1, -1):
                acc = acc * shifted + c[:, j: j + 1]
            groups[self._n_plain:] = acc
        if self._variables:
            var = np.stack([np.ravel(others[v]) for v in self._variables])  # (n_vars, N)
            pw = np.empty((self._max_power + 1,) + var.shape, dtype=var.dtype)
            pw[0] = 1.0
            for j in range(1, self._max_power + 1):
                np.multiply(pw[j - 1], var, out=pw[j])
            mono = pw[self._mono_exp[:, 0], 0]
            for v in range(1, var.shape[0]):
                mono = mono * pw[self._mono_exp[:, v], v]
            g = groups[self._mono_lo: self._mono_hi]
            g *= mono[self._group_mono]
        if not self._single:
            a = np.ravel(np.real(alpha))[None, :]
            groups *= (a >= self._lo) & (a <= self._hi)
        return np.matmul(self._fit_sum, groups)


def _disjoint_bounds(seg: Segment, all_segments) -> tuple[float, float, bool, bool]:
    """Bounds of `seg` with shared end points given to the earlier segment ("first matching
    segment wins"), so that exactly one segment of a fit contains any alpha."""
    lo_inc, hi_inc = seg.min_inclusive, seg.max_inclusive
    for earlier in all_segments[: all_segments.index(seg)]:
        if earlier.alpha_max == seg.alpha_min and earlier.max_inclusive:
            lo_inc = False
        if earlier.alpha_min == seg.alpha_max and earlier.min_inclusive:
            hi_inc = False
        if earlier.alpha_min < seg.alpha_max and seg.alpha_min < earlier.alpha_max:
            raise ValueError(f"segments overlap in alpha: {earlier} and {seg}")
    return seg.alpha_min, seg.alpha_max, lo_inc, hi_inc


def abs_real(x: np.ndarray) -> np.ndarray:
    """|x| that keeps complex-step derivatives: x * sign(Re x)."""
    x = np.asarray(x)
    if np.iscomplexobj(x):
        return x * np.where(x.real < 0, -1.0, 1.0)
    return np.abs(x)
