"""SWEEP.toml: its keys checked against the case schema, its design (grid and Latin hypercube), every
point validated before anything runs (pavedyn.sweep.spec, pavedyn.sweep.run.validate_points)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import case_text, write_sweep
from pavedyn.sweep import SweepError, key_problem, parse_sweep, validate_points
from pavedyn.sweep.spec import parse_key, point_data, set_key

PAVEDYN = Path(sys.executable).with_name("pavedyn")

QUARTER_CAR = case_text(variants=[("a", [0.0, 0.0])])


def _sweep(tmp_path: Path, body: str, base: str = QUARTER_CAR) -> Path:
    return write_sweep(tmp_path, body, base)


def _parse(tmp_path: Path, body: str) -> object:
    path = _sweep(tmp_path, body)
    return parse_sweep(path.read_text(), source=str(path), root=tmp_path)


def test_key_paths_parse_with_list_indices() -> None:
    assert parse_key("study.variants[1].r0[0]") == ("study", "variants", 1, "r0", 0)
    for bad in ("slab..h", "[0].h", "slab.h[", ".slab", "slab h"):
        with pytest.raises(ValueError):
            parse_key(bad)


@pytest.mark.parametrize(
    "key",
    [
        "slab.h",
        "foundation.K",
        "vehicle.preset",
        "vehicle.k1",  # a Tatra 815's key: known to the schema, checked per point against its model
        "vehicle.ms",
        "study.speeds_kmh",
        "study.dt",
        "study.variants[0].r0",
        "study.variants[0].r0[1]",
        "output.probes[0][1]",
        "road.profile.seed",  # the example: a key inside a free-form table, checked per point
        "road.joints.k",
    ],
)
def test_keys_of_the_case_schema_are_accepted(key: str) -> None:
    assert key_problem(key) is None


@pytest.mark.parametrize(
    ("key", "expected"),
    [
        ("slab.hh", "slab.hh: unknown key (did you mean 'slab.h'?)"),
        ("foundation.k", "foundation.k: unknown key (did you mean 'foundation.K'?)"),
        ("study.variants[0].ro", "did you mean 'study.variants[0].r0'?"),
        ("road.profil", "road.profil: unknown key (did you mean 'road.profile'?)"),
        ("slab.h[0]", "slab.h is not a list"),
        ("slab.h.x", "slab.h.x: slab.h has no keys"),
    ],
)
def test_an_unknown_key_is_named_with_a_suggestion(key: str, expected: str) -> None:
    problem = key_problem(key)
    assert problem is not None and expected in problem


def test_the_grid_is_the_product_in_file_order_and_speeds_are_each_points_list(tmp_path: Path) -> None:
    sweep = _parse(
        tmp_path,
        '[grid]\n"slab.h" = [0.2, 0.3]\n"foundation.K" = { start = 1e8, stop = 3e8, step = 1e8 }\n'
        '"study.speeds_kmh" = [40.0, 80.0]\n',
    )
    points = list(sweep.points())  # type: ignore[attr-defined]
    assert points == [{"slab.h": h, "foundation.K": k} for h in (0.2, 0.3) for k in (1e8, 2e8, 3e8)]
    assert sweep.speeds_kmh == (40.0, 80.0)  # type: ignore[attr-defined]
    assert sweep.columns == ("slab.h", "foundation.K")  # type: ignore[attr-defined]


def test_the_latin_hypercube_is_seeded_and_stratified_in_each_axis(tmp_path: Path) -> None:
    n = 12
    body = (
        f'[sample]\nn = {n}\nseed = 7\n"slab.E" = {{ low = 30e9, high = 42e9 }}\n'
        '"foundation.K" = { low = 1e7, high = 1e9, log = true }\n'
    )
    a = list(_parse(tmp_path, body).points())  # type: ignore[attr-defined]
    b = list(_parse(tmp_path, body).points())  # type: ignore[attr-defined]
    assert a == b
    other = list(_parse(tmp_path, body.replace("seed = 7", "seed = 8")).points())  # type: ignore[attr-defined]
    assert other != a
    # A Latin hypercube puts exactly one point in each of the n equal strata of every axis (McKay,
    # Beckman & Conover 1979); for the log axis the strata are equal in log(K).
    u_E = (np.array([p["slab.E"] for p in a]) - 30e9) / 12e9
    u_K = (np.log10([p["foundation.K"] for p in a]) - 7.0) / 2.0
    for u in (u_E, u_K):
        assert sorted(np.floor(u * n).astype(int)) == list(range(n))


def test_a_grid_times_a_sample_and_a_key_swept_twice(tmp_path: Path) -> None:
    sweep = _parse(
        tmp_path,
        '[grid]\n"slab.h" = [0.2, 0.3]\n[sample]\nn = 3\nseed = 1\n"slab.E" = {low = 3e10, high = 4e10}\n',
    )
    points = list(sweep.points())  # type: ignore[attr-defined]
    assert len(points) == 6 and [p["slab.h"] for p in points] == [0.2] * 3 + [0.3] * 3
    assert [p["slab.E"] for p in points[:3]] == [p["slab.E"] for p in points[3:]]
    with pytest.raises(SweepError, match="also an axis of the grid"):
        _parse(
            tmp_path,
            '[grid]\n"slab.h" = [0.2]\n[sample]\nn = 3\nseed = 1\n"slab.h" = {low = 0.2, high = 0.3}\n',
        )


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ('[grid]\n"slab.h" = []\n', "must be a non-empty list"),
        ('[grid]\n"slab.hh" = [0.2]\n', "grid.slab.hh: unknown key (did you mean 'slab.h'?)"),
        ('[sample]\nn = 3\n"slab.E" = {low = 3e10, high = 4e10}\n', "sample.seed: missing key"),
        ('[sample]\nn = 0\nseed = 1\n"slab.E" = {low = 3e10, high = 4e10}\n', "sample.n = 0"),
        ('[sample]\nn = 2\nseed = 1\n"slab.E" = {low = 4e10, high = 3e10}\n', "low < high"),
        ('[sample]\nn = 2\nseed = 1\n"slab.E" = {low = 0.0, high = 3e10, log = true}\n', "low > 0"),
        ("chunk = 0\n", "chunk = 0: must be an integer"),
        ("grd = 1\n", "grd = 1: unknown key (did you mean 'grid'?)"),
    ],
)
def test_problems_of_the_sweep_file_name_the_key_and_value(tmp_path: Path, body: str, expected: str) -> None:
    with pytest.raises(SweepError) as err:
        _parse(tmp_path, body)
    assert expected in str(err.value)


def test_a_missing_base_case_is_named_with_the_bundled_ones(tmp_path: Path) -> None:
    with pytest.raises(SweepError, match=r"'papr'.*did you mean 'paper'"):
        parse_sweep('base = "papr"\n', root=tmp_path)


def test_values_are_set_on_the_resolved_case_and_a_preset_replaces_the_sections(tmp_path: Path) -> None:
    sweep = _parse(
        tmp_path, '[grid]\n"study.variants[0].r0[0]" = [0.01]\n"vehicle.preset" = ["tatra815-static"]\n'
    )
    design = validate_points(_parse(tmp_path, '[grid]\n"study.variants[0].r0[0]" = [0.01]\n'))  # type: ignore[arg-type]
    data = point_data(design.sweep, design.base.resolved, {"study.variants[0].r0[0]": 0.01})
    assert data["study"]["variants"] == [{"name": "a", "r0": [0.01, 0.0]}]
    assert data["vehicle"]["ms"] == 2930.0  # the preset's value, resolved
    # A point naming another vehicle preset starts from the base as written: the new preset fills the
    # vehicle (a moving force, no dofs), and the variant's two coordinates no longer fit it.
    with pytest.raises(SweepError) as err:
        validate_points(sweep)  # type: ignore[arg-type]
    text = str(err.value)
    assert "1 invalid point of 1" in text
    assert "point 0 (study.variants[0].r0[0] = 0.01, vehicle.preset = 'tatra815-static')" in text
    assert "study.variants[0].r0 = [0.01, 0.0]: 2 entries, the vehicle 'moving_force' has 0 dofs" in text


def test_every_invalid_point_is_named_with_its_values_and_the_key(tmp_path: Path) -> None:
    sweep = _parse(tmp_path, '[grid]\n"slab.h" = [0.24, -0.1, 0.0]\n"foundation.K" = [1.7e8]\n')
    with pytest.raises(SweepError) as err:
        validate_points(sweep)  # type: ignore[arg-type]
    text = str(err.value)
    assert "2 invalid points of 3" in text
    assert "point 1 (slab.h = -0.1, foundation.K = 170000000.0): slab.h = -0.1: must be > 0" in text
    assert "point 2 (slab.h = 0.0, foundation.K = 170000000.0): slab.h = 0.0: must be > 0" in text
    assert "point 0" not in text


@pytest.mark.skipif(not PAVEDYN.exists(), reason="the pavedyn script is not installed beside python")
@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ('[grid]\n"fondation.K" = [1e8]\n', "grid.fondation.K: unknown key (did you mean 'foundation'?)"),
        ('[grid]\n"slab.h" = [0.24, -0.1]\n', "point 1 (slab.h = -0.1): slab.h = -0.1: must be > 0"),
    ],
)
def test_the_command_exits_2_before_running_anything(tmp_path: Path, body: str, expected: str) -> None:
    path = _sweep(tmp_path, body)
    r = subprocess.run(
        [str(PAVEDYN), "sweep", str(path), "--out", str(tmp_path / "out")], capture_output=True, text=True
    )
    assert r.returncode == 2, r.stderr
    assert expected in r.stderr
    assert not (tmp_path / "out").exists()


def test_a_sampled_speed_is_each_points_one_speed(tmp_path: Path) -> None:
    sweep = _parse(tmp_path, '[sample]\nn = 5\nseed = 2\n"study.speeds_kmh" = { low = 40.0, high = 120.0 }\n')
    design = validate_points(sweep)  # type: ignore[arg-type]
    assert list(design.counts) == [1] * 5  # one variant × one speed
    speeds = [design.case(p).study().speeds_kmh for p in range(5)]
    assert all(len(s) == 1 and 40.0 <= s[0] <= 120.0 for s in speeds)
    assert [s[0] for s in speeds] == [v[0] for v in design.values]


def test_a_key_inside_the_profile_table_is_set_on_the_point() -> None:
    """road.profile.seed (issue 15's example axis) sets the seed of the base case's ISO 8608 profile."""
    data = {"road": {"slabs": 1, "profile": {"iso8608": "C", "seed": 1}}}
    set_key(data, "road.profile.seed", 7)
    assert data["road"]["profile"] == {"iso8608": "C", "seed": 7}
