"""Results of continuation: a branch is a table of points with labelled special points.

Kept separate from the problem (what is continued) and the method (how), as in AUTO and
BifurcationKit. A branch is plain data: arrays plus a list of special points, so it can be
written to CSV/JSON, plotted, or used to start another continuation.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


@dataclass
class SpecialPoint:
    """A labelled point on a branch.

    kind: short label, one of
        equilibria: "fold" (limit point), "bp" (branch point, e.g. pitchfork), "hopf";
        periodic orbits: "fold_cycle", "period_doubling", "torus", "bp_cycle";
        either: "stability_change" (a change that fits no generic label), "start", "end".
    index: index of the computed point just before the special point on the branch.
    state: located state vector (internal units of the problem).
    parameter: located parameter value.
    data: extra numbers, e.g. {"omega": ..., "lyapunov1": ..., "multiplier": ...}.
    """

    kind: str
    index: int
    state: np.ndarray
    parameter: float
    data: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "index": int(self.index),
            "state": [float(v) for v in np.asarray(self.state).ravel()],
            "parameter": float(self.parameter),
            "data": _jsonable(self.data),
        }


@dataclass
class Branch:
    """A continued branch of equilibria or periodic orbits.

    states: (N, n) equilibrium states, or for periodic orbits one representative point per orbit.
    parameter: (N,) values of the free parameter.
    eigenvalues: (N, n) complex; eigenvalues of the Jacobian (equilibria) or Floquet
        multipliers (periodic orbits, trivial multiplier included).
    n_unstable: (N,) number of eigenvalues with positive real part (equilibria) or of
        multipliers outside the unit circle (orbits, trivial multiplier excluded).
    special_points: labelled points, in order along the branch.
    stop_reason: why the continuation ended (e.g. "max_points", "parameter bound",
        "step size below minimum at ...", "Newton diverged at ...").
    extra: per-point extra columns, each an (N,) or (N, k) array, e.g. "period",
        "amplitude_max", "amplitude_min", or orbit profiles.
    """

    kind: str  # "equilibrium" or "periodic"
    state_names: tuple[str, ...]
    parameter_name: str
    states: np.ndarray
    parameter: np.ndarray
    eigenvalues: np.ndarray
    n_unstable: np.ndarray
    special_points: list[SpecialPoint] = field(default_factory=list)
    stop_reason: str = ""
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    label: str = ""

    def __len__(self) -> int:
        return len(self.parameter)

    @property
    def stable(self) -> np.ndarray:
        return np.asarray(self.n_unstable) == 0

    def points_of(self, kind: str) -> list[SpecialPoint]:
        return [sp for sp in self.special_points if sp.kind == kind]

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "label": self.label,
            "state_names": list(self.state_names),
            "parameter_name": self.parameter_name,
            "parameter": np.asarray(self.parameter).tolist(),
            "states": np.asarray(self.states).tolist(),
            "eigenvalues_real": np.real(self.eigenvalues).tolist(),
            "eigenvalues_imag": np.imag(self.eigenvalues).tolist(),
            "n_unstable": np.asarray(self.n_unstable).astype(int).tolist(),
            "special_points": [sp.to_dict() for sp in self.special_points],
            "stop_reason": self.stop_reason,
            "extra": {k: np.asarray(v).tolist() for k, v in self.extra.items()},
        }

    def write_json(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=1))

    def write_csv(self, path: str | Path) -> None:
        """One row per point: parameter, states, stability, scalar extra columns."""
        scalar_extra = {k: np.asarray(v) for k, v in self.extra.items() if np.ndim(v) == 1}
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([self.parameter_name, *self.state_names, "n_unstable", *scalar_extra])
            for i in range(len(self)):
                w.writerow([
                    repr(float(self.parameter[i])),
                    *(repr(float(v)) for v in self.states[i]),
                    int(self.n_unstable[i]),
                    *(repr(float(v[i])) for v in scalar_extra.values()),
                ])


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        if np.iscomplexobj(obj):
            return {"real": obj.real.tolist(), "imag": obj.imag.tolist()}
        return obj.tolist()
    if isinstance(obj, complex):
        return {"real": obj.real, "imag": obj.imag}
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj
