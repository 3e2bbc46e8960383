"""An aircraft: physical parameters plus an aerodynamic model."""

from __future__ import annotations

from dataclasses import dataclass

from .aero import AeroModel
from .parameters import AircraftParameters


@dataclass(frozen=True)
class Aircraft:
    name: str
    parameters: AircraftParameters
    aero: AeroModel

    def __post_init__(self) -> None:
        if not isinstance(self.parameters, AircraftParameters):
            raise TypeError("Aircraft.parameters must be an AircraftParameters")
        if not isinstance(self.aero, AeroModel):
            raise TypeError(f"Aircraft.aero {self.aero!r} does not implement AeroModel")


def f15(pitch_damping: str = "source") -> Aircraft:
    """The built-in AFIT F-15 model of Liebst (1998), exactly as printed.

    pitch_damping="no-positive-window" is an explicit variant without the printed CMMQ's
    positive window at α ≈ 10.5°–14.3° (see `F15AfitAero`)."""
    from .afit_f15 import F15AfitAero, f15_parameters

    aero = F15AfitAero(pitch_damping=pitch_damping)
    return Aircraft(name="F-15", parameters=f15_parameters(aero.data), aero=aero)
