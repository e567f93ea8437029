"""Issue 12 pt 5: fields and the peak stress map over a road of slabs (StudyResult.field and
peak_stress_map over a RoadBasis; pavedyn.fields.road_*; docs/road.md "Fields and the stress map").

Each slab's field is its own model's (its own modal coordinates and stress model with the joints'
terms, split by pavedyn.stresses.road_slab_terms, as for ``sigma_max_MPa_s<s>``). Verification: the
map's maximum over each slab against that slab's summary column; a road of one slab against the one
slab (the same states, and a case without [road]); with k = 0 each slab's field against the isolated
slab run through the one-slab code; the deflection field at the wheel against the kernels' w_wheel;
symmetry about the centre line under a load on it; and the figure files of ``pavedyn run``.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from click.testing import CliRunner

from pavedyn.cli import main
from pavedyn.coupling import CoupledSystem
from pavedyn.fields import PassageStates, road_deflection_field, road_grid, road_peak_stress_map
from pavedyn.integrators import integrate_modal
from pavedyn.io.case import case_from_dict, load_case
from pavedyn.results import StudyResult
from pavedyn.slab import Foundation, FreeEdgeBasis, Plate
from pavedyn.slab.joints import Dowels, Joint
from pavedyn.slab.road import Road, RoadBasis, RoadSlab
from pavedyn.stresses import RoadStressModel, StressModel, StressOptions
from pavedyn.study import StudySpec, run_study
from pavedyn.vehicles import QuarterCarParams, moving_force, quarter_car

PLATE = Plate(5.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
FOUNDATION = Foundation(171.8e6)
SLAB = RoadSlab(PLATE, FOUNDATION, (8, 6))
GAP = 0.01
FORCE = moving_force([5e4], [0.0]).assemble()
QUARTER = quarter_car(QuarterCarParams(4000.0, 500.0, 3e5, 1e4, 1.6e6, 1e3)).assemble()
DOWELS = Dowels(0.032, 0.3, 200e9, 4.07e11)  # the bundled road's: 32 mm bars at 0.3 m
PATCH = (0.25, 0.25)
Y = 1.2
SPEED = 72.0  # km/h, 20 m/s
SPEC = StudySpec(
    (SPEED,), dt=2.5e-4, integrator="modal", stresses=StressOptions(patch=PATCH, static_functions=(40, 30))
)

SUMMARY_INSTANT = 1e-3
"""How far a slab's map may exceed its ``sigma_max_MPa_s<s>``: the summary searches the slab at two
instants (of the largest stress under a wheel and at the transverse edges), the map at every stored one
(tests/test_fields.py's bound, the same search)."""


def _road(n: int, joint: Joint) -> RoadBasis:
    return RoadBasis(Road((SLAB,) * n, (joint,) * (n - 1), (GAP,) * (n - 1)))


@pytest.fixture(scope="module")
def dowelled() -> StudyResult:
    """A quarter car on its tyre patch at 72 km/h over three dowelled slabs, path y = 1.2 m."""
    return run_study(CoupledSystem(QUARTER, _road(3, Joint(0.0, DOWELS)), Y, PATCH), SPEC)


def test_each_slabs_map_maximum_is_its_sigma_max_column(dowelled: StudyResult) -> None:
    """On lines through each slab's summary point (x_sigma_max_m_s<s>, y_sigma_max_m_s<s>) the map
    holds that slab's sigma_max_MPa_s<s> (the summary's instant is among the map's: 1e-9) and exceeds
    it nowhere on the slab by more than SUMMARY_INSTANT; on the default 5 cm grid each slab's maximum
    lies within 1 % below (measured 0.67 % on slab 2, whose summary point is 1.9 cm off the wheel
    path: the grid's resolution) and SUMMARY_INSTANT above; the whole map's maximum is the largest
    slab's, sigma_max_MPa, on that slab."""
    p = dowelled.passages[0]
    model = dowelled.stress_model
    assert isinstance(model, RoadStressModel) and p.states is not None
    road = model.basis.road
    lines = road_grid(road, (41, 31), model.slabs[0].paths)
    local = list(lines.local)
    ys = [lines.y]
    for s in range(3):
        x_loc = p.summary[f"x_sigma_max_m_s{s + 1}"] - road.starts[s]
        local[s] = np.unique(np.append(local[s], np.clip(x_loc, 0.0, PLATE.lx)))
        ys.append([p.summary[f"y_sigma_max_m_s{s + 1}"]])
    fine = replace(lines, local=tuple(local), y=np.unique(np.concatenate(ys)))
    peak, _ = road_peak_stress_map(model, p.states, fine)
    slab, x, y = fine.slab, fine.x, fine.y
    for s in range(1, 4):
        want = p.summary[f"sigma_max_MPa_s{s}"] * 1e6
        i = np.flatnonzero((slab == s) & np.isclose(x, p.summary[f"x_sigma_max_m_s{s}"], atol=1e-12))
        j = np.flatnonzero(y == p.summary[f"y_sigma_max_m_s{s}"])
        assert i.size == 1 and j.size == 1
        at = peak[i[0], j[0]]
        assert want * (1.0 - 1e-9) <= at <= want * (1.0 + SUMMARY_INSTANT), (s, at, want)
        assert np.max(peak[slab == s]) <= want * (1.0 + SUMMARY_INSTANT)
    default = dowelled.peak_stress_map()
    assert default.attrs["slab_starts_m"] == [0.0, 5.01, 10.02] and default.attrs["joints_m"] == [
        5.005,
        10.015,
    ]
    assert default.attrs["lx_m"] == pytest.approx(15.02) and default.attrs["paths_m"] == [Y]
    assert np.isnan(default.values[default["slab"].values == 0]).all()
    for s in range(1, 4):
        want = p.summary[f"sigma_max_MPa_s{s}"] * 1e6
        got = float(default.where(default["slab"] == s).max())
        assert want * (1.0 - 0.01) <= got <= want * (1.0 + SUMMARY_INSTANT), (s, got / want - 1.0)
    best = int(np.argmax([p.summary[f"sigma_max_MPa_s{s}"] for s in range(1, 4)])) + 1
    i_max = int(np.nanargmax(default.values)) // default.shape[1]
    assert int(default["slab"].values[i_max]) == best
    whole = float(default.max())
    assert whole == pytest.approx(p.summary["sigma_max_MPa"] * 1e6, rel=0.01)


def test_the_wheels_deflection_field_is_the_kernels_w_wheel() -> None:
    """The deflection field under the wheel equals the kernels' w_wheel at every fifth stored state with
    the patch wholly on a slab and 1 mm or more from its faces, every slab in turn. With a contact
    patch w_wheel is the deflection's mean over the patch (docs/case-files.md; the kernels' tables of
    patch-averaged shapes), so the field is averaged over the a × b patch here (24 × 24 Gauss–Legendre
    points, each slab's own basis at its own coordinates): 1e-12 of the largest w_wheel (measured
    7e-14; with the patch's edge at a face, where the kernels switch tables at a segment end, 1.3e-6).
    The passage is the study's (the same integrator, observations every step and states every
    output_dt; RawPassage.at_q: the observations at the stored states, which the histories resample)."""
    system = CoupledSystem(QUARTER, _road(3, Joint(0.0, DOWELS)), Y, PATCH)
    basis = system.basis
    assert isinstance(basis, RoadBasis)
    raw = integrate_modal(system, SPEED / 3.6, None, SPEC.dt, store_q=True, q_dt_out=SPEC.output_dt)
    at_q = raw.at_q()
    assert at_q.q is not None and at_q.w_wheel is not None
    x = at_q.schedule.positions(at_q.t, system.vehicle.offsets)[:, 0]
    top = np.abs(at_q.w_wheel).max()
    assert top > 1e-4
    lines = road_grid(basis.road, (2, 2))
    g, wg = np.polynomial.legendre.leggauss(24)
    half = 0.5 * PATCH[0]
    seen = set()
    for i in range(0, at_q.t.size, 5):
        s = int(basis.road.slab_at(x[i] - half - 1e-3))
        if s < 0 or s != int(basis.road.slab_at(x[i] + half + 1e-3)):
            continue  # the patch off the road, over a joint or its edge at a face
        local = [np.array([0.0]) for _ in lines.local]
        local[s] = x[i] - basis.road.starts[s] + half * g
        at = replace(lines, local=tuple(local), y=Y + 0.5 * PATCH[1] * g)
        w = road_deflection_field(basis, at_q.q[i], at)[at.slab == s + 1]
        mean = float(wg @ w @ wg) / 4.0
        assert abs(mean - at_q.w_wheel[i, 0]) <= 1e-12 * top, (i, s, mean, at_q.w_wheel[i, 0])
        seen.add(s)
    assert seen == {0, 1, 2}


def _as_one_slab(result: StudyResult) -> StudyResult:
    """The road-of-one-slab result as a one-slab result: its slab's basis and stress model, the states
    in the slab's own coordinates (p = V·q)."""
    basis = result.basis
    model = result.stress_model
    assert isinstance(basis, RoadBasis) and isinstance(model, RoadStressModel)
    V = basis.vectors
    passages = []
    for p in result.passages:
        st = p.states
        assert st is not None and st.q_static is not None
        mine = PassageStates(st.t, st.q @ V.T, st.P, st.x, st.q_static @ V.T)
        passages.append(replace(p, states=mine))
    return replace(result, passages=tuple(passages), basis=basis.slab_bases[0], stress_model=model.slabs[0])


def test_a_road_of_one_slab_gives_the_one_slab_field_and_map() -> None:
    """A road of one slab through the road's fields against the one-slab fields of the same states in
    the slab's own coordinates (StudyResult of the slab's FreeEdgeBasis and StressModel): w and σ at
    an instant and the peak map, 1e-12 of the largest; the same lines x, y."""
    result = run_study(CoupledSystem(QUARTER, _road(1, Joint()), Y, PATCH), SPEC)
    one = _as_one_slab(result)
    assert isinstance(one.stress_model, StressModel)
    for quantity in ("w", "sigma"):
        a = result.field("rest", SPEED, 0.12, quantity)
        b = one.field("rest", SPEED, 0.12, quantity)
        assert a.shape == b.shape and "slab" in a.coords and "slab" not in b.coords
        np.testing.assert_array_equal(a["x"].values, b["x"].values)
        np.testing.assert_array_equal(a["y"].values, b["y"].values)
        top = np.abs(b.values).max()
        assert top > 0.0
        assert np.abs(a.values - b.values).max() <= 1e-12 * top, quantity
    a, b = result.peak_stress_map(), one.peak_stress_map()
    np.testing.assert_array_equal(a["y"].values, b["y"].values)
    assert np.abs(a.values - b.values).max() <= 1e-12 * b.values.max()
    np.testing.assert_array_equal(a["t_peak"].values, b["t_peak"].values)
    assert a.attrs["lx_m"] == b.attrs["lx_m"] == 5.0


def _road_case(**road: object) -> dict:
    data = copy.deepcopy(load_case("road").resolved)
    data["slab"]["modes"] = [6, 4]
    data["study"]["speeds_kmh"] = [60.0]
    data["study"]["variants"] = data["study"]["variants"][:1]
    data["road"].update(road)
    data.setdefault("output", {}).update(stresses=True, static_functions=[40, 30])
    return data


def test_a_road_of_one_slab_in_a_case_gives_the_slab_cases_field_and_map() -> None:
    """``[road] slabs = 1`` against the same case without [road] (its modes are the slab's up to sign
    and order, and the passages agree within 1e-9: tests/test_road_passage_core.py): the σ field at an
    instant and the peak map within 1e-8 of the largest (the two integrations' difference)."""
    one = _road_case(slabs=1)
    plain = copy.deepcopy(one)
    del plain["road"]
    a = case_from_dict(one, "road1").run()
    b = case_from_dict(plain, "slab").run()
    assert isinstance(a.stress_model, RoadStressModel) and isinstance(b.stress_model, StressModel)
    fa, fb = a.field("a", 60.0, 0.2, "sigma"), b.field("a", 60.0, 0.2, "sigma")
    np.testing.assert_array_equal(fa["x"].values, fb["x"].values)
    assert np.abs(fa.values - fb.values).max() <= 1e-8 * np.abs(fb.values).max()
    ma, mb = a.peak_stress_map(), b.peak_stress_map()
    np.testing.assert_array_equal(ma["y"].values, mb["y"].values)
    assert np.abs(ma.values - mb.values).max() <= 1e-8 * mb.values.max()


def test_isolated_slabs_fields_are_each_slabs_own_one_slab_fields() -> None:
    """k = 0 (no dowels, no interlock): each slab's w and σ fields of the road equal those of the slab
    alone run as a one-slab case (FreeEdgeBasis and its own stress model: the one-slab code), slab 1
    with a rigid exit over the rest of the road and slab 2 after a rigid approach of x₂ = 5.01 m, at a
    stored instant of both with the load on that slab: 1e-9 of the largest. A moving 50 kN force on its
    path (point contact) as in tests/test_road_passage_core.py: the load is the same in both and the
    segments holding the instants have the same ends, so the steps are the same (a vehicle would reach
    slab 2 in another state after a rigid approach than after slab 1, and the road's extra segment
    ends move its steps: a quarter car differs by 3e-5 on slab 1, the modal integrator's step error)."""
    system = CoupledSystem(FORCE, _road(2, Joint(0.0)), Y)
    result = run_study(system, SPEC)
    st = result.passages[0].states
    assert st is not None
    x2 = 5.0 + GAP
    basis = FreeEdgeBasis(PLATE, FOUNDATION, 8, 6)
    for s, approach, exit, at_x in ((1, 0.0, GAP + 5.0, 2.3), (2, x2, 0.0, x2 + 2.9)):
        alone = run_study(CoupledSystem(FORCE, basis, Y, None, approach, exit), SPEC)
        other = alone.passages[0].states
        assert other is not None
        t = st.t[int(np.argmin(np.abs(st.x[:, 0] - at_x)))]
        assert np.min(np.abs(other.t - t)) < 1e-12  # stored by both
        for quantity in ("w", "sigma"):
            road_field = result.field("rest", SPEED, t, quantity)
            mine = road_field.where(road_field["slab"] == s, drop=True)
            own = alone.field("rest", SPEED, t, quantity)
            assert mine.attrs["t_s"] == pytest.approx(own.attrs["t_s"], abs=1e-12)
            np.testing.assert_allclose(mine["x"].values - (s - 1) * x2, own["x"].values, atol=1e-12)
            top = np.abs(own.values).max()
            assert top > (1e-5 if quantity == "w" else 1e5)
            assert np.abs(mine.values - own.values).max() <= 1e-9 * top, (s, quantity)


def test_a_load_on_the_centre_line_gives_a_symmetric_map() -> None:
    """Two equal dowelled slabs (the dowels centred across the lane), the wheel on the centre line
    y = ly/2: the peak map (41 × 31 lines a slab, symmetric about it) and the fields at an instant are
    symmetric about it, 1e-9 of the largest; the same road with the wheel at y = 1.2 m is not (its map
    on the same lines), so the check can fail."""
    road = _road(2, Joint(0.0, DOWELS))
    result = run_study(CoupledSystem(QUARTER, road, 0.5 * PLATE.ly, PATCH), SPEC)
    peak = result.peak_stress_map(grid=(41, 31))
    y = peak["y"].values
    assert y.size == 31 and np.abs(y + y[::-1] - PLATE.ly).max() < 1e-12 and 0.5 * PLATE.ly in y
    v = peak.values
    assert np.nanmax(np.abs(v - v[:, ::-1])) <= 1e-9 * np.nanmax(v)
    for quantity in ("w", "sigma"):
        f = result.field("rest", SPEED, 0.26, quantity).values  # the wheel near the joint
        assert np.nanmax(np.abs(f - f[:, ::-1])) <= 1e-9 * np.nanmax(np.abs(f)), quantity
    off = run_study(CoupledSystem(QUARTER, road, Y, PATCH), SPEC)
    states, model = off.passages[0].states, off.stress_model
    assert states is not None and isinstance(model, RoadStressModel)
    w, _ = road_peak_stress_map(model, states, road_grid(road.road, (41, 31), [0.5 * PLATE.ly]))
    assert np.nanmax(np.abs(w - w[:, ::-1])) > 0.1 * np.nanmax(w)


def test_pavedyn_run_of_a_road_with_stresses_writes_the_road_stress_map(tmp_path: Path) -> None:
    """``pavedyn run`` of the bundled road cut to two slabs ([6, 4], 40 × 30 reference, one speed) with
    stresses: figures/stress_map_<variant>_<speed>kmh.png and .svg, shown in report.html with its
    caption naming the slab of the largest stress, which is the summary's."""
    data = _road_case(slabs=2)
    path = tmp_path / "road2.toml"
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "-q"])
    assert r.exit_code == 0, r.output
    png, svg = out / "figures" / "stress_map_a_60kmh.png", out / "figures" / "stress_map_a_60kmh.svg"
    assert png.read_bytes()[:4] == b"\x89PNG" and svg.read_text(encoding="utf-8").lstrip().startswith("<?xml")
    report = (out / "report.html").read_text(encoding="utf-8")
    assert "<code>figures/stress_map_a_60kmh.png</code>" in report
    import pandas as pd

    summary = pd.read_csv(out / "summary.csv")
    best = int(np.argmax(summary[["sigma_max_MPa_s1", "sigma_max_MPa_s2"]].to_numpy()[0])) + 1
    assert f"on slab {best} at x = " in report
