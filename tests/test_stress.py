"""Moments and bottom-fibre stresses: Navier series, Timoshenko's tables, Westergaard's interior stress."""

from __future__ import annotations

import numpy as np
import pytest

from pavedyn.slab import Foundation, FreeEdgeBasis, Load, Plate, SineBasis, contact_patch
from pavedyn.slab import radius_of_relative_stiffness as rrs
from pavedyn.slab import westergaard as W
from pavedyn.slab.stress import bottom_fibre_stress, peak_stress, principal, stress_at

K = 171.8e6


def test_timoshenko_uniform_load_on_square_plate() -> None:
    # Timoshenko & Woinowsky-Krieger, Theory of Plates and Shells (1959), §30 table 8, ν = 0.3:
    # centre w = 0.00406 q a⁴/D, Mx = My = 0.0479 q a². A patch over the whole plate is the uniform
    # load; K = 1e-3 N/m³ is negligible. The table has 3 digits: 0.15 %.
    a, q = 4.0, 1e4
    b = SineBasis(Plate(a, a, 0.2, 30e9, 0.3, 2500.0), Foundation(1e-3), 41, 41)
    qm = b.static_response(Load(q * a * a, a / 2, a / 2, a, a))
    Mx, My, Mxy = b.moments(qm, a / 2, a / 2)
    assert abs(b.deflection(qm, a / 2, a / 2) * b.plate.D / (q * a**4) / 0.00406 - 1) < 1.5e-3
    assert abs(Mx / (q * a * a) / 0.0479 - 1) < 1.5e-3
    assert abs(My / Mx - 1) < 1e-12 and abs(Mxy) < 1e-9 * Mx


def test_moments_match_navier_series_of_a_patch() -> None:
    # Navier's double series (Timoshenko & Woinowsky-Krieger §30, eq. 130, with the Winkler term
    # added to the denominator): w_mn = 16 p/(π² m n) · sin(mπξ/lx) sin(nπη/ly) sin(mπu/2lx)
    # sin(nπv/2ly) / (D λ_mn² + K) for pressure p on u×v centred at (ξ, η); the moments follow by
    # differentiating term by term. Written independently of the basis: round-off, 1e-10.
    plate = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0)
    b = SineBasis(plate, Foundation(K), 30, 20)
    P, xi, eta, u, v = 5e4, 2.2, 1.3, 0.35, 0.25
    p = P / (u * v)
    m = np.arange(1, 31)[:, None]
    n = np.arange(1, 21)[None, :]
    am, bn = m * np.pi / plate.lx, n * np.pi / plate.ly
    wmn = (
        16
        * p
        / (np.pi**2 * m * n)
        * np.sin(am * xi)
        * np.sin(bn * eta)
        * np.sin(am * u / 2)
        * np.sin(bn * v / 2)
        / (plate.D * (am**2 + bn**2) ** 2 + K)
    )
    x, y = 2.0, 1.4
    S = np.sin(am * x) * np.sin(bn * y)
    C = np.cos(am * x) * np.cos(bn * y)
    D, nu = plate.D, plate.nu
    ref = (
        D * np.sum(wmn * (am**2 + nu * bn**2) * S),
        D * np.sum(wmn * (bn**2 + nu * am**2) * S),
        -D * (1 - nu) * np.sum(wmn * am * bn * C),
    )
    got = b.moments(b.static_response(Load(P, xi, eta, u, v)), x, y)
    np.testing.assert_allclose(got, ref, rtol=1e-10)
    np.testing.assert_allclose(b.deflection(b.static_response(Load(P, xi, eta, u, v)), x, y), np.sum(wmn * S))


# A square slab 14ℓ wide on the paper's subgrade, ν = 0.15 (the ν of the 0.316/1.069 form).
NU = 0.15
PLATE0 = Plate(6.0, 3.75, 0.24, 37.5e9, NU, 2500.0)
ELL = rrs(PLATE0, Foundation(K))


@pytest.mark.parametrize("radius", [0.15, 0.2, 0.3])
def test_westergaard_interior_stress_sine_basis(radius: float) -> None:
    # Westergaard (1926), thin-plate form (b = a, no thick-plate correction: the Kirchhoff model has
    # none), for a circle of radius a; here an equal-area square patch, 201×201 sine terms on a 14ℓ
    # slab. Measured within 0.5 %; 1.5 % allowed for the square-for-circle substitution (≈0.5 % in
    # the log term) and Westergaard's small-a/ℓ asymptotics.
    L = 14 * ELL
    b = SineBasis(Plate(L, L, 0.24, 37.5e9, NU, 2500.0), Foundation(K), 201, 201)
    side = radius * np.sqrt(np.pi)
    s = stress_at(b, b.static_response(Load(5e4, L / 2, L / 2, side, side)), L / 2, L / 2)
    ref = W.interior_stress(5e4, radius, 0.24, ELL, NU, thick_plate_correction=False)
    assert abs(s.sigma_x / ref - 1) < 0.015
    assert abs(s.sigma_1 / ref - 1) < 0.015


def test_westergaard_interior_stress_free_edge_basis() -> None:
    # The same check through the free-edge basis, 44×44 functions on a 10ℓ slab (its edges do not
    # reach the centre: e^(−5/√2) ≈ 3 %, of a moment that is already small there): 3 %, of which the
    # truncation of the patch's series is about 1 %.
    L = 10 * ELL
    b = FreeEdgeBasis(Plate(L, L, 0.24, 37.5e9, NU, 2500.0), Foundation(K), 44, 44)
    side = 0.3 * np.sqrt(np.pi)
    load = Load(5e4, L / 2, L / 2, side, side)
    q = b.static_response(load)
    ref = W.interior_stress(5e4, 0.3, 0.24, ELL, NU, thick_plate_correction=False)
    assert abs(stress_at(b, q, L / 2, L / 2).sigma_x / ref - 1) < 0.03
    peak = peak_stress(b, q, loads=load)
    assert (peak.x_bottom, peak.y_bottom) == pytest.approx((L / 2, L / 2), abs=1e-9)
    assert abs(peak.bottom / ref - 1) < 0.03


def test_westergaard_formula_forms() -> None:
    # The ν = 0.15 form σ = 0.316 P/h² (4 log10(ℓ/b) + 1.069) (Huang 2004) against the general one: its
    # coefficients are rounded to 3–4 digits, so 0.2 %. And the thick-plate radius b of Westergaard.
    P, a, h = 5e4, 0.15, 0.24
    b = np.sqrt(1.6 * a * a + h * h) - 0.675 * h
    huang = 0.316 * P / h**2 * (4 * np.log10(ELL / b) + 1.069)
    assert abs(W.interior_stress(P, a, h, ELL, 0.15) / huang - 1) < 2e-3
    assert W.equivalent_radius(0.5, h) == 0.5
    assert W.equivalent_radius(a, h) == pytest.approx(b)


def test_peak_stress_of_a_corner_load_is_top_tension() -> None:
    # A corner load bends the slab hogging at about 1–2ℓ along the bisector (Westergaard 1926), so the
    # largest tension is in the top fibre there, larger than any bottom tension.
    L = 10.0
    b = FreeEdgeBasis(Plate(L, L, 0.24, 37.5e9, 0.2, 2500.0), Foundation(K), 24, 24)
    load = Load(5e4, 0.2, 0.2, 0.4, 0.4)
    peak = peak_stress(b, b.static_response(load), loads=load)
    assert peak.top > peak.bottom
    r = np.hypot(peak.x_top, peak.y_top)
    ell = rrs(b.plate, b.foundation)
    assert 0.5 * ell < r < 3.0 * ell


def test_stress_helpers() -> None:
    sx, sy, _ = bottom_fibre_stress(1e4, 2e4, 0.0, 0.2)
    assert sx == pytest.approx(6e4 / 0.04) and sy == pytest.approx(12e4 / 0.04)
    s1, s2 = principal(1.0, -1.0, 1.0)
    assert s1 == pytest.approx(np.sqrt(2.0)) and s2 == pytest.approx(-np.sqrt(2.0))
    a, bb = contact_patch(4e4, 0.8e6, aspect=2.0)
    assert a * bb == pytest.approx(0.05) and a / bb == pytest.approx(2.0)
    load = Load.from_pressure(4e4, 1.0, 1.0, 0.8e6)
    assert load.pressure == pytest.approx(0.8e6)
    with pytest.raises(ValueError, match="both sides positive"):
        Load(1.0, 0.0, 0.0, 0.2, 0.0)


def test_sine_basis_shared_interface() -> None:
    # The flat layout of shapes_at / path_table is np.ravel of the (M, N) layout (row-major m·N + n).
    b = SineBasis(Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0), Foundation(K), 4, 3)
    np.testing.assert_allclose(b.shapes_at(1.3, 2.0), np.ravel(b.shapes(1.3, 2.0)))
    xg = np.linspace(0, 6, 7)
    phi, dphi = b.path_table(2.0, xg)
    np.testing.assert_allclose(phi[:, 2], np.ravel(b.shapes(xg[2], 2.0)))
    np.testing.assert_allclose(dphi[5], (b.kx[1] * np.cos(b.kx[1] * xg)) * b.y_factors(2.0)[2])
    q = b.static_response(Load(1e4, 2.0, 1.0, 0.3, 0.3))
    np.testing.assert_allclose(b.moments(q.ravel(), 1.0, 1.0), b.moments(q, 1.0, 1.0))
    grid = b.moments_grid(q, np.array([1.0, 2.0]), np.array([1.0, 0.5]))
    np.testing.assert_allclose(grid[0][1, 1], b.moments(q, 2.0, 0.5)[0])
