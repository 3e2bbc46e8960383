"""Small numerical helpers shared by several layers."""

from __future__ import annotations

import numpy as np


def sign_changes(v: np.ndarray) -> list[int]:
    """Indices i where v[i] and v[i+1] are finite and v changes sign between them: from
    negative to >= 0 or from positive to <= 0 (an exact zero is counted once)."""
    v = np.asarray(v)
    ok = np.isfinite(v[:-1]) & np.isfinite(v[1:])
    change = ok & (((v[:-1] < 0) & (v[1:] >= 0)) | ((v[:-1] > 0) & (v[1:] <= 0)))
    return [int(i) for i in np.flatnonzero(change)]
