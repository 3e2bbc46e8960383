"""`wingrock simulate`: time history from a wings-level trim with a sideslip disturbance."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ...analysis.simulation import simulate
from ...dynamics.states import EDGE_COLUMN_NAMES, state_to_edge_units
from ...dynamics.trim import trim_at_stabilator
from ..cli import InputError
from ..options import add_feedback_options, finite_float, model_from_args, write_json
from ..plots import plot_time_history


def register(sub):
    p = sub.add_parser("simulate", help="time history from a trim with a sideslip disturbance",
                       description="Trim the built-in F-15 at a stabilator, add a sideslip "
                       "disturbance and integrate: wing rock grows into its limit cycle (or "
                       "decays). Writes simulate.csv, simulate.json and simulate.png.")
    p.add_argument("--stabilator", type=finite_float, required=True, metavar="DEG")
    p.add_argument("--beta0", type=finite_float, default=1.0, metavar="DEG",
                   help="initial sideslip disturbance, deg (default 1)")
    p.add_argument("--time", type=finite_float, default=120.0, metavar="S",
                   help="simulated time, s (default 120)")
    p.add_argument("--dt", type=finite_float, default=0.05, metavar="S", help="output step, s")
    p.add_argument("--out", type=Path, default=Path("out/simulate"), metavar="DIR")
    add_feedback_options(p)
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    if not 0 < args.time <= 3600 or not 0 < args.dt <= args.time:
        raise InputError(f"need 0 < --dt <= --time <= 3600 s, got --time {args.time}, "
                         f"--dt {args.dt}")
    if abs(args.beta0) > 20:
        raise InputError(f"--beta0 {args.beta0}: the data cover sideslip within +-20 deg")
    eom = model_from_args(args)
    tp = trim_at_stabilator(eom, math.radians(args.stabilator))
    x0 = tp.x.copy()
    x0[1] += math.radians(args.beta0)
    with tqdm(total=args.time, desc="simulate", unit="s", leave=False) as bar:
        def progress(t, t_end):
            bar.update(t - bar.n)
        sim = simulate(eom, x0, tp.u, args.time, args.dt, progress=progress)
    xe = state_to_edge_units(sim.x)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    header = ["t_s", *EDGE_COLUMN_NAMES]
    np.savetxt(out / "simulate.csv", np.column_stack([sim.t, xe]), delimiter=",",
               header=",".join(header), comments="")
    last = sim.t >= sim.t[-1] - min(20.0, 0.25 * sim.t[-1])
    summary = {"aircraft": "F-15", "trim": tp.as_dict_deg(), "beta0_deg": args.beta0,
               "stop_reason": sim.stop_reason, "t_end_s": float(sim.t[-1]),
               "last_window_s": float(sim.t[-1] - sim.t[last][0]),
               "phi_peak_last_window_deg": float(np.max(np.abs(xe[last, 6]))),
               "alpha_range_last_window_deg": [float(xe[last, 0].min()), float(xe[last, 0].max())]}
    write_json(out / "simulate.json", summary)
    plot_time_history(sim.t, xe, out / "simulate.png",
                      f"F-15 at stabilator {args.stabilator:g}° (trim α "
                      f"{math.degrees(tp.alpha):.2f}°), β disturbance {args.beta0:g}°")
    print(f"{sim.stop_reason}; roll peak over the last {summary['last_window_s']:.0f} s: "
          f"{summary['phi_peak_last_window_deg']:.2f} deg")
    print(f"wrote {out}/simulate.png, simulate.csv, simulate.json")
    return 130 if sim.stop_reason.startswith("interrupted") else 0
