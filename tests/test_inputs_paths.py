"""Several wheel paths with the modal integrator: it agrees with RK4 (docs/case-files.md said RK4 and
scipy only; the modal scheme takes the same averaged y-factors every axle shares)."""

from __future__ import annotations

import numpy as np
import pytest

from pavedyn.io.case import parse_case
from pavedyn.study import run_study

CASE = """
[vehicle]
preset = "tatra815-identified"
[slab]
preset = "paper"
modes = [3, 3]
edges = "{edges}"
y_track = {paths}
[foundation]
preset = "paper"
[study]
preset = "rest"
speeds_kmh = [40.0, 90.0]
dt = {dt}
integrator = "{integrator}"
"""

KEYS = ("w_max_mm", "dF3_kN", "dF4_kN", "dF5_kN")


def _summaries(edges: str, paths: str, integrator: str, dt: float) -> np.ndarray:
    case = parse_case(CASE.format(edges=edges, paths=paths, integrator=integrator, dt=dt), "paths")
    result = run_study(case.system(), case.study())
    return np.array([[p.summary[k] for k in KEYS] for p in result.passages])


@pytest.mark.parametrize("edges", ["simply_supported", "free"])
def test_modal_agrees_with_rk4_on_two_wheel_paths(edges: str) -> None:
    """RK4 at 20 µs against the modal scheme at 0.1 ms on the paper's lorry, 3×3 functions: measured
    2.3e-5 relative (sine basis) and 1.5e-4 (free edges, where the point load stepping onto the edge
    rings every mode); the bound 1e-3 is 6× the larger. Either path alone differs in w_max by 18–60 %
    (the test fails if the modal scheme took one path, or ignored the split)."""
    paths = "[0.5, 2.3]"
    rk4 = _summaries(edges, paths, "rk4", 2e-5)
    modal = _summaries(edges, paths, "modal", 1e-4)
    np.testing.assert_allclose(modal, rk4, rtol=1e-3)
    for single in ("0.5", "2.3"):
        alone = _summaries(edges, single, "modal", 1e-4)
        assert np.max(np.abs(alone[:, 0] - rk4[:, 0]) / rk4[:, 0]) > 1e-2, single
