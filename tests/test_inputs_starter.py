"""`pavedyn init`: the starter is what `pavedyn run paper` runs, says so, and lists every key."""

from __future__ import annotations

import re

import pytest
from click.testing import CliRunner

from pavedyn.cli import main
from pavedyn.io.case import (
    VEHICLE_MODELS,
    FoundationSection,
    OutputSection,
    SlabSection,
    StudySection,
    bundled_cases,
    load_case,
    parse_case,
)
from pavedyn.io.starter import DEFAULT_PRESETS, starter_case


def test_the_default_starter_is_the_paper_case() -> None:
    """Same vehicle (tatra815-identified, not -assumed: ΔF3 4.84 against 6.89 kN), slab, foundation and
    study as the bundled case `paper`, value by value."""
    starter = parse_case(starter_case(), "starter.toml")
    paper = load_case("paper")
    for section in ("vehicle", "slab", "foundation", "study"):
        assert getattr(starter.model, section) == getattr(paper.model, section), section
    assert starter.compares_with_paper()  # by value: the starter is not named "paper"


def test_the_default_presets_are_those_of_the_bundled_paper_case() -> None:
    text = bundled_cases()["paper"]
    for section, name in DEFAULT_PRESETS.items():
        assert re.search(rf'\[{section}\]\s*\npreset = "{re.escape(name)}"', text), section


def test_the_help_names_the_default() -> None:
    out = " ".join(CliRunner().invoke(main, ["init", "--help"]).output.split())
    assert "pavedyn run paper" in out
    for section, name in DEFAULT_PRESETS.items():
        assert f"{section}.{name}" in out


def _listed(text: str) -> set[str]:
    return set(re.findall(r"^# (\w+) = ", text, re.MULTILINE))


@pytest.mark.parametrize("vehicle", ["tatra815-identified", "quarter-car-front-axle", "tatra815-static"])
def test_the_starter_lists_every_key(vehicle: str) -> None:
    text = starter_case([f"vehicle.{vehicle}"])
    case = parse_case(text, "starter.toml")
    cls = VEHICLE_MODELS[case.model.vehicle.model]
    expected = {k for k in cls.model_fields if k != "model"} | {"model", "name"}
    for section in (SlabSection, FoundationSection, StudySection, OutputSection):
        expected |= set(section.model_fields)
    listed = _listed(text) | set(re.findall(r"^# (\w+)(?: \(|: )", text, re.MULTILINE))
    assert expected <= listed, sorted(expected - listed)
    assert "contact_patch" in _listed(text)


def test_the_starter_with_every_key_uncommented_validates() -> None:
    """Uncommenting any key of the starter gives a valid case: the listed values and examples are
    valid values (the variants' example block excepted, it is a table of its own)."""
    lines = []
    in_block = False
    for line in starter_case().splitlines():
        if line.startswith("# [[") or line.startswith("# variants"):
            in_block = True
        elif not line.startswith("#"):
            in_block = False
        m = re.match(r"^# (\w+ = .*?)(\s+# .*)?$", line)
        lines.append(m.group(1) if m and not in_block and not line.startswith("# variants") else line)
    case = parse_case("\n".join(lines) + "\n", "uncommented.toml")
    assert case.model.output.contact_patch == [0.2, 0.25]
    assert case.name == "my-case"
