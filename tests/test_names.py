"""Variant names: they name the figures' files, so one that cannot be a file-name stem is an input error
known before anything is computed; names are HTML-escaped wherever the report shows them."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner

from pavedyn.cli import main
from pavedyn.io.case import CaseError, parse_case
from pavedyn.io.names import NAME_RULE

CASE = """
[vehicle]
preset = "quarter-car-front-axle"

[slab]
preset = "paper"
lx = 3.0

[foundation]
preset = "paper"

[study]
speeds_kmh = [60.0]
dt = 5e-4
variants = [{{ name = "rest" }}, {{ name = {name} }}]
"""


def _case(name: str) -> str:
    return CASE.format(name=f"'{name}'")  # a TOML literal string: the name exactly as written


BAD = ["a/b", "../../x", "<b>x</b>", "a\\b", ".hidden", "..", "-x", "a b", "ä", "x" * 65, "a:b"]


@pytest.mark.parametrize("name", BAD)
def test_validate_refuses_a_name_that_cannot_be_a_file_stem(tmp_path: Path, name: str) -> None:
    path = tmp_path / "case.toml"
    path.write_text(_case(name), encoding="utf-8")
    r = CliRunner().invoke(main, ["validate", str(path)])
    assert r.exit_code == 2, r.output
    assert f"study.variants[1].name = {name!r}" in r.stderr
    assert NAME_RULE in r.stderr


@pytest.mark.parametrize("name", ["a", "B", "up", "v1.2", "x_y-z+1", "9", "x" * 64])
def test_names_of_the_allowed_form_pass(name: str) -> None:
    assert parse_case(_case(name)).study().variants[1].name == name


def test_names_that_differ_only_in_case_are_refused() -> None:
    # speed_a.png and speed_A.png are one file on macOS and Windows
    with pytest.raises(CaseError) as err:
        parse_case(_case("REST"))
    assert "study.variants[1].name = 'REST'" in str(err.value) and "only in case" in str(err.value)


def test_run_refuses_before_computing_anything(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from pavedyn import study

    def not_to_be_run(*args: object, **kwargs: object) -> None:
        raise AssertionError("a passage ran before the input error was reported")

    monkeypatch.setattr(study, "run_study", not_to_be_run)
    (tmp_path / "case.toml").write_text(_case("a/b"), encoding="utf-8")
    r = CliRunner().invoke(main, ["run", str(tmp_path / "case.toml"), "--out", str(tmp_path / "out"), "-q"])
    assert r.exit_code == 2, r.output
    assert "study.variants[1].name = 'a/b'" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def test_write_study_refuses_a_result_with_such_a_name(tmp_path: Path) -> None:
    """A result built in Python (not from a case file) is checked before anything is written."""
    from pavedyn.errors import InputError
    from pavedyn.io.output import write_study

    case = parse_case(_case("up"))
    result = case.run()
    renamed = dataclasses.replace(
        result, passages=tuple(dataclasses.replace(p, variant="../x") for p in result.passages[1:])
    )
    with pytest.raises(InputError, match=r"variant '\.\./x'"):
        write_study(
            renamed, tmp_path / "out", resolved_case=case.resolved, case_name="c", command=[], timings={}
        )
    assert list(tmp_path.iterdir()) == []


def test_the_report_escapes_names() -> None:
    from pavedyn.report import build_report

    summary = pd.DataFrame({"variant": ["<b>v</b>"], "speed_kmh": [60.0], "w_max_mm": [0.5]})
    text = build_report(
        case_name="<i>case</i>",
        summary=summary,
        case_overview=[("variants", "<b>v</b>")],
        metadata={"command": ["pavedyn", "run", "<i>case</i>.toml"]},
        resolved_case_toml='name = "<b>v</b>"',
        comparison=pd.DataFrame({"variant": ["<b>v</b>"], "quantity": ["w"], "paper": [1.0]}),
        files=[("figures/speed_<b>v</b>.png", 1000, "a <b>figure</b>")],
    )
    assert "<b>" not in text and "<i>" not in text
    assert "&lt;b&gt;v&lt;/b&gt;" in text and "&lt;i&gt;case&lt;/i&gt;" in text
