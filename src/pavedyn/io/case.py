"""Case files (TOML): schema, presets, validation, and the objects a case builds.

A case has the sections ``[vehicle]``, ``[slab]``, ``[foundation]`` and ``[study]``, and an optional
``[output]``; keys are the paper's symbols in SI units (docs/case-files.md). A section may name a bundled
preset (``preset = "..."``) that fills the keys it leaves out; without one, a missing key is an error.

Validation reports every problem of a case in one go (:class:`CaseError`), each naming its key path and
value. It runs in three passes, each over everything the pass before could read:

1. TOML syntax (with line and column; nothing else can be checked without it);
2. each key on its own (pydantic, strict types: a string is never read as a number);
3. checks across keys, done here on the raw values rather than in pydantic model validators — pydantic
   skips those as soon as one field of the model fails, which would hide e.g. a wheel path outside the
   slab behind an unrelated typo — and, once the physics is readable, the RK4 stability of ``study.dt``.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import tomllib
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError

from pavedyn.coupling import CoupledSystem
from pavedyn.errors import InputError
from pavedyn.slab import Foundation, Plate, make_basis
from pavedyn.slab.loads import contact_patch
from pavedyn.slab.static import MAX_STATIC_FUNCTIONS
from pavedyn.stresses import StressOptions
from pavedyn.study import KMH, StudySpec, Variant, speeds_range
from pavedyn.vehicles import (
    QuarterCarParams,
    Tatra815Params,
    VehicleModel,
    moving_force,
    quarter_car,
    tatra815,
)

if TYPE_CHECKING:
    from concurrent.futures import Executor

    from pavedyn.results import StudyResult
    from pavedyn.study import ProgressCallback

SECTIONS = ("vehicle", "slab", "foundation", "study", "output")
REQUIRED_SECTIONS = ("vehicle", "slab", "foundation", "study")

MAX_SPEEDS = 10_000
"""Most speeds a study may have (a guard against a range with a step far too small)."""
MAX_MODES = 10_000
"""Most slab modes M·N (a guard: far more than any fixed step could resolve)."""
MAX_STEPS_PER_PASSAGE = 10_000_000
"""Most RK4 steps of one passage: every step is stored (about 80 bytes per dof), so more would not fit."""


def _pos(description: str) -> Any:
    return Field(gt=0.0, allow_inf_nan=False, description=description)


def _nonneg(description: str) -> Any:
    return Field(ge=0.0, allow_inf_nan=False, description=description)


def _finite(description: str) -> Any:
    return Field(allow_inf_nan=False, description=description)


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


# ---------------------------------------------------------------------------------------------------
# [vehicle]: one section class per vehicle model of the package


class Tatra815Section(_Section):
    """``model = "tatra815"``: the paper's plane Tatra 815 (5 dofs r1..r5, axles 3, 4, 5; MODEL.md §1)."""

    model: Literal["tatra815"] = Field(description="vehicle model")
    m1: Annotated[float, _pos("sprung body mass m1 [kg]")]
    m2: Annotated[float, _pos("front axle mass m2 [kg]")]
    m3: Annotated[float, _pos("rear tandem bogie mass m3 [kg]")]
    Iy1: Annotated[float, _pos("pitch moment of inertia of the body Iy1 [kg·m²]")]
    Iy3: Annotated[float, _pos("pitch moment of inertia of the bogie Iy3 [kg·m²]")]
    k1: Annotated[float, _pos("front suspension stiffness k1 [N/m]")]
    k2: Annotated[float, _pos("rear suspension stiffness k2 [N/m]")]
    k3: Annotated[float, _pos("front tyre stiffness k3 [N/m]")]
    k4: Annotated[float, _pos("tyre stiffness of axle 4 k4 [N/m]")]
    k5: Annotated[float, _pos("tyre stiffness of axle 5 k5 [N/m]")]
    b1: Annotated[float, _nonneg("front suspension damping b1 [N·s/m]")]
    b2: Annotated[float, _nonneg("rear suspension damping b2 [N·s/m]")]
    b3: Annotated[float, _nonneg("front tyre damping b3 [N·s/m]")]
    b4: Annotated[float, _nonneg("tyre damping of axle 4 b4 [N·s/m]")]
    b5: Annotated[float, _nonneg("tyre damping of axle 5 b5 [N·s/m]")]
    f2: Annotated[float, _nonneg("friction force of the rear suspension f2 [N]")]
    dc: Annotated[float, _pos("regularisation velocity of the friction ḋc [m/s]")]
    a: Annotated[float, _pos("centre of gravity of the body to the front axle a [m]")]
    b: Annotated[float, _pos("centre of gravity of the body to the bogie pivot b [m]")]
    c: Annotated[float, _pos("half the tandem spacing c [m]")]
    friction_law: Literal["clip", "tanh"] = Field(
        default="clip", description='friction law: "clip" (the paper\'s, default) or "tanh" (smooth)'
    )

    dof_names: ClassVar[tuple[str, ...]] = ("r1", "r2", "r3", "r4", "r5")

    def build(self) -> VehicleModel:
        p = self.model_dump(exclude={"model", "friction_law"})
        return tatra815(Tatra815Params(**p), friction_law=self.friction_law)


class QuarterCarSection(_Section):
    """``model = "quarter_car"``: sprung and unsprung mass, suspension and tyre (2 dofs, axle 1)."""

    model: Literal["quarter_car"] = Field(description="vehicle model")
    ms: Annotated[float, _pos("sprung mass [kg]")]
    mu_s: Annotated[float, _pos("unsprung mass [kg]")]
    ks: Annotated[float, _pos("suspension stiffness [N/m]")]
    cs: Annotated[float, _nonneg("suspension damping [N·s/m]")]
    kt: Annotated[float, _pos("tyre stiffness [N/m]")]
    ct: Annotated[float, _nonneg("tyre damping [N·s/m]")]

    dof_names: ClassVar[tuple[str, ...]] = ("z_sprung", "z_unsprung")

    def build(self) -> VehicleModel:
        return quarter_car(QuarterCarParams(**self.model_dump(exclude={"model"})))


class MovingForceSection(_Section):
    """``model = "moving_force"``: a train of constant forces, no dynamics (no dofs; axles 1, 2, …)."""

    model: Literal["moving_force"] = Field(description="vehicle model")
    forces_N: Annotated[
        list[Annotated[float, Field(allow_inf_nan=False)]],
        Field(min_length=1, description="forces on the road, downwards positive [N]"),
    ]
    offsets_m: Annotated[
        list[Annotated[float, Field(ge=0.0, allow_inf_nan=False)]],
        Field(min_length=1, description="distance of each force behind the first [m]; the first is 0"),
    ]

    dof_names: ClassVar[tuple[str, ...]] = ()

    def build(self) -> VehicleModel:
        return moving_force(self.forces_N, self.offsets_m)


VEHICLE_MODELS: dict[str, type[Tatra815Section | QuarterCarSection | MovingForceSection]] = {
    "tatra815": Tatra815Section,
    "quarter_car": QuarterCarSection,
    "moving_force": MovingForceSection,
}
"""Every vehicle model of the package, by the name a case gives in ``vehicle.model``."""


def _vehicle_tag(v: Any) -> str | None:
    model = v.get("model") if isinstance(v, dict) else getattr(v, "model", None)
    return model if isinstance(model, str) and model in VEHICLE_MODELS else None


VehicleSection = Annotated[
    Annotated[Tatra815Section, Tag("tatra815")]
    | Annotated[QuarterCarSection, Tag("quarter_car")]
    | Annotated[MovingForceSection, Tag("moving_force")],
    Discriminator(_vehicle_tag),
]


# ---------------------------------------------------------------------------------------------------
# [slab], [foundation]


class SlabSection(_Section):
    """``[slab]``: Kirchhoff plate, simply supported sine basis of ``modes = [M, N]`` terms (MODEL.md §2)."""

    lx: Annotated[float, _pos("slab length along the road lx [m]")]
    ly: Annotated[float, _pos("slab width ly [m]")]
    h: Annotated[float, _pos("slab thickness h [m]")]
    E: Annotated[float, _pos("Young's modulus of the concrete E [Pa]")]
    nu: Annotated[
        float,
        Field(gt=-1.0, lt=0.5, allow_inf_nan=False, description="Poisson's ratio ν [-], −1 < ν < 0.5"),
    ]
    rho: Annotated[float, _pos("density of the concrete ρ [kg/m³]")]
    omega_b: Annotated[float, _nonneg("circular frequency of damping ω_b [rad/s]")]
    modes: Annotated[
        list[Annotated[int, Field(ge=1)]],
        Field(
            min_length=2,
            max_length=2,
            description="size of the modal basis [M, N]: M functions along x and N along y, each ≥ 1",
        ),
    ]
    edges: Literal["simply_supported", "free"] = Field(
        default="simply_supported",
        description='"simply_supported": the paper\'s sine basis; "free": the isolated slab\'s free '
        "edges (Rayleigh–Ritz basis with its rigid heave, pitch and roll)",
    )
    contact: Literal["point", "patch"] = Field(
        default="point",
        description='how a wheel meets the slab: "point" (the paper\'s point contact) or "patch" (its '
        "load spread over the tyre contact rectangle, [output] contact_patch or the square of area "
        "G/tyre_pressure of the heaviest static wheel load G: the load rolls onto a free edge over "
        "the patch length instead of appearing at once)",
    )
    y_track: Annotated[
        float
        | Annotated[list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=1, max_length=4)],
        Field(
            description="wheel path y_track [m], 0 < y_track < ly; or a list of paths [y1, y2] between "
            "which each axle's load is split equally (e.g. the wheel near the edge and the other)"
        ),
    ]


class FoundationSection(_Section):
    """``[foundation]``: Winkler foundation."""

    K: Annotated[float, _pos("Winkler modulus of the foundation K [N/m³]")]


# ---------------------------------------------------------------------------------------------------
# [study]


class SpeedRange(_Section):
    """``speeds_kmh = {start, stop, step}``: from start to stop inclusive [km/h]."""

    start: Annotated[float, _pos("first speed [km/h]")]
    stop: Annotated[float, _pos("last speed [km/h], ≥ start")]
    step: Annotated[float, _pos("speed step [km/h]")]


def _speeds_tag(v: Any) -> str | None:
    if isinstance(v, list | tuple):
        return "list"
    if isinstance(v, dict | SpeedRange):
        return "range"
    return None


SpeedsKmh = Annotated[
    Annotated[
        list[Annotated[float, Field(gt=0.0, allow_inf_nan=False)]],
        Field(min_length=1),
        Tag("list"),
    ]
    | Annotated[SpeedRange, Tag("range")],
    Discriminator(
        _speeds_tag,
        custom_error_type="speeds_type",
        custom_error_message="must be a list of speeds or a table {start, stop, step} [km/h]",
    ),
]


class VariantSection(_Section):
    """``[[study.variants]]``: an initial state of the vehicle, velocities zero."""

    name: Annotated[str, Field(min_length=1, description="label of the variant in tables and files")]
    r0: Annotated[
        list[Annotated[float, Field(allow_inf_nan=False)]] | None,
        Field(description="initial coordinates, one per vehicle dof [m or rad]; omitted: at rest"),
    ] = None


class StudySection(_Section):
    """``[study]``: what to run."""

    speeds_kmh: Annotated[SpeedsKmh, Field(description="speeds [km/h]: a list or {start, stop, step}")]
    dt: Annotated[float, _pos("time step [s]: the RK4 step, or the observation grid of scipy")]
    integrator: Literal["rk4", "scipy", "modal"] = Field(
        default="rk4",
        description='"rk4" (fixed step, the paper\'s), "scipy" (adaptive solve_ivp) or "modal" '
        "(exact modal propagation: a step not limited by the highest slab mode, for many modes)",
    )
    output_dt: Annotated[float, _pos("interval of the stored time histories [s]")] = 1e-3
    variants: Annotated[
        list[VariantSection] | None,
        Field(description="initial states of the vehicle; omitted: one variant 'rest'"),
    ] = None

    def speeds(self) -> tuple[float, ...]:
        s = self.speeds_kmh
        if isinstance(s, SpeedRange):
            return speeds_range(s.start, s.stop, s.step)
        return tuple(float(v) for v in s)


# ---------------------------------------------------------------------------------------------------
# [output]: which files a run writes (no physics, so every key has a default)


class OutputSection(_Section):
    """``[output]``: what a run writes besides summary.csv, case.resolved.toml and run.json."""

    histories: bool = Field(default=True, description="write histories.nc (time histories, NetCDF)")
    figures: bool = Field(default=True, description="write figures/ (PNG and SVG)")
    report: bool = Field(default=True, description="write report.html (needs figures for its plots)")
    stresses: bool = Field(
        default=False,
        description="add the largest bottom-fibre principal stress over the slab and the passage, "
        "sigma_max_MPa (and where it is, x_sigma_max_m, y_sigma_max_m); implied by probes",
    )
    probes: Annotated[
        list[
            Annotated[list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=2, max_length=2)]
        ],
        Field(
            description="points [[x, y], ...] [m] on the slab: adds w_max_mm_p<i> (largest deflection "
            "there) and sigma_max_MPa_p<i> (largest bottom-fibre principal stress there), i from 1"
        ),
    ] = []
    tyre_pressure: Annotated[
        float,
        Field(
            gt=0.0,
            allow_inf_nan=False,
            description='tyre contact pressure [Pa] for the stresses (and [slab] contact = "patch"): '
            "each wheel's load acts on a square patch of area G/tyre_pressure, G its static load",
        ),
    ] = 0.8e6
    contact_patch: Annotated[
        list[Annotated[float, Field(gt=0.0, allow_inf_nan=False)]] | None,
        Field(
            min_length=2,
            max_length=2,
            description="sides [a, b] [m] of the tyre contact rectangle (a along x) for the stresses "
            '(and [slab] contact = "patch"), instead of the square of area G/tyre_pressure',
        ),
    ] = None
    static_functions: Annotated[
        list[Annotated[int, Field(ge=1)]] | None,
        Field(
            min_length=2,
            max_length=2,
            description="size [M, N] of the static reference model of the stresses (functions along x "
            "and y, used for static solves only; at most 20000 in all with free edges); omitted: 4 per "
            "side of the smallest tyre patch",
        ),
    ] = None
    modal_states: bool = Field(
        default=False,
        description="also write the slab's modal coordinates q (time × mode, [m]) into histories.nc and "
        "keep them for StudyResult.field; off by default for size (n_time × n_modes per passage)",
    )
    quasi_static: bool = Field(
        default=False,
        description="also run every passage quasi-statically (inertia ignored) and add the columns "
        "w_qs_max_mm and daf_w = w_max / w_qs_max (dynamic amplification of the deflection)",
    )
    passage_speeds_kmh: Annotated[
        list[Annotated[float, Field(gt=0.0, allow_inf_nan=False)]] | None,
        Field(
            description="speeds of the time-course figures (nearest computed); omitted: the one nearest 60"
        ),
    ] = None


class CaseModel(_Section):
    vehicle: VehicleSection
    slab: SlabSection
    foundation: FoundationSection
    study: StudySection
    output: OutputSection = OutputSection()


class CaseError(InputError):
    """Every problem of a case, each with its key path and value."""

    def __init__(self, source: str, problems: list[str]) -> None:
        self.source = source
        self.problems = problems
        lines = "\n".join(f"  - {p}" for p in problems)
        n = len(problems)
        super().__init__(f"{source}: {n} problem{'s' if n != 1 else ''} in the case:\n{lines}")


# ---------------------------------------------------------------------------------------------------
# Presets


@dataclass(frozen=True)
class Preset:
    """A bundled set of values for one section, with where each value comes from."""

    section: str
    name: str
    description: str
    source: str
    values: dict[str, Any]
    status: dict[str, str]
    rationale: dict[str, str]


def _read_package_toml(name: str) -> dict[str, Any]:
    return tomllib.loads(resources.files("pavedyn.data").joinpath(name).read_text(encoding="utf-8"))


@cache
def _presets() -> dict[tuple[str, str], Preset]:
    out: dict[tuple[str, str], Preset] = {}
    for section, entries in _read_package_toml("presets.toml").items():
        for name, body in entries.items():
            out[(section, name)] = Preset(
                section=section,
                name=name,
                description=body.get("description", ""),
                source=body.get("source", ""),
                values=dict(body["values"]),
                status=dict(body.get("status", {})),
                rationale=dict(body.get("rationale", {})),
            )
    return out


def presets() -> dict[tuple[str, str], Preset]:
    """All bundled presets, by (section, name)."""
    return dict(_presets())


def bundled_cases() -> dict[str, str]:
    """Names of the bundled cases and their TOML text."""
    folder = resources.files("pavedyn.data").joinpath("cases")
    return {
        p.name.removesuffix(".toml"): p.read_text(encoding="utf-8")
        for p in folder.iterdir()
        if p.name.endswith(".toml")
    }


# ---------------------------------------------------------------------------------------------------
# The validated case


@dataclass(frozen=True)
class Case:
    """A validated case: the resolved values (presets applied) and the objects they build.

    Build one with :func:`load_case` (a file or a bundled case), :func:`parse_case` (TOML text) or
    :func:`case_from_dict`; each raises :class:`CaseError` listing every problem.
    """

    name: str
    resolved: dict[str, Any]
    model: CaseModel

    def system(self) -> CoupledSystem:
        """The vehicle on the slab."""
        s, f = self.model.slab, self.model.foundation
        plate = Plate(s.lx, s.ly, s.h, s.E, s.nu, s.rho, s.omega_b)
        basis = make_basis(plate, Foundation(f.K), (s.modes[0], s.modes[1]), s.edges)
        assembled = self.model.vehicle.build().assemble()
        y_track = tuple(s.y_track) if isinstance(s.y_track, list) else s.y_track
        patch = None
        if s.contact == "patch":
            out = self.model.output
            n_paths = len(y_track) if isinstance(y_track, tuple) else 1
            wheel = max((float(g) for g in assembled.G), default=0.0) / n_paths
            patch = (
                (float(out.contact_patch[0]), float(out.contact_patch[1]))
                if out.contact_patch is not None
                else contact_patch(wheel, out.tyre_pressure)
            )
        return CoupledSystem(assembled, basis, y_track, patch)

    def study(self) -> StudySpec:
        """What to run: speeds, variants, time step, integrator."""
        st = self.model.study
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
            quasi_static=self.model.output.quasi_static,
            stresses=self._stress_options(),
            modal_states=self.model.output.modal_states,
        )

    def _stress_options(self) -> StressOptions | None:
        out = self.model.output
        if not (out.stresses or out.probes):
            return None
        probes = tuple((float(p[0]), float(p[1])) for p in out.probes)
        patch = None if out.contact_patch is None else (out.contact_patch[0], out.contact_patch[1])
        size = None if out.static_functions is None else (out.static_functions[0], out.static_functions[1])
        return StressOptions(
            probes=probes, tyre_pressure=out.tyre_pressure, patch=patch, static_functions=size
        )

    def notes(self) -> list[str]:
        """Advice on a valid case: choices that run but that the results do not support well."""
        s, out = self.model.slab, self.model.output
        notes = []
        if s.edges == "free" and s.contact == "point" and (out.stresses or out.probes):
            notes.append(
                'slab.contact = "point" with slab.edges = "free": each wheel load appears at once as it '
                "steps onto the free edge, which rings every slab mode, and the stresses do not converge "
                'with slab.modes; slab.contact = "patch" rolls the load on over its tyre patch (README, '
                "free edges)"
            )
        return notes

    def with_values(self, values: dict[str, Any]) -> Case:
        """A new case with some values replaced, by dotted key path (``{"study.dt": 5e-5}``,
        ``{"study.speeds_kmh": [30.0, 60.0]}``); validated like a case file."""
        resolved = copy.deepcopy(self.resolved)
        for path, value in values.items():
            section, _, key = path.partition(".")
            if not key:
                raise CaseError(self.name, [f"{path}: give a key path 'section.key'"])
            target = resolved.setdefault(section, {})
            if not isinstance(target, dict):
                raise CaseError(self.name, [f"{path}: {section} is not a table"])
            target[key] = value
        return case_from_dict(resolved, source=self.name)

    def run(
        self,
        *,
        executor: Executor | None = None,
        progress: ProgressCallback | None = None,
    ) -> StudyResult:
        """Run the study: every passage over speeds × variants (optionally through a
        ``concurrent.futures``-style executor); raises ``NumericalBlowUpError`` if one diverges."""
        from pavedyn.study import run_study

        spec = self.study()
        return run_study(
            self.system(),
            spec,
            executor=executor,
            progress=progress,
            attrs={
                "case": self.name,
                "integrator": spec.integrator,
                "dt_s": spec.dt,
                "output_dt_s": spec.output_dt,
            },
        )


# ---------------------------------------------------------------------------------------------------
# Validation


def _nearest(key: str, valid: list[str] | tuple[str, ...]) -> str:
    near = difflib.get_close_matches(key, list(valid), n=1, cutoff=0.5)
    return f" (did you mean {near[0]!r}?)" if near else ""


def _section_class(section: str, data: Any) -> type[_Section] | None:
    if section == "vehicle":
        return VEHICLE_MODELS.get(str(data.get("model")) if isinstance(data, dict) else "")
    others: dict[str, type[_Section]] = {
        "slab": SlabSection,
        "foundation": FoundationSection,
        "study": StudySection,
        "output": OutputSection,
    }
    return others.get(section)


def _container_class(loc: list[str], data: dict[str, Any]) -> type[_Section] | None:
    """The section class that holds the last key of ``loc`` (for 'did you mean')."""
    if len(loc) < 2:
        return None
    section = _section_class(loc[0], data.get(loc[0]))
    if loc[0] == "study" and len(loc) >= 3:
        if loc[1] == "speeds_kmh":
            return SpeedRange
        if loc[1] == "variants":
            return VariantSection
    return section if len(loc) == 2 else None


def _description(loc: list[str], data: dict[str, Any]) -> str:
    while len(loc) > 1 and loc[-1].isdigit():  # an entry of a list: the list's description
        loc = loc[:-1]
    cls = _container_class(loc, data)
    key = loc[-1]
    if cls is None or key not in cls.model_fields:
        return ""
    return cls.model_fields[key].description or ""


def _fmt(value: Any) -> str:
    if isinstance(value, float) and (math.isnan(value) or math.isinf(value)):
        return str(value)
    return repr(value)


_CONSTRAINT_MESSAGES = {
    "greater_than": "must be > {gt}",
    "greater_than_equal": "must be ≥ {ge}",
    "less_than": "must be < {lt}",
    "less_than_equal": "must be ≤ {le}",
    "finite_number": "must be a finite number",
    "float_type": "must be a number",
    "int_type": "must be an integer",
    "string_type": "must be a string",
    "bool_type": "must be true or false",
    "list_type": "must be a list",
    "model_type": "must be a table",
    "dict_type": "must be a table",
}


def _message(e: Any) -> str:
    kind, ctx = e["type"], e.get("ctx") or {}
    if kind in _CONSTRAINT_MESSAGES:
        try:
            return _CONSTRAINT_MESSAGES[kind].format(**{k: _num(v) for k, v in ctx.items()})
        except (KeyError, IndexError):
            pass
    if kind == "literal_error":
        return f"must be one of {ctx.get('expected', '')}"
    if kind == "too_short":
        return f"needs at least {ctx.get('min_length')} entries"
    if kind == "too_long":
        return f"takes at most {ctx.get('max_length')} entries"
    return str(e["msg"])


def _num(v: Any) -> Any:
    return f"{v:g}" if isinstance(v, int | float) and not isinstance(v, bool) else v


_TAGS = {"list", "range", *VEHICLE_MODELS}


def _format_errors(err: ValidationError, data: dict[str, Any], skip_missing: set[str]) -> list[str]:
    problems = []
    for e in err.errors():
        loc = [str(p) for p in e["loc"]]
        if e["type"] == "missing" and loc[0] in skip_missing:
            continue  # a section whose preset is unknown: its missing keys are that one problem
        # Drop the tags pydantic inserts into the path of a tagged union.
        if len(loc) > 1 and loc[0] in ("vehicle", "study") and loc[1] in _TAGS:
            loc = [loc[0], *loc[2:]]
        if len(loc) > 2 and loc[:2] == ["study", "speeds_kmh"] and loc[2] in _TAGS:
            loc = [*loc[:2], *loc[3:]]
        path = _key_path(loc)
        if e["type"] == "extra_forbidden":
            cls = _container_class(loc, data)
            if len(loc) == 1:
                valid: list[str] = list(SECTIONS)
            elif cls is not None:
                valid = [*cls.model_fields, *(["preset"] if len(loc) == 2 else [])]
            else:
                valid = []
            hint = _nearest(loc[-1], valid)
            if not hint and valid and len(valid) <= 8:
                hint = f" (valid: {', '.join(valid)})"
            problems.append(f"{path} = {_fmt(e.get('input'))}: unknown key{hint}")
        elif e["type"] == "missing":
            what = "section" if len(loc) == 1 else "key"
            desc = _description(loc, data)
            problems.append(f"{path}: missing {what}" + (f" ({desc})" if desc else ""))
        elif e["type"] in ("union_tag_not_found", "union_tag_invalid") and loc == ["vehicle"]:
            vehicle = data.get("vehicle")
            model = vehicle.get("model") if isinstance(vehicle, dict) else None
            valid_models = ", ".join(VEHICLE_MODELS)
            if not isinstance(vehicle, dict):
                problems.append(f"vehicle = {_fmt(vehicle)}: must be a table")
            elif model is None:
                problems.append(f"vehicle.model: missing key (the vehicle model: {valid_models})")
            else:
                near = _nearest(str(model), list(VEHICLE_MODELS))
                problems.append(
                    f"vehicle.model = {_fmt(model)}: unknown vehicle model{near}; valid: {valid_models}"
                )
        else:
            desc = _description(loc, data)
            msg = _message(e)
            problems.append(f"{path} = {_fmt(e.get('input'))}: {msg}" + (f" — {desc}" if desc else ""))
    return problems


def _key_path(loc: list[str]) -> str:
    """``study.variants[0].r0[2]`` from pydantic's location."""
    out = ""
    for part in loc:
        if part.isdigit():
            out += f"[{part}]"
        else:
            out += ("." if out else "") + part
    return out


def _apply_presets(raw: dict[str, Any], problems: list[str], failed: set[str]) -> dict[str, Any]:
    table = _presets()
    resolved: dict[str, Any] = {}
    for key, section in raw.items():
        if key not in SECTIONS or not isinstance(section, dict):
            resolved[key] = section
            continue
        section = dict(section)
        if "preset" not in section:
            resolved[key] = section
            continue
        name = section.pop("preset")
        preset = table.get((key, name)) if isinstance(name, str) else None
        if preset is None:
            valid = [n for (s, n) in table if s == key]
            near = _nearest(str(name), valid)
            problems.append(
                f"{key}.preset = {_fmt(name)}: no such {key} preset{near}; "
                f"valid: {', '.join(valid) or 'none'} (see `pavedyn presets`)"
            )
            failed.add(key)
        else:
            section = {**copy.deepcopy(preset.values), **section}
        resolved[key] = section
    return resolved


def _real(section: Any, key: str) -> float | None:
    """``section[key]`` if it is a finite number (not a bool), else None: checks across keys use only
    values that are readable; the others have their own problem already."""
    if not isinstance(section, dict):
        return None
    v = section.get(key)
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        return None
    return float(v)


def _table(data: dict[str, Any], key: str) -> dict[str, Any]:
    v = data.get(key)
    return v if isinstance(v, dict) else {}


def _cross_checks(data: dict[str, Any]) -> list[str]:
    """Checks that involve more than one key, on the raw values (see the module's docstring)."""
    problems: list[str] = []
    vehicle, slab, study = _table(data, "vehicle"), _table(data, "slab"), _table(data, "study")

    ly = _real(slab, "ly")
    paths = slab.get("y_track")
    keyed = (
        [(f"slab.y_track[{i}]", _real({"y": v}, "y")) for i, v in enumerate(paths)]
        if isinstance(paths, list)
        else [("slab.y_track", _real(slab, "y_track"))]
    )
    for key, y in keyed:
        if y is not None and ly is not None and ly > 0 and not 0.0 < y < ly:
            problems.append(
                f"{key} = {y:g}: the wheel path lies outside the slab, 0 < y_track < ly = {ly:g} m"
                + (" (on an edge the sine basis carries no load)" if y in (0.0, ly) else "")
            )

    lx = _real(slab, "lx")
    output = _table(data, "output")
    probes = output.get("probes")
    if isinstance(probes, list) and lx is not None and ly is not None:
        for i, p in enumerate(probes):
            if isinstance(p, list) and len(p) == 2:
                px, py = _real({"v": p[0]}, "v"), _real({"v": p[1]}, "v")
                if px is not None and py is not None and not (0.0 <= px <= lx and 0.0 <= py <= ly):
                    problems.append(
                        f"output.probes[{i}] = {p!r}: the point lies outside the slab, "
                        f"0 ≤ x ≤ lx = {lx:g} m, 0 ≤ y ≤ ly = {ly:g} m"
                    )

    size = output.get("static_functions")
    if (
        slab.get("edges") == "free"
        and isinstance(size, list)
        and len(size) == 2
        and all(isinstance(v, int) and not isinstance(v, bool) for v in size)
        and size[0] * size[1] > MAX_STATIC_FUNCTIONS
    ):
        problems.append(
            f"output.static_functions = {size!r}: {size[0] * size[1]} functions; with free edges at most "
            f"{MAX_STATIC_FUNCTIONS} (a dense Cholesky factorisation)"
        )

    model = vehicle.get("model")
    if model == "moving_force":
        forces, offsets = vehicle.get("forces_N"), vehicle.get("offsets_m")
        if isinstance(forces, list) and isinstance(offsets, list) and len(forces) != len(offsets):
            problems.append(
                f"vehicle.offsets_m = {offsets!r}: {len(offsets)} offsets, but forces_N has "
                f"{len(forces)}; give one offset per force"
            )
        if isinstance(offsets, list) and offsets and _real({"o": offsets[0]}, "o") not in (None, 0.0):
            problems.append(
                f"vehicle.offsets_m[0] = {offsets[0]!r}: must be 0 (offsets are distances behind the first)"
            )
    elif model == "tatra815":
        a, b, c = (_real(vehicle, k) for k in ("a", "b", "c"))
        if a is not None and b is not None and c is not None and a > 0 and b > 0 and c >= a + b:
            problems.append(
                f"vehicle.c = {c:g}: half the tandem spacing must be below a + b = {a + b:g} m "
                "(axle 4 would lie ahead of the front axle)"
            )

    speeds = study.get("speeds_kmh")
    if isinstance(speeds, dict):
        start, stop, step = (_real(speeds, k) for k in ("start", "stop", "step"))
        if start is not None and stop is not None and stop < start:
            problems.append(f"study.speeds_kmh.stop = {stop:g}: below start = {start:g}")
        elif start is not None and stop is not None and step is not None and step > 0:
            n = math.floor((stop - start) / step + 1e-9) + 1
            if n > MAX_SPEEDS:
                problems.append(
                    f"study.speeds_kmh.step = {step:g}: gives {n} speeds from {start:g} to {stop:g}; "
                    f"at most {MAX_SPEEDS}"
                )

    variants = study.get("variants")
    if isinstance(variants, list):
        cls = VEHICLE_MODELS.get(model) if isinstance(model, str) else None
        seen: set[str] = set()
        for i, v in enumerate(variants):
            if not isinstance(v, dict):
                continue
            name = v.get("name")
            if isinstance(name, str):
                if name in seen:
                    problems.append(f"study.variants[{i}].name = {name!r}: duplicate variant name")
                seen.add(name)
            r0 = v.get("r0")
            if cls is not None and isinstance(r0, list) and len(r0) != len(cls.dof_names):
                dofs = ", ".join(cls.dof_names) or "none"
                problems.append(
                    f"study.variants[{i}].r0 = {r0!r}: {len(r0)} "
                    f"{'entry' if len(r0) == 1 else 'entries'}, the vehicle {model!r} has "
                    f"{len(cls.dof_names)} dofs ({dofs})"
                )
    modes = slab.get("modes")
    if isinstance(modes, list) and len(modes) == 2 and all(_real({"m": m}, "m") for m in modes):
        if modes[0] * modes[1] > MAX_MODES:
            problems.append(f"slab.modes = {modes!r}: {modes[0] * modes[1]} modes, more than {MAX_MODES}")
    return problems


def _physics_checks(case: Case) -> list[str]:
    """Checks that need the assembled system: the RK4 stability of ``study.dt``, and the size of a run."""
    from pavedyn.integrators import check_modal_step, check_rk4_step

    problems: list[str] = []
    try:
        system = case.system()
    except ValueError as exc:  # a rule of the core the schema does not know yet
        if str(exc).startswith("y_track"):  # with a contact patch, the patch must stay on the slab
            return [f"slab.{exc}"]
        return [f"vehicle: {exc}"]
    st = case.model.study
    if st.integrator in ("rk4", "modal"):
        try:
            (check_rk4_step if st.integrator == "rk4" else check_modal_step)(system, st.dt)
        except InputError as exc:
            problems.append(f"study.dt = {st.dt:g}: {exc}")
    speeds = st.speeds()
    length = system.basis.plate.lx + float(system.vehicle.offsets.max(initial=0.0))
    slowest = length / (min(speeds) * KMH)
    steps = slowest / st.dt
    if steps > MAX_STEPS_PER_PASSAGE:
        problems.append(
            f"study.dt = {st.dt:g}: the slowest passage ({min(speeds):g} km/h, {slowest:.3g} s) would take "
            f"{steps:.3g} steps, more than {MAX_STEPS_PER_PASSAGE:.0e}; use a larger dt or higher speeds"
        )
    return problems


_TOML_POSITION = re.compile(r"\(at line (\d+), column (\d+)\)")


def _toml_problem(exc: tomllib.TOMLDecodeError, text: str) -> str:
    msg = str(exc)
    m = _TOML_POSITION.search(msg)
    if m is None:
        return f"TOML syntax error: {msg}"
    line, col = int(m.group(1)), int(m.group(2))
    what = msg[: m.start()].strip()
    lines = text.splitlines()
    shown = lines[line - 1] if 0 < line <= len(lines) else ""
    caret = " " * (col - 1) + "^"
    return f"TOML syntax error at line {line}, column {col}: {what}\n      {shown}\n      {caret}"


def case_from_dict(data: dict[str, Any], source: str = "<case>") -> Case:
    """Validate a case given as a dict (as TOML would parse it, presets by name or already applied);
    raises :class:`CaseError` listing every problem."""
    problems: list[str] = []
    failed: set[str] = set()
    data = _apply_presets(data, problems, failed)
    model: CaseModel | None = None
    try:
        model = CaseModel.model_validate(data)
    except ValidationError as exc:
        problems.extend(_format_errors(exc, data, failed))
    problems.extend(_cross_checks(data))
    problems.sort(key=_section_order)
    name = Path(source).stem if source.endswith(".toml") else source
    if model is not None and not problems:
        case = Case(name=name, resolved=data, model=model)
        problems.extend(_physics_checks(case))
        if not problems:
            return case
    raise CaseError(source, problems)


def _section_order(problem: str) -> int:
    head = re.split(r"[.\[ :=]", problem, maxsplit=1)[0]
    return SECTIONS.index(head) if head in SECTIONS else len(SECTIONS)


def parse_case(text: str, source: str = "<case>") -> Case:
    """Validate a case from TOML text; raises :class:`CaseError` listing every problem."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(source, [_toml_problem(exc, text)]) from None
    return case_from_dict(raw, source=source)


def load_case(name_or_path: str | Path) -> Case:
    """A bundled case by name (``"paper"``), or a case file by path."""
    cases = bundled_cases()
    key = str(name_or_path)
    path = Path(name_or_path)
    if key in cases and not path.is_file():
        return parse_case(cases[key], source=key)
    if not path.is_file():
        raise CaseError(
            key, [f"no such case file, and not a bundled case (bundled: {', '.join(sorted(cases))})"]
        )
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(key, [f"cannot read the case file: {exc}"]) from None
    return parse_case(text, source=str(path))
