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
    CaseModel,
    FoundationSection,
    OutputSection,
    SlabSection,
    SpeedRange,
    StudySection,
    VariantSection,
    _short,
    case_from_dict,
    plausible_ranges,
    presets,
)

DOC = (Path(__file__).resolve().parents[1] / "docs" / "case-files.md").read_text(encoding="utf-8")
README = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")


_ASSIGNMENT = r"(?:^[ \t]*|[{{,][ \t]*){key}[ \t]*="


def documented_as_key(doc: str, key: str) -> bool:
    """Whether ``key`` is documented as a key: named in backticks in the first cell of a table row
    (``| `k1`, `k2` | ...``), or assigned at the start of a line or inside an inline table (``key =``,
    ``{ start = 5.0, ...``) as in the TOML examples. A word of prose (``a``, ``h``, ``step``) is not."""
    for line in doc.splitlines():
        if line.startswith("|"):
            first = line.split("|")[1]
            if key in re.findall(r"`([^`]+)`", first):
                return True
    return re.search(_ASSIGNMENT.format(key=re.escape(key)), doc, re.MULTILINE) is not None


def _without_key(doc: str, key: str) -> str:
    """``doc`` with every table row and assignment that documents ``key`` removed."""
    pattern = re.compile(_ASSIGNMENT.format(key=re.escape(key)))
    kept = []
    for line in doc.splitlines():
        row = line.startswith("|") and key in re.findall(r"`([^`]+)`", line.split("|")[1])
        if not row and not pattern.search(line):
            kept.append(line)
    return "\n".join(kept)


SCHEMA_CLASSES = [
    *VEHICLE_MODELS.values(),
    SlabSection,
    FoundationSection,
    StudySection,
    SpeedRange,
    VariantSection,
    OutputSection,
    CaseModel,
]


@pytest.mark.parametrize("cls", SCHEMA_CLASSES, ids=lambda c: c.__name__)
def test_every_key_is_documented(cls: type) -> None:
    for key in cls.model_fields:
        if cls is CaseModel and key in SECTIONS:
            continue  # the sections: test_every_section_model_and_preset_is_documented
        assert documented_as_key(DOC, key), f"{cls.__name__}.{key} is not documented as a key"


@pytest.mark.parametrize(
    "key", ["a", "b", "c", "h", "K", "name", "model", "step", "start", "stop", "dt", "r0"]
)
def test_removing_a_keys_documentation_fails(key: str) -> None:
    """The check above looks at keys, not words: these keys are also plain words of the prose (the old
    fallback ``\\b{key}\\b`` passed for them whatever the tables said), yet without their row or
    assignment they count as undocumented."""
    assert documented_as_key(DOC, key)
    stripped = _without_key(DOC, key)
    assert re.search(rf"\b{re.escape(key)}\b", stripped), "the word stays in the prose"
    assert not documented_as_key(stripped, key)


def test_every_plausible_range_is_in_the_docs_table() -> None:
    """docs/case-files.md shows the range and source declared with each key (src/pavedyn/io/case.py)."""
    rows = {
        line.split("|")[1].strip().strip("`"): line
        for line in DOC.split("### Plausible values", 1)[1].split("\n## ", 1)[0].splitlines()
        if line.startswith("| `")
    }
    declared = plausible_ranges()
    assert set(rows) == set(declared)
    for key, p in declared.items():
        cells = [c.strip() for c in rows[key].split("|")[1:-1]]
        assert cells[1] == f"{_short(p.low)}–{_short(p.high)} {p.unit}", key
        assert cells[2] == p.source, key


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
