"""``sigma_max_MPa`` is the largest bottom-fibre stress over the slab and the whole passage, also when it
comes at another instant than the largest stress under a wheel (pavedyn.stresses.passage_stresses).

With point contact in the dynamics (the stresses on their tyre patches) a free slab's largest stress can
come at a transverse edge while a wheel rolls on or off it: the wheel about 0.14 m in, the edge point on
its path, an instant at which the stress under the wheel is not the passage's largest. The summary,
searched at the largest under-wheel instant only, missed it by 2.3 % (the first slab's free edge) and
4.1 % (the second slab's approach face) on the road below (docs/road.md, "Fields and the stress map";
docs/scripts/road_stress_map_vs_summary.py); it now searches the instant of the largest stress at the
edge points too (StressModel.edge_points). The independent value is the peak stress map, which
evaluates every stored state on 5 cm lines (pavedyn.fields): no slab's map may exceed its summary by
more than the map's own interpolation in the reference tables (SUMMARY_INSTANT, the bound of
tests/test_s9_road_fields.py and tests/test_fields.py).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pavedyn.coupling import CoupledSystem
from pavedyn.results import StudyResult
from pavedyn.slab import Foundation, FreeEdgeBasis, Plate
from pavedyn.slab.joints import Dowels, Joint
from pavedyn.slab.road import Road, RoadBasis, RoadSlab
from pavedyn.stresses import StressOptions
from pavedyn.study import StudySpec, run_study
from pavedyn.vehicles import QuarterCarParams, quarter_car

PLATE = Plate(5.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
FOUNDATION = Foundation(171.8e6)
QUARTER = quarter_car(QuarterCarParams(4000.0, 500.0, 3e5, 1e4, 1.6e6, 1e3)).assemble()
DOWELS = Dowels(0.032, 0.3, 200e9, 4.07e11)  # the bundled road's: 32 mm bars at 0.3 m
SPEC = StudySpec(
    (72.0,),
    dt=2.5e-4,
    integrator="modal",
    stresses=StressOptions(patch=(0.25, 0.25), static_functions=(40, 30)),
)
SUMMARY_INSTANT = 1e-3


@pytest.fixture(scope="module")
def road_point() -> StudyResult:
    """A quarter car with point contact at 72 km/h over three dowelled slabs, path y = 1.2 m."""
    road = Road((RoadSlab(PLATE, FOUNDATION, (8, 6)),) * 3, (Joint(0.0, DOWELS),) * 2, (0.01,) * 2)
    return run_study(CoupledSystem(QUARTER, RoadBasis(road), 1.2), SPEC)


def test_no_slabs_map_exceeds_its_summary_with_point_contact(road_point: StudyResult) -> None:
    """Every slab's map maximum lies at or below its sigma_max_MPa_s<s> (to SUMMARY_INSTANT) and within
    1 % of it (the 5 cm lines' resolution); before the edge instant was searched, slabs 1 and 2 failed
    the first bound by 2.3 % and 4.1 %."""
    p = road_point.passages[0]
    peak = road_point.peak_stress_map()
    for s in range(1, 4):
        want = p.summary[f"sigma_max_MPa_s{s}"] * 1e6
        got = float(peak.where(peak["slab"] == s).max())
        assert want * (1.0 - 0.01) <= got <= want * (1.0 + SUMMARY_INSTANT), (s, got / want - 1.0)


def test_one_free_slab_with_point_contact() -> None:
    """The same on one free slab (the one-slab path, no [road]) at 120 km/h: its map's maximum at or
    below sigma_max_MPa (to SUMMARY_INSTANT) and within 1 %; the under-wheel instant alone gave a
    summary 3.3 % below the map (the peak at the leave edge x = lx as the wheel rolls off)."""
    spec = replace(SPEC, speeds_kmh=(120.0,))
    result = run_study(CoupledSystem(QUARTER, FreeEdgeBasis(PLATE, FOUNDATION, 8, 6), 1.2), spec)
    assert result.passages[0].summary["x_sigma_max_m"] == pytest.approx(PLATE.lx, abs=1e-12)
    want = result.passages[0].summary["sigma_max_MPa"] * 1e6
    got = float(np.nanmax(result.peak_stress_map().values))
    assert want * (1.0 - 0.01) <= got <= want * (1.0 + SUMMARY_INSTANT), got / want - 1.0
