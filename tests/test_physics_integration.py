"""Properties of the coupled passage and its fixed-step RK4 integration: order of accuracy, linearity,
symmetry of the wheel path, and the stability limit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from conftest import (
    PAPER_FOUNDATION,
    PAPER_PLATE,
    TATRA,
    TATRA_LINEAR_DAMPED,
    moving_force_modal_history,
    rk4_observed_at,
)
from pavedyn.coupling import CoupledSystem
from pavedyn.errors import StepTooLargeError
from pavedyn.integrators import check_rk4_step, integrate_rk4
from pavedyn.slab import SineBasis
from pavedyn.vehicles import AssembledVehicle, Tatra815Params, moving_force, tatra815

R0 = np.array([-0.01, 0.003, 0.0, 0.0, 0.0])  # the paper's variant a (docs/model.md#a-passage)
SPEED = 20.0  # m/s (72 km/h)


def test_rk4_converges_at_fourth_order() -> None:
    """Max error of w_mid over a moving-force passage falls as dt⁴: fitted log–log slope 4 ± 0.3
    (docs/model.md#verification "time step").

    Smooth case: one constant force (2×2 modes, ω_max = 1196 rad/s) whose passage has a single segment
    [0, lx/v] plus a free-vibration segment behind a zero-load trailing axle; steps land on the exit
    time, so the forcing sin(mπvt/lx) is smooth inside every step. Reference: the closed form of
    :func:`conftest.moving_force_modal_history` (Frýba, mode by mode), exact, so no reference run is
    needed. dt from 4e-5 to 3.2e-4 s (ω_max·dt = 0.05 to 0.38): inside the asymptotic range (the
    error ratio per halving is 16.0–16.1, measured; fitted slope 4.006) and far above round-off
    (smallest error 2.9e-9 of max|w|).
    """
    plate = replace(PAPER_PLATE, omega_b=50.0)
    basis = SineBasis(plate, PAPER_FOUNDATION, 2, 2)
    system = CoupledSystem(moving_force([1.0e5, 0.0], [0.0, 6.0]).assemble(), basis, 1.4)
    speed = 250.0
    xm, ym = system.mid_point
    dts = np.array([4e-5, 8e-5, 1.6e-4, 3.2e-4])
    errors = []
    for dt in dts:
        res = integrate_rk4(system, speed, None, dt)
        w_exact = basis.deflection(moving_force_modal_history(basis, 1.0e5, speed, 1.4, res.t), xm, ym)
        errors.append(np.abs(res.w_mid - w_exact).max() / np.abs(w_exact).max())
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert abs(slope - 4.0) < 0.3
    assert errors[0] > 1e-12  # well above round-off: the fit measures truncation error


def _passage(r0: np.ndarray | None, params: Tatra815Params = TATRA_LINEAR_DAMPED) -> np.ndarray:
    basis = SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 3, 3)
    system = CoupledSystem(tatra815(params).assemble(), basis, 1.875)
    res = integrate_rk4(system, SPEED, r0, 2e-4)
    return np.concatenate([res.w_mid[:, None] * 1e3, res.P * 1e-5, res.r], axis=1)


def test_response_increments_scale_with_initial_state() -> None:
    """Without friction (f2 = 0) the coupled vehicle–slab system is linear: the response to r0 minus
    the response to r0 = 0 (which is the response to the static loads G) scales with r0, and
    superposes, to round-off.

    Tatra (dampers on, f2 = 0) on the paper's slab, 3×3 modes, 72 km/h; w_mid, P and r compared.
    Tolerance 1e-11 of the increment's size: round-off of ~2500 steps in double precision (measured
    7e-15). Control: with friction (f2 = 2 kN, ḋc = 0.01 m/s) the same check is off by 0.27 (asserted
    > 1e-3), so the test can tell a nonlinear system.
    """
    base = _passage(None)
    one = _passage(R0) - base
    assert np.abs(one).max() > 1e-3
    r1 = np.array([0.0, 0.0, 0.004, -0.003, 0.002])
    np.testing.assert_allclose(_passage(-2.5 * R0) - base, -2.5 * one, rtol=0, atol=1e-11 * np.abs(one).max())
    two = _passage(r1) - base
    both = _passage(R0 + r1) - base
    np.testing.assert_allclose(both, one + two, rtol=0, atol=1e-11 * np.abs(both).max())

    base_f = _passage(None, TATRA)
    one_f = _passage(R0, TATRA) - base_f
    scaled_f = _passage(-2.5 * R0, TATRA) - base_f
    assert np.abs(scaled_f + 2.5 * one_f).max() > 1e-3 * np.abs(one_f).max()


def _tatra_system(y_track: float, N: int = 3) -> CoupledSystem:
    return CoupledSystem(tatra815(TATRA).assemble(), SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 3, N), y_track)


def test_mirrored_wheel_path_gives_identical_passage() -> None:
    """Y_n(ly − y) = (−1)^(n+1)·Y_n(y): mirroring the wheel path about the mid line maps the solution
    q_mn to (−1)^(n+1)·q_mn, under which the deflection under the mirrored wheels, Σ q_mn·Y_n(ly − y),
    is unchanged, and the mid point sees only odd-n modes (Y_n(ly/2) = 0 for even n). So the whole
    coupled passage, friction included, is identical: w_mid, P and r agree to 1e-12 of their size
    (round-off of the sines; measured 2e-15). Control: the mid line path gives a w_mid different by
    46 % (asserted > 10 %)."""
    ly = PAPER_PLATE.ly
    a = integrate_rk4(_tatra_system(1.1, N=4), SPEED, R0, 2e-4)
    b = integrate_rk4(_tatra_system(ly - 1.1, N=4), SPEED, R0, 2e-4)
    scale_w = np.abs(a.w_mid).max()
    assert np.abs(a.w_mid - b.w_mid).max() < 1e-12 * scale_w
    assert np.abs(a.P - b.P).max() < 1e-12 * np.abs(a.P).max()
    assert np.abs(a.r - b.r).max() < 1e-12 * np.abs(a.r).max()
    c = integrate_rk4(_tatra_system(0.5 * ly, N=4), SPEED, R0, 2e-4)
    assert np.abs(a.w_mid - c.w_mid).max() > 0.1 * scale_w


def test_mid_line_path_excites_no_even_modes() -> None:
    """A wheel path on the mid line y = ly/2 loads the modes by Y_n(ly/2) = sin(nπ/2), 0 for even n
    (docs/model.md#slab), so Σ_m Σ_(n even) q_mn stays at round-off (sin(π) = 1.2e-16): below 1e-12 of
    Σ_m Σ_(n odd) q_mn (measured 4e-17). Observed by the RK4 kernel with 0/1 weights on the modes.
    Control: a path at y = 1.4 m gives an even-mode sum of 25 % of the odd one."""
    x_all = np.ones(3)
    even, odd = np.array([0.0, 1.0, 0.0, 1.0]), np.array([1.0, 0.0, 1.0, 0.0])
    for y_track, expect_even in [(0.5 * PAPER_PLATE.ly, False), (1.4, True)]:
        system = _tatra_system(y_track, N=4)
        _, s_even, _ = rk4_observed_at(system, SPEED, R0, 2e-4, x_all, even)
        _, s_odd, _ = rk4_observed_at(system, SPEED, R0, 2e-4, x_all, odd)
        ratio = np.abs(s_even).max() / np.abs(s_odd).max()
        assert (ratio > 0.05) if expect_even else (ratio < 1e-12)


@pytest.mark.parametrize(
    "vehicle",
    [tatra815(TATRA).assemble(), moving_force([1.0e5], [0.0]).assemble()],
    ids=["tatra", "moving_force"],
)
def test_rk4_stability_limit_is_real(vehicle: AssembledVehicle) -> None:
    """The RK4 stability limit h_max (|R(h·λ)| ≤ 1, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, for every
    eigenvalue; Hairer & Wanner, Solving ODEs II, IV.2) of the paper's slab with 3×3 modes: ~1.15 ms,
    set by mode 33 (2464 rad/s); for the Tatra the slab modes are bounded by their stiffening through
    the tyres.

    - 1.01·h_max is refused with StepTooLargeError; h_max itself is accepted.
    - 0.98·h_max runs and stays bounded: max|w_mid| within 1 % of the run at h_max/20.
    - 1.05·h_max, with the check bypassed (kernel called directly), grows by more than 1e6 over one
      passage at 72 km/h. So the limit is real to within 5 % (measured: 1.01·h_max already grows by
      ~800 for the Tatra and ~1e4 for the force).
    """
    system = CoupledSystem(vehicle, SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 3, 3), 1.875)
    r0 = R0 if vehicle.n_dof else None
    limit = check_rk4_step(system, 1e-6)
    assert 1.0e-3 < limit < 1.3e-3
    assert check_rk4_step(system, limit) == limit
    with pytest.raises(StepTooLargeError):
        check_rk4_step(system, 1.01 * limit)

    fine = integrate_rk4(system, SPEED, r0, limit / 20)
    w_ref = np.abs(fine.w_mid).max()
    near = integrate_rk4(system, SPEED, r0, 0.98 * limit)
    assert near.failed_at is None
    assert abs(np.abs(near.w_mid).max() - w_ref) < 0.01 * w_ref

    _, w, status = rk4_observed_at(system, SPEED, r0, 1.05 * limit, *system.mid_factors)
    assert status >= 0 or np.abs(w).max() > 1e6 * w_ref


def test_friction_law_of_the_vehicle_is_the_one_integrated() -> None:
    """docs/model.md#vehicle offers R = f2·tanh(ḋ2/ḋc) as an option beside the default clip; the vehicle
    carries the choice (``tatra815(..., friction_law="tanh")``) and the coupled system takes it from there,
    with
    no second default. The two laws give axle loads ~175 N apart at 72 km/h (measured), so a system
    that silently fell back to clip would give 0 difference and fail."""
    basis = SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 1, 1)
    veh = tatra815(TATRA, friction_law="tanh").assemble()
    system = CoupledSystem(veh, basis, 1.875)
    assert system.friction_law == "tanh"
    tanh = integrate_rk4(system, SPEED, R0, 2e-4)
    clip = integrate_rk4(CoupledSystem(tatra815(TATRA).assemble(), basis, 1.875), SPEED, R0, 2e-4)
    assert np.abs(tanh.P - clip.P).max() > 10.0
