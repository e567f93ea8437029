"""The free-edge Rayleigh–Ritz basis: its functions, rigid modes, limits and closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from pavedyn.slab import (
    Foundation,
    FreeEdgeBasis,
    Load,
    Plate,
    SineBasis,
    make_basis,
    radius_of_relative_stiffness,
)
from pavedyn.slab import westergaard as W
from pavedyn.slab.beam_functions import FreeFreeBeamFunctions, free_free_roots, gram_matrices

K = 171.8e6  # the paper's subgrade [N/m³]
FOUNDATION = Foundation(K)


def paper_plate(lx: float = 6.0, ly: float = 3.75, nu: float = 0.2) -> Plate:
    return Plate(lx, ly, 0.24, 37.5e9, nu, 2500.0, 0.1)


# -- the 1D functions --------------------------------------------------------------------------------


def test_free_free_roots_match_blevins() -> None:
    # Blevins (1979), table 8-1: λ = 4.73004074, 7.85320462, 10.9956078 for the free–free beam;
    # tabulated to 9 digits, so 1e-8 relative.
    np.testing.assert_allclose(free_free_roots(3), [4.73004074, 7.85320462, 10.9956078], rtol=1e-8)


@pytest.mark.parametrize("n_edge", [0, 4])
def test_functions_orthonormal_and_beam_stiffness_diagonal(n_edge: int) -> None:
    # ∫X_i X_k = L δ_ik by construction; ∫X_i″ X_k″ = β_i⁴ L δ_ik for the beam eigenfunctions
    # (they are eigenfunctions of d⁴/ds⁴ with free ends). Round-off of the quadrature and of the
    # Gram–Schmidt of the edge functions: 1e-8 relative.
    L = 7.0
    f = FreeFreeBeamFunctions(L, 40, n_edge)
    gram_i, _, _, B = gram_matrices(f)
    np.testing.assert_allclose(gram_i, L * np.eye(40), atol=1e-8 * L)
    m = 40 - n_edge
    beta4 = np.r_[0.0, 0.0, f.beta**4]
    np.testing.assert_allclose(B[:m, :m], L * np.diag(beta4), atol=1e-9 * L * beta4.max())
    assert list(f.parity) == [i % 2 for i in range(m)] + [0, 1, 0, 1][:n_edge]


def test_patch_integrals_match_quadrature() -> None:
    # The closed-form antiderivatives against Gauss–Legendre quadrature of the functions themselves.
    f = FreeFreeBeamFunctions(7.0, 30, 4)
    t, w = np.polynomial.legendre.leggauss(200)
    lo, hi = 1.3, 2.9
    s = lo + 0.5 * (hi - lo) * (t + 1.0)
    ref = f.evaluate(s) @ (0.5 * (hi - lo) * w)
    np.testing.assert_allclose(f.integral(lo, hi), ref, atol=1e-11)


# -- modes ---------------------------------------------------------------------------------------------


def test_rigid_heave_pitch_roll_frequency() -> None:
    # Rigid motions carry no strain energy: ω² = K/μ exactly (the foundation against the slab's mass).
    # Round-off only: 1e-10.
    b = FreeEdgeBasis(paper_plate(), FOUNDATION, 8, 6)
    mu = b.plate.mu
    assert b.rigid.sum() == 3
    np.testing.assert_allclose(b.omega2[b.rigid], K / mu, rtol=1e-10)
    assert np.all(b.omega2[~b.rigid] > K / mu)
    np.testing.assert_allclose(b.omega2[:3], K / mu, rtol=1e-10)
    # Heave is φ = 1 with the modal mass μ·lx·ly; pitch and roll are planes.
    x = np.array([0.0, 1.0, 3.0, 6.0])
    y = np.array([0.0, 3.75, 1.0, 2.0])
    phi = b.shapes_at(x, y)[b.rigid]
    heave = phi[np.argmax(np.abs(phi.mean(axis=1)))]
    np.testing.assert_allclose(heave, 1.0, rtol=1e-12)
    np.testing.assert_allclose(b.modal_mass, mu * 6.0 * 3.75)


def test_modes_are_mass_normalised_and_path_table_consistent() -> None:
    # ∫∫φ_k² dA = lx·ly (modal mass μ·lx·ly) by Gauss quadrature of the shapes: 1e-9.
    b = FreeEdgeBasis(paper_plate(), FOUNDATION, 10, 8)
    t, w = np.polynomial.legendre.leggauss(60)
    x, wx = 3.0 * (t + 1.0), 3.0 * w
    y, wy = 1.875 * (t + 1.0), 1.875 * w
    X, Y = np.meshgrid(x, y, indexing="ij")
    phi = b.shapes_at(X, Y)
    norms = np.einsum("kij,i,j->k", phi**2, wx, wy)
    np.testing.assert_allclose(norms, 6.0 * 3.75, rtol=1e-9)
    # path_table against shapes_at and a central difference of it (h = 1e-5 m: error ~1e-9).
    xg = np.linspace(0.0, 6.0, 13)
    ph, dph = b.path_table(1.1, xg)
    np.testing.assert_allclose(ph, b.shapes_at(xg, 1.1), atol=1e-12)
    h = 1e-5
    xi = xg[1:-1]
    fd = (b.shapes_at(xi + h, 1.1) - b.shapes_at(xi - h, 1.1)) / (2 * h)
    np.testing.assert_allclose(dph[:, 1:-1], fd, atol=1e-6 * np.abs(dph).max())


def test_simply_supported_choice_reproduces_sine_basis() -> None:
    # The same Ritz machinery with sine functions must give the sine basis: frequencies, static
    # deflection and moments under a patch, to round-off (1e-9).
    plate = paper_plate()
    ritz = FreeEdgeBasis(plate, FOUNDATION, 7, 5, edges="simply_supported")
    sine = SineBasis(plate, FOUNDATION, 7, 5)
    np.testing.assert_allclose(ritz.omega2, np.sort(np.ravel(sine.omega2)), rtol=1e-9)
    loads = [Load(4e4, 2.1, 1.5, 0.3, 0.4), Load(2e4, 4.0, 2.0)]
    qr, qs = ritz.static_response(loads), sine.static_response(loads)
    x = np.array([0.5, 2.1, 3.0, 4.0])
    y = np.array([0.3, 1.5, 1.875, 2.0])
    np.testing.assert_allclose(ritz.deflection(qr, x, y), sine.deflection(qs, x, y), rtol=1e-9)
    for mr, ms in zip(ritz.moments(qr, x, y), sine.moments(qs, x, y), strict=True):
        np.testing.assert_allclose(mr, ms, atol=1e-9 * np.abs(ms).max())


# -- the large slab: Westergaard and Ioannides ---------------------------------------------------------

# A square slab 14ℓ wide with ν = 0.15, the Poisson's ratio that westergaard.corner_deflection attributes
# to Ioannides et al.'s (1985) corner fit; that attribution could not be confirmed from TRR 1043 (issue 6).
# The model's coefficient moves from 1.212 at ν = 0.15 to 1.229 at ν = 0.2 (docs/slab.md), so the 2 % band
# below presumes a ν near 0.15.
NU_W = 0.15
ELL = radius_of_relative_stiffness(paper_plate(nu=NU_W), FOUNDATION)
SIDE = 14.0 * ELL
N_W = 40


@pytest.fixture(scope="module")
def large_slab() -> FreeEdgeBasis:
    b = FreeEdgeBasis(paper_plate(SIDE, SIDE, NU_W), FOUNDATION, N_W, N_W)
    _ = b.omega2
    return b


def _w(b: FreeEdgeBasis, x: float, y: float, P: float = 1e4) -> float:
    return float(b.deflection(b.static_response(Load(P, x, y)), x, y))


def test_westergaard_interior_deflection(large_slab: FreeEdgeBasis) -> None:
    # Westergaard (1926): P/(8Kℓ²) far from the edges. With 40×40 functions on 14ℓ the truncation
    # error is about −0.8 % (it falls as 1/N², test below); the issue asks for 1 %.
    ref = W.interior_deflection(1e4, K, ELL)
    assert abs(_w(large_slab, SIDE / 2, SIDE / 2) / ref - 1.0) < 0.01


def test_westergaard_edge_deflection(large_slab: FreeEdgeBasis) -> None:
    # Westergaard (1948): (1 + 0.4ν)/√6 · P/(Kℓ²) at the middle of a free edge; 1 % (the issue's).
    ref = W.edge_deflection(1e4, K, ELL, NU_W)
    assert abs(_w(large_slab, SIDE / 2, 0.0) / ref - 1.0) < 0.01


def test_ioannides_corner_deflection(large_slab: FreeEdgeBasis) -> None:
    # Ioannides et al. (1985): 1.205 P/(Kℓ²) at a corner (ν = 0.15); 2 % (the issue's). Westergaard's
    # 1.1 is 9 % lower and must fail the same test.
    ref = W.corner_deflection(1e4, K, ELL)
    w = _w(large_slab, 0.0, 0.0)
    assert abs(w / ref - 1.0) < 0.02
    assert abs(w / (1.1e4 / (K * ELL**2)) - 1.0) > 0.05


def test_interior_deflection_converges_with_basis_size() -> None:
    # Truncation error at the load point falls as 1/N² (the series tail of a point force,
    # docs/model.md#verification); a fitted order of at least 1.5 and errors shrinking at every step.
    plate = paper_plate(SIDE, SIDE, NU_W)
    ref = W.interior_deflection(1e4, K, ELL)
    sizes = np.array([10, 14, 20, 28])
    err = np.array(
        [abs(_w(FreeEdgeBasis(plate, FOUNDATION, n, n), SIDE / 2, SIDE / 2) / ref - 1) for n in sizes]
    )
    assert np.all(np.diff(err) < 0.0)
    order = -np.polyfit(np.log(sizes), np.log(err), 1)[0]
    assert order > 1.5


def test_edge_functions_make_the_free_edge_moment_vanish() -> None:
    # A free edge carries no bending moment: My(x, 0) = 0 (Kirchhoff's natural condition). Beam
    # functions alone force w_yy = 0 there and leave My = ν·Mx; with the edge functions My falls to
    # 2.1 % of Mx under an edge patch with 32 functions (4.3 % with 24): 3 % allowed.
    plate = paper_plate(10.0, 10.0, NU_W)
    load = Load(5e4, 5.0, 0.25, 0.5, 0.5)
    ratios = []
    for n_edge in (0, 4):
        b = FreeEdgeBasis(plate, FOUNDATION, 32, 32, edge_functions=n_edge)
        Mx, My, _ = b.moments(b.static_response(load), 5.0, 0.0)
        ratios.append(abs(float(My / Mx)))
    assert ratios[0] > 0.5 * NU_W
    assert ratios[1] < 0.03


# -- selection by edge condition -----------------------------------------------------------------------


def test_make_basis_selects_by_edges() -> None:
    plate = paper_plate()
    assert isinstance(make_basis(plate, FOUNDATION, (3, 2), "simply_supported"), SineBasis)
    fb = make_basis(plate, FOUNDATION, (5, 4), "free")
    assert isinstance(fb, FreeEdgeBasis)
    assert fb.n_modes == 20 and fb.omega2.shape == (20,)
    with pytest.raises(ValueError, match="edges must be one of"):
        make_basis(plate, FOUNDATION, (3, 2), "clamped")
    with pytest.raises(ValueError, match=r"FreeEdgeBasis.M"):
        FreeEdgeBasis(plate, FOUNDATION, 0, 3)
    with pytest.raises(ValueError, match="q must have shape"):
        fb.deflection(np.zeros(7), 1.0, 1.0)
