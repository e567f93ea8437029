"""The active window of slabs (issue 12, point 9; docs/road.md, "Active window";
:mod:`pavedyn.integrators.window`).

Exact where the window changes nothing: a window of the whole road is the whole-road passage; a road
of one or two slabs is unchanged; with k = 0 (isolated slabs, docs/road.md: every road mode is one
slab's mode) a slab outside the window is exactly at rest before a wheel reaches its neighbour and
acts on nothing after, so the windowed passage is the whole road's (1e-9) and the state moved from
window to window (the projection on the new window's modes) loses nothing on the slabs kept. Over
dowelled slabs it is an approximation, measured in docs/road.md (docs/scripts/road_window_check.py).
"""

from __future__ import annotations

import copy
import subprocess
import sys
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from pavedyn.integrators.passage import PassageStats, integrate_modal, integrate_rk4
from pavedyn.integrators.window import _stat_reference, integrate_windowed, segment_windows, window
from pavedyn.io.case import case_from_dict
from pavedyn.io.presets import bundled_cases

V = 80.0 / 3.6
DT = 1e-3


def _data(slabs: int, *, k0: bool = False, omega_b: float | None = None) -> dict:
    """The bundled road with [6, 4] functions per slab (small kernels), ``slabs`` slabs."""
    data = copy.deepcopy(tomllib.loads(bundled_cases()["road"]))
    data["road"]["slabs"] = slabs
    data["slab"]["modes"] = [6, 4]
    if k0:
        data["road"]["joints"] = {"k": 0.0}
    if omega_b is not None:
        data["slab"]["omega_b"] = omega_b
    return data


def _system(slabs: int, **kw):  # type: ignore[no-untyped-def]
    return case_from_dict(_data(slabs, **kw), f"road-{slabs}").system()


def _dt(system, kind: str) -> float:  # type: ignore[no-untyped-def]
    """The modal integrator's 1 ms (the case's); for RK4 well inside its limit, |h·ω| ≤ 2.5, for the
    highest mode of the road."""
    return DT if kind == "modal" else 1.0 / float(np.sqrt(np.max(system.basis.omega2)))


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference over the largest range of the columns of ``a``."""
    scale = float(np.max(a.max(axis=0) - a.min(axis=0)))
    return float(np.max(np.abs(a - b)) / scale)


def test_windows_are_the_loaded_slabs_and_one_more_each_side() -> None:
    s = _system(4)
    sched = s.schedule(V)
    wins = segment_windows(s, sched, 1)
    idx = sched.intervals
    for seg in range(idx.shape[0]):
        touched = {i for k in idx[seg] if k >= 0 for i in s.interval_slabs(int(k))}
        if touched:
            assert tuple(wins[seg]) == (max(0, min(touched) - 1), min(3, max(touched) + 1))
    assert tuple(wins[0]) == (0, 1)  # the first axle on slab 1 only
    assert tuple(wins[-1]) == (2, 3)  # the last axle leaving the road: the window stays
    with pytest.raises(ValueError, match="margin = 0"):
        segment_windows(s, sched, 0)


def test_a_window_of_the_whole_road_is_the_whole_road_passage() -> None:
    s = _system(3)
    n_seg = s.schedule(V).breaks.size - 1
    whole = np.tile([0, 2], (n_seg, 1))
    for f, kind in ((integrate_modal, "modal"), (integrate_rk4, "rk4")):
        a = f(s, V, None, _dt(s, kind), store_q=True, q_dt_out=1e-3)
        b = integrate_windowed(
            s, V, None, _dt(s, kind), integrator=kind, windows=whole, store_q=True, q_dt_out=1e-3
        )
        assert a.q is not None and b.q is not None and a.stats is not None and b.stats is not None
        assert _rel(a.P, b.P) < 1e-9 and _rel(a.w_wheel, b.w_wheel) < 1e-9
        assert np.max(np.abs(a.q - b.q)) < 1e-9 * np.max(np.abs(a.q))
        assert np.allclose(b.stats.P_max, a.stats.P_max, rtol=1e-12, atol=0.0)
        assert np.allclose(b.stats.std("P"), a.stats.std("P"), rtol=1e-9, atol=0.0)
    w = window(s, 0, 2)
    assert np.max(np.abs(w.to_road - np.eye(s.n_modes))) < 1e-9  # the same eigenproblem, the same modes


@pytest.mark.parametrize("slabs", [1, 2])
def test_one_and_two_slabs_are_unchanged(slabs: int) -> None:
    s = _system(slabs)
    a = integrate_modal(s, V, None, DT, store_q=True)
    b = integrate_windowed(s, V, None, DT, store_q=True)
    assert a.q is not None and b.q is not None
    np.testing.assert_array_equal(a.P, b.P)
    np.testing.assert_array_equal(a.q, b.q)


@pytest.mark.parametrize("kind", ["modal", "rk4"])
def test_isolated_slabs_windowed_equal_the_whole_road(kind: str) -> None:
    s = _system(3, k0=True)
    f = integrate_modal if kind == "modal" else integrate_rk4
    a = f(s, V, None, _dt(s, kind), store_q=True, q_dt_out=1e-3)
    b = integrate_windowed(s, V, None, _dt(s, kind), integrator=kind, store_q=True, q_dt_out=1e-3)
    assert a.q is not None and b.q is not None and a.q_index is not None and b.q_index is not None
    wins = segment_windows(s, a.schedule, 1)
    assert len({tuple(w) for w in wins}) == 3  # (0, 1), (0, 2), (1, 2): slab 3 enters, slab 1 leaves
    np.testing.assert_array_equal(a.t, b.t)
    assert _rel(a.P, b.P) < 1e-9
    assert _rel(a.w_wheel, b.w_wheel) < 1e-9
    assert _rel(a.w, b.w) < 1e-9  # the middle of slab 2, in every window
    # Every stored state, on the slabs of its segment's window, is the whole road's (slab 1 is dropped
    # while still vibrating, so its part differs after it left the window).
    basis = s.basis
    seg = a.segment[a.q_index]
    for i in range(3):
        pa, pb = basis.slab_coordinates(a.q, i), basis.slab_coordinates(b.q, i)
        inside = (wins[seg, 0] <= i) & (i <= wins[seg, 1])
        assert np.max(np.abs(pa[inside] - pb[inside])) < 1e-9 * np.max(np.abs(pa))
    assert np.max(np.abs(basis.slab_coordinates(b.q, 0)[seg >= np.argmax(wins[:, 0] == 1)])) == 0.0


def test_windowed_statistics_are_those_of_its_observations() -> None:
    # Observed every step, the merged statistics of the windows are the statistics of the passage's
    # observations (PassageStats.from_observations, the scipy path's), extremes, times and means.
    s = _system(3)
    b = integrate_windowed(s, V, None, DT)
    assert b.stats is not None and b.w_wheel is not None
    mine = PassageStats.from_observations(
        b.t, b.w, b.P, b.w_wheel, b.r, b.segment, b.schedule.on_slab, _stat_reference(s, 1)
    )
    for which in ("w", "P", "wheel", "r"):
        np.testing.assert_allclose(b.stats.maximum(which), mine.maximum(which), rtol=1e-12)
        np.testing.assert_allclose(b.stats.minimum(which), mine.minimum(which), rtol=1e-12)
        np.testing.assert_array_equal(b.stats.time_of_maximum(which), mine.time_of_maximum(which))
    np.testing.assert_allclose(b.stats.mean("P"), mine.mean("P"), rtol=1e-12)
    np.testing.assert_allclose(b.stats.std("P"), mine.std("P"), rtol=1e-9)
    assert b.stats.steps == int(b.schedule.steps(DT).sum())


def test_the_error_is_the_ringing_of_lightly_damped_slabs() -> None:
    # docs/road.md, "Active window": over dowelled slabs the window errs where the slabs ring (the
    # paper's ω_b = 0.1 rad/s barely damps them): vibration that in the whole road crosses into the
    # slabs outside the window is reflected at the window's end instead. Damped 200 times more, the
    # tyre forces' error falls by more than three times.
    errors = []
    for omega_b in (0.1, 20.0):
        s = _system(3, omega_b=omega_b)
        a = integrate_modal(s, V, None, DT)
        b = integrate_windowed(s, V, None, DT)
        errors.append(_rel(a.P, b.P))
    assert errors[0] > 1e-3  # an approximation, not exact
    assert errors[1] < errors[0] / 3.0


def test_the_case_key(tmp_path: Path) -> None:
    data = _data(3)
    data["road"]["window"] = 1
    case = case_from_dict(data, "w")
    assert case.study().window == 1
    assert replace(case.study(), window=None).window is None
    assert case_from_dict(_data(3), "w").study().window is None  # off by default
    for bad in (0, 1.5, "one"):
        data["road"]["window"] = bad
        path = tmp_path / "bad.toml"
        path.write_text(tomli_w.dumps(data))
        out = tmp_path / "out"
        run = subprocess.run(
            [sys.executable, "-m", "pavedyn", "run", str(path), "--out", str(out)],
            capture_output=True,
            text=True,
        )
        assert run.returncode == 2, run.stderr
        assert f"road.window = {bad!r}" in run.stderr
        assert not out.exists()


def test_a_study_passage_in_the_window_over_isolated_slabs() -> None:
    # Through the study (run_passage: the per-slab and per-joint columns from the states mapped to the
    # whole road's modes): with k = 0 the window cuts nothing a column sees.
    from pavedyn.study import run_passage

    data = _data(3, k0=True)
    case = case_from_dict(data, "k0")
    system, spec = case.system(), case.study()
    variant = spec.variants[0]
    a = run_passage(system, spec, variant, 80.0).summary
    b = run_passage(system, replace(spec, window=1), variant, 80.0).summary
    assert set(a) == set(b)
    checked = [k for k in a if k.startswith(("w_wheel_max_mm_s", "P_peak", "dF", "w_max_mm_s", "lte_j"))]
    assert len(checked) >= 3 + 3 + 2
    for k in checked:
        assert abs(float(b[k]) - float(a[k])) <= 1e-9 * max(abs(float(a[k])), 1e-12), k
