"""The builder: a validated case's model turned into what runs — the coupled system, the study spec
(with its stress options) and the checked stability limit of the step — once per case.

:class:`pavedyn.io.case.Case` keeps the one :class:`Built` it makes (``Case.built``), and every caller
(``run``, ``validate``, ``size``, the report's case overview, the command line) takes it from there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from pavedyn.coupling import CoupledSystem
from pavedyn.errors import InputError
from pavedyn.slab import Foundation, Plate, make_basis
from pavedyn.slab.loads import contact_patch
from pavedyn.study import KMH, StudySpec, Variant
from pavedyn.text import plural
from pavedyn.vehicles.model import AssembledVehicle
from pavedyn.vehicles.multibody import check_wheels_on_slab

if TYPE_CHECKING:
    from pavedyn.io.case import CaseModel, OutputSection
    from pavedyn.slab.protocol import ModalBasis
    from pavedyn.slab.road import Road
    from pavedyn.stresses import StressOptions  # scipy.linalg: imported when a case has stresses


@dataclass(frozen=True)
class Built:
    """What a case builds, once.

    Attributes:
        system: the vehicle on the slab.
        study: what to run: speeds, variants, time step, integrator, stress options.
        step_limit: the stability limit [s] that ``study.dt`` was checked against (RK4, or the
            vehicle's under the modal integrator); None for ``scipy``, which has none.
    """

    system: CoupledSystem
    study: StudySpec
    step_limit: float | None


class BuildProblems(InputError):
    """The problems found while building a valid-looking case (each a line of a ``CaseError``)."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems
        super().__init__("; ".join(problems))


def build(model: CaseModel, system: CoupledSystem | None = None) -> Built:
    """The system (``system`` if given, already built from ``model``), the study and the checked step
    of a case's model; raises :class:`BuildProblems` for what only the assembled physics can tell: a
    rule of the core the schema does not know, the stability of ``study.dt``."""
    system = system if system is not None else build_system(model)
    spec = build_study(model)
    problems: list[str] = seeds_problems(model)
    limit = None
    if spec.integrator in ("rk4", "modal"):
        from pavedyn.integrators import check_modal_step, check_rk4_step

        try:
            limit = (check_rk4_step if spec.integrator == "rk4" else check_modal_step)(system, spec.dt)
        except InputError as exc:
            problems.append(f"study.dt = {spec.dt:g}: {exc}")
    if problems:
        raise BuildProblems(problems)
    return Built(system=system, study=spec, step_limit=limit)


def build_system(model: CaseModel) -> CoupledSystem:
    """The vehicle on the slab, or on the road of ``[road]`` (its basis, approach and exit); raises
    :class:`BuildProblems` for a rule of the core that the schema does not know (a contact patch over the
    side of the slab, a road the checks across keys let through)."""
    road: Road | None = None
    basis: ModalBasis | None = None
    if model.road is not None:
        from pavedyn.io.road import build_road

        try:
            built = build_road(model)
        except ValueError as exc:
            raise BuildProblems([f"road: {exc}"]) from None
        assert built is not None
        road, basis = built
    try:
        system = _system(model, basis, road)
    except ValueError as exc:
        if str(exc).startswith("y_track"):  # with a contact patch, the patch must stay on the slab
            raise BuildProblems([f"slab.{exc}"]) from None
        raise BuildProblems([f"vehicle: {exc}"]) from None
    return _with_surface(model, system)


def seeds_problems(model: CaseModel) -> list[str]:
    """``[study] seeds`` without a random profile to draw realisations of (each naming the key)."""
    seeds = model.study.seeds
    if seeds is None:
        return []
    profile = None if model.road is None else model.road.profile
    if _is_random(profile):
        return []
    if model.road is None:
        why = "the case has no [road], so no road profile"
    elif profile is None:
        why = "[road] has no profile (the flat road)"
    else:
        why = f"road.profile = {profile!r} is a measured profile (a file): it has one realisation"
    return [
        f"study.seeds = {seeds!r}: seeds pick realisations of a random road profile, and {why}; give "
        '[road] profile = {iso8608 = "C"} (docs/profiles.md) or remove study.seeds'
    ]


def _is_random(profile: object) -> bool:
    """Whether a ``[road] profile`` value is an ISO 8608 random profile (a table without ``file``)."""
    return isinstance(profile, dict) and "file" not in profile


def on_seed(model: CaseModel, seed: int) -> CaseModel:
    """``model`` with its random profile's seed set to ``seed`` (``[study] seeds``); ``model`` itself
    when its profile is not random."""
    road = model.road
    if road is None or not _is_random(road.profile):
        return model
    assert isinstance(road.profile, dict)
    seeded = road.model_copy(update={"profile": {**road.profile, "seed": seed}})
    return model.model_copy(update={"road": seeded})


SURFACE_TABLES = ("surface_arrays",)
"""What a system keeps (:func:`pavedyn.integrators.arrays.surface_arrays`) that depends on its surface."""


def system_on_seed(model: CaseModel, system: CoupledSystem, seed: int) -> CoupledSystem:
    """``system`` (built from ``model``, on any seed) on the realisation ``seed`` of the case's random
    profile: the same vehicle and basis, its own surface tables (:func:`_with_surface`). What ``system``
    has built and kept besides its surface's (the kernels' slab and vehicle tables, the coupling's cached
    pieces), which the surface does not enter, is shared rather than built again: a study over seeds
    builds the slab tables once (3 s for the paper's lorry on 3 slabs of [8, 5] functions) and holds
    them once."""
    from dataclasses import fields, replace

    bare = replace(system, surface=None)
    own = {f.name for f in fields(system)} | set(SURFACE_TABLES)
    bare.__dict__.update({k: v for k, v in system.__dict__.items() if k not in own})
    return _with_surface(model, bare, seed)


def _with_surface(model: CaseModel, system: CoupledSystem, seed: int | None = None) -> CoupledSystem:
    """``system`` on the road's surface (profile, faulting), its tables built here so that a profile that
    does not cover the passage is a problem of the case (naming ``road.profile``), not of a passage. With
    ``[study] seeds`` the surface is that of ``seed``, by default the first seed."""
    if model.road is None:
        return system
    if seed is None and model.study.seeds:
        seed = model.study.seeds[0]
    if seed is not None:
        model = on_seed(model, seed)
    from dataclasses import replace

    from pavedyn.integrators.arrays import surface_arrays
    from pavedyn.io.road import road_surface

    try:
        surface = road_surface(model, system)
        if surface is None:
            return system
        with_surface = replace(system, surface=surface)
        surface_arrays(with_surface)
    except (InputError, ValueError) as exc:
        raise BuildProblems([str(exc) if str(exc).startswith("road.") else f"road.profile: {exc}"]) from None
    return with_surface


def _system(model: CaseModel, basis: ModalBasis | None, road: Road | None) -> CoupledSystem:
    s, f = model.slab, model.foundation
    if basis is None:
        plate = Plate(s.lx, s.ly, s.h, s.E, s.nu, s.rho, s.omega_b, s.zeta)
        basis = make_basis(plate, Foundation(f.K, f.Gp), (s.modes[0], s.modes[1]), s.edges)
    assembled = model.vehicle.build().assemble()
    y_track = tuple(s.y_track) if isinstance(s.y_track, list) else s.y_track
    patch = None
    if s.contact == "patch":
        out = model.output
        n_paths = len(y_track) if isinstance(y_track, tuple) else 1
        wheel = max((float(g) for g in assembled.G), default=0.0) / n_paths
        patch = (
            (float(out.contact_patch[0]), float(out.contact_patch[1]))
            if out.contact_patch is not None
            else contact_patch(wheel, out.tyre_pressure)
        )
    approach, exit = (0.0, 0.0) if road is None else (road.approach, road.exit)
    return CoupledSystem(
        assembled, basis, y_track, patch, approach, exit, wheel_paths=_wheel_paths(model, assembled)
    )


def _wheel_paths(model: CaseModel, vehicle: AssembledVehicle) -> tuple[float, ...] | None:
    """Each contact point on its own path, y_track + its lateral position, for a vehicle whose wheels
    have one (a space vehicle: left and right wheels); None for a plane vehicle (every contact point on
    the y_track paths): any basis, contact and integrator, with stresses. Raises :class:`BuildProblems`
    naming the wheel that would leave the slab."""
    lateral = vehicle.lateral
    if lateral.size == 0 or not np.any(lateral != 0.0):
        return None
    s = model.slab
    if isinstance(s.y_track, list):
        raise BuildProblems(
            [
                f"slab.y_track = {s.y_track!r}: a vehicle with left and right wheels runs on one centre "
                "line; give y_track as one number"
            ]
        )
    try:
        check_wheels_on_slab(vehicle.model, s.ly, float(s.y_track))
    except InputError as exc:
        raise BuildProblems([str(exc)]) from None
    return tuple(float(s.y_track) + float(y) for y in lateral)


def build_study(model: CaseModel) -> StudySpec:
    """What to run: speeds, variants, time step, integrator, stress options."""
    st = model.study
    if st.variants is None:
        variants: tuple[Variant, ...] = (Variant("rest"),)
    else:
        variants = tuple(Variant(v.name, None if v.r0 is None else tuple(v.r0)) for v in st.variants)
    return StudySpec(
        speeds_kmh=st.speeds(),
        variants=variants,
        dt=st.dt,
        integrator=st.integrator,
        output_dt=st.output_dt,
        quasi_static=model.output.quasi_static,
        stresses=stress_options(model.output),
        modal_states=model.output.modal_states,
        probes=tuple((float(p[0]), float(p[1])) for p in model.output.probes),
        seeds=tuple(st.seeds or ()),
        window=None if model.road is None else model.road.window,
    )


def stress_options(out: OutputSection) -> StressOptions | None:
    """The stress options of ``[output]``: None unless it asks for stresses (probes alone are observed
    in the integrators)."""
    if not out.stresses:
        return None
    from pavedyn.stresses import StressOptions

    probes = tuple((float(p[0]), float(p[1])) for p in out.probes)
    patch = None if out.contact_patch is None else (out.contact_patch[0], out.contact_patch[1])
    size = None if out.static_functions is None else (out.static_functions[0], out.static_functions[1])
    return StressOptions(probes=probes, tyre_pressure=out.tyre_pressure, patch=patch, static_functions=size)


@dataclass(frozen=True)
class StudySize:
    """The size of a study before it runs (:func:`study_size`, ``Case.size``).

    Attributes:
        passages: variants × speeds (× seeds).
        steps: integration steps of all passages (for ``scipy``: points of its observation grid).
        samples: stored time-history samples of all passages (the output grid k·output_dt).
        values_per_sample: numbers stored per sample in histories.nc: x_front, w_mid, one contact
            force and one wheel deflection per axle, one coordinate per vehicle dof; with probes a
            deflection (and with stresses a stress) per probe; with ``modal_states`` one modal
            coordinate per mode.
        integrator: the study's integrator.
        histories: whether histories.nc is written (``[output] histories``).
    """

    passages: int
    steps: int
    samples: int
    values_per_sample: int
    integrator: str
    histories: bool

    @property
    def histories_bytes(self) -> int:
        """Size [bytes] of the histories' data as float32 before compression (histories.nc pads
        shorter passages with NaN, which compression removes, and compresses the rest further)."""
        return 4 * self.samples * self.values_per_sample

    def describe(self) -> str:
        """One line for ``validate`` and ``run``."""
        what = "RK4 steps" if self.integrator == "rk4" else f"{self.integrator} steps"
        if self.integrator == "scipy":
            what = "grid points (scipy)"
        text = f"{plural(self.passages, 'passage')}, {self.steps:,} {what}; "
        if not self.histories:
            return text + "histories.nc not written ([output] histories = false)"
        return text + (
            f"histories.nc ≈ {_megabytes(self.histories_bytes)} before compression "
            f"({self.samples:,} samples × {self.values_per_sample} values, float32)"
        )

    def __str__(self) -> str:
        return self.describe()


def study_size(built: Built, out: OutputSection) -> StudySize:
    """How large the built study is: passages, integration steps, stored samples."""
    from pavedyn.results import n_output_samples

    system, spec = built.system, built.study
    steps = samples = 0
    for speed in spec.speeds_kmh:
        sched = system.schedule(speed * KMH)
        steps += int(sched.steps(spec.dt).sum())
        samples += n_output_samples(sched.duration, spec.output_dt)
    n_var = len(spec.variants) * max(1, len(spec.seeds))  # every passage once per seed
    values = 2 + 2 * len(system.vehicle.offsets) + system.n_dof  # x_front, w_mid, F, w_wheel, r
    values += (2 if out.stresses else 1) * len(out.probes)  # w_probe, and sigma_probe with stresses
    values += system.basis.n_modes if out.modal_states else 0  # q
    return StudySize(
        passages=n_var * len(spec.speeds_kmh),
        steps=n_var * steps,
        samples=n_var * samples,
        values_per_sample=values,
        integrator=spec.integrator,
        histories=out.histories,
    )


def _megabytes(n: int) -> str:
    return f"{n / 1e6:.3g} MB" if n >= 1e5 else f"{n / 1e3:.3g} kB"
