"""The active window with main's damping (issue 12, point 9; docs/road.md, "Active window").

A window's sub-road is damped as the whole road is: each of its modes k by 2·ω_b + 2·ζ·ω_k
(:func:`pavedyn.slab.plate.modal_damping`) plus its share of the joints' dashpots inside it, the
diagonal of V_wᵀ·C_w·V_w/m_w (:attr:`pavedyn.slab.road.RoadBasis.joint_modal_damping`): the road's own
formula for the window's own modes. A window of the whole road is the whole road, damping included.
"""

from __future__ import annotations

import copy
import tomllib

import numpy as np

from pavedyn.integrators.arrays import slab_arrays
from pavedyn.integrators.window import window
from pavedyn.io.case import case_from_dict, load_case
from pavedyn.io.presets import bundled_cases
from pavedyn.slab.plate import modal_damping

ZETA = 0.02


def _damped_system(slabs: int):  # type: ignore[no-untyped-def]
    """The bundled road with [6, 4] functions per slab, ζ = 0.02 and joint dashpots at half the limit
    the integrators take (:meth:`pavedyn.slab.road.Road.joint_damping_limits`)."""
    data = copy.deepcopy(tomllib.loads(bundled_cases()["road"]))
    data["road"]["slabs"] = slabs
    data["slab"]["modes"] = [6, 4]
    data["slab"]["zeta"] = ZETA
    undamped = case_from_dict(data, "probe").system()
    limit = min(undamped.basis.road.joint_damping_limits())
    data["road"]["joints"]["damping"] = 0.5 * limit
    return case_from_dict(data, f"road-{slabs}").system()


def test_a_windows_damping_is_the_roads_formula_for_its_own_modes() -> None:
    s = _damped_system(4)
    road = s.basis.road
    assert all(j.damping > 0.0 for j in road.joints) and road.slabs[0].plate.zeta == ZETA
    omega_b = road.slabs[0].plate.omega_b
    for first, last in ((0, 1), (1, 2), (1, 3)):
        w = window(s, first, last)
        b = w.basis
        assert b.road.slabs[0].plate.zeta == ZETA
        assert len(b.road.joints) == last - first and all(j.damping > 0.0 for j in b.road.joints)
        expected = modal_damping(b.omega2, omega_b, ZETA) + b.joint_modal_damping
        np.testing.assert_allclose(w.slab.damp[:, 0], expected, rtol=1e-12, atol=0.0)
        # Both terms present: ζ·ω_k dwarfs 2·ω_b, and the dashpots add to some modes.
        assert np.all(w.slab.damp[:, 0] > 2.0 * omega_b + 1.9 * ZETA * np.sqrt(b.omega2))
        assert np.max(b.joint_modal_damping) > 1e-3 * np.max(w.slab.damp)


def test_a_window_of_the_whole_road_is_damped_as_the_road() -> None:
    s = _damped_system(3)
    w = window(s, 0, 2)
    whole = slab_arrays(s)
    np.testing.assert_allclose(w.slab.damp, whole.damp, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(w.slab.omega2, whole.omega2, rtol=1e-12, atol=0.0)


# -- the outputs read in each window's own modes (linear end to end) ----------------------------------

V = 80.0 / 3.6


def _system(slabs: int, **joints: float):  # type: ignore[no-untyped-def]
    """The bundled road (dowelled joints, or ``joints`` instead) with [6, 4] functions per slab."""
    values = {"road.slabs": slabs, "slab.modes": [6, 4]} | ({"road.joints": dict(joints)} if joints else {})
    return load_case("road").with_values(values)


def _study_raw(system, windows=None, margin: int = 1):  # type: ignore[no-untyped-def]
    """A passage stored as a study stores it (every step observed, a state every 1 ms), in the windows
    given (or of ``margin``), its states in the windows' modes."""
    from pavedyn.integrators.window import integrate_windowed

    return integrate_windowed(
        system, V, None, 1e-3, windows=windows, margin=margin, store_q=True, q_dt_out=1e-3, road_states=False
    )


def _assert_outputs_equal(system, mine, theirs, rtol: float, same_modes: bool) -> None:  # type: ignore[no-untyped-def]
    """The window's outputs (``mine``) against those of the states in the road's modes (``theirs``);
    ``same_modes``: the window's modes are the road's (a window of the whole road)."""
    from pavedyn.road_outputs import state_outputs
    from pavedyn.slab.deflection import peak_deflection
    from pavedyn.window_outputs import window_peak, window_state_outputs

    assert theirs.q is not None
    pa, pb = peak_deflection(system.basis, theirs.q), window_peak(system, mine)
    assert abs(pb.w - pa.w) <= rtol * pa.w and pb.index == pa.index and (pb.x, pb.y) == (pa.x, pa.y)
    # The bound Σ_k |q_k|·max |φ_k| depends on the modes it is taken in: equal in the same ones.
    assert pb.bound >= pb.w and (not same_modes or abs(pb.bound - pa.bound) <= 1e-9 * pa.bound)
    a, b = state_outputs(system, theirs), window_state_outputs(system, mine)
    np.testing.assert_allclose(b.lte, a.lte, rtol=rtol, atol=0.0)
    np.testing.assert_array_equal(b.map.t, a.map.t)
    np.testing.assert_array_equal(b.map.x, a.map.x)
    assert np.max(np.abs(b.map.w - a.map.w)) <= 1e-6 * np.max(np.abs(a.map.w))  # float32


def test_a_whole_road_window_through_the_windows_outputs_is_the_whole_road() -> None:
    from pavedyn.integrators.passage import integrate_modal
    from pavedyn.integrators.window import WindowedPassage
    from pavedyn.road_outputs import state_outputs
    from pavedyn.window_outputs import window_state_outputs

    s = _system(3).system()
    n_seg = s.schedule(V).breaks.size - 1
    b = _study_raw(s, windows=np.tile([0, 2], (n_seg, 1)))
    assert isinstance(b, WindowedPassage) and b.q is None and len(b.runs) == 1
    a = integrate_modal(s, V, None, 1e-3, store_q=True, q_dt_out=1e-3)
    _assert_outputs_equal(s, b, a, 1e-9, True)
    sa, sb = state_outputs(s, a), window_state_outputs(s, b)
    assert np.all(sa.shear > 0.0) and np.all(sa.dowel > 0.0)
    np.testing.assert_allclose(sb.shear, sa.shear, rtol=1e-9, atol=0.0)
    np.testing.assert_allclose(sb.dowel, sa.dowel, rtol=1e-9, atol=0.0)


def test_the_windows_outputs_equal_those_of_its_states_in_the_roads_modes() -> None:
    # Over dowelled slabs, four windows: the largest deflection, the LTEs and the map read in each
    # window's modes equal those of the same states mapped to the road's modes (q_road = to_road·q_w,
    # 0 on the slabs outside the window). The joints' shear differs only by the joints at a window's
    # ends, which the window's sub-road has no spring for and the mapped states give k·w_face: never more.
    from pavedyn.road_outputs import state_outputs
    from pavedyn.window_outputs import window_state_outputs

    s = _system(4).system()
    b = _study_raw(s)
    assert len({r.window.first for r in b.runs} | {r.window.last for r in b.runs}) >= 3
    mapped = b.in_road_modes()
    _assert_outputs_equal(s, b, mapped, 1e-9, False)
    sa, sb = state_outputs(s, mapped), window_state_outputs(s, b)
    assert np.all(sb.shear > 0.0) and np.all(sb.shear <= sa.shear * (1.0 + 1e-9))
    assert np.all(sb.dowel <= sa.dowel * (1.0 + 1e-9))


def test_a_study_passage_over_isolated_slabs_in_the_window_reads_the_whole_roads_values() -> None:
    # k = 0: the window cuts nothing (tests/test_s7_window.py); through run_passage, whose outputs read
    # the windows' states in their own modes, every column and the map equal the whole road's.
    from dataclasses import replace

    from pavedyn.study import run_passage

    case = _system(3, k=0.0)
    system, spec = case.system(), case.study()
    variant = spec.variants[0]
    a = run_passage(system, spec, variant, 80.0, histories=False)
    b = run_passage(system, replace(spec, window=1), variant, 80.0, histories=False)
    assert set(a.summary) == set(b.summary)
    for k in ("w_slab_max_mm", "w_wheel_max_mm_s3", "w_max_mm_s2", "lte_j1", "lte_j2", "dF3_kN"):
        assert abs(float(b.summary[k]) - float(a.summary[k])) <= 1e-9 * abs(float(a.summary[k])), k
    # The map, on each instant's window: slab 1, dropped while it still vibrates, is 0 after it left.
    from pavedyn.integrators.window import segment_windows

    assert a.road is not None and b.road is not None
    ma, mb = a.road.map, b.road.map
    sched = system.schedule(80.0 / 3.6)
    wins = segment_windows(system, sched, 1)
    seg = np.clip(np.searchsorted(sched.breaks, ma.t, side="right") - 1, 0, wins.shape[0] - 1)
    on = system.basis.road.slab_at(ma.x)
    inside = (on[None, :] >= wins[seg, 0][:, None]) & (on[None, :] <= wins[seg, 1][:, None])
    assert np.max(np.abs(mb.w - ma.w)[inside]) <= 1e-6 * np.max(np.abs(ma.w))
    assert np.max(np.abs(mb.w[~inside])) == 0.0 and np.max(np.abs(ma.w[~inside])) > 0.0


# -- the case key's guidance ------------------------------------------------------------------------


def test_validate_notes_a_window_below_its_converged_damping(tmp_path) -> None:  # type: ignore[no-untyped-def]
    # docs/road.md, "Active window": the window meets the whole road within 1 % from ζ = 0.05 with
    # m = 1 and from ζ = 0.02 with m = 2 (pavedyn.io.road.WINDOW_CONVERGED_ZETA); below, a note names
    # both keys (exit 0: advice, not an error); off by default, no note.
    import subprocess
    import sys

    import tomli_w

    for margin, zeta, noted in (
        (1, 0.02, True),
        (1, 0.05, False),
        (2, 0.01, True),
        (2, 0.02, False),
        (3, 0.0, True),
        (None, 0.0, False),
    ):
        data = copy.deepcopy(tomllib.loads(bundled_cases()["road"]))
        data["slab"]["zeta"] = zeta
        if margin is not None:
            data["road"]["window"] = margin
        path = tmp_path / "case.toml"
        path.write_text(tomli_w.dumps(data))
        run = subprocess.run(
            [sys.executable, "-m", "pavedyn", "validate", str(path)], capture_output=True, text=True
        )
        assert run.returncode == 0, run.stderr
        note = [line for line in run.stderr.splitlines() if line.startswith("note: road.window")]
        assert bool(note) == noted, (margin, zeta, run.stderr)
        if noted:
            assert f"road.window = {margin}" in note[0] and f"slab.zeta = {zeta:g}" in note[0]
            assert "not converged" in note[0] and "docs/road.md" in note[0]


def test_the_window_meets_the_whole_road_where_the_slabs_are_damped() -> None:
    # docs/road.md, "Active window": the window's error is the ringing the whole road carries past its
    # ends; at ζ = 0.05 (a 200 Hz wave keeps 4 % over a 50 ms round trip) it is within 1 % on every
    # column with m = 1, at the paper's damping (ζ = 0) it is not. Four slabs of [6, 4] functions at
    # 80 km/h (the docs' table: the bundled road's [16, 10]).
    from dataclasses import replace

    from pavedyn.study import run_passage

    worst = {}
    for zeta in (0.0, 0.05):
        case = load_case("road").with_values({"road.slabs": 4, "slab.modes": [6, 4], "slab.zeta": zeta})
        system, spec = case.system(), case.study()
        a = run_passage(system, spec, spec.variants[0], 80.0, histories=False).summary
        b = run_passage(system, replace(spec, window=1), spec.variants[0], 80.0, histories=False).summary
        keys = [k for k in a if k.startswith(("w_wheel_max_mm_s", "w_max_mm_s", "lte_j", "Fmax", "Fmin"))]
        assert len(keys) >= 4 + 4 + 3 + 6
        worst[zeta] = max(abs(float(b[k]) - float(a[k])) / abs(float(a[k])) for k in keys)
    assert worst[0.05] < 0.01 < worst[0.0]
