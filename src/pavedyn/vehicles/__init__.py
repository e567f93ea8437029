"""Vehicles as data (:mod:`.model`) and the package's vehicle models (:mod:`.library`)."""

from pavedyn.vehicles.library import (
    QuarterCarParams,
    Tatra815Params,
    moving_force,
    quarter_car,
    tatra815,
)
from pavedyn.vehicles.model import GRAVITY, AssembledVehicle, Axle, Dof, Member, VehicleModel

__all__ = [
    "GRAVITY",
    "AssembledVehicle",
    "Axle",
    "Dof",
    "Member",
    "QuarterCarParams",
    "Tatra815Params",
    "VehicleModel",
    "moving_force",
    "quarter_car",
    "tatra815",
]
