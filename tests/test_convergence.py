"""`pavedyn convergence`: w_max and the static stress against the number of slab modes."""

from pathlib import Path

import numpy as np
import pandas as pd
from click.testing import CliRunner

from pavedyn.cli import main
from pavedyn.convergence import convergence, needed_size
from pavedyn.io.case import parse_case

CASE = """
[vehicle]
model = "moving_force"
forces_N = [80.0e3]
offsets_m = [0.0]
[slab]
preset = "paper"
[foundation]
preset = "paper"
[study]
speeds_kmh = [3.6]
dt = 1e-3
"""


def test_w_max_follows_the_navier_series_and_the_needed_size_is_consistent() -> None:
    """At 1 m/s a single force crosses the slab quasi-statically (the passage lasts 6 s, the slab's
    first period is 10 ms), so w_max of each size is the maximum over the wheel path of that size's
    Navier series at mid-slab (docs/model.md#verification), here within 0.5 % (dynamic part plus sampling on 1
    mm of path). The 'needed' size is the first from which every size is within tolerance of the last."""
    case = parse_case(CASE, "force")
    sizes = ((1, 1), (3, 3), (7, 7), (11, 11))
    conv = convergence(case, sizes, tolerance=0.02)
    for (M, N), w in zip(sizes, conv.table["w_max_mm"], strict=True):
        basis = case.with_values({"slab.modes": [M, N], "study.integrator": "modal"}).system().basis
        xs = np.linspace(0.0, 6.0, 601)
        navier = max(float(basis.static_deflection(80e3, x, 1.875, 3.0, 1.875)) for x in xs) * 1e3
        assert abs(w - navier) < 5e-3 * navier, (M, N, w, navier)
    t = conv.table
    # Measured: 7x7 is within 2.2 % (w) and 17 % (σ) of 11x11, 3x3 within 13 % and 52 %.
    assert conv.needed is None  # nothing below 11x11 within 2 % on the stress
    assert needed_size(t, 0.2) == (7, 7)
    assert needed_size(t, 0.6) == (3, 3)
    # More modes resolve the patch: the static stress grows towards its converged value.
    assert np.all(np.diff(t["sigma_static_MPa"]) > 0.0)


def test_cli_writes_the_table_and_rejects_bad_sizes(tmp_path: Path) -> None:
    case = tmp_path / "force.toml"
    case.write_text(CASE, encoding="utf-8")
    r = CliRunner().invoke(
        main, ["convergence", str(case), "--modes", "1x1,3x3", "--out", str(tmp_path / "c")]
    )
    assert r.exit_code == 0, r.output
    table = pd.read_csv(tmp_path / "c" / "convergence.csv")
    assert list(table["M"]) == [1, 3]
    for bad in ("3x3,1x1", "1x1,0x2", "1by1,3x3"):
        r = CliRunner().invoke(main, ["convergence", str(case), "--modes", bad])
        assert r.exit_code == 2 and "--modes" in r.output, (bad, r.output)


def test_with_stresses_in_the_case_the_passage_stress_decides() -> None:
    """The same slow force with [output] stresses: the passages' peak stress takes its static part from
    the separate static model and its dynamic remainder is nil at 1 m/s, so it is the same for every
    basis size (measured within 5e-4 from 1×1 on), while the basis's own static stress still needs
    more than 11×11; the modes needed are then set by w_max alone (7×7 at 3 %, where the basis stress
    is 17 % off)."""
    case = parse_case(CASE, "force").with_values({"output.stresses": True})
    conv = convergence(case, ((1, 1), (3, 3), (7, 7), (11, 11)), tolerance=0.03)
    t = conv.table
    assert np.abs(t["dsigma_max_rel"]).max() < 1e-3
    assert abs(t["dsigma_rel"].iloc[2]) > 0.1
    assert conv.needed == (7, 7)
