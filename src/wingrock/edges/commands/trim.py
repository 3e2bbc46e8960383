"""`wingrock trim`: straight, wings-level equilibria at given α or stabilator (degrees)."""

from __future__ import annotations

import math

from ...dynamics.trim import trim_at_alpha, trim_at_stabilator
from ..options import (add_model_options, add_output_options, float_list, model_from_args,
                       write_csv, write_json)

FIELDS = ["alpha_deg", "stabilator_deg", "theta_deg", "V_ft_s", "residual"]


def register(sub):
    p = sub.add_parser("trim", help="wings-level trim at given alpha or stabilator (deg)",
                       description="Straight, wings-level trim of the built-in F-15. Give "
                       "--alpha (solve stabilator, V, theta) or --stabilator (solve alpha, V, "
                       "theta); lists 'A,B,C' or ranges 'START:STOP:STEP' sweep.")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--alpha", type=float_list, metavar="DEG", help="angle(s) of attack, deg")
    group.add_argument("--stabilator", type=float_list, metavar="DEG",
                       help="stabilator deflection(s), deg (trim values are negative)")
    p.add_argument("--all", action="store_true",
                   help="with --stabilator: every trim found, not only the lowest alpha")
    add_output_options(p)
    add_model_options(p)
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    eom = model_from_args(args)
    points = []
    if args.alpha is not None:
        for a in args.alpha:
            points.append(trim_at_alpha(eom, math.radians(a)))
    else:
        for s in args.stabilator:
            found = trim_at_stabilator(eom, math.radians(s), all_solutions=args.all)
            points.extend(found if args.all else [found])
    rows = [tp.as_dict_deg() for tp in points]
    if str(args.json) != "-":
        print(f"{'alpha (deg)':>12} {'stab (deg)':>12} {'theta (deg)':>12} {'V (ft/s)':>10}")
        for r in rows:
            print(f"{r['alpha_deg']:12.5f} {r['stabilator_deg']:12.5f} {r['theta_deg']:12.4f} "
                  f"{r['V_ft_s']:10.2f}")
    write_json(args.json, {"aircraft": "F-15", "trims": rows})
    write_csv(args.csv, FIELDS, [[r[k] for k in FIELDS] for r in rows])
    return 0
