"""docs/case-files.md documents the whole schema, and its example of an error report is the real one."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import tomli_w

from pavedyn.io.case import (
    SECTIONS,
    VEHICLE_MODELS,
    CaseError,
    FoundationSection,
    OutputSection,
    SlabSection,
    SpeedRange,
    StudySection,
    VariantSection,
    case_from_dict,
    presets,
)

DOC = (Path(__file__).resolve().parents[1] / "docs" / "case-files.md").read_text(encoding="utf-8")
README = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")


@pytest.mark.parametrize(
    "cls",
    [
        *VEHICLE_MODELS.values(),
        SlabSection,
        FoundationSection,
        StudySection,
        SpeedRange,
        VariantSection,
        OutputSection,
    ],
    ids=lambda c: c.__name__,
)
def test_every_key_is_documented(cls: type) -> None:
    for key in cls.model_fields:
        assert f"`{key}`" in DOC or re.search(rf"\b{key}\b", DOC), f"{cls.__name__}.{key} not in docs"


def test_every_section_model_and_preset_is_documented() -> None:
    for section in SECTIONS:
        assert f"`[{section}]`" in DOC
    for model in VEHICLE_MODELS:
        assert f'`model = "{model}"`' in DOC
    for _, name in presets():
        assert f"`{name}`" in DOC


def test_readme_links_the_docs() -> None:
    assert "docs/case-files.md" in README


def test_the_documented_error_report() -> None:
    block = DOC.split("$ pavedyn validate bad.toml\n", 1)[1].split("```", 1)[0]
    documented = [line.removeprefix("  - ") for line in block.splitlines() if line.startswith("  - ")]
    case = {
        "vehicle": {"preset": "quarter-car-front-axle", "kz": 3},
        "slab": {"preset": "paper", "nu": 0.7, "y_track": 9},
        "foundation": {"K": "abc"},
        "study": {"preset": "rest", "variants": [{"name": "a", "r0": [0.01]}]},
    }
    tomli_w.dumps(case)  # the documented case is expressible in TOML
    with pytest.raises(CaseError) as err:
        case_from_dict(case, source="bad.toml")
    assert err.value.problems == documented
