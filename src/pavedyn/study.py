"""Studies: passages of one vehicle–slab system over speeds × variants.

Passages are independent, so a study maps :func:`run_passage` over them through any
``concurrent.futures``-style executor (a process pool, or a cluster's executor); without one they run in
this process. Results come back in the order of the study, whatever the order of completion.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from pavedyn.coupling import CoupledSystem
from pavedyn.errors import InputError, NumericalBlowUpError
from pavedyn.fields import PassageStates
from pavedyn.integrators import (
    RawPassage,
    check_modal_step,
    check_rk4_step,
    integrate_ivp,
    integrate_modal,
    integrate_rk4,
)
from pavedyn.quasistatic import quasi_static_passage, static_modal_response
from pavedyn.results import PassageResult, StudyResult
from pavedyn.stresses import (
    StressModel,
    StressOptions,
    passage_stresses,
    probe_histories,
    remainder,
    stress_model,
)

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
        stresses: evaluate bottom-fibre stresses and probe deflections (:mod:`pavedyn.stresses`) on
            the modal states every ``output_dt``; None for none.
        modal_states: keep the modal states every ``output_dt`` (``PassageResult.states``, and ``q`` in
            ``StudyResult.to_xarray``) even without stresses, which keep them anyway.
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
        tasks = tuple((i, k) for i in range(len(self.variants)) for k in range(len(self.speeds_kmh)))
        object.__setattr__(self, "tasks", tasks)


def run_passage(
    system: CoupledSystem,
    spec: StudySpec,
    variant: Variant,
    speed_kmh: float,
    stresses: StressModel | None = None,
) -> PassageResult:
    """One passage; raises :class:`NumericalBlowUpError` if the state stops being finite.

    With ``spec.stresses``, ``stresses`` is the system's :class:`~pavedyn.stresses.StressModel`
    (:func:`system_stress_model`); built here if None, which costs a few seconds per call.
    """
    speed = speed_kmh * KMH
    if spec.integrator == "rk4":
        raw = integrate_rk4(system, speed, variant.r0, spec.dt)
    elif spec.integrator == "modal":
        raw = integrate_modal(system, speed, variant.r0, spec.dt)
    else:
        raw = integrate_ivp(
            system,
            speed,
            variant.r0,
            spec.dt,
            method=spec.ivp_method,  # type: ignore[arg-type]
            rtol=spec.rtol,
            atol=spec.atol,
            max_step=spec.max_step,
        )
    if raw.failed_at is not None or not (np.all(np.isfinite(raw.w_mid)) and np.all(np.isfinite(raw.P))):
        t_fail = float(raw.t[raw.failed_at]) if raw.failed_at is not None else float("nan")
        raise NumericalBlowUpError(
            f"passage diverged (non-finite state) at t = {t_fail:.4g} s: variant {variant.name!r}, "
            f"speed {speed_kmh:g} km/h; reduce the time step or check the parameters",
            speed_kmh=speed_kmh,
            variant=variant.name,
            time=t_fail,
        )
    result = PassageResult.from_raw(
        raw,
        variant=variant.name,
        speed_kmh=speed_kmh,
        G=system.vehicle.G,
        axle_ids=system.vehicle.axle_ids,
        output_dt=spec.output_dt,
    )
    overflow = [k for k, v in result.summary.items() if np.isinf(v)]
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
    if stresses is not None or spec.modal_states:
        summary, states = _stresses(system, spec, stresses, variant, speed)
        result.summary.update(summary)
        result = replace(result, states=states)
    if spec.quasi_static:
        qs = quasi_static_passage(system, speed, spec.dt)
        w_qs = float(qs.w_mid.max())
        result.summary["w_qs_max_mm"] = w_qs * 1e3
        result.summary["daf_w"] = float(raw.w_mid.max()) / w_qs
        if stresses is not None:
            s_qs = _quasi_static_stress(system, stresses, qs, spec.output_dt)
            result.summary["sigma_qs_max_MPa"] = s_qs * 1e-6
            result.summary["daf_sigma"] = result.summary["sigma_max_MPa"] * 1e6 / s_qs
    return result


def system_stress_model(system: CoupledSystem, options: StressOptions) -> StressModel:
    """The stress model (static reference and influence tables) of the system's passages."""
    v = system.vehicle
    if system.contact_patch is not None:  # the stresses' patches are those of the dynamics
        options = replace(options, patch=system.contact_patch)
    spread = system.contact_patch is not None
    return stress_model(system.basis, system.paths, v.offsets, v.G, options, spread=spread)


def _stresses(
    system: CoupledSystem, spec: StudySpec, model: StressModel | None, variant: Variant, speed: float
) -> tuple[dict[str, float], PassageStates]:
    """Stress summary of a passage from its modal states every ``output_dt`` (empty without a stress
    model), and those states with the probe histories.

    The passage is integrated a second time, storing q at that interval: the summary's extremes come
    from every step of the first run, and storing q at every step would cost n_steps × n_modes.
    """
    integrate = integrate_modal if spec.integrator == "modal" else integrate_rk4
    raw = integrate(system, speed, variant.r0, spec.dt, dt_out=spec.output_dt, store_q=True)
    assert raw.q is not None
    x = raw.schedule.positions(raw.t, system.vehicle.offsets)
    if model is None:
        return {}, PassageStates(raw.t, raw.q, raw.P, x)
    q_static = static_modal_response(system, raw.P, x)
    w, sigma = probe_histories(model, raw.q, remainder(model, raw.q, raw.P, x, q_static), raw.P, x)
    states = PassageStates(raw.t, raw.q, raw.P, x, q_static, w, sigma)
    return passage_stresses(model, raw.q, raw.P, x, q_static), states


def _quasi_static_stress(system: CoupledSystem, model: StressModel, qs: RawPassage, every: float) -> float:
    """Largest bottom-fibre stress [Pa] of the quasi-static passage, on instants every ``every`` [s]:
    its states are the point loads' static response, so the stress is the reference patch stress."""
    keep = np.unique(np.searchsorted(qs.t, np.arange(0.0, qs.t[-1], every)))
    x = qs.schedule.positions(qs.t[keep], system.vehicle.offsets)
    P = qs.P[keep]
    q = static_modal_response(system, P, x)
    return passage_stresses(model, q, P, x, q)["sigma_max_MPa"] * 1e6


def _run_task(
    system: CoupledSystem, spec: StudySpec, stresses: StressModel | None, task: tuple[int, int]
) -> PassageResult:
    i, k = task
    return run_passage(system, spec, spec.variants[i], spec.speeds_kmh[k], stresses)


def run_study(
    system: CoupledSystem,
    spec: StudySpec,
    *,
    executor: Executor | None = None,
    progress: ProgressCallback | None = None,
    attrs: dict[str, object] | None = None,
) -> StudyResult:
    """All passages of ``spec``; ``progress(done, total)`` is called as passages finish.

    The step is checked against the RK4 stability limit before anything runs. With an executor, the
    slowest passages (lowest speeds, the longest) are submitted first.
    """
    for v in spec.variants:
        if v.r0 is not None and len(v.r0) != system.n_dof:
            raise InputError(
                f"study.variants[{v.name!r}].r0 has {len(v.r0)} entries, vehicle "
                f"{system.vehicle.model.name!r} has {system.n_dof}"
            )
    if spec.integrator == "rk4":
        check_rk4_step(system, spec.dt)
    elif spec.integrator == "modal":
        check_modal_step(system, spec.dt)
    stresses = None if spec.stresses is None else system_stress_model(system, spec.stresses)
    tasks = spec.tasks
    total = len(tasks)
    results: list[PassageResult | None] = [None] * total
    if executor is None:
        for n, task in enumerate(tasks):
            results[n] = _run_task(system, spec, stresses, task)
            if progress:
                progress(n + 1, total)
    else:
        order = sorted(range(total), key=lambda n: spec.speeds_kmh[tasks[n][1]])
        futures = {executor.submit(_run_task, system, spec, stresses, tasks[n]): n for n in order}
        from concurrent.futures import as_completed

        try:
            for done, fut in enumerate(as_completed(futures), start=1):
                results[futures[fut]] = fut.result()
                if progress:
                    progress(done, total)
        except BaseException:
            # One failed passage fails the study: don't wait for the passages not yet started.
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
    )


@contextmanager
def process_executor(jobs: int) -> Iterator[Executor | None]:
    """Passages in ``jobs`` worker processes (None for ``jobs`` ≤ 1: in this process). Any
    ``concurrent.futures``-style executor serves :func:`run_study` the same way."""
    if jobs <= 1:
        yield None
        return
    import multiprocessing

    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("fork")) as ex:
        yield ex


def speeds_range(start: float, stop: float, step: float) -> tuple[float, ...]:
    """Speeds from ``start`` to ``stop`` inclusive in steps of ``step`` [km/h]."""
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
    return tuple(float(start + i * step) for i in range(n))


__all__: Sequence[str] = (
    "KMH",
    "ProgressCallback",
    "StudySpec",
    "Variant",
    "run_passage",
    "run_study",
    "speeds_range",
    "system_stress_model",
)
