"""Shared helpers for the tests (not fixtures): random flight states and controls."""

import numpy as np


def random_states(rng, n, alpha_deg=(0, 34), beta_deg=(-10, 10)):
    """Random flight states inside the data (rad, ft/s, rad/s)."""
    x = np.empty((n, 8))
    x[:, 0] = np.radians(rng.uniform(*alpha_deg, n))
    x[:, 1] = np.radians(rng.uniform(*beta_deg, n))
    x[:, 2] = rng.uniform(200, 500, n)
    x[:, 3:6] = rng.uniform(-0.5, 0.5, (n, 3))
    x[:, 6] = np.radians(rng.uniform(-60, 60, n))
    x[:, 7] = np.radians(rng.uniform(-30, 30, n))
    return x


def random_controls(rng, n, rudder=True):
    u = np.radians(rng.uniform(-25, 25, (n, 4)))
    if not rudder:
        u[:, 2] = 0.0
    return u
