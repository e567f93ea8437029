"""Regression of the paper's study with the assumed Tatra 815 preset, and the RK4 / solve_ivp cross-check.

Golden values: ``tests/data/paper_assumed_summary.csv`` is the summary of
``pavedyn run <case with presets tatra815-assumed, paper, paper, paper>`` (RK4, dt = 1e-4 s), written by
pavedyn 0.1.0 at the commit that added this test. It guards against unintended changes of the results;
it is not a physical reference (those are the closed-form tests).
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pavedyn.io.case import parse_case
from pavedyn.study import run_study

GOLDEN = Path(__file__).parent / "data" / "paper_assumed_summary.csv"
CASE = """
[vehicle]
preset = "tatra815-assumed"
[slab]
preset = "paper"
[foundation]
preset = "paper"
[study]
preset = "paper"
"""
COLUMNS = ["w_max_mm", "dF3_kN", "dF4_kN", "dF5_kN", "stdF3_kN", "stdF4_kN", "stdF5_kN"]


@pytest.fixture(scope="module")
def case():  # type: ignore[no-untyped-def]
    return parse_case(CASE, "paper-assumed")


def test_paper_study_matches_golden_summary(case) -> None:  # type: ignore[no-untyped-def]
    """Every summary value within 1e-9 relative of the golden run (round-off across platforms;
    the CSV keeps 10 significant digits)."""
    got = run_study(case.system(), case.study()).summary()
    want = pd.read_csv(GOLDEN, dtype={"variant": str})
    assert list(got["variant"]) == list(want["variant"])
    np.testing.assert_array_equal(got["speed_kmh"], want["speed_kmh"])
    for col in COLUMNS:
        np.testing.assert_allclose(got[col], want[col], rtol=1e-9, atol=1e-12, err_msg=col)


def test_rk4_and_solve_ivp_agree_on_paper_summary(case) -> None:  # type: ignore[no-untyped-def]
    """Issue 2, item 4: the fixed-step RK4 and the adaptive solve_ivp path (RK45, rtol 1e-8) agree within
    0.1 % on every summary value. Checked here at five speeds spanning the range (both variants); every
    speed of the study is compared, against a NumPy solve_ivp baseline, by benchmarks/bench_study.py
    (largest relative difference 1.6e-7 in the run recorded in docs/performance.md)."""
    import dataclasses

    spec = dataclasses.replace(case.study(), speeds_kmh=(5.0, 35.0, 70.0, 100.0, 130.0))
    rk4 = run_study(case.system(), spec).summary()
    ivp = run_study(case.system(), dataclasses.replace(spec, integrator="scipy")).summary()
    for col in COLUMNS:
        np.testing.assert_allclose(rk4[col], ivp[col], rtol=1e-3, err_msg=col)
