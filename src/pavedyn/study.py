"""Studies: passages of one vehicle–slab system over speeds × variants.

Passages are independent, so a study maps :func:`run_passage` over them through any
``concurrent.futures``-style executor (a process pool, or a cluster's executor); without one they run in
this process. Results come back in the order of the study, whatever the order of completion.
"""

from __future__ import annotations

import hashlib
import math
import os
import pickle
import signal
import sys
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field, is_dataclass, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from pavedyn import integrators
from pavedyn.errors import ComputationError, InputError, NumericalBlowUpError
from pavedyn.results import PassageResult, StudyResult
from pavedyn.text import plural

if TYPE_CHECKING:
    from pavedyn.coupling import CoupledSystem
    from pavedyn.fields import PassageStates
    from pavedyn.integrators import RawPassage
    from pavedyn.integrators.window import WindowedPassage
    from pavedyn.slab.deflection import PeakDeflection
    from pavedyn.stresses import RoadStressModel, StressModel, StressOptions

# The integrators (numba, scipy.integrate) and the stresses (scipy.linalg) are imported when a passage
# runs: a case is validated and its StudySpec built without them (`pavedyn validate` starts fast).

KMH = 1.0 / 3.6
"""One km/h in m/s."""

Integrator = Literal["rk4", "scipy", "modal"]

ProgressCallback = Callable[[int, int], None]
"""``progress(done, total)``, called as passages finish."""


@dataclass(frozen=True)
class Variant:
    """An initial state of the vehicle: coordinates r(0) (m or rad), velocities zero.

    Attributes:
        name: label used in tables (``"a"``, ``"b"``).
        r0: initial coordinates, one per vehicle dof; None for rest.
    """

    name: str
    r0: tuple[float, ...] | None = None


@dataclass(frozen=True)
class StudySpec:
    """What to run.

    Attributes:
        speeds_kmh: vehicle speeds [km/h].
        variants: initial states.
        dt: RK4 step [s] (for ``"scipy"``: the observation grid, extremes taken on it).
        integrator: ``"rk4"`` (the paper's), ``"scipy"`` (adaptive ``solve_ivp``) or ``"modal"``
            (exact propagation of each slab mode, a step not limited by the highest mode).
        output_dt: interval of the decimated time histories [s].
        ivp_method, rtol, atol, max_step: options of the ``"scipy"`` path.
        quasi_static: also run each passage quasi-statically (inertia ignored) and report
            ``w_qs_max_mm`` and the dynamic amplification factor ``daf_w = w_max / w_qs_max`` (and, with
            ``stresses``, ``sigma_qs_max_MPa`` and ``daf_sigma``).
        stresses: evaluate bottom-fibre stresses (:mod:`pavedyn.stresses`, at the slab's worst point
            and at the probes) on the modal states every ``output_dt``; None for none.
        modal_states: keep the modal states every ``output_dt`` (``PassageResult.states``, and ``q`` in
            ``StudyResult.to_xarray``) even without stresses, which keep them anyway.
        probes: points (x, y) [m] on the slab whose deflection the integrators observe at every step
            (``w_max_mm_p<i>``, ``w_probe``), without the stresses; with ``stresses`` also their stress.
            Probes given only in ``stresses`` are taken from there.
        seeds: seeds of the random road profile (``[study] seeds``): every passage is repeated on each
            seed's realisation of the profile (:func:`run_study`); empty: the system's own surface.
        window: over a road, integrate each passage in an active window of slabs, this many on either
            side of those under the wheels (``[road] window``, :mod:`pavedyn.integrators.window`,
            ``rk4`` and ``modal``); None: the whole road's modes.
    """

    speeds_kmh: tuple[float, ...]
    variants: tuple[Variant, ...] = (Variant("rest"),)
    dt: float = 1e-4
    integrator: Integrator = "rk4"
    output_dt: float = 1e-3
    ivp_method: str = "RK45"
    rtol: float = 1e-8
    atol: float = 1e-12
    max_step: float = 1e-3
    quasi_static: bool = False
    stresses: StressOptions | None = None
    modal_states: bool = False
    probes: tuple[tuple[float, float], ...] = ()
    seeds: tuple[int, ...] = ()
    window: int | None = None
    tasks: tuple[tuple[int, int], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.speeds_kmh:
            raise InputError("study.speeds_kmh is empty")
        for v in self.speeds_kmh:
            if not (np.isfinite(v) and v > 0.0):
                raise InputError(f"study.speeds_kmh: every speed must be positive and finite, got {v!r}")
        if not (np.isfinite(self.dt) and self.dt > 0.0):
            raise InputError(f"study.dt must be positive, got {self.dt!r}")
        if not (np.isfinite(self.output_dt) and self.output_dt > 0.0):
            raise InputError(f"study.output_dt must be positive, got {self.output_dt!r}")
        if self.integrator not in ("rk4", "scipy", "modal"):
            raise InputError(f"study.integrator must be 'rk4', 'scipy' or 'modal', got {self.integrator!r}")
        names = [v.name for v in self.variants]
        if len(set(names)) != len(names):
            raise InputError(f"study.variants: duplicate names in {names}")
        probes = tuple((float(x), float(y)) for x, y in self.probes)
        if self.stresses is not None:
            if self.stresses.probes and probes and tuple(self.stresses.probes) != probes:
                raise InputError(
                    f"study.probes = {list(probes)} and stresses.probes = {list(self.stresses.probes)} differ"
                )
            probes = probes or tuple(self.stresses.probes)
            if tuple(self.stresses.probes) != probes:
                object.__setattr__(self, "stresses", replace(self.stresses, probes=probes))
        object.__setattr__(self, "probes", probes)
        seeds = tuple(self.seeds)
        for seed in seeds:
            if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
                raise InputError(f"study.seeds: every seed must be an integer ≥ 0, got {seed!r}")
        if len(set(seeds)) != len(seeds):
            raise InputError(f"study.seeds: duplicate seeds in {list(seeds)}")
        object.__setattr__(self, "seeds", tuple(int(x) for x in seeds))
        tasks = tuple((i, k) for i in range(len(self.variants)) for k in range(len(self.speeds_kmh)))
        object.__setattr__(self, "tasks", tasks)


def run_passage(
    system: CoupledSystem,
    spec: StudySpec,
    variant: Variant,
    speed_kmh: float,
    stresses: StressModel | RoadStressModel | None = None,
    *,
    histories: bool = True,
) -> PassageResult:
    """One passage; raises :class:`NumericalBlowUpError` if a state stops being finite or leaves the
    physically possible range (:func:`_check_states`).

    One integration gives everything published: the statistics of every step (every deflection and
    force extreme, the averages), the observations every ``output_dt`` (time histories) and the modal
    states there (the slab's largest deflection, stresses). With ``spec.stresses``, ``stresses`` is the
    system's :class:`~pavedyn.stresses.StressModel` (:func:`system_stress_model`); built here if None,
    which costs a few seconds per call. Without ``histories`` the result's time histories are empty
    (:meth:`PassageResult.from_raw`): the same summary, without resampling the histories.
    """
    speed = speed_kmh * KMH
    from pavedyn.slab.deflection import peak_deflection
    from pavedyn.slab.road import RoadBasis

    on_road = isinstance(system.basis, RoadBasis)
    middles: tuple[tuple[float, float], ...] = ()
    if on_road:  # each slab's middle observed at every step, as the one slab's is (w_max_mm_s<s>)
        from pavedyn.road_outputs import slab_middles

        middles = slab_middles(system.basis)  # type: ignore[arg-type]
    raw = _integrate(system, spec, variant, speed, middles, every_step=on_road)
    points = 1 + len(spec.probes)
    if middles:  # the histories, stresses and probe columns see the case's own points only
        raw = replace(raw, w=raw.w[:, :points], points=raw.points[:points])
    windowed = _windowed(raw)
    if windowed is not None and (spec.stresses is not None or stresses is not None or spec.modal_states):
        raw = windowed = windowed.in_road_modes()  # the stresses and states read the road's modes
    assert raw.q is not None or windowed is not None
    if raw.failed_at is not None:
        peak = None
    elif windowed is not None:  # in each window's modes (docs/road.md, "Active window")
        from pavedyn.window_outputs import window_peak

        peak = window_peak(system, windowed)
    else:
        assert raw.q is not None
        peak = peak_deflection(system.basis, raw.q)
    _check_states(system, raw, peak, variant, speed_kmh)
    assert raw.stats is not None and peak is not None
    result = PassageResult.from_raw(
        raw,
        variant=variant.name,
        speed_kmh=speed_kmh,
        G=system.vehicle.G,
        axle_ids=system.vehicle.axle_ids,
        output_dt=spec.output_dt,
        histories=histories,
    )
    summary = result.summary
    summary["w_slab_max_mm"] = peak.w * 1e3
    overflow = [k for k, v in summary.items() if math.isinf(v)]  # math's: numpy's costs 1 µs a value
    if overflow:
        raise NumericalBlowUpError(
            f"passage overflowed (infinite {', '.join(overflow)}): variant {variant.name!r}, "
            f"speed {speed_kmh:g} km/h; check the parameters",
            speed_kmh=speed_kmh,
            variant=variant.name,
            time=float("nan"),
        )
    if spec.stresses is not None and stresses is None:
        stresses = system_stress_model(system, spec.stresses)
    at_probes: dict[str, float] = {}
    if stresses is not None or spec.modal_states:
        stress_summary, states = _stresses(system, stresses, raw.at_q())
        at_probes = {k: v for k, v in stress_summary.items() if k.startswith("sigma_max_MPa_p")}
        summary.update({k: v for k, v in stress_summary.items() if k not in at_probes})
        result = replace(result, states=states)
    w_max = raw.stats.maximum("w")[:points]
    for k in range(1, points):
        summary[f"w_max_mm_p{k}"] = float(w_max[k] * 1e3)
        if f"sigma_max_MPa_p{k}" in at_probes:
            summary[f"sigma_max_MPa_p{k}"] = at_probes[f"sigma_max_MPa_p{k}"]
    if on_road:  # per slab and per joint (docs/road.md)
        from pavedyn.road_outputs import passage_road_outputs

        from_states = None
        if windowed is not None:
            from pavedyn.window_outputs import window_state_outputs

            from_states = window_state_outputs(system, windowed)
        columns, road = passage_road_outputs(system, raw, spec.probes, from_states)
        summary.update(columns)
        result = replace(result, road=road)
    if spec.quasi_static:
        from pavedyn.quasistatic import quasi_static_passage

        qs = quasi_static_passage(system, speed, spec.dt, probes=spec.probes)
        w_qs = qs.w.max(axis=0)
        summary["w_qs_max_mm"] = float(w_qs[0] * 1e3)
        summary["daf_w"] = float(w_max[0] / w_qs[0])
        if stresses is not None:
            s_qs = _quasi_static_stress(system, stresses, qs, spec.output_dt)
            summary["sigma_qs_max_MPa"] = s_qs * 1e-6
            summary["daf_sigma"] = summary["sigma_max_MPa"] * 1e6 / s_qs
        for k in range(1, w_qs.size):
            summary[f"w_qs_max_mm_p{k}"] = float(w_qs[k] * 1e3)
            summary[f"daf_w_p{k}"] = float(w_max[k] / w_qs[k])
    return result


def _integrate(
    system: CoupledSystem,
    spec: StudySpec,
    variant: Variant,
    speed: float,
    extra_points: tuple[tuple[float, float], ...] = (),
    every_step: bool = False,
) -> RawPassage:
    """The passage at ``speed`` [m/s] by the study's integrator: statistics of every step, observations
    and modal states every ``output_dt`` (and at both ends of each segment); the observation points are
    the middle, the probes, then ``extra_points`` (x, y) [m]. With ``every_step`` the observations (not
    the modal states) are kept at every step: a road's extremes per slab come from them (about 20
    numbers a step: 35 MB for the bundled road's longest passage)."""
    kept: dict[str, Any] = {
        "dt_out": spec.output_dt,
        "store_q": True,
        "probes": (*spec.probes, *extra_points),
    }
    if every_step:
        kept |= {"dt_out": None, "q_dt_out": spec.output_dt}
    from pavedyn.slab.road import RoadBasis

    if spec.window is not None and spec.integrator != "scipy" and isinstance(system.basis, RoadBasis):
        from pavedyn.integrators.window import integrate_windowed

        return integrate_windowed(
            system, speed, variant.r0, spec.dt, integrator=spec.integrator, margin=spec.window,
            road_states=False, **kept,
        )  # fmt: skip
    if spec.integrator == "rk4":
        return integrators.integrate_rk4(system, speed, variant.r0, spec.dt, **kept)
    if spec.integrator == "modal":
        return integrators.integrate_modal(system, speed, variant.r0, spec.dt, **kept)
    return integrators.integrate_ivp(
        system,
        speed,
        variant.r0,
        spec.dt,
        method=spec.ivp_method,  # type: ignore[arg-type]
        rtol=spec.rtol,
        atol=spec.atol,
        max_step=spec.max_step,
        **kept,
    )


def load_kernels(system: CoupledSystem, spec: StudySpec) -> None:
    """Load the passage kernel the study's passages run (numba's cached machine code for their
    arguments, and numba's one-off start in this process), by the first step of the first passage
    (:func:`pavedyn.integrators.passage.first_step_only`): a run's ``kernels`` phase. The ``scipy``
    integrator compiles nothing of its own ahead. Whatever the integrator, the modules every passage
    imports on its first call (the slab's peak deflection, the quasi-static reference) are imported
    here too, one-off work that the ``compute`` phase then does not count."""
    import pavedyn.quasistatic
    import pavedyn.slab.deflection  # noqa: F401

    if spec.integrator not in ("rk4", "modal"):
        return
    from pavedyn.integrators.passage import first_step_only

    with first_step_only():
        _integrate(system, spec, spec.variants[0], spec.speeds_kmh[0] * KMH)


LOAD_BOUND = 10.0
"""Largest physically possible wheel load, in vehicle weights: a larger one needs the whole vehicle
to decelerate upwards at 9 g, no road crossing does."""

COORDINATE_BOUND = 1.0
"""Largest physically possible excursion of a vehicle coordinate from static equilibrium [m or rad]:
the vehicle models are linear, for small excursions (suspension travel is a few centimetres)."""


def _windowed(raw: RawPassage) -> WindowedPassage | None:
    """``raw`` if integrated in an active window with its states in the windows' modes, else None."""
    if raw.q is not None:
        return None
    from pavedyn.integrators.window import WindowedPassage

    return raw if isinstance(raw, WindowedPassage) else None


def _check_states(
    system: CoupledSystem,
    raw: RawPassage,
    peak: PeakDeflection | None,
    variant: Variant,
    speed_kmh: float,
) -> None:
    """Refuse a passage whose integration diverged: every state that a published value comes from
    must be finite and physical, judged on magnitude from the extremes of every step (the kernels'
    statistics, :class:`~pavedyn.integrators.PassageStats`) and from the modal states every
    ``output_dt``: slab deflections (at the observation points, under the wheels, and the bound of |w|
    on the grid of :func:`~pavedyn.slab.deflection.peak_deflection`) within the slab's thickness h
    (Kirchhoff plate theory is for deflections small against h), wheel loads within
    :data:`LOAD_BOUND` vehicle weights, vehicle coordinates within :data:`COORDINATE_BOUND`. The time
    named is that of the first non-finite state, else of the earliest extreme beyond its bound."""
    h = system.basis.plate.h
    load = LOAD_BOUND * float(np.sum(system.vehicle.G))
    if raw.failed_at is not None:
        t_fail = float(raw.t[raw.failed_at])
    else:
        from pavedyn.integrators.kernels import STAT_MAX, STAT_MIN, STAT_T_MAX, STAT_T_MIN

        st = raw.stats
        assert st is not None and raw.q_index is not None and peak is not None
        bound = np.empty(st.stat.shape[0])
        for which, limit in (("w", h), ("wheel", h), ("P", load), ("r", COORDINATE_BOUND)):
            bound[st.rows(which)] = limit
        # Each row's maximum and minimum and their times, every row at once.
        when = st.stat[:, [STAT_T_MAX, STAT_T_MIN]]
        seen = ~np.isnan(when)  # a wheel never on the slab has no extreme
        late = when[seen & ~(np.abs(st.stat[:, [STAT_MAX, STAT_MIN]]) <= bound[:, None])].tolist()
        if not late:
            windowed = _windowed(raw)
            if windowed is not None:
                finite = windowed.finite_states()
            else:
                assert raw.q is not None
                finite = np.asarray(np.isfinite(raw.q).all(axis=1))
            if finite.all() and peak.bound <= h:
                return
            bad_q = ~finite
            late = [float(raw.t[raw.q_index[np.argmax(bad_q)]]) if bad_q.any() else float("nan")]
        t_fail = min(late)
    raise NumericalBlowUpError(
        f"passage diverged (a non-finite or unphysical state: deflection beyond the slab's thickness "
        f"{h:g} m, a wheel load beyond {LOAD_BOUND:g} vehicle weights or a vehicle coordinate beyond "
        f"{COORDINATE_BOUND:g}) at t = {t_fail:.4g} s: variant {variant.name!r}, speed {speed_kmh:g} km/h; "
        "reduce the time step or check the parameters",
        speed_kmh=speed_kmh,
        variant=variant.name,
        time=t_fail,
    )


def system_stress_model(system: CoupledSystem, options: StressOptions) -> StressModel | RoadStressModel:
    """The stress model (static reference and influence tables) of the system's passages; with a path
    per contact point, each axle's load on its own path; over a road, each slab's
    (:func:`~pavedyn.stresses.road_stress_model`)."""
    from pavedyn.slab.road import RoadBasis
    from pavedyn.stresses import stress_model

    v = system.vehicle
    if system.contact_patch is not None:  # the stresses' patches are those of the dynamics
        options = replace(options, patch=system.contact_patch)
    spread = system.contact_patch is not None
    own = None if system.shared_paths else system.contact_paths  # a path per contact point
    if isinstance(system.basis, RoadBasis):  # each slab's own model (docs/road.md, "Stresses")
        from pavedyn.stresses import road_stress_model

        return road_stress_model(
            system.basis, system.paths, v.offsets, v.G, options, spread=spread, axle_paths=own
        )
    return stress_model(system.basis, system.paths, v.offsets, v.G, options, spread=spread, axle_paths=own)


def _stresses(
    system: CoupledSystem, model: StressModel | RoadStressModel | None, raw: RawPassage
) -> tuple[dict[str, float], PassageStates]:
    """Stress summary of a passage from its modal states every ``output_dt`` (empty without a stress
    model), and those states with the probe histories (``raw``: the passage observed where q was
    stored, :meth:`RawPassage.at_q`; its probe deflections observed in the integrator)."""
    from pavedyn.fields import PassageStates
    from pavedyn.quasistatic import static_modal_response
    from pavedyn.stresses import (
        RoadStressModel,
        passage_stresses,
        probe_stresses,
        remainder,
        road_passage_stresses,
    )

    assert raw.q is not None
    x = raw.schedule.positions(raw.t, system.vehicle.offsets)
    w_probe = raw.w[:, 1:] if raw.w.shape[1] > 1 else None
    if model is None:
        return {}, PassageStates(raw.t, raw.q, raw.P, x, w_probe=w_probe)
    q_static = static_modal_response(system, raw.P, x)
    if isinstance(model, RoadStressModel):
        summary, sigma = road_passage_stresses(model, raw.q, raw.P, x, q_static)
        return summary, PassageStates(raw.t, raw.q, raw.P, x, q_static, w_probe, sigma)
    sigma = probe_stresses(model, remainder(model, raw.q, raw.P, x, q_static), raw.P, x)
    states = PassageStates(raw.t, raw.q, raw.P, x, q_static, w_probe, sigma)
    return passage_stresses(model, raw.q, raw.P, x, q_static), states


def _quasi_static_stress(
    system: CoupledSystem, model: StressModel | RoadStressModel, qs: RawPassage, every: float
) -> float:
    """Largest bottom-fibre stress [Pa] of the quasi-static passage, on instants every ``every`` [s]:
    its states are the point loads' static response, so the stress is the reference patch stress."""
    from pavedyn.quasistatic import static_modal_response
    from pavedyn.stresses import RoadStressModel, passage_stresses, road_passage_stresses

    keep = np.unique(np.searchsorted(qs.t, np.arange(0.0, qs.t[-1], every)))
    x = qs.schedule.positions(qs.t[keep], system.vehicle.offsets)
    P = qs.P[keep]
    q = static_modal_response(system, P, x)
    if isinstance(model, RoadStressModel):
        return road_passage_stresses(model, q, P, x, q)[0]["sigma_max_MPa"] * 1e6
    return passage_stresses(model, q, P, x, q)["sigma_max_MPa"] * 1e6


@dataclass(frozen=True, eq=False)
class SystemRecipe:
    """What rebuilds a study's system in another process: ``build(source)``.

    ``build`` is a module-level function or a method (pickled by its qualified name), ``source``
    small and picklable: a case (:meth:`pavedyn.io.case.Case.system` builds its system) or the
    system's own parameters (:func:`system_recipe`). ``key``, a hash of both, names the system in the
    worker processes' caches (:func:`built_in_worker`).

    ``reseed(source, system, seed)``, where given, is ``system`` on the realisation ``seed`` of its random
    road profile (:meth:`pavedyn.io.case.Case.on_seed`): what a study over ``seeds`` runs each passage on.
    """

    build: Callable[[Any], CoupledSystem]
    source: Any
    key: str
    reseed: Callable[[Any, CoupledSystem, int], CoupledSystem] | None = None

    @classmethod
    def of(
        cls,
        build: Callable[[Any], CoupledSystem],
        source: Any,
        reseed: Callable[[Any, CoupledSystem, int], CoupledSystem] | None = None,
    ) -> SystemRecipe:
        blob = pickle.dumps((build, source), protocol=pickle.HIGHEST_PROTOCOL)
        return cls(build, source, hashlib.sha256(blob).hexdigest(), reseed)

    def system(self) -> CoupledSystem:
        return self.build(self.source)

    def on_seed(self, system: CoupledSystem, seed: int) -> CoupledSystem:
        """``system`` (what :meth:`system` builds) on the realisation ``seed`` of its random profile."""
        if self.reseed is None:
            raise InputError(
                f"study.seeds: seed {seed!r} asks for another realisation of the road profile, but this "
                "system comes without the case that made it; run a study over seeds through its case "
                "(Case.run)"
            )
        return self.reseed(self.source, system, seed)


def system_recipe(system: CoupledSystem) -> SystemRecipe:
    """The recipe of a system given as such: the system without the tables it has built (the
    kernels' path tables, a free-edge basis's eigenvectors), which the worker builds again, the same
    way, on its first passage. A system whose basis is not a dataclass ships with that basis as it is."""
    basis = replace(system.basis) if is_dataclass(system.basis) else system.basis
    return SystemRecipe.of(_as_given, replace(system, basis=basis))


def _as_given(system: CoupledSystem) -> CoupledSystem:
    return system


@dataclass(frozen=True)
class PassageTask:
    """One passage of a study as it is shipped to a worker: the system's recipe, the study (a few
    numbers per speed and variant) and the passage's indices into ``spec.variants`` and
    ``spec.speeds_kmh``, and the seed of its profile's realisation (None: the system's own surface); a
    few kB, whatever the number of modes."""

    recipe: SystemRecipe
    spec: StudySpec
    variant: int
    speed: int
    seed: int | None = None


WORKER_CACHE_SIZE = 4
"""Systems (with their tables and stress models) a worker process keeps: the studies it serves at
once. A free-edge system's tables take about 12 kB per mode (8 MB for the paper-free case)."""

_BUILT: OrderedDict[
    str, tuple[CoupledSystem, dict[StressOptions, StressModel | RoadStressModel], dict[int, CoupledSystem]]
] = OrderedDict()
_BUILT_LOCK = threading.Lock()  # a thread pool's workers share this process's cache


def built_in_worker(
    recipe: SystemRecipe, options: StressOptions | None, seed: int | None = None
) -> tuple[CoupledSystem, StressModel | RoadStressModel | None]:
    """The system of ``recipe`` (on the realisation ``seed`` of its profile, if given) and its stress
    model for ``options``, built once per process and kept for the next passages of the study (the
    :data:`WORKER_CACHE_SIZE` most recent systems, each with its seeds' systems: the basis is built once,
    the surface tables once per seed; the stress model, which the surface does not enter, once)."""
    with _BUILT_LOCK:
        entry = _BUILT.pop(recipe.key, None)
        if entry is None:
            entry = (recipe.system(), {}, {})
        _BUILT[recipe.key] = entry
        while len(_BUILT) > WORKER_CACHE_SIZE:
            _BUILT.popitem(last=False)
        system, models, seeded = entry
        if seed is not None and seed not in seeded:  # from the last seed's system, whose tables it shares
            seeded[seed] = recipe.on_seed(next(reversed(seeded.values()), system), seed)
        ridden = system if seed is None else seeded[seed]
        if options is None:
            return ridden, None
        if options not in models:
            models[options] = system_stress_model(system, options)
        return ridden, models[options]


def _run_task(task: PassageTask) -> PassageResult:
    system, stresses = built_in_worker(task.recipe, task.spec.stresses, task.seed)
    spec = task.spec
    result = run_passage(system, spec, spec.variants[task.variant], spec.speeds_kmh[task.speed], stresses)
    return result if task.seed is None else replace(result, seed=task.seed)


def run_study(
    system: CoupledSystem,
    spec: StudySpec,
    *,
    executor: Executor | None = None,
    progress: ProgressCallback | None = None,
    attrs: dict[str, object] | None = None,
    recipe: SystemRecipe | None = None,
    step_checked: bool = False,
    static_reference: bool = True,
) -> StudyResult:
    """All passages of ``spec``; ``progress(done, total)`` is called as passages finish.

    The step is checked against the RK4 stability limit before anything runs, unless ``step_checked``
    says the caller has done so for this system and step (``Case.run``: the case's builder). With
    ``static_reference`` the result carries the quasi-static w max (``w_static_max_mm``, one more,
    quasi-static passage), the figures' reference; a calibration, which draws none, leaves it out.
    Without an executor the passages run here on ``system``. With one, each passage is a
    :class:`PassageTask` of a few kB: ``recipe`` (:class:`SystemRecipe`; the system's own,
    :func:`system_recipe`, if None) and two indices; each worker process builds the system, its
    tables and its stress model once, on its first passage of the study, and keeps them
    (:func:`built_in_worker`). The slowest passages (lowest speeds, the longest) are submitted first.

    Why the recipe rides with every task rather than once per worker: a ``concurrent.futures``
    executor has no way to address one worker (a cluster's scheduler sends any task anywhere) and
    the executor is made before the system (no pool initializer can carry it), so every task must be
    enough to rebuild what it needs. A recipe is the system's parameters, not its tables, so the
    cost of shipping it with each task is that of a few kB; a worker rebuilds only on a key it has
    not seen. ``system`` must be what ``recipe`` builds: the summaries are then the same, bit for
    bit, with and without an executor (the same code on the same inputs).

    With ``spec.seeds`` every passage runs on each seed's realisation of the road profile
    (``recipe.on_seed``: a case's recipe, :meth:`pavedyn.io.case.Case.run`), and each result carries its
    seed (``PassageResult.seed``); a task ships the seed, and a worker builds each seed's surface once.
    """
    for v in spec.variants:
        if v.r0 is not None and len(v.r0) != system.n_dof:
            raise InputError(
                f"study.variants[{v.name!r}].r0 has {plural(len(v.r0), 'entry')}, vehicle "
                f"{system.vehicle.model.name!r} has {system.n_dof}"
            )
    if not step_checked and spec.integrator == "rk4":
        integrators.check_rk4_step(system, spec.dt)
    elif not step_checked and spec.integrator == "modal":
        integrators.check_modal_step(system, spec.dt)
    # A study over seeds: every passage on each seed's surface, ordered by variant, speed, then seed.
    seeds: tuple[int | None, ...] = spec.seeds or (None,)
    tasks = [(i, k, seed) for i, k in spec.tasks for seed in seeds]
    total = len(tasks)
    results: list[PassageResult | None] = [None] * total
    stresses = None
    if executor is None:
        stresses = None if spec.stresses is None else system_stress_model(system, spec.stresses)
        made = recipe or system_recipe(system)
        if spec.seeds and made.reseed is None:
            made.on_seed(system, spec.seeds[0])  # the error, before any passage runs
        ridden: dict[int | None, CoupledSystem] = {None: system}
        last = system
        for n, (i, k, seed) in enumerate(tasks):
            if seed is not None and seed not in ridden:  # from the last system run, sharing its tables
                ridden[seed] = made.on_seed(last, seed)
            last = ridden[seed]
            one = run_passage(last, spec, spec.variants[i], spec.speeds_kmh[k], stresses)
            results[n] = one if seed is None else replace(one, seed=seed)
            if progress:
                progress(n + 1, total)
    else:
        from concurrent.futures import as_completed

        recipe = recipe or system_recipe(system)
        if spec.seeds and recipe.reseed is None:
            recipe.on_seed(system, spec.seeds[0])  # the error, before anything is submitted
        order = sorted(range(total), key=lambda n: spec.speeds_kmh[tasks[n][1]])
        futures = {executor.submit(_run_task, PassageTask(recipe, spec, *tasks[n])): n for n in order}
        try:
            # The result's own stress model, built while the workers integrate.
            stresses = None if spec.stresses is None else system_stress_model(system, spec.stresses)
            for done, fut in enumerate(as_completed(futures), start=1):
                results[futures[fut]] = fut.result()
                if progress:
                    progress(done, total)
        except BaseException:
            # One failed passage fails the study: don't wait for the passages not yet started. A process
            # pool is terminated instead (process_executor), which fails its pending futures: cancelling
            # them first made the pool's manager thread raise InvalidStateError in CPython 3.11
            # (terminate_broken sets an exception on each pending future, cancelled or not).
            if not isinstance(executor, ProcessPoolExecutor):
                for f in futures:
                    f.cancel()
            raise
    vehicle = system.vehicle
    return StudyResult(
        passages=tuple(r for r in results if r is not None),
        axle_ids=vehicle.axle_ids,
        dof_names=tuple(d.name for d in vehicle.model.dofs),
        G=tuple(float(g) for g in vehicle.G),
        attrs=dict(attrs or {}),
        basis=system.basis,
        stress_model=stresses,
        modal_states=spec.modal_states,
        probes=spec.probes,
        w_static_max_mm=(
            quasi_static_w_max(system, max(spec.speeds_kmh) * KMH, spec.dt) * 1e3
            if static_reference
            else None
        ),
    )


def quasi_static_w_max(system: CoupledSystem, speed: float, dt: float) -> float:
    """The largest mid-slab deflection [m] of the quasi-static passage (inertia of slab and vehicle
    ignored): the static reference against which the dynamic w_max reads. It does not depend on the
    speed; ``speed`` [m/s] and ``dt`` [s] set the grid of positions (that of the RK4 steps, as for
    ``w_qs_max_mm``)."""
    from pavedyn.quasistatic import quasi_static_passage

    return float(quasi_static_passage(system, speed, dt).w_mid.max())


_PASSAGE_MODULES = (
    "pavedyn.study",
    "pavedyn.integrators.passage",
    "pavedyn.integrators.modal",
    "pavedyn.stresses",
    "pavedyn.quasistatic",
    "pavedyn.fields",
)
"""The modules a passage imports (numba, scipy), which a fork server imports once for its workers."""

START_METHODS = ("fork", "forkserver", "spawn")
"""The start methods of :func:`process_executor` (:mod:`multiprocessing`'s)."""


def default_start_method() -> str:
    """The start method of :func:`process_executor` when none is given: ``$PAVEDYN_START_METHOD`` if
    set, else ``"fork"`` on Linux and ``"spawn"`` elsewhere (macOS, where a fork is unsafe once system
    libraries have started threads, and Windows).

    ``"forkserver"`` and ``"spawn"`` give the same results and pass the same interrupt tests; they
    start in about a second. Linux keeps ``fork``, which starts in milliseconds; its known risk is the
    parent's threads (BLAS's pool, the progress bar), whose locks a fork copies in whatever state
    they are."""
    import multiprocessing

    chosen = os.environ.get("PAVEDYN_START_METHOD")
    if chosen is not None:
        if chosen not in START_METHODS or chosen not in multiprocessing.get_all_start_methods():
            available = [m for m in START_METHODS if m in multiprocessing.get_all_start_methods()]
            raise InputError(f"PAVEDYN_START_METHOD = {chosen!r}: must be one of {available}")
        return chosen
    if sys.platform.startswith("linux"):
        return "fork"
    return "spawn"


@contextmanager
def process_executor(jobs: int, start_method: str | None = None) -> Iterator[Executor | None]:
    """Passages in ``jobs`` worker processes (None for ``jobs`` ≤ 1: in this process), started by
    ``start_method`` (``"fork"``, ``"forkserver"`` or ``"spawn"``; :func:`default_start_method` if
    None). Any ``concurrent.futures``-style executor serves :func:`run_study` the same way.

    The workers ignore SIGINT (Ctrl-C reaches the whole process group: the parent handles it) and are
    terminated, not waited for, when the block ends with an exception, an interrupt included.
    """
    if jobs <= 1:
        yield None
        return
    import multiprocessing

    method = default_start_method() if start_method is None else start_method
    if method not in START_METHODS:
        raise InputError(f"start_method = {method!r}: must be one of {list(START_METHODS)}")
    context = multiprocessing.get_context(method)
    if method == "forkserver":
        # The server imports what a passage needs once (a missing module is skipped); each worker is
        # a fork of it, without the parent's threads.
        context.set_forkserver_preload(list(_PASSAGE_MODULES))
    ex = ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_worker_signals)
    try:
        with _signals_deferred():
            _start_workers(ex, jobs)
        yield ex
    except BaseException:
        _terminate_workers(ex)
        ex.shutdown(wait=True, cancel_futures=True)
        raise
    ex.shutdown(wait=True)


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM held back while worker processes start, and delivered after.

    A worker (and the fork server) is created with both blocked, a mask it inherits and its
    initializer lifts: a fork copies the parent's handler, and a new interpreter installs Python's
    own, either of which would raise in a worker (and print its traceback) before the initializer
    has set it aside. The parent itself must not stop while a worker it has created still reads its
    queues at start-up (that worker would fail on queues the parent has removed, and say so): in the
    main thread, a handler records the signal, which is raised again at the end (a mask alone would
    not do, as other threads, BLAS's, may take the signal). The wait is about 1 s for a new fork
    server or spawned interpreters, milliseconds for a fork.
    """
    received: list[int] = []
    signals = (signal.SIGINT, signal.SIGTERM)
    previous = {}
    # Only the main thread sets handlers; one set outside Python (getsignal gives None) is left alone.
    if threading.current_thread() is threading.main_thread() and None not in map(signal.getsignal, signals):
        previous = {s: signal.signal(s, lambda signum, _: received.append(signum)) for s in signals}
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, set(signals))
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)  # runs the handlers of pending signals
        for s, handler in previous.items():
            signal.signal(s, handler)
        if received:
            signal.raise_signal(received[0])


WORKER_START_TIMEOUT = 300.0
"""Longest wait for the workers of :func:`process_executor` to start [s]."""


def _start_workers(ex: ProcessPoolExecutor, jobs: int) -> None:
    """Return once each of the ``jobs`` workers has run a task (its initializer first). A pool that
    does not fork creates a worker per submission while none is idle; short tasks, submitted until
    every worker has answered, keep the fast ones busy while the others start."""
    answered: set[int] = set()
    deadline = time.monotonic() + WORKER_START_TIMEOUT
    while len(answered) < jobs:
        if time.monotonic() > deadline:
            raise ComputationError(
                f"{jobs - len(answered)} of {jobs} worker processes did not start within "
                f"{WORKER_START_TIMEOUT:g} s"
            )
        answered |= {f.result() for f in [ex.submit(_worker_pid, 0.05) for _ in range(jobs)]}


def _worker_pid(wait: float) -> int:
    time.sleep(wait)
    return os.getpid()


def _worker_signals() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_SETMASK, set())


TERMINATE_TIMEOUT = 5.0
"""Longest wait for a terminated worker to end before it is killed [s]."""


def _terminate_workers(ex: ProcessPoolExecutor) -> None:
    """Stop the pool's workers now (a passage being computed is not waited for), and free the pool's
    manager thread from a result that will never arrive whole.

    A worker stopped while it sends a result leaves part of a message in the result pipe, and the
    manager thread waits for the rest of it for ever: the pool's shutdown, and the interpreter's exit,
    then hang (seen with every start method, most often under load). Once the workers have ended,
    the parent's own end of that pipe is the last writer open; closing it ends the wait with an
    EOFError, which the pool takes for a broken pool.
    """
    processes = list((getattr(ex, "_processes", None) or {}).values())  # no public way before 3.14
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(TERMINATE_TIMEOUT)
        if p.is_alive():
            p.kill()
            p.join()
    results = getattr(ex, "_result_queue", None)
    if results is not None:
        results._writer.close()


def speeds_range(start: float, stop: float, step: float) -> tuple[float, ...]:
    """Speeds from ``start`` to ``stop`` inclusive in steps of ``step`` [km/h]."""
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
    return tuple(float(start + i * step) for i in range(n))


__all__: Sequence[str] = (
    "KMH",
    "START_METHODS",
    "PassageTask",
    "ProgressCallback",
    "StudySpec",
    "SystemRecipe",
    "Variant",
    "default_start_method",
    "process_executor",
    "run_passage",
    "run_study",
    "speeds_range",
    "system_recipe",
    "system_stress_model",
)
