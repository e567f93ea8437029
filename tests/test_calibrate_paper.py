"""Acceptance of issue 3: with the identified Tatra 815 preset, the paper's study reproduces each of the
16 extremes the paper reports (docs/model.md#the-papers-reported-extremes) within 1 %.

The run is the paper's study exactly (RK4, dt = 1e-4 s, 26 speeds × 2 variants, slab preset ``paper``);
halving the step moves no summary value by more than 1e-5 relative, so the 1 % is the model's agreement
with the paper, not numerical error. The identification reached 0.39 %, and the check keeps the
issue's 1 %.
"""

from __future__ import annotations

from pavedyn.compare import compare, paper_reported
from pavedyn.io.case import parse_case, presets
from pavedyn.study import run_study

IDENTIFIED_CASE = """
[vehicle]
preset = "tatra815-identified"
[slab]
preset = "paper"
[foundation]
preset = "paper"
[study]
preset = "paper"
"""


def test_identified_preset_is_marked_identified() -> None:
    p = presets()[("vehicle", "tatra815-identified")]
    fitted = ("k1", "k2", "k3", "k4", "k5", "b1", "b2", "b3", "b4", "b5", "f2", "dc", "a", "b", "c")
    assert all(p.status[k] == "identified" for k in fitted)
    assert all(p.status[k] == "paper" for k in ("m1", "m2", "m3", "Iy1", "Iy3"))
    assert presets()[("vehicle", "tatra815-assumed")].status["k1"] == "assumed"


def test_identified_preset_reproduces_the_16_reported_extremes_within_1_percent() -> None:
    case = parse_case(IDENTIFIED_CASE, "paper")
    table = compare(run_study(case.system(), case.study()).summary(), paper_reported())
    assert len(table) == 16
    worst = table.loc[table["diff_pct"].abs().idxmax()]
    assert table["diff_pct"].abs().max() < 1.0, worst.to_dict()
