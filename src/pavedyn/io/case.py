"""Case files (TOML): reading a case, reporting its problems, and the validated :class:`Case`.

The case layer has three parts besides this one: the schema (:mod:`pavedyn.io.schema`, every section and
key declared once), the presets (:mod:`pavedyn.io.presets`), and the builder (:mod:`pavedyn.io.build`,
the system and the study a case runs, built once per case).

A case has the sections ``[vehicle]``, ``[slab]``, ``[foundation]`` and ``[study]``, and an optional
``[output]``; keys are the paper's symbols in SI units (docs/case-files.md). A section may name a bundled
preset (``preset = "..."``) that fills the keys it leaves out; without one, a missing key is an error.

Validation reports every problem of a case in one go (:class:`CaseError`), each naming its key path and
value. It runs in three passes, each over everything the pass before could read:

1. TOML syntax (with line and column; nothing else can be checked without it);
2. each key on its own (pydantic, strict types: a string is never read as a number);
3. checks across keys, done here on the raw values rather than in pydantic model validators — pydantic
   skips those as soon as one field of the model fails, which would hide e.g. a wheel path outside the
   slab behind an unrelated typo — and, once the physics is readable, what the builder finds (the RK4
   stability of ``study.dt``, the size of a passage).
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import tomllib
from dataclasses import dataclass
from functools import cache, cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from pavedyn.coupling import CoupledSystem
from pavedyn.errors import InputError
from pavedyn.io.build import BuildProblems, Built, build, build_system, study_size
from pavedyn.io.build import StudySize as StudySize
from pavedyn.io.names import clashing_names, name_problem
from pavedyn.io.presets import Preset as Preset  # re-exported: the case module's public names
from pavedyn.io.presets import _presets, bundled_cases
from pavedyn.io.presets import presets as presets
from pavedyn.io.road import (
    resolve_profile_path,
    road_plausible_items,
    road_problems,
    surface_notes,
    window_notes,
)

# The schema's names, re-exported: the case module's public names before the schema had its own.
from pavedyn.io.schema import (
    MAX_MODES,
    MAX_SPEEDS,
    PLATOON,
    REQUIRED_SECTIONS,
    SECTIONS,
    VEHICLE_MODELS,
    VEHICLE_TABLES,
    CaseModel,
    Plausible,
    SpeedRange,
    _container_class,
    _section_class,
    _VehicleSection,
    plausible_range,
)
from pavedyn.io.schema import FoundationSection as FoundationSection
from pavedyn.io.schema import MovingForceSection as MovingForceSection
from pavedyn.io.schema import OutputSection as OutputSection
from pavedyn.io.schema import QuarterCarSection as QuarterCarSection
from pavedyn.io.schema import SlabSection as SlabSection
from pavedyn.io.schema import SpeedsKmh as SpeedsKmh
from pavedyn.io.schema import StudySection as StudySection
from pavedyn.io.schema import Tatra815Section as Tatra815Section
from pavedyn.io.schema import VariantSection as VariantSection
from pavedyn.io.schema import VehicleSection as VehicleSection
from pavedyn.io.schema import plausible_ranges as plausible_ranges
from pavedyn.io.schema import section_keys as section_keys
from pavedyn.study import StudySpec
from pavedyn.text import plural

if TYPE_CHECKING:
    from concurrent.futures import Executor

    import pandas as pd

    from pavedyn.results import StudyResult
    from pavedyn.study import ProgressCallback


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

    def __getstate__(self) -> dict[str, Any]:
        # What it has built stays behind: a case is shipped to worker processes as a recipe of a few kB
        # (pavedyn.study.SystemRecipe), and each builds its system again, once.
        return {k: v for k, v in self.__dict__.items() if k in ("name", "resolved", "model")}

    @cached_property
    def built(self) -> Built:
        """The system, the study and the checked step, built once (:func:`pavedyn.io.build.build`)."""
        return build(self.model, self._system)

    @cached_property
    def _system(self) -> CoupledSystem:
        # Apart from `built`: a case made directly, whose step is not checked yet, has a system too.
        return build_system(self.model)

    def system(self) -> CoupledSystem:
        """The vehicle on the slab."""
        return self._system

    def on_seed(self, system: CoupledSystem, seed: int) -> CoupledSystem:
        """``system`` (this case's, :meth:`system`) on the realisation ``seed`` of the case's random road
        profile (``[study] seeds``; :func:`pavedyn.io.build.system_on_seed`)."""
        from pavedyn.io.build import system_on_seed

        return system_on_seed(self.model, system, seed)

    def study(self) -> StudySpec:
        """What to run: speeds, variants, time step, integrator."""
        return self.built.study

    def notes(self) -> list[str]:
        """Advice on a valid case: values far outside what their quantity takes (:class:`Plausible`),
        and choices that run but that the results do not support well."""
        s, out = self.model.slab, self.model.output
        notes = plausibility_notes(self.resolved) + surface_notes(self.system()) + window_notes(self.model)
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
        return study_size(self.built, self.model.output)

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
            step_checked=True,  # by the builder, when this case was validated
            executor=executor,
            progress=progress,
            # Workers rebuild the system from the case, and its surface per seed.
            recipe=SystemRecipe.of(Case.system, self, reseed=Case.on_seed),
            attrs={
                "case": self.name,
                "integrator": spec.integrator,
                "dt_s": spec.dt,
                "output_dt_s": spec.output_dt,
            },
        )


@cache
def _paper_model() -> CaseModel:
    # Compared by value only: not built (no system, no stability check for a comparison).
    return _validated(tomllib.loads(bundled_cases()["paper"]), "paper", physics=False).model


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
    for path, value, p in road_plausible_items(data):
        note = _plausibility_note(path, value, p)
        if note:
            notes.append(note)
    entries = data.get(VEHICLES)
    for i, entry in enumerate(entries if isinstance(entries, list) else []):
        notes += [_as_entry(n, i) for n in plausibility_notes({"vehicle": entry})]
    return notes + _vehicle_table_notes(_table(data, "vehicle"))


def _vehicle_table_notes(vehicle: dict[str, Any]) -> list[str]:
    """The notes of the entries of a multibody vehicle's bodies, members and wheels."""
    notes: list[str] = []
    for table, cls in VEHICLE_TABLES.items():
        entries = vehicle.get(table)
        for i, entry in enumerate(entries if isinstance(entries, list) else []):
            for key, raw in entry.items() if isinstance(entry, dict) else ():
                p = plausible_range(cls, key) if key in cls.model_fields else None
                value = _real({"v": raw}, "v")
                note = (
                    None
                    if p is None or value is None
                    else _plausibility_note(f"vehicle.{table}[{i}].{key}", value, p)
                )
                if note:
                    notes.append(note)
    return notes


# ---------------------------------------------------------------------------------------------------
# Validation


def _nearest(key: str, valid: list[str] | tuple[str, ...]) -> str:
    near = difflib.get_close_matches(key, list(valid), n=1, cutoff=0.5)
    return f" (did you mean {near[0]!r}?)" if near else ""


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


_TAGS = {"list", "range", *VEHICLE_MODELS, PLATOON}


def _format_errors(err: ValidationError, data: dict[str, Any], skip_missing: set[str]) -> list[str]:
    problems = []
    for e in err.errors():
        loc = [str(p) for p in e["loc"]]
        if e["type"] == "missing" and loc[0] in skip_missing:
            continue  # a section whose preset is unknown: its missing keys are that one problem
        # Drop the tags pydantic inserts into the path of a tagged union.
        if len(loc) > 1 and loc[0] in ("vehicle", "study") and loc[1] in _TAGS:
            loc = [loc[0], *loc[2:]]
        if len(loc) > 3 and loc[:2] == ["vehicle", "vehicles"] and loc[3] in _TAGS:  # [[vehicles]]
            loc = [*loc[:3], *loc[4:]]
        if len(loc) > 2 and loc[:2] == ["study", "speeds_kmh"] and loc[2] in _TAGS:
            loc = [*loc[:2], *loc[3:]]
        if len(loc) > 2 and loc[0] == "road" and loc[2] in ("count", "list", "table"):
            loc = [*loc[:2], *loc[3:]]
        path = _key_path(loc)
        if e["type"] == "extra_forbidden":
            cls = _container_class(loc, data)
            if len(loc) == 1:
                valid: list[str] = [*SECTIONS, VEHICLES, "name"]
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
        if key == VEHICLES and isinstance(section, list):
            entries = []
            for i, entry in enumerate(section):
                found: list[str] = []
                entries.append(_apply_presets({"vehicle": entry}, found, failed)["vehicle"])
                problems += [_as_entry(q, i) for q in found]
            resolved[key] = entries
            continue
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


VEHICLES = "vehicles"
"""The case file's ``[[vehicles]]``: several vehicles in one passage (:class:`PlatoonSection`)."""


def _as_entry(problem: str, i: int) -> str:
    """A problem found in ``vehicle`` told of the ``i``-th table of ``[[vehicles]]``."""
    return f"{VEHICLES}[{i}]" + problem.removeprefix("vehicle") if problem.startswith("vehicle") else problem


def _told_of_entries(problem: str) -> str:
    """A problem of the platoon ``[vehicle]`` that :func:`_platoon` made, told of the ``[[vehicles]]`` the
    case wrote: ``vehicle.vehicles[1].m1`` is ``vehicles[1].m1``, ``vehicle.headways_m[0]`` is
    ``vehicles[1].headway_m``."""
    if problem.startswith("vehicle.vehicles["):
        return problem.removeprefix("vehicle.")
    m = re.match(r"vehicle\.headways_m\[(\d+)\]", problem)
    if m:
        return f"{VEHICLES}[{int(m.group(1)) + 1}].headway_m" + problem[m.end() :]
    return problem


def _platoon(data: dict[str, Any], problems: list[str]) -> dict[str, Any]:
    """``data`` with its ``[[vehicles]]`` as one ``[vehicle]`` of model ``platoon`` (the headways taken out
    of the tables), which the schema validates as any vehicle."""
    if VEHICLES not in data:
        vehicle = data.get("vehicle")
        if isinstance(vehicle, dict) and vehicle.get("model") == PLATOON:
            problems.append(f"vehicle.model = {PLATOON!r}: write the vehicles as [[vehicles]] tables")
        return data
    entries = data[VEHICLES]
    if "vehicle" in data:
        problems.append(f"{VEHICLES}: give [vehicle] or [[vehicles]], not both")
        return {k: v for k, v in data.items() if k != VEHICLES}
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries) or len(entries) < 2:
        problems.append(f"{VEHICLES} = {_fmt(entries)}: two or more [[vehicles]] tables, front vehicle first")
        return {k: v for k, v in data.items() if k != VEHICLES}
    vehicles, headways = [], []
    for i, entry in enumerate(entries):
        entry = dict(entry)
        headway = entry.pop("headway_m", None)
        if i == 0 and headway is not None:
            problems.append(
                f"{VEHICLES}[0].headway_m = {_fmt(headway)}: the first vehicle leads; a headway is the gap "
                "to the vehicle ahead"
            )
        elif i > 0 and headway is None:
            problems.append(
                f"{VEHICLES}[{i}].headway_m: missing key (clear distance [m] from the last axle of the "
                "vehicle ahead to this one's first axle)"
            )
        elif i > 0:
            headways.append(headway)
        vehicles.append(entry)
    rest = {k: v for k, v in data.items() if k != VEHICLES}
    return {"vehicle": {"model": PLATOON, "vehicles": vehicles, "headways_m": headways}, **rest}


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
    problems.extend(road_problems(data))  # with [road], probes are in road coordinates: checked there
    if isinstance(probes, list) and lx is not None and ly is not None and "road" not in data:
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
        cls = _section_class("vehicle", vehicle)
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
            dof_names = cls.dofs_of(vehicle) if cls is not None and issubclass(cls, _VehicleSection) else None
            if dof_names is not None and isinstance(r0, list) and len(r0) != len(dof_names):
                dofs = ", ".join(dof_names) or "none"
                problems.append(
                    f"study.variants[{i}].r0 = {r0!r}: {plural(len(r0), 'entry')}, the vehicle {model!r} "
                    f"has {plural(len(dof_names), 'dof')} ({dofs})"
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
    return _validated(data, source, physics=True)


def _validated(data: dict[str, Any], source: str, physics: bool) -> Case:
    """The case of ``data``; with ``physics``, also built (:attr:`Case.built`), which checks what only
    the assembled system can tell (pass 3 of the module's docstring)."""
    problems: list[str] = []
    failed: set[str] = set()
    data = resolve_profile_path(_apply_presets(data, problems, failed), source)
    one = _platoon(data, problems)  # what the schema validates: [[vehicles]] as one [vehicle]
    model: CaseModel | None = None
    try:
        model = CaseModel.model_validate(one)
    except ValidationError as exc:
        problems.extend(_format_errors(exc, one, failed))
    problems.extend(_cross_checks(one))
    problems = [_told_of_entries(p) for p in problems]
    problems.sort(key=_section_order)
    name = Path(source).stem if source.endswith(".toml") else source
    if model is not None and model.name is not None:
        name = model.name
    if model is not None and not problems:
        # The name goes into the resolved case, so that rerunning case.resolved.toml keeps it.
        resolved = {"name": name, **{k: v for k, v in data.items() if k != "name"}}
        case = Case(name=name, resolved=resolved, model=model)
        try:
            if physics:
                case.built  # noqa: B018 - built once here, kept on the case for every later caller
        except BuildProblems as exc:
            problems.extend(exc.problems)
        if not problems:
            return case
    raise CaseError(source, problems, plausibility_notes(data))


def _section_order(problem: str) -> int:
    head = re.split(r"[.\[ :=]", problem, maxsplit=1)[0]
    head = "vehicle" if head == VEHICLES else head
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
