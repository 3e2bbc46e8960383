"""Benchmark: state-derivative throughput, one Jacobian, one trim (issue #2).

Run: python benchmarks/bench_model.py   (prints the figures; asserts nothing)
"""

import math
import os
import time

import numpy as np

from wingrock.aircraft import f15
from wingrock.dynamics.eom import EquationsOfMotion
from wingrock.dynamics.linearise import linearise
from wingrock.dynamics.trim import trim_at_alpha, trim_at_stabilator


def best_of(fn, repeat=7, number=1):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t) / number)
    return min(times)


def main():
    eom = EquationsOfMotion(f15())
    rng = np.random.default_rng(1)
    n = 100_000
    x = np.column_stack([np.radians(rng.uniform(0, 34, n)), np.radians(rng.uniform(-10, 10, n)),
                         rng.uniform(200, 500, n), rng.uniform(-0.5, 0.5, (n, 3)),
                         np.radians(rng.uniform(-60, 60, n)), np.radians(rng.uniform(-30, 30, n))])
    u = np.radians(rng.uniform(-25, 25, (n, 4)))
    t_batch = best_of(lambda: eom(x, u), repeat=5)
    tp = trim_at_alpha(eom, math.radians(21.5))
    t_jac = best_of(lambda: linearise(eom, tp.x, tp.u), repeat=5, number=200)
    t_trim_a = best_of(lambda: trim_at_alpha(eom, math.radians(21.5)), repeat=5, number=5)
    t_trim_s = best_of(lambda: trim_at_stabilator(eom, math.radians(-17.30722)), repeat=5,
                       number=5)
    x1, u1 = x[:1], u[:1]
    t_single = best_of(lambda: eom(x1, u1), repeat=5, number=500)
    print(f"machine: {os.cpu_count()} cores; numpy {np.__version__}")
    print(f"state derivative, batch of {n}: {t_batch * 1e3:.1f} ms "
          f"= {n / t_batch:.3g} evaluations/s (aim >= 1e6)")
    print(f"state derivative, single state: {t_single * 1e6:.0f} us")
    print(f"Jacobian (A and B, complex step, 12 directions in one call): {t_jac * 1e3:.3f} ms")
    print(f"trim at alpha: {t_trim_a * 1e3:.1f} ms; trim at stabilator: {t_trim_s * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
