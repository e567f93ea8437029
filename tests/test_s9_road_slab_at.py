"""A point on a slab's end belongs to that slab, also where the road's sums of lengths round past it
(pavedyn.slab.road: Road.slab_at, RoadBasis.modal_force).

A slab's interval is [x_i, x_i + lx_i] with x_i summed from the lengths and gaps before it, so for a
later slab x_end − x_start can round to one ulp more than lx_i, and a user's own sum of the same lengths
in another order can round one ulp past x_end. Before the fix a point force there was dropped: slab_at
put the user's point in the gap, and the slab's basis refused the local x = lx_i + 1 ulp.
"""

from __future__ import annotations

import numpy as np
import pytest

from pavedyn.slab import Foundation, Plate
from pavedyn.slab.joints import Joint
from pavedyn.slab.loads import Load
from pavedyn.slab.plate import radius_of_relative_stiffness
from pavedyn.slab.road import Road, RoadBasis, RoadSlab, static_lte

E, H, NU, RHO, K = 37.5e9, 0.24, 0.2, 2500.0, 171.8e6  # the paper's slab and foundation
LY, Y, FORCE = 3.75, 1.0, 5e4


def _road(gap: float, *lengths: float) -> RoadBasis:
    """Slabs of the lengths [m] in a row, joined at k/(Kℓ) = 1 across gaps of ``gap`` [m], [6, 4]
    functions each."""
    slabs = tuple(RoadSlab(Plate(lx, LY, H, E, NU, RHO), Foundation(K), (6, 4)) for lx in lengths)
    ell = radius_of_relative_stiffness(slabs[0].plate, slabs[0].foundation)
    n = len(slabs) - 1
    return RoadBasis(Road(slabs, (Joint(K * ell),) * n, (gap,) * n))


def _on_slab(rb: RoadBasis, i: int, x_local: float) -> np.ndarray:
    """The road's generalised forces of FORCE at local x on slab i alone: the slab's own f through the
    road's eigenvectors (the definition RoadBasis.modal_force applies slab by slab)."""
    V = rb.vectors[rb.offsets[i] : rb.offsets[i + 1]]
    return np.asarray(V.T @ rb.slab_bases[i].modal_force(Load(FORCE, x_local, Y)))


def test_a_point_force_on_the_end_of_a_later_slab_loads_that_slab() -> None:
    """5 m, 12 mm, 4.5 m: the second slab's x_end − x_start is 4.500000000000001, one ulp more than its
    lx; a force at x_end loads it as a force at its local lx does (to round-off, 1e-12 of the largest)."""
    rb = _road(0.012, 5.0, 4.5)
    lo, hi = rb.road.intervals[1]
    assert hi - lo > 4.5  # the rounding this test is about
    want = _on_slab(rb, 1, 4.5)
    assert np.abs(want).max() > 0.1 * FORCE
    got = rb.modal_force(Load(FORCE, hi, Y))
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(want).max())


def test_a_slabs_end_summed_another_way_is_on_the_slab_not_in_the_gap() -> None:
    """4.7 m, 12 mm, 4.7 m: (4.7 + 4.7) + 0.012 = 9.412 is one ulp past the interval's end,
    9.411999999999999; the point is on slab 1 and the force at it loads slab 1's end."""
    rb = _road(0.012, 4.7, 4.7)
    x = (4.7 + 4.7) + 0.012
    assert x > rb.road.intervals[1][1]  # the rounding this test is about
    assert rb.road.slab_at([x]).tolist() == [1]
    want = _on_slab(rb, 1, 4.7)
    np.testing.assert_allclose(
        rb.modal_force(Load(FORCE, x, Y)), want, rtol=0, atol=1e-12 * np.abs(want).max()
    )


def test_slab_at_still_tells_the_gaps_and_the_road_s_ends() -> None:
    """Rounding is all the slabs gain: a nanometre into a gap or off the road is still −1, the faces
    and a point one ulp before the road's start are on their slab."""
    road = _road(0.012, 5.0, 4.5).road
    (_, hi0), (lo1, hi1) = road.intervals
    points = [
        -1e-9,
        np.nextafter(0.0, -1.0),
        0.0,
        hi0,
        hi0 + 1e-9,
        0.5 * (hi0 + lo1),
        lo1 - 1e-9,
        np.nextafter(lo1, 0.0),
        lo1,
        hi1,
        np.nextafter(hi1, 20.0),
        hi1 + 1e-9,
    ]
    assert road.slab_at(points).tolist() == [-1, 0, 0, 0, -1, -1, -1, 1, 1, 1, 1, -1]


def test_the_static_lte_of_a_later_joint_with_the_wheel_on_its_face() -> None:
    """5 m, 4.5 m, 5 m slabs, 12 mm gaps: the second joint's static LTE under a wheel exactly at the
    end of slab 1 (where x_end − x_start rounds past lx) and a nanometre inside it (road_outputs' load
    until this fix): the same to 1e-6 (the shapes' slope over 1 nm), and a transfer between 0 and 1."""
    rb = _road(0.012, 5.0, 4.5, 5.0)
    lo, hi = rb.road.intervals[1]
    assert hi - lo > 4.5
    at = static_lte(rb, 1, Y, Load(FORCE, hi, Y))
    inside = static_lte(rb, 1, Y, Load(FORCE, hi - 1e-9, Y))
    assert 0.1 < inside < 1.0
    assert at == pytest.approx(inside, rel=1e-6)
