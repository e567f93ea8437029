"""Several wheel paths per axle (load split equally) and the quasi-static columns, through a case."""

import numpy as np

from pavedyn.io.case import parse_case
from pavedyn.study import run_study

CASE = """
[vehicle]
preset = "tatra815-identified"
[slab]
preset = "paper"
modes = [3, {N}]
y_track = {paths}
[foundation]
preset = "paper"
[study]
preset = "paper"
speeds_kmh = [50.0]
dt = 1e-4
[output]
quasi_static = true
"""


def _summary(N: int, paths: str) -> dict[str, float]:
    case = parse_case(CASE.format(N=N, paths=paths), "paths")
    return run_study(case.system(), case.study()).passages[0].summary


def test_mirrored_pair_of_paths_equals_one_path_with_one_transverse_term() -> None:
    """With one sine term across (N = 1), Y_1(y) = Y_1(ly − y), so splitting each axle's load between
    y and ly − y is the single path y exactly: the summaries agree to round-off (1e-12 relative)."""
    one = _summary(1, "0.8")
    two = _summary(1, "[0.8, 2.95]")
    for key in ("w_max_mm", "dF3_kN", "dF4_kN", "stdF5_kN"):
        assert np.isclose(one[key], two[key], rtol=1e-12), key


def test_split_load_differs_from_either_path_with_more_transverse_terms() -> None:
    """With N = 3 the pair [0.8, 2.0] is neither path alone (the modal loads are the mean of two
    different y-factor rows). The mid-slab deflection is linear in the modal loads and the vehicle's
    response hardly depends on the path, so the pair's w_max lies strictly between the single paths'."""
    a, b, pair = _summary(3, "0.8"), _summary(3, "2.0"), _summary(3, "[0.8, 2.0]")
    lo, hi = sorted((a["w_max_mm"], b["w_max_mm"]))
    assert lo < pair["w_max_mm"] < hi
    # Quasi-static columns present and the amplification is of order one at 50 km/h.
    assert 0.9 < pair["daf_w"] < 1.2 and pair["w_qs_max_mm"] > 0.0
