"""What a passage over a road of jointed slabs gives beyond the kernels (docs/road.md, "Outputs of a
passage"): the largest deflection under the wheels, at the probes and of stress per slab, the load
transfer efficiency and the shear of each joint as the first axle crosses it, and the deflection under
the wheel path along the road against time (the space–time map).

Every value is read from what one integration stored (:class:`~pavedyn.integrators.RawPassage`): the
kernels' statistics (the extremes of every step at each slab's middle and each probe), the observations
under the wheels (kept at every step over a road) and the modal states (every ``output_dt`` and at both
ends of each segment: the joints' LTE, shear and dowel forces, the space–time map).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from pavedyn.slab.loads import Load
from pavedyn.slab.road import Road, RoadBasis, static_lte

if TYPE_CHECKING:
    from pavedyn.coupling import CoupledSystem, Schedule
    from pavedyn.integrators.passage import RawPassage

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

MAP_SPACING_M = 0.05
"""Spacing [m] of the space–time map's points along the road."""

MAP_MAX_INSTANTS = 300
"""Most instants of the space–time map (stored states, evenly thinned): ≤ 300 × 500 float32 values
(0.6 MB) per passage on the bundled road, whatever the speed."""


@dataclass(frozen=True)
class RoadMap:
    """The deflection under a wheel path along the road against time (a space–time map).

    Attributes:
        t: instants [s] (stored states of the passage), (n_t,).
        x: road coordinates [m], every :data:`MAP_SPACING_M` from the first slab's leading edge to the
            last one's trailing edge, (n_x,); the deflection is 0 in the gaps.
        w: deflection [m], downwards positive, (n_t, n_x), float32.
        y: the wheel path [m] (the first axle's).
        gaps: (x_start, x_end) [m] of each joint's opening.
        x_front: position of the first axle [m] at each instant, (n_t,).
    """

    t: FloatArray
    x: FloatArray
    w: NDArray[np.float32]
    y: float
    gaps: tuple[tuple[float, float], ...]
    x_front: FloatArray


@dataclass(frozen=True)
class RoadPassage:
    """What a passage over a road gives beyond the summary's columns.

    Attributes:
        lte_static: the static LTE of each joint under the first axle's static load at the same place
            (:func:`pavedyn.slab.road.static_lte`): the quasi-static reference of ``lte_j<i>``.
        map: the space–time map (:class:`RoadMap`).
    """

    lte_static: tuple[float, ...]
    map: RoadMap


def slab_middles(basis: RoadBasis) -> tuple[tuple[float, float], ...]:
    """The middle (x, y) [m] of each slab in road coordinates: the one slab's ``w_max_mm`` point,
    slab by slab."""
    ly = basis.road.width
    return tuple((0.5 * (lo + hi), 0.5 * ly) for lo, hi in basis.road.intervals)


def first_path(system: CoupledSystem) -> float:
    """The first axle's wheel path y [m] (its first one, if its load is split between several)."""
    return float(system.contact_paths[0][0])


def lte_instants(system: CoupledSystem, basis: RoadBasis, sched: Schedule) -> FloatArray:
    """When the first axle's load reaches the end of each joint's approach slab [s], one per joint: a
    point load's position, or a contact patch's front edge, at x_end of the approach slab (the load
    wholly on the approach slab, against the joint, as a falling weight's plate is placed). These are
    the schedule's marks (:attr:`pavedyn.coupling.CoupledSystem.joint_marks`): segment ends, at which
    every integrator lands a step and stores the modal state."""
    if len(sched.marks) != len(basis.road.joints):
        raise ValueError(
            f"the schedule marks {len(sched.marks)} instants for {len(basis.road.joints)} joints: "
            "make it with CoupledSystem.schedule"
        )
    return np.array(sched.marks, dtype=float)


def states_at(t_stored: FloatArray, q: FloatArray, t: FloatArray) -> FloatArray:
    """Modal states at the instants t [s] from the stored ones at t_stored (non-decreasing, a segment
    end twice), (len t, n_modes): the state stored at t (a passage's LTE instants are segment ends, so
    stored: :func:`lte_instants`), else the line through the last two stored before t, extended to t.
    Never through a state after t: the LTE instant is the load's last one on the approach slab, and the
    next stored state may have it on the next slab, a jump a line between the two would smear (a point
    wheel 3.5 cm past the face gives nearly 1/LTE)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    out = np.empty((t.size, q.shape[1]))
    for k, tk in enumerate(t):
        i = max(int(np.searchsorted(t_stored, tk, side="right")) - 1, 0)
        earlier = np.flatnonzero(t_stored[:i] < t_stored[i])
        if abs(tk - t_stored[i]) <= 1e-9 or earlier.size == 0:  # a state stored at t (1 ns)
            out[k] = q[i]
            continue
        j = int(earlier[-1])
        s = (tk - t_stored[i]) / (t_stored[i] - t_stored[j])
        out[k] = q[i] + s * (q[i] - q[j])
    return out


def joint_ltes(
    system: CoupledSystem, basis: RoadBasis, sched: Schedule, t: FloatArray, q: FloatArray
) -> FloatArray:
    """The LTE w(leave face)/w(approach face) of each joint on the first axle's wheel path at the
    instant that axle's load reaches the joint (:func:`lte_instants`), from the stored states q
    (n, n_modes) at t [s] (:func:`states_at`), (n_joints,)."""
    q_at = states_at(t, q, lte_instants(system, basis, sched))
    y = first_path(system)
    return np.array([joint_lte(basis, q_at[i], i, y) for i in range(len(basis.road.joints))])


def joint_lte(basis: RoadBasis, q: FloatArray, joint: int, y: float) -> float:
    """w(leave face)/w(approach face) of joint ``joint`` on the path y [m] in the state q (n_modes,)."""
    wa, wl = basis.face_deflections(q, joint, y)
    return float(wl / wa)


def joint_points(basis: RoadBasis, joint: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Points y [m] across joint ``joint`` where its shear is read, the interlock's k [N/m per m] there
    and each point's dowel share [N/m per m of relative deflection] (the dowel's k_d over its spacing
    at a dowel, 0 elsewhere): the shear per metre at y is (k + share)·Δ(y)."""
    j = basis.road.joints[joint]
    width = basis.road.width
    y = np.linspace(0.0, width, 97)
    share = np.zeros(y.size)
    if j.dowels is not None:
        yd = j.dowels.positions(width)
        kd = j.dowels.stiffness(basis.road.gaps[joint]) / j.dowels.spacing
        y = np.concatenate([y, yd])
        share = np.concatenate([share, np.full(yd.size, kd)])
    return y, np.full(y.size, j.k), share


@cache
def _joint_maps(
    basis: RoadBasis,
) -> tuple[FloatArray, FloatArray, IntArray, FloatArray, IntArray]:
    """The linear maps of every joint's shear from modal coordinates, once per road: the relative face
    deflection Δ at the points that carry shear (:func:`joint_points`; none of the interlock's with
    k = 0), (n_modes, n_points), their stiffness per metre there (n_points,) and joint (n_points,), and
    each dowel's force (n_modes, n_dowels) and joint (n_dowels,): the face deflections and dowel forces
    of unit modal coordinates, every joint side by side so that a passage's states meet them in one
    product each."""
    unit = np.eye(basis.n_modes)
    none = np.zeros((basis.n_modes, 0))
    delta, stiff, at, forces, at_d = [none], [np.zeros(0)], [np.zeros(0)], [none], [np.zeros(0)]
    for i in range(len(basis.road.joints)):
        y, k, share = joint_points(basis, i)
        carry = (k + share) > 0.0
        wa, wl = basis.face_deflections(unit, i, y[carry])
        delta.append(wa - wl)
        stiff.append((k + share)[carry])
        at.append(np.full(int(carry.sum()), i))
        f = basis.dowel_forces(unit, i)
        forces.append(f)
        at_d.append(np.full(f.shape[1], i))
    return (
        np.ascontiguousarray(np.concatenate(delta, axis=1)),
        np.concatenate(stiff),
        np.concatenate(at).astype(np.int64),
        np.ascontiguousarray(np.concatenate(forces, axis=1)),
        np.concatenate(at_d).astype(np.int64),
    )


def _largest_per_joint(values: FloatArray, joint: IntArray, n: int) -> FloatArray:
    """The largest of ``values`` (n_states, n_columns) over the states and each joint's columns, (n,); 0
    for a joint without columns."""
    out = np.zeros(n)
    if values.size:
        np.maximum.at(out, joint, values.max(axis=0))
    return out


def joint_shear_extremes(basis: RoadBasis, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The largest shear per metre of each joint [N/m] over the states q (n, n_modes) and across its
    width (interlock k·Δ, dowels k_d·Δ over their spacing), and the largest force of one dowel [N] (0
    without dowels), each (n_joints,). Both are linear in q (:func:`_joint_maps`): a passage stores
    thousands of states, which the road's modes would otherwise be contracted with point by point."""
    n = len(basis.road.joints)
    delta, stiff, at, forces, at_d = _joint_maps(basis)
    shear = _largest_per_joint(np.abs(q @ delta) * stiff, at, n)
    dowel = _largest_per_joint(np.abs(q @ forces), at_d, n)
    return shear, dowel


def wheel_maxima(
    basis: RoadBasis,
    x_axles: FloatArray,
    w_wheel: FloatArray,
    exact: FloatArray,
    x_at_exact: FloatArray,
) -> FloatArray:
    """The largest deflection under the wheels on each slab [m], (n_slabs,), NaN where no wheel went.

    ``x_axles`` and ``w_wheel`` (n, n_axles): the axles' positions [m] and the deflection under them at
    the observations (over a road the study keeps them at every step); ``exact`` (n_axles,): each
    axle's largest deflection over every step (the kernels' statistics, −inf for an axle never on the
    road), reached at ``x_at_exact`` [m]. A wheel belongs to the slab its axle is over
    (:meth:`~pavedyn.slab.road.Road.slab_at`; none while over a gap). Each axle's own extreme goes to
    the slab it was reached on, so the largest of these is the kernels' ``w_wheel_max_mm`` exactly
    whatever the observations kept."""
    road = basis.road
    out = np.full(len(road.slabs), -np.inf)
    on = road.slab_at(x_axles)
    for s in range(out.size):
        here = on == s
        if here.any():
            out[s] = float(np.max(w_wheel[here]))
    where = road.slab_at(x_at_exact)
    for j, value in enumerate(exact):
        if np.isfinite(value) and where[j] >= 0:
            out[where[j]] = max(out[where[j]], float(value))
    out[~np.isfinite(out)] = np.nan
    return out


def probe_maxima(basis: RoadBasis, probes: Sequence[tuple[float, float]], w_max: FloatArray) -> FloatArray:
    """The largest deflection at the probes on each slab [m] from each probe's largest (``w_max``,
    (n_probes,), the kernels' statistics over every step), (n_slabs,), NaN for a slab without probes."""
    out = np.full(len(basis.road.slabs), np.nan)
    if not probes:
        return out
    on = basis.road.slab_at([p[0] for p in probes])
    for s in range(out.size):
        if np.any(on == s):
            out[s] = float(np.max(w_max[on == s]))
    return out


def map_x(road: Road) -> FloatArray:
    """The space–time map's points x [m] along the road, every :data:`MAP_SPACING_M`."""
    return np.linspace(0.0, road.length, int(np.ceil(road.length / MAP_SPACING_M)) + 1)


@cache
def _map_table(basis: RoadBasis, y: float) -> tuple[FloatArray, FloatArray]:
    """The space–time map's points x [m] along the road and the modes there on the path y [m],
    (n_modes, n_x), once per road and path."""
    x = map_x(basis.road)
    phi, _ = basis.path_table(y, x)
    return x, phi


def map_instants(n: int) -> IntArray:
    """Which of n stored states the space–time map keeps: at most :data:`MAP_MAX_INSTANTS`, evenly."""
    return np.unique(np.linspace(0, n - 1, min(n, MAP_MAX_INSTANTS)).round().astype(int))


def road_map(basis: RoadBasis, y: float, t: FloatArray, q: FloatArray, x_front: FloatArray) -> RoadMap:
    """The space–time map (:class:`RoadMap`) on the path y [m] of the stored states q (n, n_modes) at t
    [s], the first axle then at x_front [m] (n,); at most :data:`MAP_MAX_INSTANTS` of them, evenly."""
    keep = map_instants(t.size)
    x, phi = _map_table(basis, float(y))
    return kept_map(basis.road, y, t[keep], q[keep] @ phi, x_front[keep], x)


def kept_map(
    road: Road, y: float, t: FloatArray, w: FloatArray, x_front: FloatArray, x: FloatArray
) -> RoadMap:
    """The :class:`RoadMap` of the deflections w [m] (n_kept, n_x) at the points x [m] (:func:`map_x`)
    and the kept instants t [s] (:func:`map_instants`), the first axle then at x_front [m]."""
    gaps = tuple((hi, lo) for (_, hi), (lo, _) in zip(road.intervals[:-1], road.intervals[1:], strict=True))
    return RoadMap(
        t=t.copy(),
        x=x,
        w=w.astype(np.float32),
        y=y,
        gaps=gaps,
        x_front=np.asarray(x_front, dtype=float),
    )


@cache
def _static_ltes(
    basis: RoadBasis, G0: float, y: float, patch: tuple[float, float] | None
) -> tuple[float, ...]:
    """The static LTE of each joint (:func:`pavedyn.slab.road.static_lte`) under a load G0 [N] on the
    path y [m] at the end of the approach slab, a point or a patch (a, b) [m] whose front edge is there;
    the same for every passage of a study, so once per road and load."""
    out = []
    for i in range(len(basis.road.joints)):
        x_end = basis.road.intervals[i][1]
        if patch is None:
            load = Load(G0, x_end, y)
        else:
            load = Load(G0, x_end - 0.5 * patch[0], y, patch[0], patch[1])
        out.append(float(static_lte(basis, i, y, load)))
    return tuple(out)


@dataclass(frozen=True)
class StateOutputs:
    """What a passage's stored modal states give (:func:`state_outputs`): each joint's LTE, largest
    shear per metre [N/m] and largest dowel force [N], (n_joints,) each, and the space–time map."""

    lte: FloatArray
    shear: FloatArray
    dowel: FloatArray
    map: RoadMap


def state_outputs(system: CoupledSystem, raw: RawPassage) -> StateOutputs:
    """:class:`StateOutputs` from the stored states in the road's modes (``raw.q``)."""
    basis = system.basis
    assert isinstance(basis, RoadBasis) and raw.q is not None and raw.q_index is not None
    sched = raw.schedule
    t_q, q = raw.t[raw.q_index], raw.q
    lte = joint_ltes(system, basis, sched, t_q, q)
    shear, dowel = joint_shear_extremes(basis, q)
    front = sched.positions(t_q, system.vehicle.offsets[:1])[:, 0]
    return StateOutputs(lte, shear, dowel, road_map(basis, first_path(system), t_q, q, front))


def passage_road_outputs(
    system: CoupledSystem,
    raw: RawPassage,
    probes: Sequence[tuple[float, float]],
    states: StateOutputs | None = None,
) -> tuple[dict[str, float], RoadPassage]:
    """The summary columns of a passage over a road (docs/case-files.md: ``w_wheel_max_mm_s<i>``,
    ``w_probe_max_mm_s<i>``, ``lte_j<i>``, ``joint_shear_max_kN_per_m_j<i>``, ``dowel_force_max_kN_j<i>``)
    and its :class:`RoadPassage`. ``raw``: the passage with its statistics and stored modal states;
    ``states``: what those give, if already taken (an active window's, from its own modes:
    :func:`pavedyn.window_outputs.window_state_outputs`), else :func:`state_outputs`."""
    basis = system.basis
    assert isinstance(basis, RoadBasis)
    st = raw.stats
    assert st is not None and raw.q_index is not None
    sched = raw.schedule
    offsets = system.vehicle.offsets
    out: dict[str, float] = {}
    # Per slab: under the wheels (observations, with each axle's exact extreme) and at the probes.
    if raw.w_wheel is not None:
        t_exact = st.time_of_maximum("wheel")
        x_exact = np.array(
            [
                float(sched.positions(np.array([tt]), offsets)[0, j]) if np.isfinite(tt) else np.nan
                for j, tt in enumerate(t_exact)
            ]
        )
        per_slab = wheel_maxima(
            basis, sched.positions(raw.t, offsets), raw.w_wheel, st.maximum("wheel"), x_exact
        )
        for s, v in enumerate(per_slab, start=1):
            out[f"w_wheel_max_mm_s{s}"] = float(v * 1e3)
    # The kernels observe the middle, the probes, then each slab's middle (study.run_passage).
    w_max = st.maximum("w")
    middles = w_max[1 + len(probes) :]
    if middles.size == len(basis.road.slabs):
        for s, v in enumerate(middles, start=1):
            out[f"w_max_mm_s{s}"] = float(v * 1e3)
    if probes:
        at = probe_maxima(basis, probes, w_max[1 : 1 + len(probes)])
        for s, v in enumerate(at, start=1):
            out[f"w_probe_max_mm_s{s}"] = float(v * 1e3)
    # Per joint: LTE as the first axle reaches the joint, the largest shear over the stored states.
    got = state_outputs(system, raw) if states is None else states
    y = first_path(system)
    G0 = float(system.vehicle.G[0]) / len(system.contact_paths[0])
    for i in range(len(basis.road.joints)):
        out[f"lte_j{i + 1}"] = float(got.lte[i])
        out[f"joint_shear_max_kN_per_m_j{i + 1}"] = float(got.shear[i] * 1e-3)
        out[f"dowel_force_max_kN_j{i + 1}"] = float(got.dowel[i] * 1e-3)
    lte_static = _static_ltes(basis, G0, y, system.contact_patch)
    return out, RoadPassage(lte_static=lte_static, map=got.map)
