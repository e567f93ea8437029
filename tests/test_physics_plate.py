"""Physics of the slab alone: the Navier series, a moving constant force, Westergaard's limit.

Closed forms of docs/model.md#verification; each test states its tolerance and where the remaining error comes
from.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from conftest import PAPER_FOUNDATION, PAPER_PLATE, moving_force_modal_history
from pavedyn.coupling import CoupledSystem
from pavedyn.integrators import integrate_rk4
from pavedyn.slab import Foundation, Plate, SineBasis, radius_of_relative_stiffness
from pavedyn.vehicles import moving_force

FORCE = 1.0e5  # N
Y_OFF_CENTRE = 1.4  # m: a wheel path off the mid line, so that even-n modes are loaded too


def test_slow_passage_follows_navier_influence_line() -> None:
    """A constant force crossing at 0.5 m/s gives the static Navier series at its position.

    Reference: docs/model.md#verification, w(x, y) = (4P/(lx·ly))·Σ φ_mn(ξ, η)·φ_mn(x, y)/(D·λ_mn² + K) for
    the same 4×4 modes (:meth:`SineBasis.static_deflection`), at ξ = v·t, η = y_track, (x, y) = mid-slab.

    Slab damping raised to ω_b = 50 rad/s (ζ = 0.08 for mode 11) so that the entry transient dies
    out. Two errors are left, both known in size: the quasi-static lag of each mode, a relative
    2·ω_b·Ω/ω² ≈ 7e-5 for mode 11 (Ω = πv/lx); and the free vibration the entering force excites,
    of relative size Ω/ω ≈ 4e-4, gone after 0.2 s (e^(−ω_b·t) = 5e-5). Tolerances: 1e-3 of w_max over
    the whole passage, 2e-4 after 0.2 s (measured 3.6e-4 and 5.0e-5). A wrong modal mass, stiffness,
    mode shape or load sign is off by order one.
    """
    plate = replace(PAPER_PLATE, omega_b=50.0)
    basis = SineBasis(plate, PAPER_FOUNDATION, 4, 4)
    system = CoupledSystem(moving_force([FORCE], [0.0]).assemble(), basis, Y_OFF_CENTRE)
    speed = 0.5
    res = integrate_rk4(system, speed, None, 5e-4)
    xm, ym = system.mid_point
    pick = slice(None, None, 10)
    t, w = res.t[pick], res.w_mid[pick]
    w_static = np.array([basis.static_deflection(FORCE, speed * ti, Y_OFF_CENTRE, xm, ym) for ti in t])
    w_max = w_static.max()
    assert w_max > 0.0
    err = np.abs(w - w_static) / w_max
    assert err.max() < 1e-3
    assert err[t > 0.2].max() < 2e-4


def test_moving_force_matches_closed_form_mode_by_mode() -> None:
    """A force of 100 kN at 250 m/s on a 3×3 basis, then 0.024 s of free vibration after it leaves.

    Reference: each q_mn is the damped oscillator q̈ + 2ω_b·q̇ + ω_mn²·q = (4P/(μ·lx·ly))·
    sin(mπvt/lx)·sin(nπy/ly) while the force is on the slab, free afterwards (docs/model.md#verification;
    Frýba, "Vibration of Solids and Structures under Moving Loads", beam case mode by mode: particular plus
    homogeneous solution), summed at mid-slab. A trailing axle of zero load keeps the passage running
    after the force leaves. Speed chosen so that Ω_11/ω_11 = 0.22: the response differs from the
    quasi-static one by 22 % of max|w| (asserted > 2 %), and the free vibration after the exit reaches
    20 % (asserted > 1 %), so dynamics is tested, not statics; ω_b = 50 rad/s so that damping matters.

    Tolerance 1e-7 of max|w|: RK4's global error at ω_max·dt = 0.05 is 3.8e-9 of max|w| (measured),
    so the margin is 26×; a wrong damping, frequency or phase is off by more than 1e-3.
    """
    plate = replace(PAPER_PLATE, omega_b=50.0)
    basis = SineBasis(plate, PAPER_FOUNDATION, 3, 3)
    system = CoupledSystem(moving_force([FORCE, 0.0], [0.0, 6.0]).assemble(), basis, Y_OFF_CENTRE)
    speed = 250.0
    res = integrate_rk4(system, speed, None, 2e-5)
    q = moving_force_modal_history(basis, FORCE, speed, Y_OFF_CENTRE, res.t)
    xm, ym = system.mid_point
    w_exact = basis.deflection(q, xm, ym)
    scale = np.abs(w_exact).max()
    assert np.abs(res.w_mid - w_exact).max() < 1e-7 * scale

    on = res.t <= plate.lx / speed
    quasi_static = np.array(
        [basis.static_deflection(FORCE, speed * ti, Y_OFF_CENTRE, xm, ym) for ti in res.t[on][::20]]
    )
    assert np.abs(w_exact[on][::20] - quasi_static).max() > 0.02 * scale
    # The free vibration after the exit is a real part of the signal, not round-off.
    assert np.abs(res.w_mid[~on]).max() > 0.01 * scale


def test_westergaard_interior_limit() -> None:
    """Centre deflection of a large simply supported slab tends to Westergaard's P/(8·√(K·D)).

    Reference: Westergaard (1926), interior load on an infinite plate on a Winkler foundation,
    w0 = P/(8·K·ℓ²), ℓ = (D/K)^¼ (docs/model.md#verification). Paper's plate and foundation, ℓ = 0.715 m;
    square slab L = 15 m = 21·ℓ. The simply supported edge acts as a mirror force at 2·7.5 m = 21·ℓ, whose
    influence decays as e^(−21/√2) ≈ 4e-7 of w0. Truncation to M×M modes drops the wave numbers
    outside the square |k_x|, |k_y| < Mπ/L; in the continuum limit that tail is
    (1 + 2/π)·L²/(π³·ℓ²·M²) of w0 (the 1/M² law), 4.6e-4 at M = 250 and 1.2e-4 at M = 500.

    Checks at M = N = 500: the series approaches w0 from below, its error is within 5 % of that
    estimate (measured 1e-3 off), and halving M quadruples the error (ratio within 3.9–4.1, measured
    3.99). The error itself is below 2e-4 of w0 (measured 9.3e-5).
    """
    L = 15.0
    plate = Plate(lx=L, ly=L, h=0.24, E=37.5e9, nu=0.20, rho=2500.0)
    found = PAPER_FOUNDATION
    ell = radius_of_relative_stiffness(plate, found)
    assert L / ell > 20.0
    w0 = FORCE / (8.0 * found.K * ell**2)
    np.testing.assert_allclose(w0, FORCE / (8.0 * np.sqrt(found.K * plate.D)), rtol=1e-14)

    def error(M: int) -> float:
        basis = SineBasis(plate, found, M, M)
        return float((w0 - basis.static_deflection(FORCE, L / 2, L / 2, L / 2, L / 2)) / w0)

    err_250, err_500 = error(250), error(500)
    assert 0.0 < err_500 < 2e-4
    assert 3.9 < err_250 / err_500 < 4.1
    estimate = (1.0 + 2.0 / np.pi) * L**2 / (np.pi**3 * ell**2 * 500**2)
    assert abs(err_500 / estimate - 1.0) < 0.05


def test_westergaard_needs_a_large_slab() -> None:
    """Control of the test above: on the paper's 6 m × 3.75 m slab (8.4·ℓ × 5.2·ℓ) the edges are close
    enough to matter, and the converged Navier series (200×200 modes, truncation ~1e-4) at the centre
    differs from Westergaard's w0 by 2.9 %. Asserted: more than 1 %, so the limit test above can tell a
    large slab from a small one.
    """
    basis = SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 200, 200)
    ell = radius_of_relative_stiffness(PAPER_PLATE, PAPER_FOUNDATION)
    w0 = FORCE / (8.0 * PAPER_FOUNDATION.K * ell**2)
    w = float(basis.static_deflection(FORCE, 3.0, 1.875, 3.0, 1.875))
    assert abs(w - w0) / w0 > 0.01


def test_free_edge_vs_support_sanity() -> None:
    """The sine basis is simply supported (docs/model.md#slab): every mode vanishes on the edges,
    so the static deflection at an edge point is zero to round-off (1e-12 of the centre value)."""
    basis = SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 8, 8)
    centre = float(basis.static_deflection(FORCE, 3.0, 1.875, 3.0, 1.875))
    for x, y in [(0.0, 1.0), (6.0, 2.0), (2.0, 0.0), (4.0, 3.75)]:
        assert abs(float(basis.static_deflection(FORCE, 3.0, 1.875, x, y))) < 1e-12 * centre


def test_plate_constants() -> None:
    """D = E·h³/(12·(1 − ν²)) and μ = ρ·h (docs/model.md#slab) for the paper's slab: D = 45.0 MN·m,
    μ = 600 kg/m² (paper section 4), to round-off; ω_11² from the modal stiffness by hand."""
    np.testing.assert_allclose(PAPER_PLATE.D, 37.5e9 * 0.24**3 / (12 * 0.96), rtol=1e-14)
    np.testing.assert_allclose(PAPER_PLATE.mu, 600.0, rtol=1e-14)
    basis = SineBasis(PAPER_PLATE, Foundation(171.8e6), 2, 2)
    lam11 = (np.pi / 6.0) ** 2 + (np.pi / 3.75) ** 2
    np.testing.assert_allclose(basis.omega2[0, 0], (PAPER_PLATE.D * lam11**2 + 171.8e6) / 600.0, rtol=1e-14)
    np.testing.assert_allclose(basis.modal_mass, 600.0 * 6.0 * 3.75 / 4.0, rtol=1e-14)
