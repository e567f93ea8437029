"""The schema derives the vehicle sections from the parameters' declarations (pavedyn.parameters),
which live next to each vehicle's parameter class: one declaration per parameter (issue 11, point 5)."""

from __future__ import annotations

import dataclasses
import pickle

import pytest

from pavedyn.io.case import CaseError, case_from_dict, load_case
from pavedyn.io.schema import (
    FOUNDATION_PARAMS,
    SLAB_PARAMS,
    SPEED_RANGE_PARAMS,
    STUDY_PARAMS,
    VEHICLE_MODELS,
    FoundationSection,
    QuarterCarSection,
    SlabSection,
    SpeedRange,
    StudySection,
    Tatra815Section,
    plausible_ranges,
)
from pavedyn.parameters import Param, declared
from pavedyn.vehicles import QuarterCarParams, Tatra815Params

DERIVED = [(Tatra815Section, Tatra815Params), (QuarterCarSection, QuarterCarParams)]


@pytest.mark.parametrize(("section", "params"), DERIVED, ids=lambda c: c.__name__)
def test_every_declared_parameter_is_a_key_with_its_declaration(section: type, params: type) -> None:
    fields = section.model_fields
    for name, p in declared(params).items():
        f = fields[name]
        assert f.description == f"{p.doc} [{p.unit}]"
        assert f.is_required()
        bounds = {type(m).__name__: m for m in f.metadata}
        assert (bounds["Gt"].gt if "Gt" in bounds else None) == p.gt, name
        assert (bounds["Ge"].ge if "Ge" in bounds else None) == p.ge, name
        assert bounds["AllowInfNan"].allow_inf_nan is False
        if p.plausible is None:
            assert "Plausible" not in bounds, name
        else:
            low, high, source = p.plausible
            plausible = bounds["Plausible"]
            assert (plausible.low, plausible.high, plausible.unit, plausible.source) == (
                low,
                high,
                p.unit,
                source,
            )
            assert plausible_ranges()[f"vehicle.{name}"] == plausible  # what the docs table shows
    # The section has the declared keys and nothing else but the model (and the friction law).
    extra = {"model", "friction_law"} if params is Tatra815Params else {"model"}
    assert set(fields) == set(declared(params)) | extra


def test_every_parameter_of_the_dataclasses_is_declared() -> None:
    for params in (Tatra815Params, QuarterCarParams):
        for f in dataclasses.fields(params):
            assert isinstance(f.metadata.get("param"), Param), f"{params.__name__}.{f.name}"


def test_a_declared_bound_is_enforced_with_its_description() -> None:
    case = load_case("paper")
    with pytest.raises(CaseError) as err:
        case.with_values({"vehicle.m1": 0.0})
    assert err.value.problems == ["vehicle.m1 = 0.0: must be > 0 — sprung body mass m1 [kg]"]
    with pytest.raises(CaseError) as err:
        case.with_values({"vehicle.b2": -1.0})
    assert err.value.problems == ["vehicle.b2 = -1.0: must be ≥ 0 — rear suspension damping b2 [N·s/m]"]


def test_the_section_builds_the_declared_parameters() -> None:
    case = load_case("paper")
    section = case.model.vehicle
    assert isinstance(section, Tatra815Section)
    built = section.build()
    values = case.resolved["vehicle"]
    assert built.dofs[0].inertia == values["m1"]  # r1: the body, mass m1
    assert {d.name for d in built.dofs} == set(Tatra815Section.dof_names)


def test_generated_sections_pickle_and_are_known_by_name() -> None:
    # A process pool ships cases (calibration, convergence) by pickle: the generated classes must be
    # found again by module and name.
    case = load_case("paper")
    again = pickle.loads(pickle.dumps(case.model))
    assert again == case.model
    assert VEHICLE_MODELS["tatra815"] is Tatra815Section
    assert Tatra815Section.__module__ == "pavedyn.io.schema"


def test_quarter_car_from_its_declarations() -> None:
    data = {
        "vehicle": {"model": "quarter_car", "ms": 4000.0, "mu_s": 400.0, "ks": 2e5, "cs": 1e4, "kt": 1.6e6},
        "slab": {"preset": "paper"},
        "foundation": {"preset": "paper"},
        "study": {"preset": "rest"},
    }
    with pytest.raises(CaseError) as err:
        case_from_dict(data)
    assert err.value.problems == ["vehicle.ct: missing key (tyre damping [N·s/m])"]
    case = case_from_dict({**data, "vehicle": {**data["vehicle"], "ct": 0.0}})
    assert case.model.vehicle.build().dofs[1].inertia == 400.0


@pytest.mark.parametrize(
    ("section", "params"),
    [
        (SlabSection, SLAB_PARAMS),
        (FoundationSection, FOUNDATION_PARAMS),
        (StudySection, STUDY_PARAMS),
        (SpeedRange, SPEED_RANGE_PARAMS),
    ],
    ids=["slab", "foundation", "study", "speeds_kmh"],
)
def test_slab_foundation_and_study_keys_come_from_their_declarations(
    section: type, params: dict[str, Param]
) -> None:
    for name, p in params.items():
        f = section.model_fields[name]
        assert f.description == p.description
        kinds = {type(m).__name__: m for m in f.metadata}
        assert (kinds["Lt"].lt if "Lt" in kinds else None) == p.lt, name
        assert (kinds["Gt"].gt if "Gt" in kinds else None) == p.gt, name
        assert ("Plausible" in kinds) == (p.plausible is not None), name


def test_a_remark_after_the_unit_stays_in_the_message() -> None:
    with pytest.raises(CaseError) as err:
        load_case("paper").with_values({"slab.nu": 0.5})
    assert err.value.problems == ["slab.nu = 0.5: must be < 0.5 — Poisson's ratio ν [-], −1 < ν < 0.5"]


def test_presets_values_show_each_declared_unit_and_status() -> None:
    from click.testing import CliRunner

    from pavedyn.cli import main
    from pavedyn.io.presets import presets
    from pavedyn.io.schema import declarations
    from pavedyn.io.starter import toml_value

    r = CliRunner().invoke(main, ["presets", "--values"])
    assert r.exit_code == 0, r.output
    lines = {line.strip() for line in r.stdout.splitlines()}
    checked = 0
    for (section, _), p in presets().items():
        for key, p_decl in declarations(section, p.values).items():
            if key not in p.values:
                continue
            unit = f" {p_decl.unit}" if p_decl.unit != "-" else ""
            status = p.status.get(key)
            notes = "; ".join(n for n in (status, p_decl.doc) if n)
            assert f"{key} = {toml_value(p.values[key])}{unit}  ({notes})" in lines, (section, key)
            checked += 1
    assert checked > 40  # every preset's declared keys, not an empty loop
    assert "m1 = 11475.0 kg  (paper; sprung body mass m1)" in lines
