"""The exact modal propagation (integrate_modal): against RK4, Navier's static series, its order
and its stability with many modes at steps far beyond the RK4 limit."""

import numpy as np
import pytest

from pavedyn.coupling import CoupledSystem
from pavedyn.errors import StepTooLargeError
from pavedyn.integrators import check_modal_step, check_rk4_step, integrate_modal, integrate_rk4
from pavedyn.integrators.modal import oscillator_coefficients
from pavedyn.slab import Foundation, Plate, SineBasis
from pavedyn.vehicles import QuarterCarParams, moving_force, quarter_car
from test_integrators_fast import R0, _system

PLATE = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
FOUNDATION = Foundation(171.8e6)


def test_oscillator_coefficients_against_closed_form() -> None:
    # Free response and constant load for q̈ + c·q̇ + ω²·q = g: closed forms of the damped oscillator.
    om2, c, h = np.array([4.0e4, 9.0e10]), np.array([0.2, 0.2]), 1e-3
    Phi, Gam = oscillator_coefficients(om2, c, h, h)
    wd = np.sqrt(om2 - 0.25 * c**2)
    e = np.exp(-0.5 * c * h)
    np.testing.assert_allclose(Phi[0, 0], e * (np.cos(wd * h) + 0.5 * c / wd * np.sin(wd * h)), atol=1e-14)
    np.testing.assert_allclose(Phi[0, 1], e * np.sin(wd * h) / wd, rtol=1e-12)
    # A constant load is the sum of the three samples' responses: q = (1 − Φ11)/ω² for q(0) = q̇(0) = 0.
    np.testing.assert_allclose(Gam[0].sum(axis=0), (1.0 - Phi[0, 0]) / om2, rtol=1e-9)
    # Unconditional stability: the free propagator's eigenvalues have modulus e^{−c·h/2} ≤ 1.
    for i in range(2):
        lam = np.linalg.eigvals(Phi[:, :, i])
        np.testing.assert_allclose(np.abs(lam), e[i], rtol=1e-9)


def test_modal_agrees_with_rk4_at_small_step() -> None:
    system = _system(3, 2)
    for v in (60 / 3.6, 130 / 3.6):
        a = integrate_rk4(system, v, R0, 2.5e-5).stats
        b = integrate_modal(system, v, R0, 1e-4).stats
        assert a is not None and b is not None
        # Both integration errors are ~1e-8 here (RK4 at 2.5e-5 s, the modal scheme at 1e-4 s); the
        # extremes are sampled on grids 4× apart, which costs ~1e-6: tolerance 1e-5.
        assert b.w_mid_max == pytest.approx(a.w_mid_max, rel=1e-5)
        np.testing.assert_allclose(b.P_max - b.P_min, a.P_max - a.P_min, rtol=1e-5)
        np.testing.assert_allclose(b.P_std, a.P_std, rtol=1e-5)


def test_modal_order_of_accuracy() -> None:
    # Smooth problem (quarter car, no friction): error of the vehicle state at the end of the passage
    # against RK4 at 2e-6 s. The load is interpolated quadratically over a step: third order at least
    # (observed ≈ 3.8: the slab's own error is higher order); band [3, 4.5].
    veh = quarter_car(QuarterCarParams(4000.0, 500.0, 3e5, 1e4, 1.6e6, 1e3)).assemble()
    system = CoupledSystem(veh, SineBasis(PLATE, FOUNDATION, 3, 3), 1.875)
    ref = integrate_rk4(system, 20.0, [0.01, 0.0], 2e-6, dt_out=1e-2).r[-1]
    dts = np.array([8e-4, 4e-4, 2e-4])
    err = [
        np.abs(integrate_modal(system, 20.0, [0.01, 0.0], dt, dt_out=1e-2).r[-1] - ref).max() for dt in dts
    ]
    slope = np.polyfit(np.log(dts), np.log(err), 1)[0]
    assert 3.0 <= slope <= 4.5, (slope, err)


def test_slow_passage_gives_navier_static_deflection() -> None:
    # docs/model.md#verification: a very slow passage of a constant force gives the static Navier series of
    # the same M×N at every position. v = 0.5 m/s: the load's frequency πv/lx = 0.26 rad/s against ω₁₁ = 598
    # rad/s, dynamic amplification ~ 2e-7. The entry excites free vibration of relative size
    # ~1/(ω·t_cross) ~ 3e-4, so the slab is damped (ω_b = 2 rad/s) and positions after the first 2 s
    # are compared; tolerance 1e-5 of the peak. The step (5 ms) is 80× the RK4 limit of these 9×9
    # modes, which the exact propagation does not care about.
    force = 50e3
    plate = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 2.0)
    basis = SineBasis(plate, FOUNDATION, 9, 9)
    system = CoupledSystem(moving_force([force], [0.0]).assemble(), basis, 1.875)
    with pytest.raises(StepTooLargeError):
        check_rk4_step(system, 5e-3)
    raw = integrate_modal(system, 0.5, None, 5e-3)
    x = 0.5 * raw.t
    static = np.array([basis.static_deflection(force, xi, 1.875, 3.0, 1.875) for xi in x])
    late = raw.t > 2.0
    assert np.abs(raw.w_mid - static)[late].max() < 1e-5 * static.max()


@pytest.mark.parametrize("M", [25, 101])
def test_many_modes_stable_at_large_steps(M: int) -> None:
    # 25×25 and 101×101 modes need RK4 steps below ~1.7e-5 and ~1e-6 s; the modal scheme at 1e-4 and
    # 1e-3 s stays finite, its coupling iteration converges in a few sweeps, and the two steps agree
    # on w_max to 0.1 % and on ΔF to 0.2 %.
    system = _system(M, M)
    assert check_modal_step(system, 1e-3) > 1e-3
    v = 130 / 3.6
    a = integrate_modal(system, v, R0, 1e-4, dt_out=1e-3)
    b = integrate_modal(system, v, R0, 1e-3, dt_out=1e-3)
    assert a.stats is not None and b.stats is not None
    assert a.iterations is not None and a.iterations[2] == 0 and a.iterations[1] <= 8
    assert b.stats.w_mid_max == pytest.approx(a.stats.w_mid_max, rel=1e-3)
    np.testing.assert_allclose(b.stats.P_max - b.stats.P_min, a.stats.P_max - a.stats.P_min, rtol=2e-3)
