"""Passages over a slab described by a tabulated basis: the free-edge slab in the time integration."""

import dataclasses

import numpy as np

from pavedyn.coupling import CoupledSystem
from pavedyn.integrators import integrate_modal, integrate_rk4
from pavedyn.quasistatic import quasi_static_passage
from pavedyn.slab import Foundation, FreeEdgeBasis, Load, Plate, SineBasis
from pavedyn.vehicles import Axle, Dof, Member, QuarterCarParams, VehicleModel, moving_force, quarter_car

PLATE = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
FOUNDATION = Foundation(171.8e6)
QUARTER = quarter_car(QuarterCarParams(4000.0, 500.0, 3e5, 1e4, 1.6e6, 1e3)).assemble()


def test_same_machinery_with_sine_functions_reproduces_the_sine_basis() -> None:
    """FreeEdgeBasis with edges="simply_supported" is the sine basis built by Rayleigh–Ritz; through
    the tabulated path of the kernels (cubic Hermite tables of the mode shapes along the wheel path)
    its passage must equal the analytic sine passage: axle loads and mid-slab deflection within 1e-6
    relative (table interpolation error ~1e-9; the Ritz eigen-solve reorders but does not change modes)."""
    sine = CoupledSystem(QUARTER, SineBasis(PLATE, FOUNDATION, 4, 3), 1.2)
    ritz = CoupledSystem(QUARTER, FreeEdgeBasis(PLATE, FOUNDATION, 4, 3, edges="simply_supported"), 1.2)
    a = integrate_rk4(sine, 15.0, [0.01, 0.0], 5e-5)
    b = integrate_rk4(ritz, 15.0, [0.01, 0.0], 5e-5)
    np.testing.assert_allclose(b.P, a.P, rtol=1e-6)
    assert np.abs(b.w_mid - a.w_mid).max() < 1e-6 * np.abs(a.w_mid).max()


def test_slow_force_on_the_free_slab_follows_its_static_deflection() -> None:
    """A force crossing the free-edge slab at 0.5 m/s with the slab's damping raised (ω_b = 60 rad/s,
    so the step on at the free edge dies out within 0.1 s) deflects the middle as the static solution
    of the same basis does with the force where it is: within 1 % of the peak after the first 0.5 s.
    With the modal integrator, whose step the stiff high modes cannot stall."""
    plate = dataclasses.replace(PLATE, omega_b=60.0)
    basis = FreeEdgeBasis(plate, FOUNDATION, 10, 8)
    system = CoupledSystem(moving_force([80e3], [0.0]).assemble(), basis, 1.875)
    raw = integrate_modal(system, 0.5, None, 1e-3)
    keep = raw.t > 0.5
    x = 0.5 * raw.t[keep]
    static = np.array(
        [float(basis.deflection(basis.static_response(Load(80e3, xi, 1.875)), 3.0, 1.875)) for xi in x]
    )
    assert np.abs(raw.w_mid[keep] - static).max() < 1e-2 * static.max()
    # The quasi-static passage (tabulated path factors in numpy) gives the same static line.
    qs = quasi_static_passage(system, 0.5, 1e-3)
    sel = qs.t > 0.5
    np.testing.assert_allclose(qs.w_mid[sel], static[: sel.sum()], rtol=1e-6, atol=1e-9 * static.max())


def _two_quarter_cars() -> VehicleModel:
    """Two quarter cars 2 m apart as one vehicle (axles 1 and 2)."""
    dofs, members = [], []
    for j in (1, 2):
        dofs += [Dof(f"zs{j}", 4000.0), Dof(f"zu{j}", 500.0)]
        members += [
            Member(f"suspension {j}", {f"zs{j}": 1.0, f"zu{j}": -1.0}, 3e5, 1e4),
            Member(f"tyre {j}", {f"zu{j}": 1.0}, 1.6e6, 1e3, axle=j),
        ]
    return VehicleModel("two", tuple(dofs), tuple(members), (Axle(1, 0.0), Axle(2, 2.0)))


def test_load_steps_on_at_the_free_edge() -> None:
    """With free edges the mode shapes do not vanish at x = 0: the second axle, entering a slab the
    first has already deflected, sees the road under it drop by w(0, t) at once, so its tyre spring
    force jumps at the entry instant (a break of the schedule, where the integrator lands a step: the
    left and right limits are both observed). With simply supported edges w(0) = 0, and only the tyre
    damper force jumps, by c_t·v·∂w/∂x (docs/model.md#coupling): measured 0.58 N against 16.6 N for free
    edges."""
    veh = _two_quarter_cars().assemble()
    t_entry = 2.0 / 20.0
    jumps = []
    for basis in (FreeEdgeBasis(PLATE, FOUNDATION, 8, 6), SineBasis(PLATE, FOUNDATION, 8, 6)):
        raw = integrate_rk4(CoupledSystem(veh, basis, 1.875), 20.0, None, 2e-5)
        i = int(np.flatnonzero(np.isclose(raw.t, t_entry))[0])
        assert np.isclose(raw.t[i + 1], t_entry)  # both limits at the break
        jumps.append(abs(raw.P[i + 1, 1] - raw.P[i, 1]))
    free, sine = jumps
    assert free > 10.0 * sine and sine < 5.0, jumps
