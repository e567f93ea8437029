"""The road of jointed slabs (pavedyn.slab.road, pavedyn.slab.joints): assembly, limits, interface."""

from __future__ import annotations

import numpy as np
import pytest

from pavedyn.slab import Foundation, FreeEdgeBasis, Plate
from pavedyn.slab.joints import Dowels, Joint
from pavedyn.slab.loads import Load
from pavedyn.slab.plate import radius_of_relative_stiffness
from pavedyn.slab.road import Road, RoadBasis, RoadSlab, static_lte

E, H, NU, RHO, K = 37.5e9, 0.24, 0.2, 2500.0, 171.8e6
LY = 3.75
ELL = radius_of_relative_stiffness(Plate(5.0, LY, H, E, NU, RHO), Foundation(K))


def slab(lx: float = 5.0, modes: tuple[int, int] = (10, 8), h: float = H, Gp: float = 0.0) -> RoadSlab:
    return RoadSlab(Plate(lx, LY, h, E, NU, RHO), Foundation(K, Gp), modes)


def road(
    k: float, slabs: tuple[RoadSlab, ...] | None = None, gap: float = 0.01, **joint: object
) -> RoadBasis:
    s = slabs if slabs is not None else (slab(5.0), slab(4.5))
    n = len(s) - 1
    return RoadBasis(Road(s, (Joint(k, **joint),) * n, (gap,) * n))  # type: ignore[arg-type]


def test_geometry_intervals_and_slab_at() -> None:
    r = road(0.0, (slab(5.0), slab(4.5), slab(6.0)), gap=0.02).road
    assert r.intervals == ((0.0, 5.0), (5.02, 9.52), (9.54, 15.54))
    assert r.length == pytest.approx(15.54)
    np.testing.assert_array_equal(
        r.slab_at([-0.1, 0.0, 5.0, 5.01, 5.02, 9.53, 15.54, 16.0]), [-1, 0, 0, -1, 1, -1, 2, -1]
    )


def test_no_joint_stiffness_gives_each_isolated_slab() -> None:
    """k = 0: every road mode is one slab's mode, and a load on slab 2 deflects slab 2 as the isolated
    free slab (1e-6 relative) and leaves slab 1 at rest."""
    rb = road(0.0)
    b1 = FreeEdgeBasis(Plate(5.0, LY, H, E, NU, RHO), Foundation(K), 10, 8)
    b2 = FreeEdgeBasis(Plate(4.5, LY, H, E, NU, RHO), Foundation(K), 10, 8)
    np.testing.assert_allclose(rb.omega2, np.sort(np.concatenate([b1.omega2, b2.omega2])), rtol=1e-10)
    x0 = rb.road.intervals[1][0]
    ld = Load(5e4, x0 + 1.2, 0.8)
    q = rb.static_response(ld)
    pts_x, pts_y = np.array([1.2, 4.5, 0.0, 2.0]), np.array([0.8, 3.0, 1.0, 1.9])
    alone = b2.deflection(b2.static_response(Load(5e4, 1.2, 0.8)), pts_x, pts_y)
    np.testing.assert_allclose(rb.deflection(q, x0 + pts_x, pts_y), alone, rtol=1e-6)
    assert np.max(np.abs(rb.deflection(q, np.array([0.5, 4.9, 5.0]), 1.0))) < 1e-12 * np.max(np.abs(alone))
    Mx_road = rb.moments(q, x0 + 1.0, 0.8)[0]
    assert float(Mx_road) == pytest.approx(
        float(b2.moments(b2.static_response(Load(5e4, 1.2, 0.8)), 1.0, 0.8)[0]), rel=1e-6
    )


def test_a_road_of_one_slab_is_the_free_slab() -> None:
    one = RoadBasis(Road((slab(6.0),), (), ()))
    b = FreeEdgeBasis(Plate(6.0, LY, H, E, NU, RHO), Foundation(K), 10, 8)
    np.testing.assert_allclose(one.omega2, b.omega2, rtol=1e-12)
    ld = Load(5e4, 2.0, 1.0, 0.2, 0.2)
    x, y = np.linspace(0.0, 6.0, 7), np.full(7, 1.0)
    np.testing.assert_allclose(
        one.deflection(one.static_response(ld), x, y), b.deflection(b.static_response(ld), x, y), rtol=1e-9
    )


def test_a_very_stiff_joint_makes_the_faces_deflect_together() -> None:
    rb = road(1e7 * K * ELL)
    x1, x2 = rb.road.intervals[0][1], rb.road.intervals[1][0]
    q = rb.static_response(Load(5e4, x1, 1.0))
    y = np.linspace(0.0, LY, 9)
    wa, wl = rb.deflection(q, np.full(9, x1), y), rb.deflection(q, np.full(9, x2), y)
    np.testing.assert_allclose(wl, wa, rtol=1e-5)


def test_lte_rises_monotonically_with_k_from_0_to_1() -> None:
    ks = [0.0, 1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0, 1e4]
    lte = [static_lte(road(k * K * ELL), 0, 1.0) for k in ks]
    assert lte[0] == 0.0
    assert np.all(np.diff(lte) > 0.0), lte
    assert lte[1] < 0.002 and lte[-1] > 0.999


def test_symmetric_loading_gives_a_symmetric_field() -> None:
    """Two equal slabs, the load at the middle of the joint: w(x, y) = w(L − x, y) and = w(x, ly − y)."""
    rb = road(0.5 * K * ELL, (slab(5.0), slab(5.0)))
    L = rb.road.length
    q = rb.static_response([Load(2.5e4, 5.0, LY / 2), Load(2.5e4, 5.01, LY / 2)])
    x = np.array([0.3, 2.0, 4.99, 5.0])
    y = np.array([0.2, 1.0, 1.875, 3.0])
    np.testing.assert_allclose(rb.deflection(q, x, y), rb.deflection(q, L - x, y), rtol=1e-9)
    np.testing.assert_allclose(rb.deflection(q, x, y), rb.deflection(q, x, LY - y), rtol=1e-9)


def test_dowels_add_discrete_springs_of_friberg_stiffness() -> None:
    d = Dowels(0.032, 0.3)
    with_dowels = static_lte(road(0.0, dowels=d), 0, 1.125)
    assert 0.5 < with_dowels < 1.0
    # Between two dowels the faces are less tied than at one.
    assert static_lte(road(0.0, dowels=d), 0, 1.275) < with_dowels


def test_path_table_is_the_shapes_and_zero_in_the_gap() -> None:
    rb = road(0.3 * K * ELL)
    x = np.array([0.0, 2.0, 5.0, 5.005, 5.01, 7.0, 9.51])
    phi, dphi = rb.path_table(1.0, x)
    np.testing.assert_allclose(phi, rb.shapes_at(x, 1.0), rtol=1e-12, atol=0.0)
    assert not phi[:, 3].any() and not dphi[:, 3].any()
    h = 1e-6
    fd = (rb.path_table(1.0, [7.0 + h])[0] - rb.path_table(1.0, [7.0 - h])[0])[:, 0] / (2 * h)
    np.testing.assert_allclose(dphi[:, 5], fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))


def test_modes_are_mass_normalised_to_the_road_mass() -> None:
    rb = road(0.3 * K * ELL)
    V, m = rb.vectors, rb.slab_masses
    np.testing.assert_allclose(
        V.T @ (m[:, None] * V), rb.road_mass * np.eye(rb.n_modes), atol=1e-9 * rb.road_mass
    )
    np.testing.assert_allclose(
        V.T @ rb.stiffness_matrix @ V,
        np.diag(rb.road_mass * rb.omega2),
        rtol=1e-8,
        atol=1e-6 * np.max(rb.omega2) * rb.road_mass,
    )


def test_moments_use_each_slabs_own_rigidity() -> None:
    """k = 0 and slabs of different thickness: each slab's moment is its own basis's (its D)."""
    s1, s2 = slab(5.0, h=0.20), slab(5.0, h=0.30)
    rb = road(0.0, (s1, s2))
    ld = [Load(5e4, 2.5, 1.8), Load(5e4, 7.51, 1.8)]
    q = rb.static_response(ld)
    for i, s in enumerate((s1, s2)):
        b = FreeEdgeBasis(s.plate, s.foundation, 10, 8)
        qi = b.static_response(Load(5e4, 2.5, 1.8))
        x0 = rb.road.starts[i]
        assert float(rb.moments(q, x0 + 2.4, 1.8)[0]) == pytest.approx(
            float(b.moments(qi, 2.4, 1.8)[0]), rel=1e-6
        )


def test_joint_damping_is_symmetric_and_zero_without_dashpots() -> None:
    assert not road(1e8).joint_damping.any()
    C = road(1e8, damping=2e4).joint_damping
    np.testing.assert_allclose(C, C.T, atol=1e-12 * np.abs(C).max())
    assert np.all(np.linalg.eigvalsh(C) > -1e-9 * np.abs(C).max())


def test_faulting_is_recorded_per_joint() -> None:
    r = Road((slab(), slab(), slab()), (Joint(1e8, fault_m=0.003), Joint(1e8)), (0.01, 0.01))
    assert r.faults == (0.003, 0.0)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (
            lambda: Road(
                (slab(), RoadSlab(Plate(5.0, 4.0, H, E, NU, RHO), Foundation(K), (10, 8))),
                (Joint(),),
                (0.01,),
            ),
            "widths",
        ),
        (lambda: Road((slab(), slab()), (Joint(),), (-0.01,)), "gaps"),
        (lambda: Joint(-1.0), "Joint.k"),
        (lambda: Dowels(0.032, 5.0).positions(LY), "wider than the slab"),
    ],
)
def test_bad_roads_are_refused(make: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make()  # type: ignore[operator]


def test_interval_tables_have_nodes_on_the_faces_and_are_the_shapes() -> None:
    rb = road(0.3 * K * ELL)
    tables = rb.interval_tables(1.0, 0.01)
    assert len(tables) == 2
    for (lo, hi), (x, phi, dphi) in zip(rb.road.intervals, tables, strict=True):
        assert x[0] == lo and x[-1] == pytest.approx(hi, abs=1e-12) and np.diff(x).max() <= 0.01 + 1e-12
        np.testing.assert_allclose(phi[:, 1:-1], rb.shapes_at(x[1:-1], 1.0), rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(dphi[:, 1:-1], rb.path_table(1.0, x[1:-1])[1], rtol=1e-8, atol=1e-9)
    # The approach face's table is slab 2's one-sided limit, not the gap's zero.
    assert np.abs(tables[1][1][:, 0]).max() > 0.1


def test_face_deflections_shear_and_dowel_forces_balance_the_load_on_the_unloaded_slab() -> None:
    """With the load on slab 1 only, slab 2 carries on its foundation exactly what the joint passes:
    ∫ k·Δ dy + Σ dowel forces = ∫∫ K·w dA over slab 2 (its rigid-body heave mode's equilibrium;
    Winkler foundation, no Pasternak layer)."""
    d = Dowels(0.032, 0.3)
    rb = road(0.5 * K * ELL, dowels=d)
    x1 = rb.road.intervals[0][1]
    q = rb.static_response(Load(5e4, x1 - 0.1, 1.2))
    wa, wl = rb.face_deflections(q, 0, np.array([1.2]))
    assert float(wl[0] / wa[0]) == pytest.approx(static_lte(rb, 0, 1.2, Load(5e4, x1 - 0.1, 1.2)), rel=1e-12)
    t, w = np.polynomial.legendre.leggauss(80)
    y = 0.5 * LY * (t + 1.0)
    passed = float(np.sum(0.5 * LY * w * rb.joint_shear(q, 0, y))) + float(np.sum(rb.dowel_forces(q, 0)))
    # ∫∫ K·w over slab 2 by Gauss–Legendre in x and y.
    x2, lx2 = rb.road.intervals[1][0], 4.5
    tx, wx = np.polynomial.legendre.leggauss(60)
    X, Y = np.meshgrid(x2 + 0.5 * lx2 * (tx + 1.0), y, indexing="ij")
    carried = K * float(np.sum(np.outer(0.5 * lx2 * wx, 0.5 * LY * w) * rb.deflection(q, X, Y)))
    assert passed == pytest.approx(carried, rel=1e-6)
    assert 0.1 * 5e4 < passed < 5e4


def test_max_modes_keeps_the_lowest_road_modes() -> None:
    s = (slab(5.0), slab(4.5))
    full = road(0.3 * K * ELL, s)
    cut = RoadBasis(Road(s, (Joint(0.3 * K * ELL),), (0.01,)), max_modes=40)
    assert cut.n_modes == 40
    np.testing.assert_allclose(cut.omega2, full.omega2[:40], rtol=1e-12)
