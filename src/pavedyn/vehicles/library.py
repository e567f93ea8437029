"""The vehicles of the package, each built from data by :mod:`pavedyn.vehicles.model`.

Nothing here types an equation of motion: each function lists bodies, members and axles.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from pavedyn.text import plural
from pavedyn.vehicles.model import Axle, Dof, FrictionLaw, Member, VehicleModel


@dataclass(frozen=True)
class Tatra815Params:
    """Parameters of the plane Tatra 815 model (docs/model.md#vehicle); symbols are the paper's.

    Masses [kg], inertias [kg·m²], stiffnesses [N/m], dampings [N·s/m], friction force ``f2`` [N],
    regularisation velocity ``dc`` [m/s] (the paper's ḋc), lengths [m]: ``a`` from the body's centre of
    gravity forward to the front axle, ``b`` back to the bogie pivot, ``c`` half the tandem spacing.
    """

    m1: float
    m2: float
    m3: float
    Iy1: float
    Iy3: float
    k1: float
    k2: float
    k3: float
    k4: float
    k5: float
    b1: float
    b2: float
    b3: float
    b4: float
    b5: float
    f2: float
    dc: float
    a: float
    b: float
    c: float


def tatra815(p: Tatra815Params, friction_law: FrictionLaw = "clip") -> VehicleModel:
    """The paper's plane model of the Tatra 815: 5 mass dofs, 3 contact points (axles 3, 4, 5).

    Deformations (docs/model.md#vehicle): d1 = r1 - a·r2 - r3, d2 = r1 + b·r2 - r4, d3 = r3 - u3,
    d4 = r4 - c·r5 - u4, d5 = r4 + c·r5 - u5; friction acts in the rear suspension (member 2).
    """
    s = p.a + p.b
    dofs = (
        Dof("r1", p.m1),
        Dof("r2", p.Iy1, translational=False),
        Dof("r3", p.m2),
        Dof("r4", p.m3),
        Dof("r5", p.Iy3, translational=False),
    )
    members = (
        Member("front suspension", {"r1": 1.0, "r2": -p.a, "r3": -1.0}, p.k1, p.b1),
        Member(
            "rear suspension",
            {"r1": 1.0, "r2": p.b, "r4": -1.0},
            p.k2,
            p.b2,
            friction=p.f2,
            friction_velocity=p.dc,
        ),
        Member("tyre 3", {"r3": 1.0}, p.k3, p.b3, axle=3),
        Member("tyre 4", {"r4": 1.0, "r5": -p.c}, p.k4, p.b4, axle=4),
        Member("tyre 5", {"r4": 1.0, "r5": p.c}, p.k5, p.b5, axle=5),
    )
    axles = (Axle(3, 0.0), Axle(4, s - p.c), Axle(5, s + p.c))
    return VehicleModel("tatra815", dofs, members, axles, friction_law)


@dataclass(frozen=True)
class QuarterCarParams:
    """Quarter car: sprung mass ``ms`` and unsprung mass ``mu_s`` [kg], suspension ``ks`` [N/m],
    ``cs`` [N·s/m], tyre ``kt`` [N/m], ``ct`` [N·s/m]."""

    ms: float
    mu_s: float
    ks: float
    cs: float
    kt: float
    ct: float


def quarter_car(p: QuarterCarParams) -> VehicleModel:
    """Sprung and unsprung mass with suspension and tyre spring–dampers; one axle, id 1.

    Dofs ``z_sprung``, ``z_unsprung`` (positive upwards).
    """
    dofs = (Dof("z_sprung", p.ms), Dof("z_unsprung", p.mu_s))
    members = (
        Member("suspension", {"z_sprung": 1.0, "z_unsprung": -1.0}, p.ks, p.cs),
        Member("tyre", {"z_unsprung": 1.0}, p.kt, p.ct, axle=1),
    )
    return VehicleModel("quarter_car", dofs, members, (Axle(1, 0.0),))


def moving_force(forces_N: Sequence[float], offsets_m: Sequence[float]) -> VehicleModel:
    """A train of constant vertical forces, downwards positive [N], at distances behind the first
    [m]; axle ids 1, 2, …; no dynamics."""
    if len(forces_N) != len(offsets_m):
        raise ValueError(f"forces_N has {plural(len(forces_N), 'entry')} but offsets_m has {len(offsets_m)}")
    axles = tuple(
        Axle(i + 1, float(o), load=float(f)) for i, (f, o) in enumerate(zip(forces_N, offsets_m, strict=True))
    )
    return VehicleModel("moving_force", (), (), axles)
