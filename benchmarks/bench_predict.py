"""Benchmark: the whole §9 prediction procedure over 200 α points from a derivative table
(issue #4; aim < 50 ms so a designer can run it inside an optimisation loop).

Timed: trim line from the tables (stabilator from Cm = 0 by Newton, θ0 and V0 from the force
balance), the trigger parameter X_φ and the lateral Hurwitz criterion at every point, and the
located onset of both predictors (all sign changes refined together to 1e-13 rad).
Not timed: building the tables (done once per design).

Run: python benchmarks/bench_predict.py   (prints the figures; asserts nothing)
"""

import math
import os
import time

import numpy as np

from wingrock.aircraft import f15
from wingrock.aircraft.aircraft_file import export_tables
from wingrock.analysis import feedback as fb
from wingrock.analysis import trigger as tg


def best_of(fn, repeat=15):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times), float(np.median(times))


def main():
    aircraft = f15()
    t = time.perf_counter()
    tables = export_tables(aircraft)
    t_tables = time.perf_counter() - t
    par = aircraft.parameters
    alpha = np.radians(np.linspace(10.0, 30.0, 200))
    pred = tg.predict_onset(tables, par, alpha)
    best, median = best_of(lambda: tg.predict_onset(tables, par, alpha))
    best_grid, _ = best_of(lambda: tg.predict_onset(tables, par, alpha, refine=False))
    best_fb, _ = best_of(lambda: tg.predict_onset(tables, par, alpha,
                                                  feedback=fb.PAPER_FEEDBACK["p+beta"]))
    print(f"machine: {os.cpu_count()} cores; numpy {np.__version__}")
    print(f"tables: {len(tables.names)} tables, {len(tables.alpha_rad)} x "
          f"{len(tables.stabilator_rad)} breakpoints (built once in {t_tables * 1e3:.0f} ms)")
    print(f"prediction procedure, 200 alpha points, onsets located: best {best * 1e3:.1f} ms, "
          f"median {median * 1e3:.1f} ms (aim < 50 ms)")
    print(f"  grid only (no root refinement): {best_grid * 1e3:.1f} ms; "
          f"with Kp+Kbeta feedback: {best_fb * 1e3:.1f} ms")
    for key, o in pred.onsets.items():
        print(f"  onset {key}: alpha {math.degrees(o.alpha):.6f} deg")


if __name__ == "__main__":
    main()
