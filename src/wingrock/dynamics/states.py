"""The state and control vectors of the 8-state model (paper eqs 2.1–2.8).

Inside wingrock: angles in rad, rates in rad/s, V in ft/s. At the edges: degrees.
"""

from __future__ import annotations

import numpy as np

from ..aircraft.aero import CONTROL_NAMES

STATE_NAMES = ("alpha", "beta", "V", "p", "q", "r", "phi", "theta")
STATE_UNITS_INTERNAL = ("rad", "rad", "ft/s", "rad/s", "rad/s", "rad/s", "rad", "rad")
STATE_UNITS_EDGE = ("deg", "deg", "ft/s", "deg/s", "deg/s", "deg/s", "deg", "deg")
N_STATES = len(STATE_NAMES)
# column names of files written at the edges: "alpha_deg", "V_ft_s", "p_deg_s", ...
EDGE_COLUMN_NAMES = tuple(f"{n}_{u.replace('/', '_')}" for n, u in zip(STATE_NAMES,
                                                                      STATE_UNITS_EDGE))
ALPHA, BETA, V, P, Q, R, PHI, THETA = range(N_STATES)
LONGITUDINAL = (ALPHA, V, Q, THETA)
LATERAL = (BETA, P, R, PHI)
# States that change sign under the mirror image in the x-z plane
MIRROR_STATES = (BETA, P, R, PHI)
MIRROR_CONTROLS = (1, 2, 3)  # aileron, rudder, differential tail

_ANGULAR = np.array([u != "ft/s" for u in STATE_UNITS_INTERNAL])


def state_to_edge_units(x: np.ndarray) -> np.ndarray:
    """Internal state (rad, rad/s, ft/s) → edge units (deg, deg/s, ft/s)."""
    x = np.asarray(x, dtype=float)
    return np.where(_ANGULAR, np.degrees(x), x)


def state_from_edge_units(x: np.ndarray) -> np.ndarray:
    """Edge-unit state (deg, deg/s, ft/s) → internal (rad, rad/s, ft/s)."""
    x = np.asarray(x, dtype=float)
    return np.where(_ANGULAR, np.radians(x), x)


def mirror(x: np.ndarray, u: np.ndarray | None = None):
    """Mirror image in the aircraft's x-z plane: β, p, r, φ and the lateral controls change sign."""
    xm = np.array(x, copy=True)
    xm[..., list(MIRROR_STATES)] *= -1
    if u is None:
        return xm
    um = np.array(u, copy=True)
    um[..., list(MIRROR_CONTROLS)] *= -1
    return xm, um


__all__ = ["STATE_NAMES", "CONTROL_NAMES", "N_STATES", "mirror", "state_to_edge_units",
           "state_from_edge_units"]
