"""Integrators of one passage: fixed-step RK4 (the paper's), the exact modal propagation (many slab
modes) and adaptive ``solve_ivp`` (the reference the fast paths are tested against).

All integrate segment by segment between the instants at which axles enter or leave the slab
(:func:`pavedyn.coupling.schedule`; the kernels run on its clock τ = t + ``kernel_shift``), so that
every load switch and every jump of a tyre damper force falls on a segment end, and all use the one
set of coupled equations of :mod:`pavedyn.integrators.kernels`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pavedyn.coupling import CoupledSystem, Schedule, time_weights
from pavedyn.errors import ComputationError
from pavedyn.integrators import kernels, modal, specialised
from pavedyn.integrators.arrays import (
    SlabArrays,
    SurfaceArrays,
    VehicleArrays,
    segment_tables,
    slab_arrays,
    surface_arrays,
    vehicle_arrays,
)

IvpMethod = Literal["RK45", "DOP853", "Radau", "BDF", "LSODA"]

_FIRST_STEP: ContextVar[bool] = ContextVar("pavedyn_first_step", default=False)


@contextmanager
def first_step_only() -> Iterator[None]:
    """Inside this block :func:`integrate_rk4` and :func:`integrate_modal` integrate only the first step
    of a passage (one step of the length the passage would take), with the arguments, and so the kernel
    overload, of the whole passage: what loads numba's cached machine code (and its one-off start in a
    process) for the passages that follow, at the cost of one step (``pavedyn.study.load_kernels``)."""
    token = _FIRST_STEP.set(True)
    try:
        yield
    finally:
        _FIRST_STEP.reset(token)


def _first_step(sched: Schedule, steps: NDArray[np.int64]) -> tuple[Schedule, NDArray[np.int64]]:
    """``sched`` cut to its first step, and its one step (:func:`first_step_only`)."""
    h = (sched.breaks[1] - sched.breaks[0]) / steps[0]
    cut = replace(
        sched,
        breaks=np.array([sched.breaks[0], sched.breaks[0] + h]),
        on_slab=sched.on_slab[:1],
        interval=None if sched.interval is None else sched.interval[:1],
        marks=(),
    )
    return cut, np.ones(1, dtype=np.int64)


@dataclass(frozen=True)
class PassageStats:
    """Statistics of a passage over every integration grid point, whatever is stored: the one source of
    every extreme and average of the summary (:func:`pavedyn.results.summarise`).

    Extremes are taken at every grid point (both limits at a segment end), with the time of the first
    of equal ones; mean and standard deviation are time averages over the whole passage with trapezoid
    weights inside each segment (segments joined at their ends), std = √(⟨f²⟩ − ⟨f⟩²), the sums taken
    about ``ref`` (the static loads for the axle loads) so that std keeps its digits.

    Attributes:
        stat: the kernels' sums, rows :func:`pavedyn.integrators.kernels.stat_rows` (the deflection at
            each observation point, each axle load, the deflection under each axle while it is on the
            slab, each vehicle coordinate), columns :data:`pavedyn.integrators.kernels.N_STAT`.
        ref: the reference of each row's sums.
        duration: length of the passage [s].
        steps: integration steps (for ``scipy``: intervals of the observation grid).
        n_points, n_axles: observation points and axles (the rows' layout).
        liftoff: per axle [time in the air [s], times it left the road], shape (n_axles, 2), from
            every grid point (:func:`pavedyn.integrators.kernels.liftoff_step`); None where not counted.
    """

    stat: NDArray[np.float64]
    ref: NDArray[np.float64]
    duration: float
    steps: int
    n_points: int
    n_axles: int
    liftoff: NDArray[np.float64] | None = None

    @classmethod
    def from_sums(
        cls,
        stat: NDArray[np.float64],
        ref: NDArray[np.float64],
        duration: float,
        steps: int,
        n_points: int,
        n_axles: int,
        air: NDArray[np.float64] | None = None,
    ) -> PassageStats:
        """From the kernels' sums (``stat`` of shape (:func:`~pavedyn.integrators.kernels.stat_rows`,
        N_STAT)) and their references ``ref``; ``air``: the lift-off accumulators
        (:func:`~pavedyn.integrators.kernels.new_liftoff`)."""
        liftoff = None if air is None else np.ascontiguousarray(air[:, :2])
        return cls(stat.copy(), ref.copy(), float(duration), int(steps), int(n_points), int(n_axles), liftoff)

    @classmethod
    def from_observations(
        cls,
        t: NDArray[np.float64],
        w: NDArray[np.float64],
        P: NDArray[np.float64],
        w_wheel: NDArray[np.float64],
        r: NDArray[np.float64],
        segment: NDArray[np.int64],
        on_slab: NDArray[np.float64],
        ref: NDArray[np.float64],
    ) -> PassageStats:
        """From observations at every grid point of each segment (both its ends): ``w`` (n, n_points),
        ``P`` and ``w_wheel`` (n, n_axles), ``r`` (n, n_dof), ``segment`` (n,), the schedule's
        ``on_slab`` (n_seg, n_axles); accumulated as the passage kernels do
        (:func:`~pavedyn.integrators.kernels.accumulate_observations`), with the trapezoid weights of
        :func:`~pavedyn.coupling.time_weights`."""
        w2 = np.ascontiguousarray(np.reshape(w, (t.size, -1)), dtype=np.float64)
        stat = kernels.new_stats(ref.size)
        kernels.accumulate_observations(
            stat, np.ascontiguousarray(t, dtype=np.float64), w2, np.ascontiguousarray(P, dtype=np.float64),
            np.ascontiguousarray(w_wheel, dtype=np.float64), np.ascontiguousarray(r, dtype=np.float64),
            np.ascontiguousarray(on_slab[segment], dtype=np.float64), ref, time_weights(t, segment),
        )  # fmt: skip
        n_seg = int(np.unique(segment).size)
        return cls(stat, ref, float(t[-1] - t[0]), t.size - n_seg, w2.shape[1], P.shape[1])

    def rows(self, which: str) -> slice:
        """The rows of ``stat`` of ``which``: ``"w"``, ``"P"``, ``"wheel"`` or ``"r"`` (:meth:`maximum`)."""
        n_p, na = self.n_points, self.n_axles
        if which == "w":
            return slice(0, n_p)
        if which == "P":
            return slice(n_p, n_p + na)
        if which == "wheel":
            return slice(n_p + na, n_p + 2 * na)
        if which == "r":
            return slice(n_p + 2 * na, self.stat.shape[0])
        raise KeyError(which)

    def maximum(self, which: str) -> NDArray[np.float64]:
        """Largest value of each row of ``which`` (``"w"``: the observation points [m], ``"P"``: axle
        loads [N], ``"wheel"``: the deflection under each axle on the slab [m] (−inf for an axle never
        on it), ``"r"``: vehicle coordinates)."""
        return self.stat[self.rows(which), kernels.STAT_MAX].copy()

    def minimum(self, which: str) -> NDArray[np.float64]:
        return self.stat[self.rows(which), kernels.STAT_MIN].copy()

    def time_of_maximum(self, which: str) -> NDArray[np.float64]:
        """When each row of ``which`` reaches its maximum [s] (the first time; NaN if never observed)."""
        return self.stat[self.rows(which), kernels.STAT_T_MAX].copy()

    def time_of_minimum(self, which: str) -> NDArray[np.float64]:
        return self.stat[self.rows(which), kernels.STAT_T_MIN].copy()

    def mean(self, which: str) -> NDArray[np.float64]:
        """Time average of each row of ``which`` over the passage: ``"w"`` or ``"P"`` (the other rows
        keep their extremes only)."""
        if which not in ("w", "P"):
            raise ValueError(f"the kernels keep no averages of {which!r}, only of 'w' and 'P'")
        rows = self.rows(which)
        return self.ref[rows] + self.stat[rows, kernels.STAT_SUM] / self.duration

    def std(self, which: str) -> NDArray[np.float64]:
        """Time-weighted standard deviation of each row of ``which`` (as :meth:`mean`)."""
        self.mean(which)  # refuses the rows without sums
        rows = self.rows(which)
        shifted = self.stat[rows, kernels.STAT_SUM] / self.duration
        squares = self.stat[rows, kernels.STAT_SUM_SQ]
        with np.errstate(over="ignore", invalid="ignore"):  # an overflowed passage: inf/nan, refused later
            return np.asarray(np.sqrt(np.maximum(squares / self.duration - shifted**2, 0.0)))

    @property
    def airborne_s(self) -> NDArray[np.float64]:
        """Total time in the air of each axle [s] (0 where the lift-off was not counted)."""
        return np.zeros(self.n_axles) if self.liftoff is None else self.liftoff[:, 0].copy()

    @property
    def liftoffs(self) -> NDArray[np.int64]:
        """How many times each axle left the road."""
        counts = np.zeros(self.n_axles) if self.liftoff is None else self.liftoff[:, 1]
        return np.rint(counts).astype(np.int64)

    @property
    def w_mid_max(self) -> float:
        """Largest mid-slab deflection [m] (observation point 0), downwards positive."""
        return float(self.stat[0, kernels.STAT_MAX])

    @property
    def w_mid_min(self) -> float:
        return float(self.stat[0, kernels.STAT_MIN])

    @property
    def w_mid_mean(self) -> float:
        return float(self.mean("w")[0])

    @property
    def w_mid_std(self) -> float:
        return float(self.std("w")[0])

    @property
    def P_max(self) -> NDArray[np.float64]:
        """Largest load of each axle on the road [N], downwards positive (contact force F = −P, so
        max F − min F = P_max − P_min)."""
        return self.maximum("P")

    @property
    def P_min(self) -> NDArray[np.float64]:
        return self.minimum("P")

    @property
    def P_mean(self) -> NDArray[np.float64]:
        return self.mean("P")

    @property
    def P_std(self) -> NDArray[np.float64]:
        return self.std("P")


@dataclass(frozen=True)
class RawPassage:
    """Observations of a passage.

    Attributes:
        t: time [s], shape (n,); a segment end appears twice (left and right limit).
        w: deflection at each observation point [m], downwards positive, shape (n, n_points): point 0
            is the middle of the slab, the others the probes (``points`` names them).
        P: load of each axle on the road [N], downwards positive, shape (n, n_axles).
        r: vehicle coordinates, shape (n, n_dof).
        segment: index of the segment of each observation, shape (n,).
        schedule: the passage's segments.
        failed_at: index of the first non-finite observation, or None.
        stats: extremes, means and standard deviations over every grid point (None only after a
            failure or for the quasi-static passage); computed while integrating, so they hold even
            when the observations are decimated (``dt_out``).
        iterations: for :func:`integrate_modal`, the coupling iterations (total, most in one step,
            steps that reached ``max_iter``); None for the other integrators.
        q: modal coordinates q [m per unit mode shape] at the observations ``q_index``, shape
            (n_q, n_modes), modes in the order of the slab arrays (row-major (M, N) for the sine
            basis); only with ``store_q=True``, else None.
        w_wheel: deflection under each axle [m], downwards positive, shape (n, n_axles): the one the
            integrator's contact saw (with a contact patch its mean over the patch), 0 while the
            axle is off the slab; None where not computed (the quasi-static passage).
        q_index: the observation each row of ``q`` belongs to, shape (n_q,) (with ``store_q``).
        points: names of the observation points, ``("mid", "p1", …)``.
    """

    t: NDArray[np.float64]
    w: NDArray[np.float64]
    P: NDArray[np.float64]
    r: NDArray[np.float64]
    segment: NDArray[np.int64]
    schedule: Schedule
    failed_at: int | None = None
    stats: PassageStats | None = None
    iterations: tuple[int, int, int] | None = None
    q: NDArray[np.float64] | None = None
    w_wheel: NDArray[np.float64] | None = None
    q_index: NDArray[np.int64] | None = None
    points: tuple[str, ...] = ("mid",)

    @property
    def w_mid(self) -> NDArray[np.float64]:
        """Deflection at the middle of the slab [m], shape (n,)."""
        return self.w[:, 0]

    def at_q(self) -> RawPassage:
        """The observations at which q was stored (``q_index``), with q: a passage observed on that
        coarser grid. Its ``stats`` still cover every integration step."""
        if self.q is None or self.q_index is None:
            raise ValueError("the passage was integrated without store_q")
        i = self.q_index
        wheel = None if self.w_wheel is None else self.w_wheel[i]
        return replace(
            self,
            t=self.t[i],
            w=self.w[i],
            P=self.P[i],
            r=self.r[i],
            segment=self.segment[i],
            w_wheel=wheel,
            q_index=np.arange(i.size, dtype=np.int64),
        )


def point_names(probes: Sequence[tuple[float, float]]) -> tuple[str, ...]:
    """Names of the observation points: ``"mid"``, then ``"p1"``, ``"p2"``, … for the probes."""
    return ("mid", *(f"p{k + 1}" for k in range(len(probes))))


def _obs_every(dt: float, dt_out: float | None) -> int:
    """Grid points between stored observations for an output interval ``dt_out`` [s]."""
    if dt_out is None:
        return 1
    if not dt_out > 0.0:
        raise ValueError(f"dt_out must be positive or None, got {dt_out!r}")
    return max(1, int(np.floor(dt_out / dt * (1.0 + 1e-12))))


def _q_every(dt: float, obs_every: int, q_dt_out: float | None) -> int:
    """Grid points between stored modal states: every ``floor(q_dt_out/dt)`` rounded down to a
    multiple of the observations' interval (every observation for None)."""
    if q_dt_out is None:
        return obs_every
    return max(1, _obs_every(dt, q_dt_out) // obs_every) * obs_every


def _stat_reference(system: CoupledSystem, n_points: int = 1) -> NDArray[np.float64]:
    """References of the statistics' rows (:func:`~pavedyn.integrators.kernels.stat_rows`): sums of the
    axle loads are taken about the static loads so that std keeps its digits, the others about 0."""
    na = system.vehicle.offsets.size
    return np.concatenate([np.zeros(n_points), system.vehicle.G, np.zeros(na + system.n_dof)])


def integrate_rk4(
    system: CoupledSystem,
    speed: float,
    r0: ArrayLike | None,
    dt: float,
    *,
    dt_out: float | None = None,
    store_q: bool = False,
    q_dt_out: float | None = None,
    specialise: bool = True,
    probes: Sequence[tuple[float, float]] = (),
) -> RawPassage:
    """One passage at ``speed`` [m/s] by fixed-step RK4 with steps of at most ``dt`` [s]; each
    segment between load switches is cut into equal steps.

    ``dt_out`` [s]: store an observation every ``floor(dt_out/dt)`` steps and at both ends of each
    segment (None: every step). ``stats`` always covers every step. ``store_q``: also keep the
    modal coordinates (``RawPassage.q``) of every observation, or with ``q_dt_out`` [s] of the
    observations every ``floor(q_dt_out/dt)`` steps (rounded down to a multiple of the observations'
    interval) and at both ends of each segment, the same integration. ``specialise``: use the kernel
    generated for this vehicle's structure and basis size (:mod:`pavedyn.integrators.specialised`;
    compiled once per structure and machine), else the generic one (generated for the dense structure of
    the same sizes: every entry of B, every friction term); both give the same numbers.
    ``probes``: points (x, y) [m] on the slab observed at every step besides its middle.
    """
    run = _Setup.of(system, speed, dt, dt_out, store_q, q_dt_out, "rk4", specialise, probes)
    t, w, P, wu, r, seg, stat, status = run.kernel(
        *run.passage_args(system, r0, speed),
        run.tanh,
        run.obs_every,
        run.ref,
        run.q,
        run.q_every,
        run.q_at,
        run.surface,
        run.air,
        run.seg_tab,
    )
    return _raw(t, w, P, wu, r, seg, stat, status, run, run.sched)


@dataclass(frozen=True)
class _SystemSetup:
    """What the fast kernels take that depends on the system alone (for one kind of integrator, one set
    of observation points, specialised or not), not on the speed: built once per system and kept with it
    (:meth:`of`), so that a study's passages share it."""

    veh: VehicleArrays
    tanh: bool
    kind: specialised.Kind
    specialise: bool
    slab: SlabArrays
    factors: tuple[NDArray[np.float64], NDArray[np.float64]]
    ref: NDArray[np.float64]
    points: tuple[str, ...]
    surface: SurfaceArrays
    kernel: Callable[..., Any]
    n_axles: int
    _seg_tabs: dict[bytes, NDArray[np.int64]]

    def seg_tab(self, sched: Schedule) -> NDArray[np.int64]:
        """Each axle's table in each segment of ``sched`` (:func:`segment_tables`), kept per pattern of
        loaded intervals: the order in which axles meet the road's ends, hence the pattern, is the same at
        every speed."""
        intervals = np.ascontiguousarray(sched.intervals, dtype=np.int64)
        key = intervals.shape[0].to_bytes(8, "little") + intervals.tobytes()
        tab = self._seg_tabs.get(key)
        if tab is None:
            tab = self._seg_tabs[key] = segment_tables(self.slab, intervals)
        return tab

    @classmethod
    def of(
        cls,
        system: CoupledSystem,
        kind: specialised.Kind,
        specialise: bool,
        probes: Sequence[tuple[float, float]],
    ) -> _SystemSetup:
        """The setup of ``system`` for these options, built on first use and kept in the system's
        ``__dict__`` (as :mod:`pavedyn.integrators.arrays` keeps the arrays: a copy made by
        ``dataclasses.replace`` starts without it)."""
        points = tuple((float(x), float(y)) for x, y in probes)
        kept: dict[tuple[Any, ...], _SystemSetup] = system.__dict__.setdefault("passage_setups", {})
        key = (kind, bool(specialise), points)
        setup = kept.get(key)
        if setup is None:
            setup = kept[key] = cls._build(system, kind, specialise, points)
        return setup

    @classmethod
    def _build(
        cls,
        system: CoupledSystem,
        kind: specialised.Kind,
        specialise: bool,
        probes: tuple[tuple[float, float], ...],
    ) -> _SystemSetup:
        veh = vehicle_arrays(system)
        tanh = system.friction_law == "tanh"
        flat = _flat(system, kind)
        slab = slab_arrays(system, flat=flat)
        M, N = slab.basis_size
        factors = system.point_factors(probes, flat=flat)
        surface = surface_arrays(system)
        # The kernel of ``kind``: generated for the vehicle's structure (compiled or loaded on first use)
        # or the generic one (generated for the dense structure).
        structure = specialised.Structure.of(veh, M, N, tanh, surface.present)
        kernel = specialised.passage_kernel(structure if specialise else structure.dense(), kind)
        return cls(
            veh, tanh, kind, bool(specialise), slab, factors, _stat_reference(system, factors[0].shape[0]),
            point_names(probes), surface, kernel, int(system.vehicle.offsets.size), {},
        )  # fmt: skip


@dataclass(frozen=True)
class _Setup:
    """What the fast kernels of one passage take besides the system's arrays: the system's part
    (:class:`_SystemSetup`, shared by every passage of the system) and the passage's own."""

    fixed: _SystemSetup
    sched: Schedule
    steps: NDArray[np.int64]
    obs_every: int
    q: NDArray[np.float64] | None
    q_every: int
    q_at: NDArray[np.int64] | None
    air: NDArray[np.float64]
    seg_tab: NDArray[np.int64]

    @property
    def kernel(self) -> Callable[..., Any]:
        return self.fixed.kernel

    @property
    def tanh(self) -> bool:
        return self.fixed.tanh

    @property
    def ref(self) -> NDArray[np.float64]:
        return self.fixed.ref

    @property
    def surface(self) -> SurfaceArrays:
        return self.fixed.surface

    @property
    def slab(self) -> SlabArrays:
        return self.fixed.slab

    @property
    def points(self) -> tuple[str, ...]:
        return self.fixed.points

    def passage_args(self, system: CoupledSystem, r0: ArrayLike | None, speed: float) -> tuple[Any, ...]:
        """The arguments both passage kernels begin with: initial state, the schedule on the kernels'
        clock, steps, speed, the vehicle and slab arrays and the observation points' factors."""
        return (
            system.initial_state(r0),
            self.sched.breaks + self.sched.kernel_shift,
            np.ascontiguousarray(self.sched.on_slab),
            self.steps,
            float(speed),
            self.fixed.veh,
            self.fixed.slab,
            *self.fixed.factors,
        )

    @classmethod
    def of(
        cls,
        system: CoupledSystem,
        speed: float,
        dt: float,
        dt_out: float | None,
        store_q: bool,
        q_dt_out: float | None,
        kind: specialised.Kind,
        specialise: bool,
        probes: Sequence[tuple[float, float]],
    ) -> _Setup:
        """The system's part (kept with it), then the schedule and its steps, the observation interval,
        the q buffers and the lift-off accumulators of this passage."""
        fixed = _SystemSetup.of(system, kind, specialise, probes)
        sched = system.schedule(speed)
        steps = sched.steps(dt)
        if _FIRST_STEP.get():
            sched, steps = _first_step(sched, steps)
        obs_every = _obs_every(dt, dt_out)
        q_every = _q_every(dt, obs_every, q_dt_out)
        q, q_at = _q_buffers(system, steps, q_every, store_q)
        air = kernels.new_liftoff(fixed.n_axles)
        return cls(fixed, sched, steps, obs_every, q, q_every, q_at, air, fixed.seg_tab(sched))


def _flat(system: CoupledSystem, kind: specialised.Kind) -> bool:
    """Whether the modal integrator takes the sine basis tabulated (a path per contact point: its
    y-contractions assume one set of y-factors; :mod:`pavedyn.integrators.modal`)."""
    from pavedyn.slab.basis import SineBasis

    sine = isinstance(system.basis, SineBasis) and system.contact_patch is None
    return kind == "modal" and sine and not system.shared_paths


def _q_buffers(
    system: CoupledSystem, steps: NDArray[np.int64], q_every: int, store_q: bool
) -> tuple[NDArray[np.float64] | None, NDArray[np.int64] | None]:
    if not store_q:
        return None, None
    n = kernels.n_observations(steps, q_every)
    return np.empty((n, system.n_modes)), np.full(n, -1, dtype=np.int64)


def _raw(t, w, P, wu, r, seg, stat, status, run: _Setup, sched: Schedule) -> RawPassage:
    q, q_at = run.q, run.q_at
    t = t - sched.kernel_shift  # the kernels' clock τ back to the passage's t, also for the extremes' times
    stat = stat.copy()
    stat[:, [kernels.STAT_T_MAX, kernels.STAT_T_MIN]] -= sched.kernel_shift
    if status >= 0:
        end = int(status) + 1
        n_q = 0 if q_at is None else int(np.count_nonzero(q_at >= 0))
        qs = None if q is None else q[:n_q]
        qi = None if q_at is None else q_at[:n_q]
        return RawPassage(
            t[:end], w[:end], P[:end], r[:end], seg[:end], sched, int(status), None,
            q=qs, w_wheel=wu[:end], q_index=qi, points=run.points,
        )  # fmt: skip
    n_p = len(run.points)
    stats = PassageStats.from_sums(
        stat, run.ref, sched.duration, int(run.steps.sum()), n_p, P.shape[1], run.air
    )
    return RawPassage(
        t, w, P, r, seg, sched, None, stats, q=q, w_wheel=wu, q_index=q_at, points=run.points
    )  # fmt: skip


def modal_coefficients(
    system: CoupledSystem, sched: Schedule, steps: NDArray[np.int64], slab: SlabArrays | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-segment coefficients of :func:`pavedyn.integrators.modal.passage_modal` for the slab arrays
    it takes (``slab``; default those of the system with every contact point on the same paths)."""
    slab = slab_arrays(system, flat=_flat(system, "modal")) if slab is None else slab
    if not np.all(slab.Yc == slab.Yc[0]):  # the modal loop contracts every axle with one Y
        raise ValueError("the modal integrator needs one set of y-factors for every contact point")
    h = np.diff(sched.breaks) / steps
    parts = [
        modal.segment_coefficients(slab.omega2, slab.damp, slab.inv_mass, slab.Yc[0], float(hs)) for hs in h
    ]
    coefs = np.ascontiguousarray(np.stack([p[0] for p in parts]))
    contacts = np.ascontiguousarray(np.stack([p[1] for p in parts]))
    return coefs, contacts


def integrate_modal(
    system: CoupledSystem,
    speed: float,
    r0: ArrayLike | None,
    dt: float,
    *,
    dt_out: float | None = None,
    tol: float = 1e-7,
    max_iter: int = 20,
    store_q: bool = False,
    q_dt_out: float | None = None,
    specialise: bool = True,
    probes: Sequence[tuple[float, float]] = (),
) -> RawPassage:
    """One passage by exact modal propagation (:mod:`pavedyn.integrators.modal`) with steps of at
    most ``dt`` [s], landing on every load switch; the step is limited by the vehicle only.

    ``dt_out`` as in :func:`integrate_rk4`. ``tol`` [N]: the coupling iteration of a step stops when
    no axle load changes by more than ``tol``; ``max_iter`` bounds it (steps that reach it are
    counted in ``RawPassage.iterations``). The default, 1e-7 N, is ~3e-12 of the static axle loads:
    a tighter one spends iterations on round-off (1e-9 N cost 0.4 iterations per step more and moved
    the summary values by 1e-14 relative). ``store_q``, ``q_dt_out``, ``specialise`` and ``probes``
    as in :func:`integrate_rk4`.
    """
    run = _Setup.of(system, speed, dt, dt_out, store_q, q_dt_out, "modal", specialise, probes)
    coefs, contacts = modal_coefficients(system, run.sched, run.steps, run.slab)
    t, w, P, wu, r, seg, stat, status, iters = run.kernel(
        *run.passage_args(system, r0, speed),
        coefs,
        contacts,
        run.tanh,
        run.obs_every,
        run.ref,
        float(tol),
        int(max_iter),
        run.q,
        run.q_every,
        run.q_at,
        run.surface,
        run.air,
        run.seg_tab,
    )
    raw = _raw(t, w, P, wu, r, seg, stat, status, run, run.sched)
    return replace(raw, iterations=(int(iters[0]), int(iters[1]), int(iters[2])))


def integrate_ivp(
    system: CoupledSystem,
    speed: float,
    r0: ArrayLike | None,
    dt_obs: float,
    *,
    method: IvpMethod = "RK45",
    rtol: float = 1e-8,
    atol: float = 1e-12,
    max_step: float = 1e-3,
    dt_out: float | None = None,
    store_q: bool = False,
    q_dt_out: float | None = None,
    probes: Sequence[tuple[float, float]] = (),
) -> RawPassage:
    """One passage by ``scipy.integrate.solve_ivp``, restarted at each load switch; observed on the
    grid that :func:`integrate_rk4` would use with step ``dt_obs`` (dense output), so that extremes
    are taken at the same resolution: every point of it enters ``stats``, and ``dt_out``,
    ``store_q``, ``q_dt_out`` and ``probes`` choose what is kept as :func:`integrate_rk4` does."""
    from scipy.integrate import solve_ivp  # 0.5 s to import: only for this path, not the RK4 or modal

    sched = system.schedule(speed)
    shift = sched.kernel_shift  # the kernels' clock, τ = t + shift
    steps = sched.steps(dt_obs)
    obs_every = _obs_every(dt_obs, dt_out)
    q_every = _q_every(dt_obs, obs_every, q_dt_out)
    veh, slab = vehicle_arrays(system), slab_arrays(system)
    Xp, Yp = system.point_factors(tuple(probes))
    names = point_names(probes)
    ref = _stat_reference(system, Xp.shape[0])
    stat = kernels.new_stats(ref.size)
    seg_tab = segment_tables(slab, sched.intervals)
    tanh = system.friction_law == "tanh"
    n_axles = system.vehicle.offsets.size
    ws = np.zeros(kernels.scratch_size(n_axles, veh.nm, slab.kx.size))
    surface = surface_arrays(system)
    air = kernels.new_liftoff(n_axles)
    structure = specialised.Structure.of(veh, *slab.basis_size, tanh, surface.present)
    rhs, observe = kernels.rhs.compiled(structure), kernels.observe.compiled(structure)
    P = np.empty(n_axles)
    y = system.initial_state(r0)
    kept: list[tuple[NDArray, ...]] = []
    qs, q_at = [], []
    n_obs = 0
    failed_at = None
    o_q = 2 * system.n_dof
    for s, ns in enumerate(steps):
        eps = np.ascontiguousarray(sched.on_slab[s])
        tab = np.ascontiguousarray(seg_tab[s])
        t0, t1 = sched.breaks[s], sched.breaks[s + 1]

        def f(
            t: float, yy: NDArray[np.float64], eps: NDArray[np.float64] = eps, tab: NDArray[np.int64] = tab
        ) -> NDArray:
            dy = np.empty_like(yy)
            rhs(t + shift, yy, eps, float(speed), veh, slab, tanh, dy, P, ws, surface, tab)
            return dy

        sol = solve_ivp(
            f,
            (t0, t1),
            y,
            method=method,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
            dense_output=True,
        )
        if not sol.success:
            raise ComputationError(f"solve_ivp failed in segment {s} [{t0:g}, {t1:g}] s: {sol.message}")
        grid = np.linspace(t0, t1, int(ns) + 1)
        Y = np.ascontiguousarray(sol.sol(grid))
        Y[:, -1] = sol.y[:, -1]
        w, Pg, wu = observe(grid + shift, Y, eps, float(speed), veh, slab, Xp, Yp, tanh, surface, tab)
        r = np.ascontiguousarray(Y[: system.n_dof].T)
        i = np.arange(grid.size)
        bad = ~(np.isfinite(Y).all(axis=0) & np.isfinite(w).all(axis=1) & np.isfinite(Pg).all(axis=1))
        if bad.any():  # stop at the first non-finite state, kept as the last observation (as the kernels)
            first = int(np.argmax(bad))
            keep = np.flatnonzero(((i % obs_every == 0) | (i == ns)) & (i < first))
            keep = np.append(keep, first)
            failed_at = n_obs + keep.size - 1
        else:
            keep = np.flatnonzero((i % obs_every == 0) | (i == ns))  # the kernels' choice of points
            h = (t1 - t0) / ns
            weights = np.full(grid.size, h)
            weights[[0, -1]] = 0.5 * h
            on = np.ascontiguousarray(np.repeat(eps[None, :], grid.size, axis=0))
            kernels.accumulate_observations(stat, grid, w, Pg, wu, r, on, ref, weights)
            kernels.liftoff_observations(air, grid, Pg)
        seg = np.full(keep.size, s, dtype=np.int64)
        kept.append((grid[keep], w[keep], Pg[keep], wu[keep], r[keep], seg))
        if store_q:
            mask = (keep % q_every == 0) | (keep == ns)
            mask[-1] |= failed_at is not None
            on_q = keep[mask]
            qs.append(Y[o_q : o_q + system.n_modes, on_q].T)
            q_at.append(n_obs + np.searchsorted(keep, on_q))
        n_obs += keep.size
        if failed_at is not None:
            break
        y = sol.y[:, -1].copy()
    t_all, w_all, P_all, wu_all, r_all, seg_all = (np.concatenate(parts) for parts in zip(*kept, strict=True))
    stats = None
    if failed_at is None:
        stats = PassageStats.from_sums(stat, ref, sched.duration, int(steps.sum()), len(names), n_axles, air)
    return RawPassage(
        t_all,
        w_all,
        P_all,
        r_all,
        seg_all,
        sched,
        failed_at=failed_at,
        stats=stats,
        q=np.concatenate(qs) if store_q else None,
        w_wheel=wu_all,
        q_index=np.concatenate(q_at).astype(np.int64) if store_q else None,
        points=names,
    )
