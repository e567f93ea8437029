"""The outputs of a passage integrated in an active window of slabs, read in each window's own modes
(docs/road.md, "Active window"; the integration: :mod:`pavedyn.integrators.window`).

Every output of a study's passage without stresses is linear in the modal state, L·q_road =
(L·E·V_w)·q_w, so each is evaluated as L_w·q_w with L_w built once per window, O(window) per state:
:func:`window_peak`, the road's largest deflection on its search grid; :func:`window_state_outputs`,
the joints' LTE, shear and dowel forces and the space–time map.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from pavedyn.coupling import CoupledSystem
from pavedyn.integrators.window import Window, WindowedPassage
from pavedyn.road_outputs import (
    StateOutputs,
    first_path,
    joint_lte,
    joint_shear_extremes,
    kept_map,
    lte_instants,
    map_instants,
    map_x,
    states_at,
)
from pavedyn.slab.deflection import PeakDeflection, peak_search, slab_grid

F64 = NDArray[np.float64]


def _grid_maps(system: CoupledSystem, win: Window) -> tuple[NDArray[np.int64], F64, F64]:
    """The whole road's search grid of :func:`~pavedyn.slab.deflection.peak_deflection` on the window's
    slabs: the grid points' flat indices (ix·ny + iy), the window's modes there (n_modes, n_points) and
    each mode's largest |value| on them; kept per window."""
    cache: dict[tuple[int, int], tuple[NDArray[np.int64], F64, F64]] = system.__dict__.setdefault(
        "_window_grids", {}
    )
    key = (win.first, win.last)
    if key not in cache:
        xg, yg = slab_grid(win.whole)
        on = win.whole.road.slab_at(xg)
        ix = np.flatnonzero((on >= win.first) & (on <= win.last))
        X, Y = np.meshgrid(xg[ix], yg, indexing="ij")
        phi = np.ascontiguousarray(win.road_shapes(X.ravel(), Y.ravel()))
        flat = (ix[:, None] * yg.size + np.arange(yg.size)[None, :]).ravel()
        c = np.abs(phi).max(axis=1) if phi.size else np.zeros(win.n_modes)
        cache[key] = (flat.astype(np.int64), phi, c)
    return cache[key]


def _times(phi: F64) -> Callable[[F64], F64]:
    """q ↦ q·phi."""

    def product(q: F64) -> F64:
        return np.asarray(q @ phi, dtype=float)

    return product


def window_peak(system: CoupledSystem, raw: WindowedPassage) -> PeakDeflection:
    """The largest downward deflection over the road of the passage's stored states on the whole road's
    search grid (:func:`~pavedyn.slab.deflection.peak_deflection`'s, whose search it runs), each run's
    states in its window's modes on the grid points of the window's slabs (0 elsewhere: the slabs
    outside the window are at rest in the windowed passage)."""
    xg, yg = slab_grid(raw.whole)
    best = PeakDeflection(-np.inf, 0, float("nan"), float("nan"), 0.0)
    bounds = []
    for run in raw.runs:
        if run.q.shape[0] == 0:
            continue
        flat, phi, c = _grid_maps(system, run.window)
        if flat.size == 0:
            continue
        chunk = max(1, 4_000_000 // flat.size)
        w, at, point, top = peak_search(run.q, c, _times(phi), chunk)
        bounds.append(top)
        if w > best.w:
            g = int(flat[point])
            best = PeakDeflection(w, run.start + at, float(xg[g // yg.size]), float(yg[g % yg.size]), 0.0)
    if not bounds:
        raise ValueError("window_peak needs at least one stored state")
    bound = float(np.max(bounds)) if np.all(np.isfinite(bounds)) else float("nan")
    return replace(best, bound=bound)


def _map_maps(system: CoupledSystem, win: Window, y: float) -> tuple[NDArray[np.int64], F64]:
    """The space–time map's points (:func:`~pavedyn.road_outputs.map_x`) on the window's slabs and the
    window's modes there on the path y [m], (n_modes, n_points); kept per window and path."""
    cache: dict[tuple[int, int, float], tuple[NDArray[np.int64], F64]] = system.__dict__.setdefault(
        "_window_map_points", {}
    )
    key = (win.first, win.last, float(y))
    if key not in cache:
        x = map_x(win.whole.road)
        on = win.whole.road.slab_at(x)
        cols = np.flatnonzero((on >= win.first) & (on <= win.last))
        cache[key] = (
            cols.astype(np.int64),
            np.ascontiguousarray(win.road_shapes(x[cols], np.asarray(y), True)),
        )
    return cache[key]


def window_state_outputs(system: CoupledSystem, raw: WindowedPassage) -> StateOutputs:
    """:class:`~pavedyn.road_outputs.StateOutputs` of a windowed passage, each from its windows' states
    through their own maps (module docstring):

    - each joint's LTE from the state at its instant (:func:`~pavedyn.road_outputs.lte_instants`), in
      the run that holds it (the last one to start at or before it: a segment end is stored at the end
      of one run and the start of the next, and :func:`~pavedyn.road_outputs.states_at` takes the later);
      both faces are in that window (the first axle loads the approach slab, and the window keeps
      ``margin`` ≥ 1 slabs beyond it);
    - each joint's largest shear and dowel force over the runs in whose window it lies (the joints at a
      window's ends are not in its sub-road: the windowed passage has no spring there);
    - the space–time map at the instants the whole road's keeps, 0 off the window's slabs."""
    whole = raw.whole
    assert raw.q_index is not None
    sched = raw.schedule
    t_q = raw.t[raw.q_index]
    n_j = len(whole.road.joints)
    y = first_path(system)
    starts = np.array([t_q[r.start] if r.q.shape[0] else np.inf for r in raw.runs])
    lte = np.full(n_j, np.nan)
    for i, tk in enumerate(lte_instants(system, whole, sched)):
        k = int(np.searchsorted(starts, tk, side="right")) - 1
        run = raw.runs[max(k, 0)]
        win = run.window
        if not (win.first <= i and i + 1 <= win.last):
            raise AssertionError(f"joint {i + 1} is not inside the window {win.first + 1}–{win.last + 1}")
        q_at = states_at(t_q[run.start : run.stop], run.q, np.array([tk]))
        lte[i] = joint_lte(win.basis, q_at[0], i - win.first, y)
    shear, dowel = np.zeros(n_j), np.zeros(n_j)
    for run in raw.runs:
        if run.q.shape[0] == 0 or run.window.last == run.window.first:
            continue
        sh, dw = joint_shear_extremes(run.window.basis, run.q)
        at = slice(run.window.first, run.window.last)
        shear[at] = np.maximum(shear[at], sh)
        dowel[at] = np.maximum(dowel[at], dw)
    keep = map_instants(t_q.size)
    x = map_x(whole.road)
    w = np.zeros((keep.size, x.size))
    rows = np.arange(keep.size)
    stops = np.array([r.stop for r in raw.runs])
    which = np.searchsorted(stops, keep, side="right")
    for k in np.unique(which):
        run = raw.runs[int(k)]
        cols, phi = _map_maps(system, run.window, y)
        mine = which == k
        w[np.ix_(rows[mine], cols)] = run.q[keep[mine] - run.start] @ phi
    front = sched.positions(t_q[keep], system.vehicle.offsets[:1])[:, 0]
    return StateOutputs(lte, shear, dowel, kept_map(whole.road, y, t_q[keep], w, front, x))
