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
    """Many fits sharing one principal variable, evaluated together."""

    def __init__(self, fits: list[PiecewiseFit]):
        principals = {f.principal for f in fits}
        if len(principals) != 1:
            raise ValueError(f"a FitSet needs one principal variable, got {sorted(principals)}")
        self.principal = principals.pop()
        self.fits = list(fits)
        rows: dict[float, list[np.ndarray]] = {}
        self._plan = []  # per fit: list of (segment, [(shift, row, monomial), ...])
        for fit in self.fits:
            seg_plans = []
            for seg in fit.segments:
                terms = []
                for monomial, coefs in seg.groups:
                    bucket = rows.setdefault(seg.shift, [])
                    terms.append((seg.shift, len(bucket), monomial))
                    bucket.append(coefs)
                seg_plans.append((seg, terms))
            self._plan.append(seg_plans)
        self._matrices = {}
        for shift, coef_list in rows.items():
            k = max(len(c) for c in coef_list)
            m = np.zeros((len(coef_list), k))
            for i, c in enumerate(coef_list):
                m[i, : len(c)] = c
            self._matrices[shift] = m

    def evaluate(self, principal: np.ndarray, alpha: np.ndarray,
                 others: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Values of every fit. principal and alpha (rad) share one batch shape; `others` maps
        variable names to arrays of that shape. Returns {fit name: array}."""
        shape = np.shape(principal)
        x = np.ravel(principal)
        a_real = np.ravel(np.real(alpha))
        flat = {k: np.ravel(v) for k, v in others.items()}
        group_values = {}
        for shift, m in self._matrices.items():
            s = x - shift if shift else x
            table = np.empty((m.shape[1],) + s.shape, dtype=np.result_type(s, float))
            table[0] = 1.0
            for i in range(1, m.shape[1]):
                table[i] = table[i - 1] * s
            group_values[shift] = m @ table
        mono_cache: dict[Monomial, np.ndarray] = {}
        out = {}
        for fit, seg_plans in zip(self.fits, self._plan):
            value = None
            for seg, terms in reversed(seg_plans):  # first matching segment wins
                seg_value = 0.0
                for shift, row, monomial in terms:
                    v = group_values[shift][row]
                    if monomial:
                        v = v * self._monomial(monomial, flat, mono_cache)
                    seg_value = seg_value + v
                value = seg_value if value is None else np.where(seg.contains(a_real),
                                                                 seg_value, value)
            out[fit.name] = np.reshape(value, shape)
        return out

    @staticmethod
    def _monomial(monomial: Monomial, flat, cache) -> np.ndarray:
        v = cache.get(monomial)
        if v is None:
            v = 1.0
            for var, pw in monomial:
                x = flat[var]
                v = v * (x if pw == 1 else x**pw)
            cache[monomial] = v
        return v


def abs_real(x: np.ndarray) -> np.ndarray:
    """|x| that keeps complex-step derivatives: x * sign(Re x)."""
    x = np.asarray(x)
    if np.iscomplexobj(x):
        return x * np.where(x.real < 0, -1.0, 1.0)
    return np.abs(x)
