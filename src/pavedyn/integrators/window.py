"""A passage over a road integrated in an active window of slabs (docs/road.md, "Active window").

The road's global modes each span every slab, so a step in them costs O(slabs) and a passage O(slabs²).
Here each segment of the passage's schedule (:class:`pavedyn.coupling.Schedule`) is integrated only on
the slabs near the vehicle: those a wheel loads during the segment, plus ``margin`` slabs on either
side (clipped to the road), in the modes of that sub-road (its own :class:`~pavedyn.slab.road.RoadBasis`:
the stacked modal coordinates of its slabs and the joints inside it). A step then costs O(window), the
passage O(slabs).

Where consecutive segments have different windows the state moves from one to the next at the segment
end: the per-slab coordinates p = V_w·q of the old window (and ṗ), restricted to the slabs kept, zeros
for the slabs entering (at rest), projected on the new window's modes q' = V_w'ᵀ·M_w'·p'/m_w' (exact:
the window keeps all its modes, which span its slabs' Ritz space). A slab left behind is dropped with
its remaining vibration, which would act on the window only through one joint: the approximation.

The stored states stay in their windows' modes (:class:`WindowedPassage`, one :class:`WindowRun` per
run of segments with one window), and the outputs a study passage reads from them are linear in q:
L·q_road = (L·E·V_w)·q_w, so each is evaluated in the window's own modes through that window's small
maps (:mod:`pavedyn.window_outputs`: the road's largest deflection on its search grid, the joints' LTE,
shear and dowel forces, the space–time map), O(window) per state. Only what needs the
whole road's modes (the stresses, the modal states of the histories) maps them,
q_road = Vᵀ·M·E·V_w·q_w/m_road (exact in the Ritz space; E puts the window's slabs in the road's
stacked coordinates; :meth:`WindowedPassage.in_road_modes`), O(window × road) per state. The statistics
of the pieces are merged as one passage's; the observation points (the middle, probes, each slab's
middle) are observed in the window's modes, 0 on a slab outside it.

The kernels are the ordinary ones, called once per run of segments with one window (their ``y_end``
returns the state at the run's end); each window size compiles its kernel once per machine. Windows of
equal sub-roads (the same slabs and joints) share their eigenproblem and tables, shifted along x.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from itertools import pairwise
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pavedyn.coupling import CoupledSystem, Schedule
from pavedyn.integrators import kernels, specialised
from pavedyn.integrators.arrays import SlabArrays, segment_tables, slab_arrays, surface_arrays, vehicle_arrays
from pavedyn.integrators.passage import (
    _FIRST_STEP,
    PassageStats,
    RawPassage,
    _first_step,
    _obs_every,
    _q_every,
    _stat_reference,
    integrate_modal,
    integrate_rk4,
    modal_coefficients,
    point_names,
)
from pavedyn.slab.road import Road, RoadBasis

F64 = NDArray[np.float64]

DEFAULT_MARGIN = 1
"""Slabs kept on either side of those under the wheels."""


def segment_windows(
    system: CoupledSystem, sched: Schedule, margin: int = DEFAULT_MARGIN
) -> NDArray[np.int64]:
    """The window (first, last slab, inclusive) of each segment, (n_seg, 2): the slabs the axles load
    during the segment (:meth:`~pavedyn.coupling.CoupledSystem.interval_slabs` of their intervals) with
    ``margin`` more on either side, clipped to the road. A segment in which no axle loads the road
    keeps the window before it (the road vibrates on), or before the first loaded one takes that one's
    (the road is at rest)."""
    if not isinstance(system.basis, RoadBasis):
        raise ValueError("segment_windows: the system's basis is not a road (RoadBasis)")
    if not (isinstance(margin, int) and margin >= 1):
        # With margin 0 a window's end slab carries a wheel, and a contact patch spanning the joint
        # beyond it would load a slab outside the window.
        raise ValueError(f"window margin = {margin!r}: must be an integer ≥ 1")
    n = len(system.basis.road.slabs)
    idx = sched.intervals
    out = np.full((idx.shape[0], 2), -1, dtype=np.int64)
    for s in range(idx.shape[0]):
        touched = [i for k in idx[s] if k >= 0 for i in system.interval_slabs(int(k))]
        if touched:
            out[s] = max(0, min(touched) - margin), min(n - 1, max(touched) + margin)
    loaded = np.flatnonzero(out[:, 0] >= 0)
    if loaded.size == 0:
        out[:] = (0, min(n - 1, margin))
        return out
    out[: loaded[0]] = out[loaded[0]]
    for s in range(loaded[0] + 1, out.shape[0]):
        if out[s, 0] < 0:
            out[s] = out[s - 1]
    return out


def sub_road(road: Road, first: int, last: int) -> Road:
    """Slabs ``first`` to ``last`` (inclusive) of ``road`` with the joints between them, as a road from
    x = 0 (no approach or exit)."""
    return Road(road.slabs[first : last + 1], road.joints[first:last], road.gaps[first:last])


@dataclass(frozen=True)
class Window:
    """The modes of one window of slabs and what the kernels take for it, in the whole road's ξ.

    Attributes:
        first, last: the window's slabs (inclusive).
        basis: the sub-road's basis (every mode kept).
        slab: the kernels' arrays: the sub-road's tables shifted to the window's place, ``tab_of``
            indexed by the whole road's loaded intervals (−1 for those outside the window).
        rows: the window's slice of the whole road's stacked slab coordinates.
        whole: the whole road's basis.
    """

    first: int
    last: int
    basis: RoadBasis
    slab: SlabArrays
    rows: slice
    whole: RoadBasis

    @cached_property
    def to_road(self) -> F64:
        """(n_road_modes, n_window_modes): q_road = to_road·q_w (module docstring; needs the whole road's
        modes, built on first use)."""
        V, b = self.whole.vectors, self.basis
        m = (V[self.rows].T * self.whole.slab_masses[self.rows][None, :]) @ b.vectors / self.whole.road_mass
        return np.ascontiguousarray(m)

    def road_shapes(self, x: F64, y: F64, path: bool = False) -> F64:
        """The window's modes at road points (x, y) [m] (n,), (n_modes, n): 0 on a slab outside the
        window and in the gaps; each point on the slab the whole road puts it on, in that slab's own
        coordinates (no rounding of the window's own slab positions). ``path``: y is one wheel path
        (a scalar) and the values come from the slabs' ``path_table``, as the road's space–time map."""
        whole, b = self.whole, self.basis
        out = np.zeros((b.n_modes, x.size))
        on = whole.road.slab_at(x)
        for i in range(self.first, self.last + 1):
            m = on == i
            if not m.any():
                continue
            k = i - self.first
            sb = b.slab_bases[k]
            local = x[m] - whole.road.starts[i]
            phi = sb.path_table(float(y), local)[0] if path else sb.shapes_at(local, y[m])
            out[:, m] = b.vectors[b.offsets[k] : b.offsets[k + 1]].T @ phi
        return out

    @property
    def n_modes(self) -> int:
        return self.basis.n_modes

    def to_slabs(self, q: F64) -> F64:
        """The window's slab coordinates p = V_w·q (…, n_rows) of its modal coordinates q (…, n_modes)."""
        return np.asarray(q @ self.basis.vectors.T, dtype=float)

    def from_slabs(self, p: F64) -> F64:
        """The projection q = V_wᵀ·M_w·p/m_w of slab coordinates p (…, n_rows) on the window's modes."""
        return np.asarray(p @ self.projection, dtype=float)

    @cached_property
    def projection(self) -> F64:
        """M_w·V_w/m_w (n_rows, n_modes): :meth:`from_slabs`' matrix."""
        b = self.basis
        return np.ascontiguousarray(b.slab_masses[:, None] * b.vectors / b.road_mass)


def _shared(system: CoupledSystem, road: Road) -> tuple[RoadBasis, CoupledSystem]:
    """The sub-road's basis and a system on it (built once per distinct sub-road and system)."""
    cache: dict[Road, tuple[RoadBasis, CoupledSystem]] = system.__dict__.setdefault("_window_roads", {})
    if road not in cache:
        basis = RoadBasis(road)
        sub = CoupledSystem(
            system.vehicle, basis, system.y_track, system.contact_patch, 0.0, 0.0, system.wheel_paths, None
        )
        cache[road] = (basis, sub)
    return cache[road]


def window(system: CoupledSystem, first: int, last: int) -> Window:
    """The window of slabs ``first``…``last`` of ``system``'s road (built once per system)."""
    cache: dict[tuple[int, int], Window] = system.__dict__.setdefault("_windows", {})
    key = (int(first), int(last))
    if key in cache:
        return cache[key]
    whole = system.basis
    assert isinstance(whole, RoadBasis)
    basis, sub = _shared(system, sub_road(whole.road, first, last))
    x_a = whole.road.starts[first]
    own = slab_arrays(sub)
    # The whole road's loaded intervals on the window's slabs are the sub-road's, shifted by x_a (a
    # window's end slabs carry no wheel, margin ≥ 1, so no interval is cut differently there).
    tab_of = np.full((own.tab_of.shape[0], len(system.loaded)), -1, dtype=np.int64)
    scale = max(1.0, whole.road.length)
    for k, (lo, hi) in enumerate(system.loaded):
        if not all(first <= i <= last for i in system.interval_slabs(k)):
            continue
        match = [
            ks
            for ks, (a, b) in enumerate(sub.loaded)
            if abs(a + x_a - lo) <= 1e-12 * scale and abs(b + x_a - hi) <= 1e-12 * scale
        ]
        if len(match) == 1:
            tab_of[:, k] = own.tab_of[:, match[0]]
    slab = own._replace(tab_x0=own.tab_x0 + x_a, tab_of=tab_of)
    rows = slice(whole.offsets[first], whole.offsets[last + 1])
    out = Window(key[0], key[1], basis, slab, rows, whole)
    cache[key] = out
    return out


def window_point_factors(
    system: CoupledSystem, win: Window, probes: Sequence[tuple[float, float]]
) -> tuple[NDArray[np.int64], F64, F64]:
    """The observation points (the whole road's middle point, then ``probes`` in road coordinates) on
    the window's slabs, and their factors in the window's modes
    (:meth:`~pavedyn.coupling.CoupledSystem.point_factors` of the sub-road's system): (their indices
    among the points, Xp, Yp), kept per window and probes. The others read 0 in the window (its
    slabs only move), and are left out of its kernel: observed, they would cost O(road) per step."""
    cache: dict[tuple[Any, ...], tuple[NDArray[np.int64], F64, F64]] = system.__dict__.setdefault(
        "_window_points", {}
    )
    key = (win.first, win.last, tuple((float(x), float(y)) for x, y in probes))
    if key not in cache:
        whole = system.basis
        assert isinstance(whole, RoadBasis)
        _, sub = _shared(system, sub_road(whole.road, win.first, win.last))
        x_a = whole.road.starts[win.first]
        pts = [system.mid_point, *key[2]]
        on = whole.road.slab_at(np.array([x for x, _ in pts]))
        sel = np.flatnonzero((on >= win.first) & (on <= win.last)).astype(np.int64)
        Xp, Yp = sub.point_factors(tuple((pts[i][0] - x_a, pts[i][1]) for i in sel))
        cache[key] = (sel, np.ascontiguousarray(Xp[1:]), np.ascontiguousarray(Yp[1:]))
    return cache[key]


def _runs(windows: NDArray[np.int64]) -> list[tuple[int, int]]:
    """Runs [s0, s1) of consecutive segments with one window."""
    change = np.flatnonzero(np.any(windows[1:] != windows[:-1], axis=1)) + 1
    bounds = [0, *change.tolist(), windows.shape[0]]
    return list(pairwise(bounds))


def _merge_stats(acc: F64, part: F64) -> None:
    """The statistics of a later piece of the passage into ``acc`` (columns of
    :data:`pavedyn.integrators.kernels.N_STAT`): extremes with their times (the first of equal ones
    kept), sums added."""
    k = kernels
    hi = part[:, k.STAT_MAX] > acc[:, k.STAT_MAX]
    acc[hi, k.STAT_MAX], acc[hi, k.STAT_T_MAX] = part[hi, k.STAT_MAX], part[hi, k.STAT_T_MAX]
    lo = part[:, k.STAT_MIN] < acc[:, k.STAT_MIN]
    acc[lo, k.STAT_MIN], acc[lo, k.STAT_T_MIN] = part[lo, k.STAT_MIN], part[lo, k.STAT_T_MIN]
    for c in (k.STAT_SUM, k.STAT_SUM_SQ):
        acc[:, c] += part[:, c]


@dataclass(frozen=True)
class WindowRun:
    """The states a passage stored during one run of segments with one window.

    Attributes:
        window: the run's window.
        q: the states in the window's modes, (n, window.n_modes).
        start: the first state's row among the passage's stored states (``q_index``).
    """

    window: Window
    q: F64
    start: int

    @property
    def stop(self) -> int:
        return self.start + self.q.shape[0]


@dataclass(frozen=True)
class WindowedPassage(RawPassage):
    """A passage integrated in an active window (:func:`integrate_windowed`): a
    :class:`~pavedyn.integrators.passage.RawPassage` whose stored states are kept in their windows' modes,
    ``runs`` (in order: the rows of ``q_index``), and ``q`` is None unless mapped to the whole road's modes
    (:meth:`in_road_modes`)."""

    runs: tuple[WindowRun, ...] = ()

    def in_road_modes(self) -> WindowedPassage:
        """The passage with ``q`` in the whole road's modes (O(window × road) per state)."""
        if self.q is not None or self.q_index is None:
            return self
        n = self.whole.n_modes
        q = np.concatenate([np.zeros((0, n)), *(r.q @ r.window.to_road.T for r in self.runs)])
        return replace(self, q=q)

    @property
    def whole(self) -> RoadBasis:
        """The whole road's basis."""
        return self.runs[0].window.whole

    def finite_states(self) -> NDArray[np.bool_]:
        """Whether each stored state is finite, (n_q,)."""
        return np.concatenate([np.zeros(0, dtype=bool), *(np.isfinite(r.q).all(axis=1) for r in self.runs)])


def integrate_windowed(
    system: CoupledSystem,
    speed: float,
    r0: ArrayLike | None,
    dt: float,
    *,
    integrator: Literal["modal", "rk4"] = "modal",
    margin: int = DEFAULT_MARGIN,
    dt_out: float | None = None,
    store_q: bool = False,
    q_dt_out: float | None = None,
    probes: Sequence[tuple[float, float]] = (),
    tol: float = 1e-7,
    max_iter: int = 20,
    specialise: bool = True,
    windows: NDArray[np.int64] | None = None,
    road_states: bool = True,
) -> RawPassage:
    """One passage over a road by ``integrator`` (``"modal"`` or ``"rk4"``, the arguments as
    :func:`pavedyn.integrators.passage.integrate_modal`'s and ``integrate_rk4``'s), integrated in the
    active window of slabs of each segment (module docstring; ``margin`` slabs either side). Where every
    segment's window is the whole road this is the ordinary integrator, exactly (a plain
    :class:`~pavedyn.integrators.passage.RawPassage`); else a :class:`WindowedPassage`, whose stored
    states (``store_q``) are kept in their windows' modes and, with ``road_states``, also mapped to the
    whole road's modes as ``q`` (O(window × road) per state: without it the outputs read them through
    :mod:`pavedyn.window_outputs`, O(window)). ``windows`` (n_seg, 2): each
    segment's window (first, last slab) instead of :func:`segment_windows`' (never the ordinary
    integrator then: the tests' handle). Under :func:`~pavedyn.integrators.passage.first_step_only`
    each run of one window integrates its first step only, which loads every window's kernel."""
    if integrator not in ("modal", "rk4"):
        raise ValueError(f"integrate_windowed: integrator = {integrator!r}, must be 'modal' or 'rk4'")
    sched = system.schedule(speed)
    wins = segment_windows(system, sched, margin) if windows is None else np.asarray(windows, dtype=np.int64)
    n_seg = sched.breaks.size - 1
    if wins.shape != (n_seg, 2):
        raise ValueError(f"windows must have shape ({n_seg}, 2) (one per segment), got {wins.shape}")
    n_slabs = len(system.basis.road.slabs)  # type: ignore[attr-defined]
    common: dict[str, Any] = {
        "dt_out": dt_out, "store_q": store_q, "q_dt_out": q_dt_out, "specialise": specialise,
        "probes": tuple(probes),
    }  # fmt: skip
    if windows is None and np.all(wins[:, 0] == 0) and np.all(wins[:, 1] == n_slabs - 1):
        if integrator == "modal":
            return integrate_modal(system, speed, r0, dt, tol=tol, max_iter=max_iter, **common)
        return integrate_rk4(system, speed, r0, dt, **common)

    steps = sched.steps(dt)
    obs_every = _obs_every(dt, dt_out)
    q_every = _q_every(dt, obs_every, q_dt_out)
    veh = vehicle_arrays(system)
    tanh = system.friction_law == "tanh"
    surface = surface_arrays(system)
    air = kernels.new_liftoff(system.vehicle.offsets.size)
    names = point_names(probes)
    ref = _stat_reference(system, len(names))
    n_p = len(names)
    n, na = system.n_dof, system.vehicle.offsets.size
    whole = system.basis
    assert isinstance(whole, RoadBasis)
    stat = kernels.new_stats(ref.size)
    iters = np.zeros(3, dtype=np.int64)
    pieces: list[tuple[F64, ...]] = []
    runs: list[WindowRun] = []
    q_ats: list[NDArray[np.int64]] = []
    n_obs, n_stored = 0, 0
    state = system.initial_state(r0)[: 2 * n]
    q_slabs = np.zeros((2, whole.offsets[-1]))  # p and ṗ of the road's stacked slab coordinates
    failed_at: int | None = None
    shift = sched.kernel_shift
    first_only = _FIRST_STEP.get()
    for s0, s1 in _runs(wins):
        win = window(system, int(wins[s0, 0]), int(wins[s0, 1]))
        Mw = win.n_modes
        qw = win.from_slabs(q_slabs[:, win.rows])
        y0 = np.concatenate([state, qw[0], qw[1]])
        part = replace(
            sched, breaks=sched.breaks[s0 : s1 + 1], on_slab=sched.on_slab[s0:s1],
            interval=sched.intervals[s0:s1],
        )  # fmt: skip
        st = steps[s0:s1]
        if first_only:  # each window's kernel loaded by one step (pavedyn.study.load_kernels)
            part, st = _first_step(part, st)
        sel, Xp, Yp = window_point_factors(system, win, probes)
        run_ref = _stat_reference(system, sel.size)
        seg_tab = segment_tables(win.slab, part.intervals)
        if np.any((part.intervals >= 0) & (seg_tab < 0)):
            raise AssertionError("a loaded axle without a table in its window")  # segment_windows' promise
        if store_q:
            n_q = kernels.n_observations(st, q_every)
            q_buf: F64 | None = np.empty((n_q, Mw))
            q_at: NDArray[np.int64] | None = np.full(n_q, -1, dtype=np.int64)
        else:
            q_buf, q_at = None, None
        y_end = np.empty_like(y0)
        structure = specialised.Structure.of(veh, Mw, 1, tanh, surface.present)
        kernel = specialised.passage_kernel(structure if specialise else structure.dense(), integrator)
        head = (
            y0, part.breaks + shift, np.ascontiguousarray(part.on_slab), st, float(speed), veh, win.slab,
            Xp, Yp,
        )  # fmt: skip
        if integrator == "modal":
            coefs, contacts = modal_coefficients(system, part, st, win.slab)
            out = kernel(
                *head, coefs, contacts, tanh, obs_every, run_ref, float(tol), int(max_iter), q_buf, q_every,
                q_at, surface, air, seg_tab, y_end,
            )  # fmt: skip
            it = out[8]
            iters[0] += it[0]
            iters[1] = max(iters[1], it[1])
            iters[2] += it[2]
        else:
            out = kernel(*head, tanh, obs_every, run_ref, q_buf, q_every, q_at, surface, air, seg_tab, y_end)
        t, w, P, wu, r, seg, part_stat, status = out[:8]
        end = t.size if status < 0 else int(status) + 1
        w_all_points = np.zeros((end, n_p))
        w_all_points[:, sel] = w[:end]
        pieces.append((t[:end] - shift, w_all_points, P[:end], wu[:end], r[:end], seg[:end] + s0))
        if q_buf is not None and q_at is not None:
            got = q_at >= 0
            runs.append(WindowRun(win, np.ascontiguousarray(q_buf[got]), n_stored))
            n_stored += int(np.count_nonzero(got))
            q_ats.append(q_at[got] + n_obs)
        if status >= 0:
            failed_at = n_obs + int(status)
            break
        n_obs += end
        # The points off the window read 0 at every grid point of the run, from its first.
        full = np.zeros_like(stat)
        full[:, 4:6] = part.breaks[0] + shift
        full[sel] = part_stat[: sel.size]
        full[n_p:] = part_stat[sel.size :]
        _merge_stats(stat, full)
        state = y_end[: 2 * n]
        q_slabs[:] = 0.0
        q_slabs[:, win.rows] = win.to_slabs(np.stack([y_end[2 * n : 2 * n + Mw], y_end[2 * n + Mw :]]))
    t_all, w_all, P_all, wu_all, r_all, seg_all = (np.concatenate(p) for p in zip(*pieces, strict=True))
    q_index = np.concatenate(q_ats).astype(np.int64) if store_q else None
    iterations = (int(iters[0]), int(iters[1]), int(iters[2])) if integrator == "modal" else None
    stats = None
    if failed_at is None:
        stat[:, kernels.STAT_T_MAX :] -= shift  # the times of the extremes
        stats = PassageStats.from_sums(stat, ref, sched.duration, int(steps.sum()), len(names), na, air)
    out_raw = WindowedPassage(
        t_all, w_all, P_all, r_all, seg_all, sched, failed_at, stats, iterations, None, wu_all, q_index,
        names, tuple(runs),
    )  # fmt: skip
    return out_raw.in_road_modes() if store_q and road_states else out_raw
