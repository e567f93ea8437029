"""The vehicle–slab system of one passage (docs/model.md#coupling and #a-passage).

A wheel on a loaded segment of the road (a slab) loads it and rides on its deflected surface; a
wheel off it rolls on rigid, flat ground. The road runs along x: a rigid approach of length
``approach`` before x = 0, the loaded intervals (ξ_start, ξ_end) of the path coordinate (the slab
[0, lx]; over a road of slabs (:class:`~pavedyn.slab.road.RoadBasis`) one per slab, with the rigid
gaps of the joints between, and with a contact patch longer than a gap one more where the patch
spans the joint), and a rigid exit of length ``exit``. At t = 0 the first axle is at x = −approach;
the passage ends when the last axle has passed the end of the loaded road plus ``exit``. Loads switch
on and off as axles enter and leave the loaded intervals, so a passage is cut into segments at those
instants, and every integrator lands a step on each of them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from itertools import pairwise
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pavedyn.slab.basis import SineBasis
from pavedyn.slab.protocol import ModalBasis
from pavedyn.slab.road import EDGE_ROUNDING, RoadBasis
from pavedyn.text import plural
from pavedyn.vehicles.model import AssembledVehicle

if TYPE_CHECKING:
    from pavedyn.profiles.surface import RoadSurface


@dataclass(frozen=True)
class Schedule:
    """Segments of a passage between the instants at which axles enter or leave a loaded interval.

    Attributes:
        speed: vehicle speed v [m/s].
        breaks: segment ends [s], from 0 to the passage's duration, shape (n_seg + 1,).
        on_slab: 1.0 where axle j is on a loaded interval during segment s, shape (n_seg, n_axles).
        x0: position x of the first axle at t = 0 [m]: −approach, and −a/2 more for a contact patch
            of length a (its front edge then reaches x = −approach at t = 0).
        start: path coordinate ξ of the first axle at t = 0 [m], −approach. The kernels place axle j
            at ξ_j = v·τ − offset_j on their own clock τ = t + ``kernel_shift``.
        loaded: the loaded intervals (ξ_start, ξ_end) of the path coordinate [m].
        interval: the loaded interval axle j is on during segment s, −1 off the road (rigid ground),
            int64 (n_seg, n_axles): it picks the axle's table of a tabulated basis
            (:func:`pavedyn.integrators.arrays.segment_tables`); ``on_slab`` is interval ≥ 0.
        marks: instants [s] at which the first axle reaches the path coordinates ``schedule`` was
            given as ``marks``, in their order: each is a break (a segment end, where every integrator
            lands a step and stores the state), e.g. a joint's LTE instant over a road.
    """

    speed: float
    breaks: NDArray[np.float64]
    on_slab: NDArray[np.float64]
    x0: float = 0.0
    start: float = 0.0
    loaded: tuple[tuple[float, float], ...] = ()
    interval: NDArray[np.int64] | None = None
    marks: tuple[float, ...] = ()

    @property
    def intervals(self) -> NDArray[np.int64]:
        """``interval``, or for a schedule made without it 0 where an axle is on the road."""
        if self.interval is not None:
            return self.interval
        return np.where(self.on_slab > 0.0, 0, -1).astype(np.int64)

    def positions(self, t: ArrayLike, offsets: ArrayLike) -> NDArray[np.float64]:
        """Axle positions x_j(t) = x0 + v·t − offset_j [m], shape (*t.shape, n_axles)."""
        return self.x0 + self.speed * np.asarray(t, dtype=float)[..., None] - np.asarray(offsets, dtype=float)

    @property
    def kernel_shift(self) -> float:
        """τ − t [s]: the kernels' clock, on which the first axle is at ξ = v·τ (0.0 without approach)."""
        return self.start / self.speed

    @property
    def duration(self) -> float:
        return float(self.breaks[-1])

    def steps(self, dt: float) -> NDArray[np.int64]:
        """Number of equal steps of each segment so that none exceeds ``dt`` [s]."""
        lengths = np.diff(self.breaks)
        return np.maximum(1, np.ceil(lengths / dt * (1.0 - 1e-12))).astype(np.int64)


def time_weights(t: NDArray[np.float64], segment: NDArray[np.int64]) -> NDArray[np.float64]:
    """Trapezoid weights [s] of observations taken segment by segment (a break appears twice)."""
    w = np.zeros(t.size)
    same = segment[1:] == segment[:-1]
    h = np.where(same, np.diff(t), 0.0)
    w[:-1] += 0.5 * h
    w[1:] += 0.5 * h
    return w


def schedule(
    offsets: ArrayLike,
    lx: float,
    speed: float,
    x0: float = 0.0,
    *,
    approach: float = 0.0,
    exit: float = 0.0,
    loaded: Sequence[tuple[float, float]] | None = None,
    marks: Sequence[float] = (),
) -> Schedule:
    """The segments of a passage at ``speed`` [m/s] of axles at ``offsets`` [m] along a path of length
    ``lx`` [m] (the slab's, or the slab's plus a contact patch's: then ``x0`` = −a/2), after a rigid
    ``approach`` [m] and followed by a rigid ``exit`` [m]; ``loaded``: the intervals (ξ_start, ξ_end)
    [m] of the path where an axle loads the road (default the whole path, (0, lx)). The first axle
    starts at ξ = −approach; the passage ends when the last one reaches ξ = lx + exit. ``marks``: path
    coordinates ξ [m] at whose instants (the first axle, ``offsets[0]``, there) a segment also ends
    (:attr:`Schedule.marks`; none outside the passage)."""
    if not speed > 0.0:
        raise ValueError(f"speed must be positive, got {speed!r}")
    if not (approach >= 0.0 and exit >= 0.0 and np.isfinite(approach) and np.isfinite(exit)):
        raise ValueError(f"approach and exit must be finite and ≥ 0 m, got {approach!r}, {exit!r}")
    intervals = ((0.0, float(lx)),) if loaded is None else tuple((float(a), float(b)) for a, b in loaded)
    off = np.asarray(offsets, dtype=float)
    duration = (approach + lx + exit + off.max()) / speed
    edges = [(approach + a + off) / speed for a, _ in intervals] + [
        (approach + b + off) / speed for _, b in intervals
    ]
    at = (approach + np.asarray(marks, dtype=float) + off[0]) / speed
    if not np.all((at >= 0.0) & (at <= duration)):
        raise ValueError(f"marks = {tuple(marks)!r} m: the first axle does not reach them in the passage")
    events = np.concatenate([[0.0, duration], *edges, at])
    events = events[(events >= 0.0) & (events <= duration)]
    breaks = np.unique(events)
    # Merge instants closer than round-off so that no segment is empty.
    keep = np.concatenate([[True], np.diff(breaks) > 1e-12 * duration])
    breaks = breaks[keep]
    breaks[-1] = duration
    # Each mark is the break it fell on (merged with an edge within round-off: that edge).
    at_break = tuple(float(breaks[np.argmin(np.abs(breaks - tk))]) for tk in at)
    mid = 0.5 * (breaks[:-1] + breaks[1:])
    x = speed * mid[:, None] - approach - off[None, :]
    # The intervals do not overlap and every end of one is a break: a segment lies within one or none.
    where = np.full(x.shape, -1, dtype=np.int64)
    for k, (a, b) in enumerate(intervals):
        where[(x > a) & (x < b)] = k
    on = (where >= 0).astype(float)
    return Schedule(
        float(speed), breaks, on, float(x0 - approach), float(-approach), intervals, where, at_break
    )  # fmt: skip


PATH_TABLE_TOLERANCE = 1e-8
"""Largest relative error of the mode-shape tables' cubic Hermite interpolation along a wheel path, for
the shortest wave of the basis (:func:`path_table_points`)."""

PATH_TABLE_MIN_POINTS = 3001
"""Fewest points of a mode-shape table: 2 mm on the 6 m slab of the bundled cases, whose numbers they
keep (the tolerance alone would give them 1200 or fewer)."""


def hermite_basis(s, dx):  # untyped: scalars in compiled code, arrays in NumPy
    """The cubic Hermite basis on a cell of length ``dx`` [m] at the fraction ``s`` ∈ [0, 1] of it: the one
    source of the interpolation of every mode-shape table along a path (the kernels'
    :func:`~pavedyn.integrators.kernels.x_factors_table`, which the quasi-static passage calls too, and the
    integral of :func:`patch_path_table`). With f0, f1 the values and f0', f1' the slopes [1/m] at the
    cell's ends: f = h00·f0 + h10·f0' + h01·f1 + h11·f1' and df/dx = g01·(f1 − f0) + g10·f0' + g11·f1'.
    Returns (h00, h10, h01, h11, g01, g10, g11); plain arithmetic, so that numba compiles it for scalars
    and NumPy runs it on arrays, with the same operations in the same order."""
    s2 = s * s
    s3 = s2 * s
    h00 = 2.0 * s3 - 3.0 * s2 + 1.0
    h10 = (s3 - 2.0 * s2 + s) * dx
    h01 = 3.0 * s2 - 2.0 * s3
    h11 = (s3 - s2) * dx
    g01 = 6.0 * (s - s2) / dx
    g10 = 3.0 * s2 - 4.0 * s + 1.0
    g11 = 3.0 * s2 - 2.0 * s
    return h00, h10, h01, h11, g01, g10, g11


def path_table_points(length: float, basis: ModalBasis) -> int:
    """Points of a table of mode shapes along a wheel path of ``length`` [m] (equally spaced, both
    ends) on a slab of ``basis`` (one slab's: a road's tables are sized by the slab they lie on).

    The cubic Hermite interpolant of φ on a grid of spacing h errs by at most h⁴·max|φ⁗|/384; for the
    shortest wave of the basis along x, φ = sin(2πx/λ) with λ_min = 2·lx/M (the M-th function along x
    has at most M half-waves), that is (2π·h/λ_min)⁴/384 of its amplitude, at most
    :data:`PATH_TABLE_TOLERANCE` for h = λ_min/(2π)·(384·tol)^¼ (≈ λ_min/142). The table has the points
    that spacing needs over ``length``, and at least :data:`PATH_TABLE_MIN_POINTS` over the slab's
    length lx, in proportion over a shorter piece of it (where a contact patch spans a joint)."""
    lx = basis.plate.lx
    lam = 2.0 * lx / max(int(basis.M), 1)
    h = lam / (2.0 * np.pi) * (384.0 * PATH_TABLE_TOLERANCE) ** 0.25
    share = min(1.0, length / lx)
    least = min(PATH_TABLE_MIN_POINTS, int(np.ceil((PATH_TABLE_MIN_POINTS - 1) * share * (1.0 - 1e-12))) + 1)
    return max(least, int(np.ceil(length / h)) + 1)


@dataclass(frozen=True)
class CoupledSystem:
    """A vehicle on a slab, or on a road of slabs. The arrays the kernels take are built from it, and
    kept with it, by :mod:`pavedyn.integrators.arrays` (this module knows nothing of the integrators).

    Attributes:
        vehicle: the assembled vehicle.
        basis: the slab's modal basis: the sine basis (evaluated analytically in the kernels) or any
            other (e.g. the free-edge basis, or a road's :class:`~pavedyn.slab.road.RoadBasis` over road
            coordinates), which the kernels take as tables of its mode shapes along each wheel path,
            one per loaded interval (:meth:`interval_table`), interpolated by cubic Hermite polynomials.
        y_track: wheel path y [m] of every axle; or several paths, between which each axle's load is
            split equally (e.g. the two wheels of an axle). The axle then rides on the mean deflection
            of its paths, the counterpart of the split load, so the coupling stays symmetric.
        contact_patch: None for point contact (docs/model.md#coupling, the paper's); or the sides (a along x,
            b along y) [m] of a rectangle over which every wheel presses uniformly and whose mean
            deflection it rides on: the load rolls onto the slab over the patch length instead of
            appearing at once, and its modal forces decay for modes shorter than the patch. The
            kernels then take the basis as tables of patch-averaged mode shapes along the path
            (:func:`patch_path_table`), over the path coordinate ξ = x + a/2 ∈ [0, lx + a].
        approach: length [m] of rigid road before the slab: the first axle starts at x = −approach
            (0: at the slab's entry edge, the paper's passage).
        exit: length [m] of rigid road after the slab that the last axle still travels (0: the
            passage ends as it leaves the slab).
        wheel_paths: None, or the lateral position y [m] of each contact point (the kernels' axles,
            in the vehicle's axle order), each on its own path instead of ``y_track``'s shared ones:
            an axle with a left and a right wheel is two contact points at the same offset. Any basis,
            point contact or patches, every integrator, and the stresses (each load on its own path).
        surface: None for the flat road (the paper's), or the road surface (profile, faulting steps,
            enveloping) that every wheel meets besides the slab's deflection, u = z − w
            (docs/model.md#coupling); the surface's x is ξ + ``x0``.
    """

    vehicle: AssembledVehicle
    basis: ModalBasis
    y_track: float | tuple[float, ...]
    contact_patch: tuple[float, float] | None = None
    approach: float = 0.0
    exit: float = 0.0
    wheel_paths: tuple[float, ...] | None = None
    surface: RoadSurface | None = None

    def __post_init__(self) -> None:
        for name in ("approach", "exit"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} = {value!r} m: must be finite and ≥ 0")
        ly = self.basis.plate.ly
        half = 0.0
        if self.contact_patch is not None:
            a, b = self.contact_patch
            if not (a > 0.0 and b > 0.0):
                raise ValueError(f"contact_patch = {self.contact_patch!r}: both sides must be positive")
            half = 0.5 * b
        n_axles = self.vehicle.offsets.size
        if self.wheel_paths is not None and len(self.wheel_paths) != n_axles:
            raise ValueError(
                f"wheel_paths = {self.wheel_paths!r}: one y per contact point, the vehicle has {n_axles}"
            )
        named = [("y_track", y) for y in self.paths] + [("wheel_paths", y) for y in self.wheel_paths or ()]
        for name, y in named:
            if not half <= y <= ly - half:
                where = "lies outside the slab" if half == 0.0 else "puts the contact patch over the side"
                raise ValueError(f"{name} = {y!r} m {where} ({half:g} ≤ y ≤ {ly - half:g})")

    @property
    def path_length(self) -> float:
        """Length [m] of the path coordinate the kernels use: lx, plus the patch length a."""
        a = 0.0 if self.contact_patch is None else self.contact_patch[0]
        return float(self.basis.plate.lx + a)

    @property
    def x0(self) -> float:
        """Position x of the first axle when its path coordinate is ξ = 0 [m]: 0, or −a/2 with a contact
        patch (at t = 0 it is at x0 − approach, :class:`Schedule`)."""
        return 0.0 if self.contact_patch is None else -0.5 * float(self.contact_patch[0])

    @cached_property
    def slabs(self) -> tuple[tuple[float, ModalBasis, NDArray[np.float64] | None], ...]:
        """Each slab along the road as (x_start [m], its own basis, V): the system's modes restricted to
        the slab are Vᵀ·φ of the slab's (V the slab's rows of the road's eigenvectors,
        :attr:`~pavedyn.slab.road.RoadBasis.vectors`), or the slab's own modes (V None) for one slab."""
        b = self.basis
        if not isinstance(b, RoadBasis):
            return ((0.0, b, None),)
        return tuple(
            (x0, sb, b.vectors[b.offsets[i] : b.offsets[i + 1]])
            for i, (x0, sb) in enumerate(zip(b.road.starts, b.slab_bases, strict=True))
        )

    @cached_property
    def _pieces(self) -> tuple[tuple[tuple[float, float], tuple[int, ...]], ...]:
        a = 0.0 if self.contact_patch is None else float(self.contact_patch[0])
        # Slab i is loaded while ξ (the patch's front edge) is in (x_i, x_i + lx_i + a).
        spans = [(x0, x0 + sb.plate.lx + a) for x0, sb, _ in self.slabs]
        ends = np.unique(np.array(spans).ravel())
        out = []
        for lo, hi in pairwise(ends):
            mid = 0.5 * (lo + hi)
            on = tuple(i for i, (a0, b0) in enumerate(spans) if a0 < mid < b0)
            if on and hi > lo:
                out.append(((float(lo), float(hi)), on))
        return tuple(out)

    @property
    def loaded(self) -> tuple[tuple[float, float], ...]:
        """The loaded intervals (ξ_start, ξ_end) of the path coordinate [m], in order along the road:
        one slab's [0, path_length]; over a road one per slab, and where a contact patch longer than a
        joint's gap spans the joint one more, on which it loads both slabs. The rigid gaps lie between
        them. Each interval gets its own tables (:meth:`interval_table`)."""
        return tuple(span for span, _ in self._pieces)

    def interval_slabs(self, k: int) -> tuple[int, ...]:
        """The slabs an axle on loaded interval ``k`` loads (one, or two where a patch spans a joint)."""
        return self._pieces[k][1]

    def interval_table(
        self, k: int, paths: tuple[float, ...]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The mode shapes φ_k an axle on loaded interval ``k`` rides on and loads, and ∂φ_k/∂ξ [1/m],
        along the path coordinate ξ on the interval's grid (both ends, :func:`path_table_points` of its
        length and the slab's modes), averaged over ``paths`` (the axle's load split equally between
        them), each (n_modes, n_ξ): the shapes at the point, or averaged over the contact patch
        (:func:`patch_path_table`), summed over the slabs the interval touches."""
        (lo, hi), touched = self._pieces[k]
        n = max(path_table_points(hi - lo, self.slabs[i][1]) for i in touched)
        grid = np.linspace(lo, hi, n)
        tables = []
        for y in paths:
            parts = []
            for i in touched:
                x0, sb, V = self.slabs[i]
                local = grid - x0
                if self.contact_patch is None:
                    p, d = sb.path_table(float(y), local)
                else:
                    # local = grid − x0 carries the rounding of road coordinates of size hi
                    tol = EDGE_ROUNDING * max(1.0, abs(hi))
                    p, d = patch_path_table(sb, float(y), local, self.contact_patch, tol)
                parts.append((p, d) if V is None else (V.T @ p, V.T @ d))
            phi, dphi = parts[0]
            for p, d in parts[1:]:
                phi, dphi = phi + p, dphi + d
            tables.append((phi, dphi))
        if len(tables) == 1:  # the mean of one is itself, exactly; np.mean would copy a road's 100 MB twice
            return tables[0]
        return np.mean([t[0] for t in tables], axis=0), np.mean([t[1] for t in tables], axis=0)

    @property
    def paths(self) -> tuple[float, ...]:
        """The shared wheel paths y [m] of ``y_track``."""
        return self.y_track if isinstance(self.y_track, tuple) else (float(self.y_track),)

    @property
    def contact_paths(self) -> tuple[tuple[float, ...], ...]:
        """The paths y [m] each contact point rides on (its load split equally between them): its own
        of ``wheel_paths``, else the shared ``paths``."""
        if self.wheel_paths is not None:
            return tuple((float(y),) for y in self.wheel_paths)
        return tuple(self.paths for _ in range(self.vehicle.offsets.size))

    @property
    def shared_paths(self) -> bool:
        """Whether every contact point rides on the same paths (then the tables, the modal integrator's
        y-factors and the stress model are shared)."""
        return len(set(self.contact_paths)) <= 1

    @property
    def friction_law(self) -> str:
        """The vehicle's friction law, ``"clip"`` or ``"tanh"`` (docs/model.md#vehicle)."""
        return self.vehicle.model.friction_law

    @property
    def n_dof(self) -> int:
        return self.vehicle.n_dof

    @property
    def n_modes(self) -> int:
        return int(self.basis.n_modes)

    @property
    def mid_point(self) -> tuple[float, float]:
        """The observation point "mid" (x, y) [m]: the middle of the slab; on a road, of its middle
        slab (the ⌈n/2⌉-th of n)."""
        x0, sb, _ = self.slabs[(len(self.slabs) - 1) // 2]
        return x0 + 0.5 * sb.plate.lx, 0.5 * sb.plate.ly

    @property
    def mid_factors(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The middle of the slab's row of :meth:`point_factors`: (X (M,), Y (N,))."""
        Xp, Yp = self.point_factors()
        return Xp[0], Yp[0]

    @cached_property
    def _point_factor_cache(self) -> dict[tuple[tuple[float, ...], ...], tuple[NDArray, NDArray]]:
        return {}

    def point_factors(
        self, probes: tuple[tuple[float, float], ...] = (), *, flat: bool = False
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Shape factors (Xp (n, M), Yp (n, N)) of the observation points as the kernels take them
        (:func:`pavedyn.integrators.kernels.point_deflections`): the middle of the slab, then each probe
        (x, y) [m] (road coordinates on a road); w_p = Σ_mn Xp[p, m]·q_mn·Yp[p, n] in the kernels' mode
        layout (``flat``: the sine basis as tabulated, :func:`pavedyn.integrators.arrays.slab_arrays`).
        Kept per probe set."""
        key = tuple((float(x), float(y)) for x, y in probes)
        cache_key = (*key, (np.inf, np.inf)) if flat else key  # a point no probe can be
        if cache_key not in self._point_factor_cache:
            pts = [self.mid_point, *key]
            if isinstance(self.basis, SineBasis) and self.contact_patch is None and not flat:
                Xp = np.array([self.basis.x_factors(x) for x, _ in pts])
                Yp = np.array([self.basis.y_factors(y) for _, y in pts])
            else:
                Xp = np.array([np.ravel(self.basis.shapes_at(x, y)) for x, y in pts])
                Yp = np.ones((len(pts), 1))
            self._point_factor_cache[cache_key] = (np.ascontiguousarray(Xp), np.ascontiguousarray(Yp))
        return self._point_factor_cache[cache_key]

    def initial_state(self, r0: ArrayLike | None) -> NDArray[np.float64]:
        """State at t = 0: the vehicle displaced by ``r0``, all velocities zero, the slab at rest."""
        y = np.zeros(2 * self.n_dof + 2 * self.n_modes)
        if r0 is not None:
            r = np.asarray(r0, dtype=float)
            if r.shape != (self.n_dof,):
                raise ValueError(
                    f"initial state r0 has {plural(r.size, 'entry')}, the vehicle "
                    f"{self.vehicle.model.name!r} has {plural(self.n_dof, 'dof')}"
                )
            y[: self.n_dof] = r
        return y

    @property
    def joint_marks(self) -> tuple[float, ...]:
        """The path coordinate ξ [m] at which the first axle's load reaches the end of each joint's
        approach slab, in joint order: the point load's position, or a contact patch's front edge, at
        x_end = x_i + lx_i (its LTE instant, docs/road.md); none on one slab."""
        return tuple(x0 + sb.plate.lx for x0, sb, _ in self.slabs[:-1])

    def schedule(self, speed: float) -> Schedule:
        """The passage's segments at ``speed`` [m/s] over the approach, the loaded road and the exit;
        over a road a segment also ends at each joint's LTE instant (:attr:`joint_marks`,
        :attr:`Schedule.marks`), so that the state there is integrated to and stored, not extrapolated.

        Kept per speed with the system (the last :data:`SCHEDULES_KEPT` speeds): a study's variants ride
        the same speeds. Nothing writes into a schedule's arrays once made; they are not made read-only,
        as numba compiles a kernel of its own for read-only arrays."""
        kept: dict[float, Schedule] = self.__dict__.setdefault("schedules", {})
        made = kept.pop(speed, None)
        if made is None:
            made = schedule(
                self.vehicle.offsets, self.path_length, speed, self.x0,
                approach=self.approach, exit=self.exit, loaded=self.loaded, marks=self.joint_marks,
            )  # fmt: skip
            if len(kept) >= SCHEDULES_KEPT:
                del kept[next(iter(kept))]  # the least recently asked for
        kept[speed] = made
        return made


SCHEDULES_KEPT = 64
"""Speeds whose schedule :meth:`CoupledSystem.schedule` keeps (a few kB each)."""


PATCH_GAUSS_POINTS = 8
"""Gauss–Legendre points across the patch width b (exact for mode shapes of degree ≤ 15 in y over
the patch: shapes whose wavelength is at least the patch width)."""


def patch_path_table(
    basis: ModalBasis, y: float, xi: ArrayLike, patch: tuple[float, float], rounding: float | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Patch-averaged mode shapes along a wheel path, and their derivatives, at path coordinates ξ.

    For a patch [ξ − a, ξ] × [y − b/2, y + b/2] (ξ its front edge, x along the slab):
    φ̄_k(ξ) = (1/(a·b)) ∫∫ φ̃_k dx dy with φ̃_k = φ_k on the slab and 0 off it (rigid ground), and
    dφ̄_k/dξ = (1/(a·b)) ∫ (φ̃_k(ξ, y') − φ̃_k(ξ − a, y')) dy', both exactly; the y integral by
    Gauss–Legendre (:data:`PATCH_GAUSS_POINTS`), the x integral from the antiderivative of the cubic
    Hermite interpolant of φ_k on a grid of :func:`path_table_points` over the slab. Shapes (n_modes,
    len(ξ)). An edge within ``rounding`` [m] of a face is on the slab (default
    :data:`~pavedyn.slab.road.EDGE_ROUNDING` of lx + a): a table's end node where an edge meets a face
    holds the limit from inside its interval, also when ξ − a comes out an ulp past lx.
    """
    a, b = patch
    lx = basis.plate.lx
    xi = np.asarray(xi, dtype=float)
    g, wg = np.polynomial.legendre.leggauss(PATCH_GAUSS_POINTS)
    ys = y + 0.5 * b * g
    grid = np.linspace(0.0, lx, path_table_points(lx, basis))
    h = grid[1] - grid[0]
    phi = np.zeros((basis.n_modes, grid.size))
    dphi = np.zeros_like(phi)
    for yy, ww in zip(ys, 0.5 * wg, strict=True):
        p, d = basis.path_table(float(yy), grid)
        phi += ww * p
        dphi += ww * d
    # ∫ of the interpolant (:func:`hermite_basis`) over the first fraction t of cell i, by 2-point Gauss–
    # Legendre: exact for its cubic, so the integral needs no formula of its own.
    nodes = 0.5 + np.array([-0.5, 0.5]) / np.sqrt(3.0)

    def cell_integral(i: NDArray[np.int64], t: NDArray[np.float64]) -> NDArray[np.float64]:
        total = np.zeros((basis.n_modes, i.size))
        for node in nodes:
            h00, h10, h01, h11 = hermite_basis(node * t, h)[:4]
            total += h00 * phi[:, i] + h10 * dphi[:, i] + h01 * phi[:, i + 1] + h11 * dphi[:, i + 1]
        return np.asarray(0.5 * h * t * total)

    cells = np.arange(grid.size - 1)
    F = np.concatenate(
        [np.zeros((basis.n_modes, 1)), np.cumsum(cell_integral(cells, np.ones(cells.size)), axis=1)], axis=1
    )

    def antiderivative(x: NDArray[np.float64]) -> NDArray[np.float64]:
        xc = np.clip(x, 0.0, lx)
        s = np.clip(xc / h, 0.0, grid.size - 1)
        # The floor alone is not enough: past ~4500 points size − 1 − 1e-12 rounds to size − 1, the last node.
        i = np.minimum(np.floor(s).astype(int), grid.size - 2)
        return np.asarray(F[:, i] + cell_integral(i, s - i))

    mean = (antiderivative(xi) - antiderivative(xi - a)) / a

    tol = EDGE_ROUNDING * max(1.0, lx + a) if rounding is None else rounding

    def on_slab(x: NDArray[np.float64]) -> NDArray[np.float64]:
        inside = (x >= -tol) & (x <= lx + tol)
        vals = np.zeros((basis.n_modes, x.size))
        for yy, ww in zip(ys, 0.5 * wg, strict=True):
            vals[:, inside] += ww * basis.path_table(float(yy), x[inside])[0]
        return vals

    slope = (on_slab(xi) - on_slab(xi - a)) / a
    return mean, slope
