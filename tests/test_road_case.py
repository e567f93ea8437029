"""[road] in the case file: the bundled case, the road it builds, and bad input (exit 2, key and value)."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from click.testing import CliRunner

from pavedyn.cli import main
from pavedyn.io.case import CaseError, case_from_dict, load_case
from pavedyn.io.road import build_road


def _road_case() -> dict[str, Any]:
    return copy.deepcopy(load_case("road").resolved)


def _problems(data: dict[str, Any]) -> str:
    with pytest.raises(CaseError) as info:
        case_from_dict(data, "bad")
    return str(info.value)


def test_the_bundled_road_validates_and_builds_five_dowelled_slabs() -> None:
    case = load_case("road")
    built = build_road(case.model)
    assert built is not None
    road, basis = built
    assert len(road.slabs) == 5 and len(road.joints) == 4
    assert road.intervals[1] == pytest.approx((5.01, 10.01))
    d = road.joints[0].dowels
    assert d is not None and d.diameter == 0.032 and d.spacing == 0.3
    assert len(d.positions(road.width)) == 12
    assert all(s.plate.h == 0.24 and s.modes == (16, 10) for s in road.slabs)
    assert basis.road is road


def test_without_road_a_case_is_one_slab_as_before() -> None:
    assert load_case("paper").model.road is None
    assert build_road(load_case("paper").model) is None


def test_road_slabs_override_slab_keys_and_the_foundation() -> None:
    data = _road_case()
    data["road"]["slabs"] = [{"lx": 4.5}, {"lx": 6.0, "h": 0.26, "K": 1.0e8, "Gp": 1.0e7}]
    road, _ = build_road(case_from_dict(data, "two").model)  # type: ignore[misc]
    assert [s.plate.lx for s in road.slabs] == [4.5, 6.0]
    assert road.slabs[1].plate.h == 0.26 and road.slabs[1].foundation.K == 1.0e8
    assert road.slabs[1].foundation.Gp == 1.0e7 and road.slabs[0].foundation.K == 171.8e6


def test_per_joint_tables() -> None:
    data = _road_case()
    data["road"]["slabs"] = 3
    data["road"]["joints"] = [{"k": 1.0e8, "fault_m": 0.004}, {"k": 2.0e8, "damping": 2e3}]
    road, _ = build_road(case_from_dict(data, "joints").model)  # type: ignore[misc]
    assert [j.k for j in road.joints] == [1.0e8, 2.0e8]
    assert road.faults == (0.004, 0.0) and road.joints[1].damping == 2e3


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (lambda d: d["road"].update(gap_m=-0.01), "road.gap_m = -0.01"),
        (lambda d: d["road"]["joints"].update(k=-5.0), "road.joints.k = -5.0"),
        (
            lambda d: d["road"]["joints"]["dowels"].update(spacing_m=4.0),
            "road.joints.dowels.spacing_m = 4: the dowels are wider apart",
        ),
        (
            lambda d: d["road"].update(slabs=[{"lx": 5.0}, {"ly": 4.0}]),
            "road.slabs[1].ly = 4: differs from slab.ly = 3.75; slabs of different widths",
        ),
        (
            lambda d: d["slab"].update(edges="simply_supported"),
            "slab.edges = 'simply_supported': a road's slabs must be free-edged",
        ),
        (
            lambda d: d.setdefault("output", {}).update(probes=[[5.005, 1.0]]),
            "output.probes[0] = [5.005, 1.0]: the point lies in a joint's gap",
        ),
        (
            lambda d: d.setdefault("output", {}).update(probes=[[30.0, 1.0]]),
            "output.probes[0] = [30.0, 1.0]: the point lies off the road",
        ),
        (
            lambda d: d["road"].update(joints=[{"k": 1.0}]),
            "road.joints: 1 [[road.joints]] tables for 5 slabs",
        ),
        (lambda d: d["road"].update(slabs=0), "road.slabs = 0"),
        (lambda d: d["road"].update(slabs="five"), "road.slabs = 'five': must be a number of slabs"),
    ],
)
def test_bad_road_input_names_key_and_value(change: Any, expected: str) -> None:
    data = _road_case()
    change(data)
    assert expected in _problems(data)


def test_probes_in_road_coordinates_are_accepted() -> None:
    data = _road_case()
    data["output"] = {"probes": [[12.0, 1.0]]}  # observed by the integrators; stresses over a road: not yet
    case_from_dict(data, "probes")


def test_a_large_fault_earns_a_note() -> None:
    data = _road_case()
    data["road"]["joints"]["fault_m"] = 0.15
    notes = case_from_dict(data, "fault").notes()
    assert any(n.startswith("road.joints.fault_m = 0.15 m is far above") for n in notes), notes


def test_validate_exits_2_on_bad_road_and_run_writes_nothing(tmp_path: Path) -> None:
    data = _road_case()
    data["road"]["gap_m"] = -1.0
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    r = CliRunner().invoke(main, ["validate", str(path)])
    assert r.exit_code == 2 and "road.gap_m = -1.0" in r.stderr
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["run", str(path), "--out", str(out)])
    assert r.exit_code == 2 and not out.exists()
    r = CliRunner().invoke(main, ["validate", "road"])
    assert r.exit_code == 0, r.output


def test_the_bundled_dowelled_joint_transfers_as_crovettis_relation_says() -> None:
    """The bundled joint (32 mm dowels at 300 mm, Friberg: k/(Kℓ) = 2.77) on two of the bundled slabs,
    under the heaviest axle's patch (47.2 kN at 0.8 MPa) at the centre line: LTE within 0.02 of
    Crovetti's relation at the same k/(Kℓ); 0.672 measured (a regression guard)."""
    from pavedyn.slab.loads import Load, contact_patch
    from pavedyn.slab.plate import radius_of_relative_stiffness
    from pavedyn.slab.road import static_lte
    from pavedyn.slab.westergaard import crovetti_lte

    data = _road_case()
    data["road"]["slabs"] = 2
    road, basis = build_road(case_from_dict(data, "two").model)  # type: ignore[misc]
    d, s = road.joints[0].dowels, road.slabs[0]
    assert d is not None
    per_metre = d.stiffness(road.gaps[0]) * len(d.positions(road.width)) / road.width
    k_kl = per_metre / (s.foundation.K * radius_of_relative_stiffness(s.plate, s.foundation))
    a, b = contact_patch(47.2e3, 0.8e6)
    lte = static_lte(basis, 0, 1.875, Load(47.2e3, 5.0 - a / 2, 1.875, a, b))
    assert k_kl == pytest.approx(2.768, abs=1e-3)
    assert lte == pytest.approx(0.672, abs=0.002)
    assert abs(lte - crovetti_lte(k_kl)) < 0.02


def test_too_many_modes_in_all_are_refused() -> None:
    data = _road_case()
    data["road"]["slabs"] = 30  # 30 × 160 = 4800 modes
    assert "road.slabs = 30: 4800 modes in all" in _problems(data)
