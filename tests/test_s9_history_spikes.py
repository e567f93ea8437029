"""Single-sample spikes in a road's tyre forces at the segment end where a patch's rear edge leaves a
slab (issue s9): the end node of the joint interval's table lost the leaving slab's term.

The tables of a loaded interval (``CoupledSystem.interval_table``) hold, at both end nodes, the limit
from inside the interval. At the end of a joint interval the patch's rear edge sits on the approach
slab's face, ξ − a = lx; in road coordinates made local, ξ − x0 − a came out an ulp past lx on the
bundled road's fourth joint (20.272798623882487 − 15.03 − 0.24279862388248658 = 5.000000000000001),
so the face counted as off the slab: the node's slope ∂φ̄/∂ξ lacked −φ(lx)/a, the right limit's value.
The kernels read it at the segment's last grid point (its observation and the last step's end stage):
the left limit of the axle load at that segment end took the value of the 0.45 ms in which the rear
edge is over the gap (rigid ground, 0 deflection, docs/model.md), 16 N off the segment's trend.
Which ends round off depends on the lengths: none of the bundled road's on 1, 2 or 3 slabs (one slab
has none), one on 5, eight on 20; hence the 5-slab road here, the fewest slabs that show it.
"""

from __future__ import annotations

import numpy as np
import pytest

from pavedyn.io.case import load_case
from pavedyn.study import run_passage

KMH = 80.0


def _road(slabs: int):  # type: ignore[no-untyped-def]
    """The bundled road (patches, dowelled free-edge slabs) with ``slabs`` slabs of [6, 4] modes and
    ζ = 0.05 (the case the spike was found in, with fewer modes: the table's ends do not depend on them)."""
    return load_case("road").with_values({"road.slabs": slabs, "slab.modes": [6, 4], "slab.zeta": 0.05})


@pytest.fixture(scope="module")
def road5():  # type: ignore[no-untyped-def]
    case = _road(5)
    return case.system(), case.study()


def _end_slopes(phi: np.ndarray, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """∂φ̄/∂ξ at the first and last node from the table's own means, one-sided from inside the interval
    (second order, error O(dx²·φ̄''')): the limits the end nodes must hold."""
    start = -(3.0 * phi[:, 0] - 4.0 * phi[:, 1] + phi[:, 2]) / (2.0 * dx)
    end = (3.0 * phi[:, -1] - 4.0 * phi[:, -2] + phi[:, -3]) / (2.0 * dx)
    return start, end


@pytest.mark.parametrize("slabs", [5, 20])
def test_interval_tables_hold_the_inside_limits_at_both_ends(slabs: int) -> None:
    """Every loaded interval of the road: the tabulated slope at each end node equals the one-sided
    derivative of the tabulated mean from inside the interval. Measured on 5 slabs: ≤ 1.5e-6 of the
    table's largest slope at every end of every interval (the finite difference's own error), except,
    before the fix, the end of interval 7 (the fourth joint's): 0.67; on 20 slabs the ends of eight
    joint intervals came out an ulp past a face."""
    system = _road(slabs).system()
    paths = system.contact_paths[0]
    for k, (lo, hi) in enumerate(system.loaded):
        phi, dphi = system.interval_table(k, paths)
        dx = (hi - lo) / (phi.shape[1] - 1)
        start, end = _end_slopes(phi, dx)
        scale = np.abs(dphi).max()
        assert np.abs(start - dphi[:, 0]).max() / scale < 1e-4, (k, "start")
        assert np.abs(end - dphi[:, -1]).max() / scale < 1e-4, (k, "end")


def _rear_leaves(system, kmh: float) -> tuple[float, int]:  # type: ignore[no-untyped-def]
    """The segment end at which the last axle's patch leaves the last joint interval (its rear edge
    leaves slab n − 1's face) and that axle's index."""
    sched = system.schedule(kmh / 3.6)
    joint = len(system.loaded) - 2  # the last joint's interval: the patch spans it, loading both slabs
    assert len(system.interval_slabs(joint)) == 2
    j = sched.intervals.shape[1] - 1
    s = int(np.flatnonzero((sched.intervals[:-1, j] == joint) & (sched.intervals[1:, j] == joint + 1))[0])
    return float(sched.breaks[s + 1]), j


def _extrapolated(t: np.ndarray, F: np.ndarray, k: int) -> float:
    """F at t[k] by the cubic through the four samples before it (in one smooth segment)."""
    return float(np.polyval(np.polyfit(t[k - 4 : k] - t[k], F[k - 4 : k], 3), 0.0))


def test_history_has_no_spike_before_the_rear_edge_leaves_a_slab(road5) -> None:  # type: ignore[no-untyped-def]
    """The resampled history (``PassageResult.F``, every output_dt) at the last output instant before
    that segment end lies on the cubic through the four before it, within 3 N (0.11 % of the axle's
    range, 2.67 kN); measured before the fix: 14.3 N off (the single-sample spike), after: 1.25 N (the
    cubic's own error on this history: the raw left limit is 2.3 N off the cubic through the four grid
    points before it)."""
    system, spec = road5
    at, j = _rear_leaves(system, KMH)
    res = run_passage(system, spec, spec.variants[0], KMH)
    k = int(np.searchsorted(res.t, at)) - 1  # the output instant just before the segment end
    assert 0.0 < at - res.t[k] < spec.output_dt
    F = res.F[:, j]
    off = abs(F[k] - _extrapolated(res.t, F, k))
    assert off < 3.0, off
