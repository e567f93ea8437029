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
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError

from pavedyn.coupling import CoupledSystem
from pavedyn.errors import InputError
from pavedyn.io.names import clashing_names, name_problem
from pavedyn.io.presets import Preset as Preset  # re-exported: the case module's public names
from pavedyn.io.presets import _presets, bundled_cases
from pavedyn.io.presets import presets as presets
from pavedyn.slab import Foundation, Plate, make_basis
from pavedyn.slab.loads import contact_patch
from pavedyn.study import KMH, StudySpec, Variant, speeds_range
from pavedyn.text import plural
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

    import pandas as pd

    from pavedyn.results import StudyResult
    from pavedyn.stresses import StressOptions  # scipy.linalg: imported when a case has stresses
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


@dataclass(frozen=True)
class Plausible:
    """The values a physical quantity takes in practice, declared next to its key (as an ``Annotated``
    entry, which pydantic keeps in the field's metadata and does not validate): a value outside
    [low, high] earns a ``note:`` from ``validate`` and ``run`` (exit code unchanged; a unit typed
    wrongly, MPa for Pa or mm for m, lands 10³–10⁶ away). The bounds are an order of magnitude or so
    beyond typical values, so a real but unusual case is not flagged; docs/case-files.md lists them."""

    low: float
    high: float
    unit: str
    source: str


_SRC_VEHICLE = (
    "heavy road vehicles: the paper's Tatra 815; Cebon, Handbook of Vehicle–Road Interaction (1999)"
)
_SRC_TYRE = (
    "a lorry tyre is ~1 MN/m per tyre, 0.6–0.9 MPa (Cebon 1999); the paper's lorry: 1.5–1.8 MN/m per axle"
)
_PLAUSIBLE_BODY_MASS = Plausible(500.0, 1e5, "kg", _SRC_VEHICLE + " (m1 = 11 475 kg)")
_PLAUSIBLE_AXLE_MASS = Plausible(20.0, 1e4, "kg", _SRC_VEHICLE + " (m2 = 455 kg, m3 = 1070 kg)")
_PLAUSIBLE_SUSPENSION = Plausible(1e4, 1e7, "N/m", _SRC_VEHICLE + " (k1 = 200 kN/m, k2 = 800 kN/m assumed)")
_PLAUSIBLE_TYRE = Plausible(1e5, 1e8, "N/m", _SRC_TYRE)
_PLAUSIBLE_GEOMETRY = Plausible(0.1, 20.0, "m", "vehicle dimensions: the paper's a = 3.3 m, c = 0.73 m")


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


# ---------------------------------------------------------------------------------------------------
# [vehicle]: one section class per vehicle model of the package


class Tatra815Section(_Section):
    """``model = "tatra815"``: the paper's plane Tatra 815, its 8 DOF being 5 mass dofs r1..r5 and 3
    massless tyre contact points (axles 3, 4, 5; docs/model.md#vehicle)."""

    model: Literal["tatra815"] = Field(description="vehicle model")
    m1: Annotated[float, _pos("sprung body mass m1 [kg]"), _PLAUSIBLE_BODY_MASS]
    m2: Annotated[float, _pos("front axle mass m2 [kg]"), _PLAUSIBLE_AXLE_MASS]
    m3: Annotated[float, _pos("rear tandem bogie mass m3 [kg]"), _PLAUSIBLE_AXLE_MASS]
    Iy1: Annotated[
        float,
        _pos("pitch moment of inertia of the body Iy1 [kg·m²]"),
        Plausible(100.0, 1e6, "kg·m²", _SRC_VEHICLE + " (Iy1 = 31 149 kg·m²)"),
    ]
    Iy3: Annotated[
        float,
        _pos("pitch moment of inertia of the bogie Iy3 [kg·m²]"),
        Plausible(10.0, 1e5, "kg·m²", _SRC_VEHICLE + " (Iy3 = 466 kg·m²)"),
    ]
    k1: Annotated[float, _pos("front suspension stiffness k1 [N/m]"), _PLAUSIBLE_SUSPENSION]
    k2: Annotated[float, _pos("rear suspension stiffness k2 [N/m]"), _PLAUSIBLE_SUSPENSION]
    k3: Annotated[float, _pos("front tyre stiffness k3 [N/m]"), _PLAUSIBLE_TYRE]
    k4: Annotated[float, _pos("tyre stiffness of axle 4 k4 [N/m]"), _PLAUSIBLE_TYRE]
    k5: Annotated[float, _pos("tyre stiffness of axle 5 k5 [N/m]"), _PLAUSIBLE_TYRE]
    b1: Annotated[float, _nonneg("front suspension damping b1 [N·s/m]")]
    b2: Annotated[float, _nonneg("rear suspension damping b2 [N·s/m]")]
    b3: Annotated[float, _nonneg("front tyre damping b3 [N·s/m]")]
    b4: Annotated[float, _nonneg("tyre damping of axle 4 b4 [N·s/m]")]
    b5: Annotated[float, _nonneg("tyre damping of axle 5 b5 [N·s/m]")]
    f2: Annotated[float, _nonneg("friction force of the rear suspension f2 [N]")]
    dc: Annotated[float, _pos("regularisation velocity of the friction ḋc [m/s]")]
    a: Annotated[float, _pos("centre of gravity of the body to the front axle a [m]"), _PLAUSIBLE_GEOMETRY]
    b: Annotated[float, _pos("centre of gravity of the body to the bogie pivot b [m]"), _PLAUSIBLE_GEOMETRY]
    c: Annotated[float, _pos("half the tandem spacing c [m]"), _PLAUSIBLE_GEOMETRY]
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
    ms: Annotated[float, _pos("sprung mass [kg]"), _PLAUSIBLE_BODY_MASS]
    mu_s: Annotated[float, _pos("unsprung mass [kg]"), _PLAUSIBLE_AXLE_MASS]
    ks: Annotated[float, _pos("suspension stiffness [N/m]"), _PLAUSIBLE_SUSPENSION]
    cs: Annotated[float, _nonneg("suspension damping [N·s/m]")]
    kt: Annotated[float, _pos("tyre stiffness [N/m]"), _PLAUSIBLE_TYRE]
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
        Plausible(
            1e3,
            1e6,
            "N",
            "axle loads of road vehicles: at most 115 kN per driving axle in the EU (Directive 96/53/EC)",
        ),
    ]
    offsets_m: Annotated[
        list[Annotated[float, Field(ge=0.0, allow_inf_nan=False)]],
        Field(min_length=1, description="distance of each force behind the first [m]; the first is 0"),
        Plausible(0.0, 50.0, "m", "road vehicles are at most 25.25 m long in the EU (Directive 96/53/EC)"),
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
    """``[slab]``: Kirchhoff plate, simply supported sine basis of ``modes = [M, N]`` terms
    (docs/model.md#slab)."""

    lx: Annotated[
        float,
        _pos("slab length along the road lx [m]"),
        Plausible(1.0, 30.0, "m", "slabs of jointed pavements are 3.5–6 m long (the paper: 6 m)"),
    ]
    ly: Annotated[
        float,
        _pos("slab width ly [m]"),
        Plausible(1.0, 20.0, "m", "a slab is one or two lanes wide, 3–4.5 m each (the paper: 3.75 m)"),
    ]
    h: Annotated[
        float,
        _pos("slab thickness h [m]"),
        Plausible(0.05, 1.0, "m", "concrete pavement slabs are 0.15–0.40 m thick (the paper: 0.24 m)"),
    ]
    E: Annotated[
        float,
        _pos("Young's modulus of the concrete E [Pa]"),
        Plausible(5e9, 1e11, "Pa", "EN 1992-1-1, Table 3.1: Ecm = 27–44 GPa (the paper: 37.5 GPa)"),
    ]
    nu: Annotated[
        float,
        Field(gt=-1.0, lt=0.5, allow_inf_nan=False, description="Poisson's ratio ν [-], −1 < ν < 0.5"),
    ]
    rho: Annotated[
        float,
        _pos("density of the concrete ρ [kg/m³]"),
        Plausible(
            1000.0,
            3500.0,
            "kg/m³",
            "EN 1991-1-1, Table A.1: normal-weight concrete 2400 kg/m³ (the paper: 2500)",
        ),
    ]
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

    K: Annotated[
        float,
        _pos("Winkler modulus of the foundation K [N/m³]"),
        Plausible(
            5e6,
            1e9,
            "N/m³",
            "moduli of subgrade reaction are 13–400 MN/m³ (50–1500 pci; the paper: 171.8 MN/m³)",
        ),
    ]


# ---------------------------------------------------------------------------------------------------
# [study]


_PLAUSIBLE_SPEED = Plausible(1.0, 250.0, "km/h", "road vehicles: the paper's study is 5–130 km/h")


class SpeedRange(_Section):
    """``speeds_kmh = {start, stop, step}``: from start to stop inclusive [km/h]."""

    start: Annotated[float, _pos("first speed [km/h]"), _PLAUSIBLE_SPEED]
    stop: Annotated[float, _pos("last speed [km/h], ≥ start"), _PLAUSIBLE_SPEED]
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

    speeds_kmh: Annotated[
        SpeedsKmh, Field(description="speeds [km/h]: a list or {start, stop, step}"), _PLAUSIBLE_SPEED
    ]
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
        Plausible(1e5, 2e6, "Pa", _SRC_TYRE),
    ] = 0.8e6
    contact_patch: Annotated[
        list[Annotated[float, Field(gt=0.0, allow_inf_nan=False)]] | None,
        Field(
            min_length=2,
            max_length=2,
            description="sides [a, b] [m] of the tyre contact rectangle (a along x) for the stresses "
            '(and [slab] contact = "patch"), instead of the square of area G/tyre_pressure',
        ),
        Plausible(0.05, 1.0, "m", "a lorry tyre's contact patch is 0.15–0.35 m a side (Cebon 1999)"),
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
    name: Annotated[
        str | None,
        Field(
            min_length=1,
            description="name of the case: the default output directory runs/<name>, the report's title; "
            "omitted: the file's name without .toml",
        ),
    ] = None
    vehicle: VehicleSection
    slab: SlabSection
    foundation: FoundationSection
    study: StudySection
    output: OutputSection = OutputSection()


class CaseError(InputError):
    """Every problem of a case, each with its key path and value."""

    def __init__(self, source: str, problems: list[str], notes: list[str] | None = None) -> None:
        self.source = source
        self.problems = problems
        self.notes = list(notes or [])
        lines = "\n".join(f"  - {p}" for p in problems)
        # A value far from its plausible range often explains a problem (h in mm: a stability limit).
        lines += "".join(f"\n  note: {n}" for n in self.notes)
        super().__init__(f"{source}: {plural(len(problems), 'problem')} in the case:\n{lines}")


# ---------------------------------------------------------------------------------------------------
# Presets: in pavedyn.io.presets (no pydantic, no numpy: `pavedyn presets` starts fast)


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
        from pavedyn.stresses import StressOptions

        probes = tuple((float(p[0]), float(p[1])) for p in out.probes)
        patch = None if out.contact_patch is None else (out.contact_patch[0], out.contact_patch[1])
        size = None if out.static_functions is None else (out.static_functions[0], out.static_functions[1])
        return StressOptions(
            probes=probes, tyre_pressure=out.tyre_pressure, patch=patch, static_functions=size
        )

    def notes(self) -> list[str]:
        """Advice on a valid case: values far outside what their quantity takes (:class:`Plausible`),
        and choices that run but that the results do not support well."""
        s, out = self.model.slab, self.model.output
        notes = plausibility_notes(self.resolved)
        if s.edges == "free" and s.contact == "point" and (out.stresses or out.probes):
            notes.append(
                'slab.contact = "point" with slab.edges = "free": each wheel load appears at once as it '
                "steps onto the free edge, which rings every slab mode, and the stresses do not converge "
                'with slab.modes; slab.contact = "patch" rolls the load on over its tyre patch (README, '
                "free edges)"
            )
        return notes

    def compares_with_paper(self) -> bool:
        """Whether a run sets the paper's reported extremes beside the summary (paper_comparison.csv):
        the case is the paper's, by name (``name = "paper"``, which case.resolved.toml records, or the
        bundled case; its parameters may differ, e.g. ``tatra815-assumed``) or by value (the vehicle,
        slab, foundation and study of ``paper`` under any name); and only if its study has the paper's
        speeds and variants and its vehicle is a Tatra 815, whose axles 3–5 the extremes are of."""
        paper = _paper_model()
        if self.model.vehicle.model != "tatra815":
            return False
        st, ps = self.model.study, paper.study
        if (st.speeds(), st.variants) != (ps.speeds(), ps.variants):
            return False
        same = all(getattr(self.model, s) == getattr(paper, s) for s in REQUIRED_SECTIONS)
        return self.name == "paper" or same

    def paper_comparison(self, result: StudyResult) -> pd.DataFrame | None:
        """The paper's reported extremes beside the result's (:func:`pavedyn.compare.compare`) where
        :meth:`compares_with_paper`, else None: what ``pavedyn run`` and :func:`pavedyn.write_outputs`
        write as paper_comparison.csv and show in the report and the figures."""
        if not self.compares_with_paper():
            return None
        from pavedyn.compare import compare, paper_reported

        return compare(result.summary(), paper_reported())

    def size(self) -> StudySize:
        """How large the study is: passages, integration steps, stored samples (:class:`StudySize`)."""
        from pavedyn.results import n_output_samples

        system, spec = self.system(), self.study()
        steps = samples = 0
        for speed in spec.speeds_kmh:
            sched = system.schedule(speed * KMH)
            steps += int(sched.steps(spec.dt).sum())
            samples += n_output_samples(sched.duration, spec.output_dt)
        n_var = len(spec.variants)
        out = self.model.output
        values = 2 + len(system.vehicle.offsets) + system.n_dof
        values += 2 * len(out.probes)  # sigma_probe and w_probe
        values += system.basis.n_modes if out.modal_states else 0  # q
        return StudySize(
            passages=n_var * len(spec.speeds_kmh),
            steps=n_var * steps,
            samples=n_var * samples,
            values_per_sample=values,
            integrator=spec.integrator,
            histories=self.model.output.histories,
        )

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
        from pavedyn.study import SystemRecipe, run_study

        spec = self.study()
        return run_study(
            self.system(),
            spec,
            executor=executor,
            progress=progress,
            recipe=SystemRecipe.of(Case.system, self),  # workers rebuild the system from the case
            attrs={
                "case": self.name,
                "integrator": spec.integrator,
                "dt_s": spec.dt,
                "output_dt_s": spec.output_dt,
            },
        )


@dataclass(frozen=True)
class StudySize:
    """The size of a study before it runs (:meth:`Case.size`).

    Attributes:
        passages: variants × speeds.
        steps: integration steps of all passages (for ``scipy``: points of its observation grid).
        samples: stored time-history samples of all passages (the output grid k·output_dt).
        values_per_sample: numbers stored per sample in histories.nc: x_front, w_mid, one contact
            force per axle, one coordinate per vehicle dof; with probes a stress and a deflection per
            probe; with ``modal_states`` one modal coordinate per mode.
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


def _megabytes(n: int) -> str:
    return f"{n / 1e6:.3g} MB" if n >= 1e5 else f"{n / 1e3:.3g} kB"


@cache
def _paper_model() -> CaseModel:
    return parse_case(bundled_cases()["paper"], source="paper").model


# ---------------------------------------------------------------------------------------------------
# Plausible values


_PLAUSIBLE_SECTIONS: tuple[tuple[str, str], ...] = (
    ("vehicle", ""),
    ("slab", ""),
    ("foundation", ""),
    ("study", ""),
    ("study", "speeds_kmh"),
    ("output", ""),
)


def plausible_range(cls: type[_Section], key: str) -> Plausible | None:
    """The plausible range declared with a key (None for a key without one)."""
    return next((m for m in cls.model_fields[key].metadata if isinstance(m, Plausible)), None)


def plausible_ranges() -> dict[str, Plausible]:
    """Every declared plausible range, by key path (``vehicle.m1``, ``study.speeds_kmh.start``)."""
    classes: list[tuple[str, type[_Section]]] = [("vehicle", c) for c in VEHICLE_MODELS.values()]
    classes += [
        ("slab", SlabSection),
        ("foundation", FoundationSection),
        ("study", StudySection),
        ("study.speeds_kmh", SpeedRange),
        ("output", OutputSection),
    ]
    out: dict[str, Plausible] = {}
    for prefix, cls in classes:
        for key in cls.model_fields:
            p = plausible_range(cls, key)
            if p is not None:
                out[f"{prefix}.{key}"] = p
    return out


_FACTORS = {1e3: "10³", 1e6: "10⁶", 1e9: "10⁹", 1e-3: "10⁻³", 1e-6: "10⁻⁶", 1e-9: "10⁻⁹"}


def _plausibility_note(path: str, value: float, p: Plausible) -> str | None:
    v = abs(value)
    if v == 0.0 or p.low <= v <= p.high:
        return None
    side = "below" if v < p.low else "above"
    note = (
        f"{path} = {value:g} {p.unit} is far {side} the plausible {_short(p.low)}–{_short(p.high)} {p.unit}; "
        f"{p.source}"
    )
    fits = [name for f, name in _FACTORS.items() if p.low <= v * f <= p.high]
    if fits:
        note += f"; ×{fits[0]} would be plausible: a value in another unit? (keys are in SI units)"
    return note


def _short(x: float) -> str:
    """1e+09 as 1e9, 10000 as 1e4, 500 as 500."""
    text = f"{x:g}" if x == 0.0 or 1e-2 <= abs(x) < 1e4 else f"{x:.3g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def plausibility_notes(data: dict[str, Any]) -> list[str]:
    """A note for every readable value outside its :class:`Plausible` range (raw values, so that the
    notes can accompany the problems of a case that does not validate)."""
    notes: list[str] = []
    for section, sub in _PLAUSIBLE_SECTIONS:
        table = _table(data, section)
        cls = _section_class(section, table)
        if sub:
            table, cls = _table(table, sub), SpeedRange
        if cls is None:
            continue
        prefix = f"{section}.{sub}" if sub else section
        for key in cls.model_fields:
            p = plausible_range(cls, key)
            raw = table.get(key)
            if p is None or raw is None:
                continue
            items = [(f"{prefix}.{key}[{i}]", x) for i, x in enumerate(raw)] if isinstance(raw, list) else []
            if not isinstance(raw, list):
                items = [(f"{prefix}.{key}", raw)]
            for path, x in items:
                value = _real({"v": x}, "v")
                note = None if value is None else _plausibility_note(path, value, p)
                if note:
                    notes.append(note)
    return notes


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


def section_keys(section: str, resolved: dict[str, Any]) -> tuple[str, ...] | None:
    """The keys that ``[section]`` of a resolved case accepts (for the vehicle, those of its model);
    None for a section the schema does not know."""
    cls = _section_class(section, resolved.get(section))
    return None if cls is None else tuple(cls.model_fields)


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
        return f"needs at least {plural(int(ctx.get('min_length', 0)), 'entry')}"
    if kind == "too_long":
        return f"takes at most {plural(int(ctx.get('max_length', 0)), 'entry')}"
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
                valid: list[str] = [*SECTIONS, "name"]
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
    ):
        from pavedyn.slab.static import MAX_STATIC_FUNCTIONS  # scipy, needed by free edges anyway

        if size[0] * size[1] > MAX_STATIC_FUNCTIONS:
            problems.append(
                f"output.static_functions = {size!r}: {size[0] * size[1]} functions; with free edges at "
                f"most {MAX_STATIC_FUNCTIONS} (a dense Cholesky factorisation)"
            )

    model = vehicle.get("model")
    if model == "moving_force":
        forces, offsets = vehicle.get("forces_N"), vehicle.get("offsets_m")
        if isinstance(forces, list) and isinstance(offsets, list) and len(forces) != len(offsets):
            problems.append(
                f"vehicle.offsets_m = {offsets!r}: {plural(len(offsets), 'offset')}, but forces_N has "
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
                elif name and (why := name_problem(name)) is not None:
                    problems.append(f"study.variants[{i}].name = {name!r}: {why}")
                seen.add(name)
            r0 = v.get("r0")
            if cls is not None and isinstance(r0, list) and len(r0) != len(cls.dof_names):
                dofs = ", ".join(cls.dof_names) or "none"
                problems.append(
                    f"study.variants[{i}].r0 = {r0!r}: {plural(len(r0), 'entry')}, the vehicle {model!r} "
                    f"has {plural(len(cls.dof_names), 'dof')} ({dofs})"
                )
        names = [str(v.get("name", "")) if isinstance(v, dict) else "" for v in variants]
        for i, name, other in clashing_names(names):
            problems.append(
                f"study.variants[{i}].name = {name!r}: differs from {other!r} only in case "
                "(their files would be one on a case-insensitive file system)"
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
    if model is not None and model.name is not None:
        name = model.name
    if model is not None and not problems:
        # The name goes into the resolved case, so that rerunning case.resolved.toml keeps it.
        resolved = {"name": name, **{k: v for k, v in data.items() if k != "name"}}
        case = Case(name=name, resolved=resolved, model=model)
        problems.extend(_physics_checks(case))
        if not problems:
            return case
    raise CaseError(source, problems, plausibility_notes(data))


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
        near = _nearest(path.stem if path.suffix == ".toml" else key, list(cases))
        raise CaseError(
            key,
            [f"no such case file, and not a bundled case{near} (bundled: {', '.join(sorted(cases))})"],
        )
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(key, [f"cannot read the case file: {exc}"]) from None
    return parse_case(text, source=str(path))
