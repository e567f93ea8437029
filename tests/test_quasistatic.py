"""The quasi-static passage (inertia of slab and vehicle ignored)."""

import dataclasses

import numpy as np
import pytest

from pavedyn.coupling import CoupledSystem
from pavedyn.quasistatic import quasi_static_passage
from pavedyn.slab import Foundation, Plate, SineBasis
from pavedyn.study import StudySpec, run_study
from pavedyn.vehicles import Axle, Dof, Member, VehicleModel, moving_force

PLATE = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
BASIS = SineBasis(PLATE, Foundation(171.8e6), 5, 5)


def test_single_force_follows_the_navier_influence_line() -> None:
    """docs/model.md#verification: a force P at (ξ, η) deflects the middle by the Navier series
    (4P/(lx·ly))·Σ φ(ξ, η)·φ(lx/2, ly/2)/(D·λ² + K); the quasi-static passage must equal it at every
    position, to round-off (1e-12 relative), since both are the same truncated series."""
    system = CoupledSystem(moving_force([80e3], [0.0]).assemble(), BASIS, 1.2)
    qs = quasi_static_passage(system, 10.0, 1e-3)
    x = 10.0 * qs.t
    want = np.array([BASIS.static_deflection(80e3, xi, 1.2, 3.0, 1.875) for xi in x])
    np.testing.assert_allclose(qs.w_mid, want, rtol=1e-12, atol=1e-12 * want.max())


def _rigid_beam_on_three_tyres() -> VehicleModel:
    """A rigid body (heave z, pitch θ) on three tyres at 0, 2 and 4 m: statically indeterminate."""
    dofs = (Dof("z", 10000.0), Dof("theta", 20000.0, translational=False))
    members = tuple(
        Member(f"tyre {i}", {"z": 1.0, "theta": 2.0 - x}, 1.0e6, axle=i + 1)
        for i, x in enumerate((0.0, 2.0, 4.0))
    )
    return VehicleModel("beam3", dofs, members, tuple(Axle(i + 1, x) for i, x in enumerate((0.0, 2.0, 4.0))))


def test_indeterminate_vehicle_keeps_equilibrium_and_redistributes_load() -> None:
    """For a statically indeterminate vehicle the slab's deflection moves load between the axles,
    but the total vertical force and the moment about the middle axle stay those of the weight
    (statics: ΣP = m·g, Σ P_j·(x_j − x_2) = 0 for the centre of gravity over the middle axle); tolerance
    1e-9 relative (a linear solve)."""
    veh = _rigid_beam_on_three_tyres().assemble()
    system = CoupledSystem(veh, BASIS, 1.875)
    qs = quasi_static_passage(system, 10.0, 1e-3)
    weight = 10000.0 * 9.81
    np.testing.assert_allclose(qs.P.sum(axis=1), weight, rtol=1e-9)
    np.testing.assert_allclose(qs.P @ np.array([2.0, 0.0, -2.0]), 0.0, atol=1e-9 * weight)
    assert np.abs(qs.P - veh.G).max() > 1e-4 * weight  # the slab does redistribute


def test_slow_dynamic_passage_tends_to_the_quasi_static_one() -> None:
    """At 2 km/h the passage takes ~11 s, far longer than every natural period (< 1 s), so the
    dynamic w_max comes within 0.5 % of the quasi-static one (measured 3e-6 for the damped
    three-tyre beam); the amplification factor is reported."""
    veh = _rigid_beam_on_three_tyres()
    damped = VehicleModel(
        veh.name, veh.dofs, tuple(dataclasses.replace(m, b=2e4) for m in veh.members), veh.axles
    )
    system = CoupledSystem(damped.assemble(), BASIS, 1.875)
    res = run_study(system, StudySpec(speeds_kmh=(2.0,), dt=2e-4, quasi_static=True))
    s = res.passages[0].summary
    assert abs(s["daf_w"] - 1.0) < 5e-3
    # The quasi-static w_max is the Navier series (BASIS.static_deflection, summed over the axles) of the
    # quasi-static passage's own loads at the instant of its maximum: superposition of static point loads,
    # 1e-9 relative (the same truncated series, summed in another order).
    qs = quasi_static_passage(system, 2.0 / 3.6, 2e-4)
    i = int(np.argmax(qs.w_mid))
    x = qs.schedule.positions(qs.t[i], system.vehicle.offsets)
    on = (x >= 0.0) & (x <= PLATE.lx)
    navier = sum(
        float(BASIS.static_deflection(P, xj, 1.875, PLATE.lx / 2, PLATE.ly / 2))
        for P, xj, o in zip(qs.P[i], x, on, strict=True)
        if o
    )
    assert s["w_qs_max_mm"] == pytest.approx(navier * 1e3, rel=1e-9)
