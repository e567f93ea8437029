"""The vehicles of the package, each built from data by :mod:`pavedyn.vehicles.model`.

Nothing here types an equation of motion: each function lists bodies, members and axles.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from pavedyn.parameters import param
from pavedyn.text import plural
from pavedyn.vehicles.model import Axle, Dof, FrictionLaw, Member, VehicleModel

# Plausible ranges (low, high, source) of the parameters, in their units (pavedyn.parameters.Plausible).
SOURCE_VEHICLES = (
    "heavy road vehicles: the paper's Tatra 815; Cebon, Handbook of Vehicle–Road Interaction (1999)"
)
SOURCE_TYRES = (
    "a lorry tyre is ~1 MN/m per tyre, 0.6–0.9 MPa (Cebon 1999); the paper's lorry: 1.5–1.8 MN/m per axle"
)
_BODY_MASS = (500.0, 1e5, SOURCE_VEHICLES + " (m1 = 11 475 kg)")
_AXLE_MASS = (20.0, 1e4, SOURCE_VEHICLES + " (m2 = 455 kg, m3 = 1070 kg)")
_SUSPENSION = (1e4, 1e7, SOURCE_VEHICLES + " (k1 = 200 kN/m, k2 = 800 kN/m assumed)")
_TYRE = (1e5, 1e8, SOURCE_TYRES)
_GEOMETRY = (0.1, 20.0, "vehicle dimensions: the paper's a = 3.3 m, c = 0.73 m")


@dataclass(frozen=True)
class Tatra815Params:
    """Parameters of the plane Tatra 815 model (docs/model.md#vehicle); symbols are the paper's. Each
    field declares its unit, bounds and plausible range (:func:`pavedyn.parameters.param`), from which
    the case schema's ``[vehicle] model = "tatra815"`` is derived.

    Masses [kg], inertias [kg·m²], stiffnesses [N/m], dampings [N·s/m], friction force ``f2`` [N],
    regularisation velocity ``dc`` [m/s] (the paper's ḋc), lengths [m]: ``a`` from the body's centre of
    gravity forward to the front axle, ``b`` back to the bogie pivot, ``c`` half the tandem spacing.
    """

    m1: float = param("sprung body mass m1", "kg", gt=0.0, plausible=_BODY_MASS)
    m2: float = param("front axle mass m2", "kg", gt=0.0, plausible=_AXLE_MASS)
    m3: float = param("rear tandem bogie mass m3", "kg", gt=0.0, plausible=_AXLE_MASS)
    Iy1: float = param(
        "pitch moment of inertia of the body Iy1",
        "kg·m²",
        gt=0.0,
        plausible=(100.0, 1e6, SOURCE_VEHICLES + " (Iy1 = 31 149 kg·m²)"),
    )
    Iy3: float = param(
        "pitch moment of inertia of the bogie Iy3",
        "kg·m²",
        gt=0.0,
        plausible=(10.0, 1e5, SOURCE_VEHICLES + " (Iy3 = 466 kg·m²)"),
    )
    k1: float = param("front suspension stiffness k1", "N/m", gt=0.0, plausible=_SUSPENSION)
    k2: float = param("rear suspension stiffness k2", "N/m", gt=0.0, plausible=_SUSPENSION)
    k3: float = param("front tyre stiffness k3", "N/m", gt=0.0, plausible=_TYRE)
    k4: float = param("tyre stiffness of axle 4 k4", "N/m", gt=0.0, plausible=_TYRE)
    k5: float = param("tyre stiffness of axle 5 k5", "N/m", gt=0.0, plausible=_TYRE)
    b1: float = param("front suspension damping b1", "N·s/m", ge=0.0)
    b2: float = param("rear suspension damping b2", "N·s/m", ge=0.0)
    b3: float = param("front tyre damping b3", "N·s/m", ge=0.0)
    b4: float = param("tyre damping of axle 4 b4", "N·s/m", ge=0.0)
    b5: float = param("tyre damping of axle 5 b5", "N·s/m", ge=0.0)
    f2: float = param("friction force of the rear suspension f2", "N", ge=0.0)
    dc: float = param("regularisation velocity of the friction ḋc", "m/s", gt=0.0)
    a: float = param("centre of gravity of the body to the front axle a", "m", gt=0.0, plausible=_GEOMETRY)
    b: float = param("centre of gravity of the body to the bogie pivot b", "m", gt=0.0, plausible=_GEOMETRY)
    c: float = param("half the tandem spacing c", "m", gt=0.0, plausible=_GEOMETRY)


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

    ms: float = param("sprung mass", "kg", gt=0.0, plausible=_BODY_MASS)
    mu_s: float = param("unsprung mass", "kg", gt=0.0, plausible=_AXLE_MASS)
    ks: float = param("suspension stiffness", "N/m", gt=0.0, plausible=_SUSPENSION)
    cs: float = param("suspension damping", "N·s/m", ge=0.0)
    kt: float = param("tyre stiffness", "N/m", gt=0.0, plausible=_TYRE)
    ct: float = param("tyre damping", "N·s/m", ge=0.0)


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
