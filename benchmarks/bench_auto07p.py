"""Benchmark: the whole Figure 2 computation through AUTO-07p (bifpy) and through wingrock.

Same work on both sides: branch 1 (wings-level) in stabilator from a trim at -2 deg to -30 deg
with its special points; the branches switched at every branch point found on it, both senses,
with their special points; the periodic branch from the lateral (wing-rock) Hopf point with
Floquet multipliers. Continuation parameter: stabilator in degrees. Step norm: V taken out
(AUTO THU(3) = 0, wingrock scale(V) = 1e6), so a step limit is in degrees of stabilator.

Run:  python benchmarks/bench_auto07p.py            (prints the figures; asserts nothing)
      python benchmarks/bench_auto07p.py --dsmax-study   (+ AUTO's periodic branch at
            DSMAX 0.25 deg, NTST 40: what it labels and which stability changes it leaves
            unlabelled; ~1.5 min more)
Needs bifpy (.ci/install-auto07p). AUTO calls wingrock's Python model back for every
evaluation, so its time is split into "in the model" (Python callbacks, f + exact Jacobian)
and "AUTO's own" (the Fortran: linear algebra, Floquet, bookkeeping) - the latter is a lower
bound for AUTO-07p with a compiled model.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "auto07p"))
import auto_oracle as ao  # noqa: E402
import problems as P  # noqa: E402
import wingrock_side as W  # noqa: E402

STAB_START, STAB_END = -2.0, -30.0

# Comparable settings (both sides)
EQ_DSMAX = 0.1  # deg of stabilator per step, equilibria
PO_DSMAX = 0.5  # periodic branch
PO_NTST, PO_NCOL, PO_POINTS = 20, 4, 70
EQ_TOL = 1e-9  # AUTO EPSL = EPSU; wingrock newton_tol (relative)
EQ_EPSS = 1e-7  # AUTO EPSS; wingrock location_tol 1e-9 (arclength)
PO_TOL = 1e-7  # AUTO EPSL = EPSU on orbits; wingrock newton_tol 1e-9


def _fmt_specials(items):
    return ", ".join(f"{k} {p:.5f}" for k, p in items) or "-"


def auto_side(pb):
    m = pb.auto_model(compiled=False)
    out, t_all = {}, time.perf_counter()
    x0, p0 = P.f15_trim(STAB_START)
    b1 = ao.equilibria(m, x0, p0, p_min=STAB_END, p_max=STAB_START + 0.1, ds=-0.05,
                       dsmax=EQ_DSMAX, nmx=5000, epsl=EQ_TOL, epsu=EQ_TOL, epss=EQ_EPSS,
                       thu=P.F15_THU_NO_V)
    runs = [("branch 1", b1)]
    for k, bp in enumerate(b1.labels("BP")):
        for ds in (0.05, -0.05):
            r = ao.switch_branch(m, b1, bp, ds=ds, nmx=2000)
            runs.append((f"BP{k + 1} {'+' if ds > 0 else '-'}", r))
    hb = b1.labels("HB")[-1]
    po = ao.periodic_from_hopf(m, b1, hb, ds=-0.05, dsmax=PO_DSMAX, p_min=STAB_END,
                               p_max=STAB_START, ntst=PO_NTST, ncol=PO_NCOL, nmx=PO_POINTS,
                               epsl=PO_TOL, epsu=PO_TOL, thu=P.F15_THU_NO_V)
    runs.append(("wing rock", po))
    out["total"] = time.perf_counter() - t_all
    out["runs"] = runs
    return out


def wingrock_side(pb):
    scale = P.F15_WINGROCK_SCALE_NO_V
    common = dict(newton_tol=EQ_TOL, location_tol=1e-9, scale=scale, p_min=STAB_END,
                  p_max=STAB_START + 0.1)
    out, t_all = {}, time.perf_counter()
    x0, p0 = P.f15_trim(STAB_START)
    t = time.perf_counter()
    b1 = W.equilibria(pb, x0, p0, -1, ds=0.05, ds_max=EQ_DSMAX, max_points=5000, **common)
    runs = [("branch 1", b1, time.perf_counter() - t)]
    for k, bp in enumerate(W.specials(b1, "BP")):
        for d in (+1, -1):
            t = time.perf_counter()
            try:
                r = W.switch(pb, bp, d, ds=0.05, ds_max=EQ_DSMAX, max_points=2000, **common)
            except Exception as exc:  # noqa: BLE001 - report, keep timing the rest
                print(f"  wingrock: switch at BP{k + 1} {d:+d} failed: {exc}")
                continue
            runs.append((f"BP{k + 1} {'+' if d > 0 else '-'}", r, time.perf_counter() - t))
    hopfs = W.specials(b1, "HB")
    if hopfs and W.periodic_available():
        t = time.perf_counter()
        po = W.periodic_from_hopf(pb, hopfs[-1], ntst=PO_NTST, ncol=PO_NCOL, ds=0.05,
                                  ds_max=PO_DSMAX, p_min=STAB_END, p_max=STAB_START,
                                  max_points=PO_POINTS, newton_tol=1e-9,
                                  state_weights=(1, 1, 1e-6, 1, 1, 1, 1, 1))
        runs.append(("wing rock", po, time.perf_counter() - t))
    out["total"] = time.perf_counter() - t_all
    out["runs"] = runs
    return out


def dsmax_study(pb):
    """AUTO's wing-rock branch at DSMAX 0.25 deg, NTST 40: labels vs stability changes."""
    m = pb.auto_model(compiled=False)
    x0, p0 = P.f15_trim(-18.0)
    eq = ao.equilibria(m, x0, p0, p_min=-21.0, p_max=-17.9, ds=-0.05, dsmax=0.1, nmx=400,
                       thu=P.F15_THU_NO_V)
    po = ao.periodic_from_hopf(m, eq, eq.labels("HB")[0], ds=-0.05, dsmax=0.25,
                               p_min=STAB_END, p_max=STAB_START, ntst=40, ncol=4, nmx=70,
                               thu=P.F15_THU_NO_V)
    print(f"\nAUTO-07p periodic branch, DSMAX 0.25 deg, NTST 40 ({po.seconds:.1f} s):")
    print("  labels:", _fmt_specials((s.label, s.p) for s in po.specials))
    nu = ao.unstable_counts(po)
    for i in np.nonzero(nu[1:] != nu[:-1])[0]:
        if i == 0:
            continue
        lab = [s.label for s in po.labels("LP", "BP", "PD", "TR")
               if min(abs(s.point_number - 1 - i), abs(s.point_number - 2 - i)) <= 1]
        turn = (po.p[i + 1] - po.p[i]) * (po.p[i] - po.p[i - 1]) < 0 or (
            i + 2 < len(po.p) and (po.p[i + 2] - po.p[i + 1]) * (po.p[i + 1] - po.p[i]) < 0)
        mu_a = np.sort(np.abs(po.spectra[i]))[::-1][:2]
        mu_b = np.sort(np.abs(po.spectra[i + 1]))[::-1][:2]
        print(f"  points {i}->{i + 1}: stabilator {po.p[i]:.4f} -> {po.p[i + 1]:.4f}, "
              f"unstable multipliers {nu[i]} -> {nu[i + 1]} (|mu| {mu_a.round(4)} -> "
              f"{mu_b.round(4)}), parameter turns: {turn}, AUTO label: {lab or 'NONE'}")


def report(name, side, auto=False):
    print(f"\n{name}: total {side['total']:.2f} s")
    for entry in side["runs"]:
        if auto:
            label, r = entry
            s = r.stats
            cb = s["f_seconds"] + s["jac_seconds"]
            sp = [(x.label, x.p) for x in r.labels()]
            print(f"  {label:10s} {len(r.p):5d} points {r.seconds:7.2f} s  (in the Python "
                  f"model {cb:6.2f} s: {s['f_calls']} f + {s['jac_calls']} Jacobians; "
                  f"AUTO's own {r.seconds - cb:5.2f} s; ends at {r.p[-1]:.3f})  {_fmt_specials(sp)}")
        else:
            label, b, secs = entry
            sp = [(x.kind, x.parameter) for x in b.special_points
                  if x.kind not in ("start", "end")]
            print(f"  {label:10s} {len(b):5d} points {secs:7.2f} s  {_fmt_specials(sp)}"
                  f"  [{b.stop_reason}]")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dsmax-study", action="store_true")
    ap.add_argument("--no-wingrock", action="store_true")
    args = ap.parse_args()
    if not ao.bifpy_available():
        sys.exit("bifpy is not installed: run .ci/install-auto07p")
    pb = P.f15_problem()
    print(f"F-15 Figure 2, stabilator {STAB_START} -> {STAB_END} deg; cores: {os.cpu_count()}")
    print(f"equilibria: step <= {EQ_DSMAX} deg, tolerances {EQ_TOL:g} (AUTO EPSL=EPSU, "
          f"EPSS {EQ_EPSS:g}); periodic: NTST {PO_NTST}, NCOL {PO_NCOL}, step <= {PO_DSMAX}, "
          f"{PO_POINTS} orbits, tolerance {PO_TOL:g}")
    a = auto_side(pb)
    report("AUTO-07p (bifpy, Python model callbacks, exact Jacobian)", a, auto=True)
    cb = sum(r.stats["f_seconds"] + r.stats["jac_seconds"] for _, r in a["runs"])
    print(f"  AUTO's own time (total less the model): {a['total'] - cb:.2f} s")
    if not args.no_wingrock:
        if W.available():
            report("wingrock", wingrock_side(pb))
        else:
            print("\nwingrock: engine not importable; skipped")
    if args.dsmax_study:
        dsmax_study(pb)


if __name__ == "__main__":
    main()
