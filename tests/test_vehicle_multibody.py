"""Multibody vehicles (docs/vehicles.md): the package's vehicles as its data, hand-derived matrices of a
half car and of the articulated five-axle vehicle, statics, symmetric space ≡ plane, platoons.

Geometry convention of every hand derivation below (docs/vehicles.md#conventions): x rearwards from the
first axle, a point (x, y) of a body with centre of mass (x_B, y_B) moves by heave + (x − x_B)·pitch +
(y − y_B)·roll, a member's deformation is z_upper − z_lower, a tyre's z_body.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest
from scipy import linalg

from conftest import vehicle_preset
from pavedyn.io.presets import presets
from pavedyn.io.schema import MultibodySection, Tatra815Section
from pavedyn.vehicles import (
    GRAVITY,
    Axle,
    Dof,
    Member,
    QuarterCarParams,
    Tatra815Params,
    VehicleModel,
    moving_force,
    platoon,
    quarter_car,
    tatra815,
)


def preset(name: str) -> dict[str, Any]:
    """A copy of the bundled preset's values, free to change (the package keeps its own)."""
    return copy.deepcopy(presets()[("vehicle", name)].values)


def multibody(name: str) -> VehicleModel:
    return MultibodySection.model_validate(preset(name)).build()


def tatra_params(name: str = "tatra815-assumed") -> Tatra815Params:
    return Tatra815Params(**vehicle_preset(name))  # type: ignore[arg-type]


# ---------------------------------------------------------------------------------------------------
# The package's vehicles are data of the multibody description: same assembly as before


def tatra815_before(p: Tatra815Params) -> VehicleModel:
    """The Tatra 815 exactly as pavedyn.vehicles.library listed it before the multibody description
    (commit 8d28b14): its rows ∂d/∂r typed from docs/model.md#vehicle. A regression reference."""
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
        Member("rear suspension", {"r1": 1.0, "r2": p.b, "r4": -1.0}, p.k2, p.b2, p.f2, p.dc),
        Member("tyre 3", {"r3": 1.0}, p.k3, p.b3, axle=3),
        Member("tyre 4", {"r4": 1.0, "r5": -p.c}, p.k4, p.b4, axle=4),
        Member("tyre 5", {"r4": 1.0, "r5": p.c}, p.k5, p.b5, axle=5),
    )
    return VehicleModel("tatra815", dofs, members, (Axle(3, 0.0), Axle(4, s - p.c), Axle(5, s + p.c)))


def assert_same_assembly(
    got: VehicleModel, want: VehicleModel, rtol: float = 1e-12, typed_offsets: bool = False
) -> None:
    """Same dofs, members, contact points and assembled M, B, k, b, friction, G, offsets: exact where
    no arithmetic differs, B and G to ``rtol`` (an arm x − x_B differs from the typed one by an ulp);
    with ``typed_offsets`` the offsets too (3.7 typed against s − c computed)."""
    a, b = got.assemble(), want.assemble()
    assert [d.name for d in got.dofs] == [d.name for d in want.dofs]
    assert [m.name for m in got.members] == [m.name for m in want.members]
    assert a.axle_ids == b.axle_ids and a.labels == b.labels
    exact = ("mass", "k", "b", "friction", "member_axle", "tyre_of_axle")
    for name in exact if typed_offsets else (*exact, "offsets"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    np.testing.assert_allclose(a.offsets, b.offsets, rtol=rtol)
    np.testing.assert_array_equal(a.friction_velocity[a.friction > 0], b.friction_velocity[b.friction > 0])
    np.testing.assert_allclose(a.B, b.B, rtol=rtol, atol=rtol * np.abs(b.B).max())
    np.testing.assert_allclose(a.G, b.G, rtol=rtol)


@pytest.mark.parametrize("name", ["tatra815-assumed", "tatra815-identified"])
def test_tatra815_is_multibody_data(name: str) -> None:
    assert_same_assembly(tatra815(tatra_params(name)), tatra815_before(tatra_params(name)))


def test_quarter_car_and_moving_force_are_multibody_data() -> None:
    p = QuarterCarParams(ms=2930.0, mu_s=455.0, ks=2e5, cs=1e4, kt=1.5e6, ct=2e3)
    before = VehicleModel(
        "quarter_car",
        (Dof("z_sprung", p.ms), Dof("z_unsprung", p.mu_s)),
        (
            Member("suspension", {"z_sprung": 1.0, "z_unsprung": -1.0}, p.ks, p.cs),
            Member("tyre", {"z_unsprung": 1.0}, p.kt, p.ct, axle=1),
        ),
        (Axle(1, 0.0),),
    )
    got = quarter_car(p)
    a, b = got.assemble(), before.assemble()
    for name in ("mass", "B", "k", "b", "G", "offsets"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    forces = moving_force([33208.0, 47161.0, 47161.0], [0.0, 3.7, 5.15]).assemble()
    np.testing.assert_array_equal(forces.G, [33208.0, 47161.0, 47161.0])
    np.testing.assert_array_equal(forces.offsets, [0.0, 3.7, 5.15])
    assert forces.axle_ids == (1, 2, 3) and forces.labels == ("1", "2", "3")


def test_tatra815_multibody_preset_is_tatra815_assumed() -> None:
    """The case-file description of the Tatra (preset tatra815-multibody) assembles as the
    ``model = "tatra815"`` section with tatra815-assumed."""
    plane = Tatra815Section.model_validate(preset("tatra815-assumed")).build()
    assert_same_assembly(multibody("tatra815-multibody"), plane, typed_offsets=True)


# ---------------------------------------------------------------------------------------------------
# Half car: M and K by hand


def half_car_by_hand() -> tuple[np.ndarray, np.ndarray]:
    """M and K of the half-car preset from its geometry: body (heave zb, pitch θ) with its centre of
    mass a behind the front axle, front axle z1 at 0, rear axle z2 at L. Deformations d_f = zb − a·θ
    − z1, d_r = zb + (L − a)·θ − z2, tyres z1, z2; K = ∂²V/∂r² of V = ½·Σk·d² written out."""
    v = preset("half-car")
    body, front, rear = v["bodies"]
    a, L = body["x"], rear["x"]
    b = L - a
    kf, kr = v["members"][0]["k"], v["members"][1]["k"]
    k1, k2 = v["wheels"][0]["kt"], v["wheels"][1]["kt"]
    K = np.array(
        [
            [kf + kr, -a * kf + b * kr, -kf, -kr],
            [-a * kf + b * kr, a**2 * kf + b**2 * kr, a * kf, -b * kr],
            [-kf, a * kf, kf + k1, 0.0],
            [-kr, -b * kr, 0.0, kr + k2],
        ]
    )
    M = np.diag([body["mass"], body["Iy"], front["mass"], rear["mass"]])
    return M, K


def test_half_car_matrices_by_hand() -> None:
    veh = multibody("half-car").assemble()
    M, K = half_car_by_hand()
    np.testing.assert_allclose(np.diag(veh.mass), M, rtol=1e-12)
    np.testing.assert_allclose(veh.stiffness_matrix(), K, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    # Static loads: the body's weight shared by the lever rule, plus each axle's own.
    v = preset("half-car")
    body, front, rear = v["bodies"]
    a, L = body["x"], rear["x"]
    want = [
        GRAVITY * (body["mass"] * (L - a) / L + front["mass"]),
        GRAVITY * (body["mass"] * a / L + rear["mass"]),
    ]
    np.testing.assert_allclose(veh.G, want, rtol=1e-12)


# ---------------------------------------------------------------------------------------------------
# The five-axle articulated vehicle: M, K and the static loads by hand


def semi_trailer_by_hand() -> tuple[np.ndarray, np.ndarray]:
    """M and K of semi-trailer-5axle from its geometry, dofs (zc, θc, z1, z2, zt, θt, zb, θb): tractor
    at xc, steer axle at 0, drive axle at x2, trailer at xt, tridem bogie at its pivot xb; fifth wheel at
    xk (trailer above, tractor below), tyres at x2 of the drive axle and xb ∓ e, xb on the bogie.
    Each row below is ∂d/∂r of one member typed from the geometry; K = Σ k·rowᵀ·row."""
    v = preset("semi-trailer-5axle")
    tractor, steer, drive, trailer, tridem = v["bodies"]
    xc, xt, xb = tractor["x"], trailer["x"], tridem["x"]
    x2, xk = drive["x"], v["members"][2]["x"]
    w = v["wheels"]
    rows = {
        "steer suspension": [1, -xc, -1, 0, 0, 0, 0, 0],
        "drive suspension": [1, x2 - xc, 0, -1, 0, 0, 0, 0],
        "fifth wheel": [-1, -(xk - xc), 0, 0, 1, xk - xt, 0, 0],
        "trailer suspension": [0, 0, 0, 0, 1, xb - xt, -1, 0],
        "tyre 1": [0, 0, 1, 0, 0, 0, 0, 0],
        "tyre 2": [0, 0, 0, 1, 0, 0, 0, 0],
        "tyre 3": [0, 0, 0, 0, 0, 0, 1, w[2]["x"] - xb],
        "tyre 4": [0, 0, 0, 0, 0, 0, 1, 0],
        "tyre 5": [0, 0, 0, 0, 0, 0, 1, w[4]["x"] - xb],
    }
    k = [m["k"] for m in v["members"]] + [wh["kt"] for wh in w]
    K = sum(ki * np.outer(r, r) for ki, r in zip(k, rows.values(), strict=True))
    tractor_part = [tractor["mass"], tractor["Iy"], steer["mass"], drive["mass"]]
    M = np.diag([*tractor_part, trailer["mass"], trailer["Iy"], tridem["mass"], tridem["Iy"]])
    return M, np.asarray(K, dtype=float)


def test_semi_trailer_matrices_by_hand() -> None:
    veh = multibody("semi-trailer-5axle").assemble()
    M, K = semi_trailer_by_hand()
    np.testing.assert_allclose(np.diag(veh.mass), M, rtol=1e-12)
    np.testing.assert_allclose(veh.stiffness_matrix(), K, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    np.testing.assert_array_equal(veh.offsets, [0.0, 3.8, 9.69, 11.0, 12.31])


def test_semi_trailer_static_loads_by_statics() -> None:
    """Statics by hand: the trailer rests on the kingpin (xk) and the bogie pivot (xb), so by moments
    the kingpin carries K = g·m_t·(xb − xt)/(xb − xk); the bogie carries the rest plus its own weight,
    shared equally by its three tyres (equal tyres placed symmetrically about the pivot: the bogie
    stays level). The tractor carries its weight and K on the steer (0) and drive (x2) axles: by moments
    about the steer axle R2 = (g·m_c·xc + K·xk)/x2, R1 = g·m_c + K − R2; each axle adds its own weight.
    The preset was set up for 6.5 t, 11.5 t and 22 t (3 × 7.33 t) axle loads, 40 t in all."""
    v = preset("semi-trailer-5axle")
    tractor, steer, drive, trailer, tridem = v["bodies"]
    xk, x2 = v["members"][2]["x"], drive["x"]
    g = GRAVITY
    kingpin = g * trailer["mass"] * (tridem["x"] - trailer["x"]) / (tridem["x"] - xk)
    bogie = g * (trailer["mass"] + tridem["mass"]) - kingpin
    R2 = (g * tractor["mass"] * tractor["x"] + kingpin * xk) / x2
    R1 = g * tractor["mass"] + kingpin - R2
    want = [R1 + g * steer["mass"], R2 + g * drive["mass"], bogie / 3, bogie / 3, bogie / 3]
    veh = multibody("semi-trailer-5axle").assemble()
    np.testing.assert_allclose(veh.G, want, rtol=1e-9)
    # The preset's own design figures (EU Directive 96/53/EC limits, rationale in presets.toml).
    np.testing.assert_allclose(veh.G / g, [6500.0, 11500.0, 22000 / 3, 22000 / 3, 22000 / 3], rtol=1e-4)


# ---------------------------------------------------------------------------------------------------
# A symmetric space vehicle is the plane one


def test_symmetric_space_tatra_reduces_to_plane() -> None:
    """tatra815-space splits every member of tatra815-assumed into a left and a right half at ±y. With
    the plane dofs embedded (heave and pitch equal, rolls zero) by T, Tᵀ·K_space·T = K_plane and
    Tᵀ·C·T = C_plane; K couples no roll with a heave or pitch (left–right symmetry); left + right wheel
    loads are the plane axle loads; the plane frequencies are among the space ones."""
    space = multibody("tatra815-space").assemble()
    plane = tatra815(tatra_params()).assemble()
    names = [d.name for d in space.model.dofs]
    plane_names = [d.name for d in plane.model.dofs]
    T = np.zeros((len(names), len(plane_names)))
    for j, n in enumerate(plane_names):
        T[names.index(n), j] = 1.0
    Ks, Kp = space.stiffness_matrix(), plane.stiffness_matrix()
    np.testing.assert_allclose(T.T @ Ks @ T, Kp, rtol=1e-12, atol=1e-12 * np.abs(Kp).max())
    Cp = plane.damping_matrix()
    np.testing.assert_allclose(
        T.T @ space.damping_matrix() @ T, Cp, rtol=1e-12, atol=1e-12 * np.abs(Cp).max()
    )
    roll = [i for i, d in enumerate(space.model.dofs) if d.motion == "roll"]
    sym = [i for i, d in enumerate(space.model.dofs) if d.motion != "roll"]
    assert len(roll) == 3
    np.testing.assert_allclose(Ks[np.ix_(sym, roll)], 0.0, atol=1e-9 * np.abs(Ks).max())
    np.testing.assert_allclose(space.G[0::2] + space.G[1::2], plane.G, rtol=1e-12)
    np.testing.assert_allclose(space.G[0::2], space.G[1::2], rtol=1e-12)
    assert space.labels == ("3L", "3R", "4L", "4R", "5L", "5R")
    np.testing.assert_array_equal(space.lateral, [1.0, -1.0] * 3)
    w_space = np.sqrt(linalg.eigh(Ks, np.diag(space.mass), eigvals_only=True))
    w_plane = np.sqrt(linalg.eigh(Kp, np.diag(plane.mass), eigvals_only=True))
    for w in w_plane:
        assert np.min(np.abs(w_space - w)) < 1e-9 * w


# ---------------------------------------------------------------------------------------------------
# Platoons


def test_platoon_of_two_tatras() -> None:
    """Two Tatras 10 m apart (last axle of the first to the first of the second): the second's contact
    points 5.15 + 10 m further back, the matrices block-diagonal copies, the loads repeated."""
    one = tatra815(tatra_params())
    two = platoon([one, one], [10.0]).assemble()
    single = one.assemble()
    n = single.n_dof
    np.testing.assert_allclose(two.offsets, np.r_[single.offsets, single.offsets + 15.15], rtol=1e-15)
    np.testing.assert_array_equal(two.G, np.r_[single.G, single.G])
    K = two.stiffness_matrix()
    np.testing.assert_array_equal(K[:n, :n], single.stiffness_matrix())
    np.testing.assert_array_equal(K[n:, n:], single.stiffness_matrix())
    np.testing.assert_array_equal(K[:n, n:], 0.0)
    assert two.labels == ("v1_3", "v1_4", "v1_5", "v2_3", "v2_4", "v2_5")
    assert two.axle_ids == (1, 2, 3, 4, 5, 6)
    assert [d.name for d in two.model.dofs][:2] == ["v1_r1", "v1_r2"]
