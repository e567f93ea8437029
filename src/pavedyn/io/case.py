"""Case files (TOML): schema, presets, validation, and the objects a case builds.

A case has the sections ``[vehicle]``, ``[slab]``, ``[foundation]`` and ``[study]``; keys are the
paper's symbols in SI units. A section may name a bundled preset (``preset = "..."``) that fills the keys
it leaves out; without one, a missing key is an error. Every problem of a case is reported in one go,
each naming its key path and value (:class:`CaseError`).
"""

from __future__ import annotations

import difflib
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from pavedyn.coupling import CoupledSystem
from pavedyn.errors import InputError
from pavedyn.slab import Foundation, Plate, SineBasis
from pavedyn.study import StudySpec, Variant, speeds_range
from pavedyn.vehicles import (
    QuarterCarParams,
    Tatra815Params,
    VehicleModel,
    moving_force,
    quarter_car,
    tatra815,
)

SECTIONS = ("vehicle", "slab", "foundation", "study")

Positive = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Tatra815Section(_Section):
    """``[vehicle]`` with ``model = "tatra815"`` (MODEL.md §1)."""

    model: Literal["tatra815"]
    m1: Positive
    m2: Positive
    m3: Positive
    Iy1: Positive
    Iy3: Positive
    k1: Positive
    k2: Positive
    k3: Positive
    k4: Positive
    k5: Positive
    b1: NonNegative
    b2: NonNegative
    b3: NonNegative
    b4: NonNegative
    b5: NonNegative
    f2: NonNegative
    dc: Positive
    a: Positive
    b: Positive
    c: Positive
    friction_law: Literal["clip", "tanh"] = "clip"

    def build(self) -> VehicleModel:
        p = self.model_dump(exclude={"model", "friction_law"})
        return tatra815(Tatra815Params(**p), friction_law=self.friction_law)


class QuarterCarSection(_Section):
    """``[vehicle]`` with ``model = "quarter_car"``: sprung ``ms`` and unsprung ``mu_s`` masses [kg],
    suspension ``ks`` [N/m], ``cs`` [N·s/m], tyre ``kt`` [N/m], ``ct`` [N·s/m]."""

    model: Literal["quarter_car"]
    ms: Positive
    mu_s: Positive
    ks: Positive
    cs: NonNegative
    kt: Positive
    ct: NonNegative

    def build(self) -> VehicleModel:
        return quarter_car(QuarterCarParams(**self.model_dump(exclude={"model"})))


class MovingForceSection(_Section):
    """``[vehicle]`` with ``model = "moving_force"``: forces [N], downwards positive, and their distances
    behind the first [m] (the first is 0)."""

    model: Literal["moving_force"]
    forces_N: list[Finite] = Field(min_length=1)
    offsets_m: list[NonNegative] = Field(min_length=1)

    @model_validator(mode="after")
    def _check(self) -> MovingForceSection:
        if len(self.forces_N) != len(self.offsets_m):
            raise ValueError(
                f"forces_N has {len(self.forces_N)} entries but offsets_m has {len(self.offsets_m)}"
            )
        if self.offsets_m[0] != 0.0:
            raise ValueError(f"offsets_m[0] must be 0 (distances behind the first), got {self.offsets_m[0]}")
        return self

    def build(self) -> VehicleModel:
        return moving_force(self.forces_N, self.offsets_m)


VehicleSection = Annotated[
    Tatra815Section | QuarterCarSection | MovingForceSection, Field(discriminator="model")
]


class SlabSection(_Section):
    """``[slab]``: plate [m, Pa, -, kg/m³, rad/s], ``modes = [M, N]``, wheel path ``y_track`` [m]."""

    lx: Positive
    ly: Positive
    h: Positive
    E: Positive
    nu: Annotated[float, Field(gt=-1.0, lt=0.5, allow_inf_nan=False)]
    rho: Positive
    omega_b: NonNegative
    modes: tuple[Annotated[int, Field(ge=1)], Annotated[int, Field(ge=1)]]
    y_track: Finite

    @model_validator(mode="after")
    def _check_track(self) -> SlabSection:
        if not 0.0 <= self.y_track <= self.ly:
            raise ValueError(f"y_track = {self.y_track} lies outside the slab, 0 ≤ y ≤ ly = {self.ly}")
        return self


class FoundationSection(_Section):
    """``[foundation]``: Winkler modulus ``K`` [N/m³]."""

    K: Positive


class SpeedRange(_Section):
    start: Positive
    stop: Positive
    step: Positive

    @model_validator(mode="after")
    def _check(self) -> SpeedRange:
        if self.stop < self.start:
            raise ValueError(f"stop = {self.stop} is below start = {self.start}")
        return self


class VariantSection(_Section):
    name: str = Field(min_length=1)
    r0: list[Finite] | None = None


class StudySection(_Section):
    """``[study]``: speeds [km/h] as a list or ``{start, stop, step}``, RK4 step ``dt`` [s], integrator,
    output interval of the time histories ``output_dt`` [s], and ``[[study.variants]]``."""

    speeds_kmh: list[Positive] | SpeedRange
    dt: Positive
    integrator: Literal["rk4", "scipy"] = "rk4"
    output_dt: Positive = 1e-3
    variants: list[VariantSection] | None = None

    @field_validator("speeds_kmh")
    @classmethod
    def _non_empty(cls, v: list[float] | SpeedRange) -> list[float] | SpeedRange:
        if isinstance(v, list) and not v:
            raise ValueError("at least one speed is needed")
        return v

    def speeds(self) -> tuple[float, ...]:
        s = self.speeds_kmh
        if isinstance(s, SpeedRange):
            return speeds_range(s.start, s.stop, s.step)
        return tuple(float(v) for v in s)


class CaseModel(_Section):
    vehicle: VehicleSection
    slab: SlabSection
    foundation: FoundationSection
    study: StudySection


class CaseError(InputError):
    """Every problem of a case, each with its key path and value."""

    def __init__(self, source: str, problems: list[str]) -> None:
        self.source = source
        self.problems = problems
        lines = "\n".join(f"  - {p}" for p in problems)
        super().__init__(f"{source}: {len(problems)} problem(s) in the case:\n{lines}")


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


def presets() -> dict[tuple[str, str], Preset]:
    """All bundled presets, by (section, name)."""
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


def bundled_cases() -> dict[str, str]:
    """Names of the bundled cases and their TOML text."""
    folder = resources.files("pavedyn.data").joinpath("cases")
    return {
        p.name.removesuffix(".toml"): p.read_text(encoding="utf-8")
        for p in folder.iterdir()
        if p.name.endswith(".toml")
    }


# ---------------------------------------------------------------------------------------------------
# Loading


@dataclass(frozen=True)
class Case:
    """A validated case: the resolved values (presets applied) and the objects they build."""

    name: str
    resolved: dict[str, Any]
    model: CaseModel

    def system(self) -> CoupledSystem:
        s, f = self.model.slab, self.model.foundation
        plate = Plate(s.lx, s.ly, s.h, s.E, s.nu, s.rho, s.omega_b)
        basis = SineBasis(plate, Foundation(f.K), s.modes[0], s.modes[1])
        vehicle = self.model.vehicle.build()
        return CoupledSystem(vehicle.assemble(), basis, s.y_track)

    def study(self) -> StudySpec:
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
        )


def _nearest(key: str, valid: list[str]) -> str:
    near = difflib.get_close_matches(key, valid, n=1, cutoff=0.5)
    return f" (did you mean {near[0]!r}?)" if near else ""


_SECTION_MODELS: dict[str, type[_Section]] = {
    "tatra815": Tatra815Section,
    "quarter_car": QuarterCarSection,
    "moving_force": MovingForceSection,
    "slab": SlabSection,
    "foundation": FoundationSection,
    "study": StudySection,
}


def _valid_keys(section: str, data: dict[str, Any]) -> list[str]:
    kind = str(data.get("model", "tatra815")) if section == "vehicle" else section
    cls = _SECTION_MODELS.get(kind, Tatra815Section)
    return [*cls.model_fields.keys(), "preset"]


def _format_errors(err: ValidationError, data: dict[str, Any]) -> list[str]:
    problems = []
    for e in err.errors():
        loc = [str(p) for p in e["loc"]]
        # Drop the discriminator tag pydantic inserts into the path of a tagged union.
        if len(loc) > 1 and loc[0] == "vehicle" and loc[1] in ("tatra815", "quarter_car", "moving_force"):
            loc = [loc[0], *loc[2:]]
        loc = [p for p in loc if p not in ("list[constrained-float]", "SpeedRange")]
        path = ".".join(loc)
        if e["type"] == "extra_forbidden":
            section = loc[0] if loc else ""
            section_data = data.get(section, {}) if isinstance(data.get(section), dict) else {}
            valid = _valid_keys(section, section_data) if section in SECTIONS else list(SECTIONS)
            problems.append(f"{path}: unknown key{_nearest(loc[-1], valid)}")
        elif e["type"] == "missing":
            what = "section" if len(loc) == 1 and loc[0] in SECTIONS else "key"
            problems.append(f"{path}: missing {what}")
        else:
            value = e.get("input")
            problems.append(f"{path} = {value!r}: {e['msg']}")
    return problems


def _apply_presets(raw: dict[str, Any], problems: list[str]) -> dict[str, Any]:
    table = presets()
    resolved: dict[str, Any] = {}
    for key, section in raw.items():
        if key not in SECTIONS or not isinstance(section, dict):
            resolved[key] = section
            continue
        section = dict(section)
        name = section.pop("preset", None)
        if name is not None:
            preset = table.get((key, str(name)))
            if preset is None:
                valid = [n for (s, n) in table if s == key]
                problems.append(
                    f"{key}.preset = {name!r}: no such {key} preset; valid: {', '.join(valid) or 'none'}"
                )
            else:
                section = {**preset.values, **section}
        resolved[key] = section
    return resolved


def parse_case(text: str, source: str = "<case>") -> Case:
    """Validate a case from TOML text; raises :class:`CaseError` listing every problem."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(source, [f"TOML syntax: {exc}"]) from None
    problems: list[str] = []
    resolved = _apply_presets(raw, problems)
    model: CaseModel | None = None
    try:
        model = CaseModel.model_validate(resolved)
    except ValidationError as exc:
        problems.extend(_format_errors(exc, resolved))
    if model is not None:
        _check_case(model, problems)
    if problems:
        raise CaseError(source, problems)
    assert model is not None
    return Case(name=Path(source).stem, resolved=resolved, model=model)


def _check_case(model: CaseModel, problems: list[str]) -> None:
    """Checks across sections, once each section is valid on its own."""
    vehicle = model.vehicle.build().assemble()
    variants = model.study.variants or []
    names = [v.name for v in variants]
    for i, v in enumerate(variants):
        if names.count(v.name) > 1:
            problems.append(f"study.variants[{i}].name = {v.name!r}: duplicate variant name")
        if v.r0 is not None and len(v.r0) != vehicle.n_dof:
            dofs = ", ".join(d.name for d in vehicle.model.dofs)
            problems.append(
                f"study.variants[{i}].r0 = {v.r0!r}: {len(v.r0)} entries, the vehicle "
                f"{vehicle.model.name!r} has {vehicle.n_dof} ({dofs})"
            )


def load_case(name_or_path: str | Path) -> Case:
    """A bundled case by name (``"paper"``), or a case file by path."""
    cases = bundled_cases()
    key = str(name_or_path)
    if key in cases:
        return parse_case(cases[key], source=key)
    path = Path(name_or_path)
    if not path.is_file():
        raise CaseError(
            key, [f"no such case file, and not a bundled case (bundled: {', '.join(sorted(cases))})"]
        )
    return parse_case(path.read_text(encoding="utf-8"), source=str(path))
