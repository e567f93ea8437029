"""The complete case of issue 2 runs as written through the command line."""

import tomllib
from pathlib import Path

import numpy as np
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
    # At 5–15 km/h the passage is quasi-static for the slab (its first period is ~12 ms against a passage
    # of 1.4 s or more), so w_max is the one-term closed form's largest static deflection under the axle
    # loads (Navier, one sine term: w = Σ G_j sin(πx_j/lx) / (lx·ly/4 · (D·π⁴(1/lx² + 1/ly²)² + K)) at the
    # middle). What separates them is the vehicle's own oscillation from its initial state r0, which moves
    # the axle loads by a few per cent while the rear axles are near the middle: measured 0.04–0.18 %;
    # 1 % leaves room for that and fails for any error in the slab's stiffness, the foundation or the loads.
    np.testing.assert_allclose(summary["w_max_mm"], _one_term_static_w_max_mm(), rtol=1e-2)
    # The resolved case reproduces the input values.
    resolved = tomllib.loads((out / "case.resolved.toml").read_text())
    assert resolved["vehicle"]["k2"] == 800.0e3
    assert resolved["study"]["variants"][0]["r0"] == [-0.01, 0.003, 0.0, 0.0, 0.0]
    # The time courses are drawn at the speed nearest 60 km/h.
    for name in ("histories.nc", "run.json", "figures/speed.png", "figures/passage_15kmh.svg"):
        assert (out / name).is_file(), name


def _one_term_static_w_max_mm() -> float:
    """The largest mid-slab deflection of the example's slab (1×1 sine term, simply supported, Winkler)
    under its vehicle's static axle loads as the vehicle crosses, from the closed form [mm]."""
    case = tomllib.loads(EXAMPLE.read_text())
    slab, K, veh = case["slab"], case["foundation"]["K"], case["vehicle"]
    lx, ly = slab["lx"], slab["ly"]
    D = slab["E"] * slab["h"] ** 3 / (12.0 * (1.0 - slab["nu"] ** 2))
    k11 = lx * ly / 4.0 * (D * np.pi**4 * (1.0 / lx**2 + 1.0 / ly**2) ** 2 + K)
    # Static axle loads of the Tatra 815 (the paper's statics: the body on its springs, lever arms a, b;
    # the tandem split equally between its two axles by the balance beam).
    g = 9.81
    body = veh["m1"] * g
    front = body * veh["b"] / (veh["a"] + veh["b"]) + veh["m2"] * g
    rear = (body * veh["a"] / (veh["a"] + veh["b"]) + veh["m3"] * g) / 2.0
    G = np.array([front, rear, rear])
    offsets = np.array([0.0, veh["a"] + veh["b"] - veh["c"], veh["a"] + veh["b"] + veh["c"]])
    x_front = np.linspace(0.0, lx + offsets[-1], 400_001)
    x = x_front[:, None] - offsets[None, :]
    on = (x >= 0.0) & (x <= lx)
    w = (G * np.sin(np.pi * x / lx) * on).sum(axis=1) / k11
    return float(w.max() * 1e3)


def test_static_reference_of_the_figures_is_the_one_term_closed_form() -> None:
    """The quasi-static w max that the figures draw as the static reference (StudyResult.w_static_max_mm)
    is the closed form above: the Tatra 815 is statically determinate on its axles (front axle and
    balanced tandem), so the moving static loads are G exactly; the passage's RK4 grid samples the
    flat maximum finely (0.4 mm steps at 15 km/h), 1e-6 relative."""
    import pavedyn

    result = pavedyn.load_case(str(EXAMPLE)).run()
    assert result.w_static_max_mm is not None
    np.testing.assert_allclose(result.w_static_max_mm, _one_term_static_w_max_mm(), rtol=1e-6)
    assert result.to_xarray().attrs["w_static_max_mm"] == result.w_static_max_mm
