"""Benchmark: the whole Figure 2 computation with wingrock's defaults (no AUTO-07p needed).

Branch 1 (wings level) from a trim at -2 deg to -30 deg with its special points, the branches
switched at its branch points (both senses), and the periodic branch from the lateral Hopf
point with Floquet multipliers. Prints wall time per part and the share spent in the model
(f and its complex-step Jacobian). For wingrock beside AUTO-07p on the same work and step
limits, run benchmarks/bench_auto07p.py (needs bifpy).

Run: python benchmarks/bench_bifurcation.py   (prints the figures; asserts nothing)
"""

import math
import os
import time

import numpy as np

from wingrock.aircraft import f15
from wingrock.analysis import bifurcation as bif
from wingrock.dynamics import eom as eom_module


class TimedEOM(eom_module.EquationsOfMotion):
    """The F-15 equations of motion, counting calls and time spent in them."""

    calls = 0
    seconds = 0.0

    def __call__(self, x, u):
        t = time.perf_counter()
        try:
            return super().__call__(x, u)
        finally:
            TimedEOM.calls += 1
            TimedEOM.seconds += time.perf_counter() - t


def main():
    eom = TimedEOM(f15())
    t0 = time.perf_counter()
    bif.bifurcation_study(eom, periodic=False)
    t_eq = time.perf_counter() - t0
    calls_eq, model_eq = TimedEOM.calls, TimedEOM.seconds
    t0 = time.perf_counter()
    full = bif.bifurcation_study(eom, periodic=True)
    t_all = time.perf_counter() - t0
    calls_all, model_all = TimedEOM.calls - calls_eq, TimedEOM.seconds - model_eq
    print(f"machine: {os.cpu_count()} cores; numpy {np.__version__}")
    for br in full.equilibria + full.periodic:
        sps = ", ".join(f"{sp.kind} {math.degrees(sp.parameter):.4f}" for sp in br.special_points)
        print(f"  {br.label}: {len(br)} points; {sps}")
    print(f"equilibrium branches (1 + switched): {t_eq:.2f} s, {calls_eq} model calls, "
          f"{model_eq:.2f} s in the model")
    print(f"whole Figure 2 (equilibria + wing-rock orbits): {t_all:.2f} s, {calls_all} model "
          f"calls, {model_all:.2f} s in the model ({100 * model_all / t_all:.0f} %)")


if __name__ == "__main__":
    main()
