"""The complete case of issue 2 runs as written through the command line."""

import tomllib
from pathlib import Path

import pandas as pd
from click.testing import CliRunner

from pavedyn.cli import main

EXAMPLE = Path(__file__).parent / "data" / "issue2_example.toml"


def test_issue_example_case_runs_and_writes_its_outputs(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = CliRunner().invoke(main, ["run", str(EXAMPLE), "--out", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    summary = pd.read_csv(out / "summary.csv")
    assert list(summary.columns[:6]) == ["variant", "speed_kmh", "w_max_mm", "dF3_kN", "dF4_kN", "dF5_kN"]
    assert list(summary["speed_kmh"]) == [5, 10, 15]
    # Deflection downwards positive and of the order of the quasi-static one-term value (~0.07 mm).
    assert summary["w_max_mm"].between(0.05, 0.1).all()
    # The resolved case reproduces the input values.
    resolved = tomllib.loads((out / "case.resolved.toml").read_text())
    assert resolved["vehicle"]["k2"] == 800.0e3
    assert resolved["study"]["variants"][0]["r0"] == [-0.01, 0.003, 0.0, 0.0, 0.0]
    # The time courses are drawn at the speed nearest 60 km/h.
    for name in ("histories.nc", "run.json", "figures/speed.png", "figures/passage_15kmh.svg"):
        assert (out / name).is_file(), name
