"""Static load transfer of a joint: the published relation, an independent finite-element model, the
convergence of the road's basis, and Friberg's dowel stiffness against a beam model of the dowel."""

from __future__ import annotations

import numpy as np
import pytest

from pavedyn.slab import Foundation, Plate
from pavedyn.slab.joints import Dowels, Joint
from pavedyn.slab.loads import Load
from pavedyn.slab.plate import radius_of_relative_stiffness
from pavedyn.slab.road import Road, RoadBasis, RoadSlab, lte_curve, static_lte
from pavedyn.slab.westergaard import crovetti_lte

E, H, NU, RHO, K = 37.5e9, 0.24, 0.2, 2500.0, 171.8e6
LY, LX = 3.75, 5.0
D = E * H**3 / (12.0 * (1.0 - NU**2))
ELL = radius_of_relative_stiffness(Plate(LX, LY, H, E, NU, RHO), Foundation(K))


def two_slabs(k: float, modes: tuple[int, int]) -> RoadBasis:
    s = RoadSlab(Plate(LX, LY, H, E, NU, RHO), Foundation(K), modes)
    return RoadBasis(Road((s, s), (Joint(k),), (0.01,)))


# Measured with [20, 16] functions per slab, a point wheel at the approach face 1 m from the side:
# k/(Kℓ) →  LTE (pavedyn)  vs  Crovetti
#   0.01      0.0107           0.0164
#   0.1       0.0952           0.1055
#   1         0.4617           0.4545
#   10        0.8377           0.8548
#   100       0.9683           0.9765
CURVE = [(0.01, 0.0107), (0.1, 0.0952), (1.0, 0.4617), (10.0, 0.8377), (100.0, 0.9683)]


def test_lte_against_crovettis_fit_of_ioannides_and_korovesis() -> None:
    """Within 0.02 of the published relation (largest gap 0.017 at k/(Kℓ) = 10; the fit is for a
    falling-weight plate of radius 0.15 m on slabs of other sizes, this a point wheel 1 m from the side
    of a 5 m × 3.75 m slab)."""
    slab = RoadSlab(Plate(LX, LY, H, E, NU, RHO), Foundation(K), (20, 16))
    curve = lte_curve(slab, [k for k, _ in CURVE], 1.0)
    for (k, measured), lte in zip(CURVE, curve, strict=True):
        assert lte == pytest.approx(measured, abs=2e-4)  # regression guard of the table above
        assert abs(lte - crovetti_lte(k)) < 0.02, k
    assert curve[1] == static_lte(two_slabs(0.1 * K * ELL, (20, 16)), 0, 1.0)


def _fe_lte(k: float, nx: int, ny: int, y0: float) -> float:
    """A static finite-element model of the two slabs (scikit-fem, Morley's nonconforming Kirchhoff
    triangle, Winkler springs, the joint's interlock lumped on the face nodes by the trapezoidal rule),
    a point force on the approach face at y0: w(leave face)/w(approach face)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spl
    from skfem import Basis, BilinearForm, ElementTriMorley, MeshTri, asm
    from skfem.helpers import dd, ddot, trace

    mesh = MeshTri.init_tensor(np.linspace(0.0, LX, nx + 1), np.linspace(0.0, LY, ny + 1))
    basis = Basis(mesh, ElementTriMorley())

    @BilinearForm
    def plate(u, v, w):  # type: ignore[no-untyped-def]
        return D * ((1.0 - NU) * ddot(dd(u), dd(v)) + NU * trace(dd(u)) * trace(dd(v))) + K * u * v

    A = asm(plate, basis)
    n = A.shape[0]
    nodal = basis.nodal_dofs[0]
    x, y = mesh.p
    leave = np.flatnonzero(np.isclose(x, LX))
    leave = leave[np.argsort(y[leave])]
    approach = np.flatnonzero(np.isclose(x, 0.0))
    approach = approach[np.argsort(y[approach])]
    yy = y[leave]
    w = np.zeros_like(yy)
    w[:-1] += 0.5 * np.diff(yy)
    w[1:] += 0.5 * np.diff(yy)
    a, b = nodal[leave], nodal[approach] + n
    rows = np.concatenate([a, a, b, b])
    cols = np.concatenate([a, b, a, b])
    vals = np.concatenate([k * w, -k * w, -k * w, k * w])
    stiff = sp.block_diag([A, A], format="csr") + sp.csr_matrix((vals, (rows, cols)), shape=(2 * n, 2 * n))
    f = np.zeros(2 * n)
    j = int(np.argmin(np.abs(yy - y0)))
    f[a[j]] = 5e4
    u = spl.spsolve(stiff.tocsc(), f)
    return float(u[b[j]] / u[a[j]])


@pytest.mark.parametrize("k", [0.8, 8.0])
def test_lte_against_an_independent_finite_element_model(k: float) -> None:
    """Within 2 % of the finite-element model (80 × 60 × 2 Morley triangles per slab). Measured: Ritz
    [20, 16] 0.4154 and 0.8135, FE 0.4114 and 0.8041 (1.0 %, 1.2 %); refined, Ritz [36, 28] 0.4133 and
    0.8084, FE 160 × 120 0.4122 and 0.8058 (0.3 %): the Ritz values converge from above, the FE ones
    from below, to the same limit."""
    pytest.importorskip("skfem")
    ritz = static_lte(two_slabs(k * K * ELL, (20, 16)), 0, 1.0)
    fe = _fe_lte(k * K * ELL, 80, 60, 1.0)
    assert ritz == pytest.approx(fe, rel=0.02)


def test_basis_size_convergence_under_a_tyre_patch() -> None:
    """The criterion of the road's basis size (docs/road.md): under a tyre patch (0.25 m square, the
    lorry's heaviest wheel at 0.8 MPa) at the approach face, the face deflection and the LTE change by
    less than 1 % from [16, 10] functions per slab (the bundled road case's) to [24, 16]."""
    patch = Load(5e4, LX - 0.125, 1.0, 0.25, 0.25)
    out = []
    for modes in ((16, 10), (24, 16)):
        rb = two_slabs(1.0 * K * ELL, modes)
        q = rb.static_response(patch)
        w = rb.deflection(q, np.array([LX, LX + 0.01]), np.array([1.0, 1.0]))
        out.append((float(w[0]), float(w[1] / w[0])))
    (w0, lte0), (w1, lte1) = out
    assert abs(w0 / w1 - 1.0) < 0.01
    assert abs(lte0 / lte1 - 1.0) < 0.01


def _beam_dowel_compliance(d: Dowels, z: float, n_el: int = 400) -> float:
    """Δ/P of a dowel modelled as an Euler–Bernoulli beam (cubic Hermite elements): two embedded
    lengths of 12/β on Winkler springs K_d·d per metre, the free length z between; the springs of the
    leave side grounded at Δ = 1, those of the approach side at 0: P is the force the springs pass."""
    EI = d.E * np.pi * d.diameter**4 / 64.0
    kw = d.support_modulus * d.diameter
    Le = 12.0 / d.beta
    edges = np.concatenate(
        [np.linspace(-z / 2 - Le, -z / 2, n_el + 1), np.linspace(z / 2, z / 2 + Le, n_el + 1)]
    )
    edges = np.unique(np.concatenate([edges, np.linspace(-z / 2, z / 2, 9)]))
    nn = edges.size
    A = np.zeros((2 * nn, 2 * nn))
    f = np.zeros(2 * nn)
    g, wg = np.polynomial.legendre.leggauss(6)
    for e in range(nn - 1):
        x0, x1 = edges[e], edges[e + 1]
        h = x1 - x0
        ke = (
            EI
            / h**3
            * np.array(
                [
                    [12, 6 * h, -12, 6 * h],
                    [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                    [-12, -6 * h, 12, -6 * h],
                    [6 * h, 2 * h * h, -6 * h, 4 * h * h],
                ]
            )
        )
        mid = 0.5 * (x0 + x1)
        if abs(mid) > z / 2:
            s = 0.5 * (g + 1.0)
            N = np.array(
                [1 - 3 * s**2 + 2 * s**3, h * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3, h * (s**3 - s**2)]
            )
            ke = ke + kw * h * (N * 0.5 * wg) @ N.T
            if mid > 0:
                f[2 * e : 2 * e + 4] += kw * h * (N * 0.5 * wg).sum(axis=1)
        A[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += ke
    u = np.linalg.solve(A, f)
    # The force the leave side's springs pass into the bar: kw·∫(Δ − w) over the leave side.
    P = 0.0
    for e in range(nn - 1):
        x0, x1 = edges[e], edges[e + 1]
        if 0.5 * (x0 + x1) > z / 2:
            h = x1 - x0
            s = 0.5 * (g + 1.0)
            N = np.array(
                [1 - 3 * s**2 + 2 * s**3, h * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3, h * (s**3 - s**2)]
            )
            P += kw * h * float(np.sum(0.5 * wg * (1.0 - N.T @ u[2 * e : 2 * e + 4])))
    return 1.0 / P


@pytest.mark.parametrize("z", [0.0, 0.01, 0.02])
def test_friberg_dowel_stiffness_against_a_beam_model(z: float) -> None:
    """The Friberg–Timoshenko closed form (pavedyn.slab.joints) without its shear term against the beam
    on Winkler springs solved by finite elements: 1e-4."""
    d = Dowels(0.032, 0.3)
    G = d.E / (2 * (1 + d.nu))
    kappa = 6 * (1 + d.nu) / (7 + 6 * d.nu)
    shear = z / (kappa * G * np.pi * d.diameter**2 / 4)
    assert 1.0 / d.stiffness(z) - shear == pytest.approx(_beam_dowel_compliance(d, z), rel=1e-4)


def test_friberg_beta_of_huangs_example() -> None:
    """Huang (2004, §4.3): a ¾-in dowel, E = 29e6 psi, K_d = 1.5e6 pci: β = 0.889 in⁻¹."""
    inch, psi = 0.0254, 6894.757
    d = Dowels(0.75 * inch, 0.3, E=29e6 * psi, support_modulus=1.5e6 * psi / inch)
    assert d.beta * inch == pytest.approx(0.889, abs=5e-4)
