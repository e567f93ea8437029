"""Why a point wheel at walking pace does not give the static LTE, and when a passage does (docs/road.md,
"What the LTE does with speed").

A point load that rolls off the rigid approach onto a free slab edge is a step of the full load on the
slab: each mode k, q̈ + 2ω_b·q̇ + ω²·q = g(t), starts at rest while its quasi-static response to the
load at the edge, g(0)/ω², is not zero, so it rings about the quasi-static response with that amplitude,
damped by e^{−ω_b·t} only (ω_b = 0.1 rad/s on the paper's slab: a 10 s decay, longer than the 3.6 s a
walking-pace wheel takes to cross a 5 m slab). Where the wheel reaches the joint the faces therefore
carry a ringing that has nothing to do with the speed's inertia forces (which are O(v²)), and whose
phase ω·lx/v changes with every speed: the LTE swings about the static one (−6 %, +24 %, −6 % at 1, 2.5
and 5 km/h), and approaches it as v → 0 only through the damping's envelope e^{−ω_b·lx/v}.

The closed form of that response (the linear oscillator's particular solution g/ω² − c·ġ/ω⁴ to first
order in v, plus the free motion that starts it at rest: any vibration text, e.g. Clough & Penzien,
*Dynamics of Structures*, 2nd ed., 1993, §2-3 and §3-2) is written out here, from the basis's own
shapes along the path, independent of the kernels' tables and of their time stepping.
"""

from __future__ import annotations

import numpy as np
import pytest

from pavedyn.coupling import CoupledSystem
from pavedyn.slab import Foundation, Plate
from pavedyn.slab.joints import Joint
from pavedyn.slab.loads import Load
from pavedyn.slab.plate import radius_of_relative_stiffness
from pavedyn.slab.road import Road, RoadBasis, RoadSlab, static_lte
from pavedyn.study import StudySpec, Variant, run_passage
from pavedyn.vehicles import QuarterCarParams, moving_force, quarter_car
from pavedyn.vehicles.model import AssembledVehicle

FOUNDATION = Foundation(171.8e6)
QUARTER = quarter_car(QuarterCarParams(4000.0, 500.0, 3e5, 1e4, 1.6e6, 1e3)).assemble()
FORCE_N = 4.4e4
FORCE = moving_force([FORCE_N], [0.0]).assemble()
Y = 1.0
LX = 5.0
KMH = 1.0 / 3.6


def _two_slabs(omega_b: float) -> RoadBasis:
    """Two of the paper's 5 m slabs ([10, 6] functions) joined at k/(Kℓ) = 1 (tests/test_road_outputs.py)."""
    plate = Plate(LX, 3.75, 0.24, 37.5e9, 0.2, 2500.0, omega_b)
    ell = radius_of_relative_stiffness(plate, FOUNDATION)
    slab = RoadSlab(plate, FOUNDATION, (10, 6))
    return RoadBasis(Road((slab, slab), (Joint(FOUNDATION.K * ell),), (0.01,)))


def _lte(
    basis: RoadBasis, vehicle: AssembledVehicle, speed_kmh: float, patch: tuple[float, float] | None = None
) -> float:
    spec = StudySpec((speed_kmh,), integrator="modal", dt=1e-3, output_dt=1e-3)
    system = CoupledSystem(vehicle, basis, Y, patch)
    return float(run_passage(system, spec, Variant("rest"), speed_kmh).summary["lte_j1"])


def _closed_form_lte(basis: RoadBasis, speed_kmh: float) -> float:
    """LTE of a constant force F stepping onto the first slab's edge at t = 0 and moving at v, read as it
    reaches the face (t = lx/v): per mode, the particular solution q_p = g/ω² − c·ġ/ω⁴ (g = F·φ(v·t)/m,
    c = 2ω_b; its O(v²) terms dropped) plus the free motion e^{−ω_b·t}(A·cos ω_d·t + B·sin ω_d·t) with
    q(0) = q̇(0) = 0."""
    v = speed_kmh * KMH
    t = LX / v
    om2, m = basis.omega2, basis.modal_mass
    ob = basis.road.slabs[0].plate.omega_b
    phi, dphi = basis.path_table(Y, np.array([0.0, LX]))

    def particular(at: int) -> np.ndarray:
        g, gdot = FORCE_N * phi[:, at] / m, FORCE_N * v * dphi[:, at] / m
        return g / om2 - 2.0 * ob * gdot / om2**2

    a = -particular(0)
    qdot0 = FORCE_N * v * dphi[:, 0] / m / om2
    wd = np.sqrt(om2 - ob**2)
    b = (ob * a - qdot0) / wd
    q = particular(1) + np.exp(-ob * t) * (a * np.cos(wd * t) + b * np.sin(wd * t))
    wa, wl = basis.face_deflections(q, 0, Y)
    return float(wl / wa)


@pytest.mark.parametrize(("speed_kmh", "off_static"), [(1.0, -0.0062), (2.5, 0.2417), (5.0, -0.0621)])
def test_a_point_force_at_walking_pace_meets_the_closed_form_of_its_entry_ringing(
    speed_kmh: float, off_static: float
) -> None:
    """The core's lte_j1 of a moving force at 1, 2.5 and 5 km/h (paper's ω_b = 0.1 rad/s) equals the
    closed form to 1e-6 (measured 1e-9 to 5e-8, the O(v²) terms it drops), and both are off the static
    LTE by −0.6 %, +24 % and −6 %: the entry step's ringing, not a defect of the LTE's reading."""
    basis = _two_slabs(0.1)
    got = _lte(basis, FORCE, speed_kmh)
    assert got == pytest.approx(_closed_form_lte(basis, speed_kmh), abs=1e-6)
    assert got / static_lte(basis, 0, Y) - 1.0 == pytest.approx(off_static, abs=2e-4)


def test_with_the_ringing_damped_a_walking_pace_passage_has_the_static_lte() -> None:
    """The quarter car with point contact at 5 km/h: with ω_b = 5 rad/s the entry's ringing has decayed
    by e^{−ω_b·lx/v} = 1.5e-8 when the wheel reaches the joint, and lte_j1 is static_lte within 1e-4
    (measured 1.6e-5); with ω_b = 1 rad/s (e^{−3.6} = 0.027) it is off by 1.9e-3; with the paper's
    0.1 rad/s (0.70) by 4.6 %."""
    for omega_b, lo, hi in ((5.0, 0.0, 1e-4), (1.0, 1e-3, 3e-3), (0.1, 0.04, 0.05)):
        basis = _two_slabs(omega_b)
        off = abs(_lte(basis, QUARTER, 5.0) / static_lte(basis, 0, Y) - 1.0)
        assert lo <= off <= hi, (omega_b, off)


@pytest.mark.parametrize("speed_kmh", [1.0, 2.5, 5.0])
def test_a_tyre_patch_rolls_the_load_on_and_gives_the_static_lte(speed_kmh: float) -> None:
    """A 0.25 m × 0.2 m patch takes a/v ≥ 0.18 s to roll on, many periods of the slowest mode (11.7 ms):
    no step, no ringing to speak of, and the quarter car's lte_j1 is the patch's static LTE (the patch
    against the face) within 1e-3 at the paper's ω_b = 0.1 rad/s (measured 2.5e-5, 2.7e-4, 5.9e-4)."""
    basis = _two_slabs(0.1)
    static = static_lte(basis, 0, Y, Load(FORCE_N, LX - 0.125, Y, 0.25, 0.2))
    assert _lte(basis, QUARTER, speed_kmh, (0.25, 0.2)) == pytest.approx(static, rel=1e-3)
