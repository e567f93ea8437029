"""Parameter identification (issue 3): the fitter recovers parameters from targets that the model itself
produced, and reports as unidentifiable a combination the targets cannot separate.

Both use cheap cases (a quarter car and a pair of moving forces, a few speeds, a coarse step), so the
whole module runs in seconds; the paper's identification itself is reproduced by the command in
docs/calibration.md.
"""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from pavedyn.calibration import Problem, calibrate, parse_targets
from pavedyn.calibration.problem import target_values
from pavedyn.calibration.targets import TargetsError
from pavedyn.io.case import parse_case

QUARTER_CAR = """
[vehicle]
model = "quarter_car"
ms = 4000.0
mu_s = 500.0
ks = 3.0e5
cs = 1.0e4
kt = 1.6e6
ct = 1.0e3

[slab]
preset = "paper"

[foundation]
preset = "paper"

[study]
speeds_kmh = [20.0, 50.0, 80.0]
dt = 1.0e-3

[[study.variants]]
name = "up"
r0 = [0.01, 0.0]
"""

# True values of the recovery test, and a start away from them (the case's values are the start).
TRUE = {"ks": 3.0e5, "cs": 1.0e4, "kt": 1.6e6}
START = {"ks": 4.2e5, "cs": 6.0e3, "kt": 1.2e6}


def _targets(fit: str, parameters: str, targets: list[dict[str, object]]) -> str:
    lines = [fit, parameters]
    for t in targets:
        lines.append("[[target]]")
        for k, v in t.items():
            lines.append(f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"')
    return "\n".join(lines)


QC_PARAMETERS = """
[[parameter]]
name = "ks"
key = "vehicle.ks"
lower = 1.0e5
upper = 1.0e6

[[parameter]]
name = "cs"
key = "vehicle.cs"
lower = 2.0e3
upper = 5.0e4

[[parameter]]
name = "kt"
key = "vehicle.kt"
lower = 5.0e5
upper = 4.0e6
"""


def _quarter_car_targets() -> str:
    """Targets produced by the model itself at the true values: the force dispersion and its standard
    deviation at each speed (smooth in the parameters), plus an extreme over speed of w_max with its
    speed, as the paper's targets are."""
    case = parse_case(QUARTER_CAR, "qc")
    truth = Problem.build(case, parse_targets(_targets("", QC_PARAMETERS, [_dummy()])))
    result = truth.run(np.array([TRUE["ks"], TRUE["cs"], TRUE["kt"]]))
    targets: list[dict[str, object]] = []
    for speed in (20.0, 50.0, 80.0):
        for column in ("dF1_kN", "stdF1_kN"):
            targets.append(
                {"variant": "up", "column": column, "stat": "at", "speed_kmh": speed, "value": 1.0}
            )
    targets.append({"variant": "up", "column": "w_max_mm", "stat": "max", "value": 1.0})
    specs = parse_targets(_targets("", QC_PARAMETERS, targets)).target
    values, speeds, _ = target_values(result, specs, 0.05)
    for t, v in zip(targets, values, strict=True):
        t["value"] = float(v)
    targets[-1]["speed_kmh"] = float(speeds[-1])
    targets[-1]["speed_weight"] = 0.01
    return _targets("[fit]\nstarts = 2\nseed = 3\nmax_nfev = 30\ntolerance = 1e-4", QC_PARAMETERS, targets)


def _dummy() -> dict[str, object]:
    return {"variant": "up", "column": "dF1_kN", "stat": "at", "speed_kmh": 20.0, "value": 1.0}


def _start_case() -> str:
    text = QUARTER_CAR
    for name, value in START.items():
        text = text.replace(f"{name} = {TRUE[name]:.1e}".replace("e+0", "e"), f"{name} = {value:.3e}")
    return text


def test_fitter_recovers_parameters_from_self_produced_targets() -> None:
    """Zero-residual problem: the optimum is the truth, so the fit from a start 20–40 % away must land
    on it. Tolerance 1e-3 relative: the targets are exact (the same model, step and speeds), and the
    least-squares stop (ftol 1e-10 on a cost that is quadratic in the parameter error) leaves a parameter
    error of order sqrt(ftol) ≈ 1e-5 relative; 1e-3 leaves a wide margin for the forward-difference
    Jacobian's slower convergence within max_nfev."""
    case = parse_case(_start_case(), "qc-start")
    assert case.resolved["vehicle"]["ks"] == START["ks"]
    problem = Problem.build(case, parse_targets(_quarter_car_targets()))
    result = calibrate(problem)
    best = result.identified
    assert best.reached
    for name, v in zip(problem.space.names, best.values, strict=True):
        assert v == pytest.approx(TRUE[name], rel=1e-3), name
    ident = result.identifiability
    assert ident.pinned.all()
    assert ident.weak == ()


TWO_FORCES = """
[vehicle]
model = "moving_force"
forces_N = [40000.0, 40000.0, 30000.0]
offsets_m = [0.0, 0.0, 3.0]

[slab]
preset = "paper"

[foundation]
preset = "paper"

[study]
speeds_kmh = [30.0, 90.0]
dt = 2.0e-3
"""

TWO_FORCES_TARGETS = """
[fit]
starts = 1
max_nfev = 20

[[parameter]]
name = "F1"
key = "vehicle.forces_N[0]"
lower = 2.0e4
upper = 6.0e4
scale = "linear"

[[parameter]]
name = "F2"
key = "vehicle.forces_N[1]"
lower = 2.0e4
upper = 6.0e4
scale = "linear"

[[parameter]]
name = "F3"
key = "vehicle.forces_N[2]"
lower = 1.0e4
upper = 5.0e4
scale = "linear"

[[target]]
variant = "rest"
column = "w_max_mm"
stat = "at"
speed_kmh = 30.0
value = 0.07

[[target]]
variant = "rest"
column = "w_max_mm"
stat = "at"
speed_kmh = 90.0
value = 0.07

[[target]]
variant = "rest"
column = "w_min_mm"
stat = "at"
speed_kmh = 30.0
value = -0.002
residual = "absolute"
scale = 0.001
"""


def test_identifiability_reports_a_sum_the_targets_cannot_separate() -> None:
    """Two forces at the same place act on the slab only through their sum F1 + F2: the Jacobian has a
    zero singular value, whose direction is z(F1) - z(F2) (same bounds, so equal weights), and neither
    force is pinned, while F3 (acting elsewhere) is."""
    problem = Problem.build(parse_case(TWO_FORCES, "two-forces"), parse_targets(TWO_FORCES_TARGETS))
    result = calibrate(problem)
    ident = result.identifiability
    s = ident.singular_values
    assert s[-1] < 1e-9 * s[0]
    assert len(ident.weak) >= 1
    k = ident.weak[-1]
    v = ident.vectors[:, k] * np.sign(ident.vectors[0, k])
    np.testing.assert_allclose(v, [1 / np.sqrt(2), -1 / np.sqrt(2), 0.0], atol=1e-6)
    assert not ident.pinned[0] and not ident.pinned[1]
    assert "z(F1)" in ident.combination(k) and "z(F2)" in ident.combination(k)


def test_targets_file_errors_name_the_key() -> None:
    bad = """
[[parameter]]
name = "k1"
key = "k1"
lower = 2.0
upper = 1.0
[[target]]
variant = "a"
column = "w_max_mm"
stat = "at"
value = 1.0
"""
    with pytest.raises(TargetsError) as err:
        parse_targets(bad, "bad.toml")
    text = str(err.value)
    assert "parameter.0" in text and "target.0" in text and "speed_kmh" in text


def test_bundled_paper_targets_fit_the_paper_case() -> None:
    """The bundled targets: the 16 reported extremes, every unknown parameter bounded with a rationale,
    and the assumed values inside the bounds."""
    from pavedyn.calibration import load_targets
    from pavedyn.compare import paper_reported

    tf = load_targets("paper")
    assert len(tf.target) == 16
    reported = {(r.variant, r.column, r.stat): r.value for r in paper_reported()}
    assert {(t.variant, t.column, t.stat): t.value for t in tf.target} == reported
    assert all(p.rationale for p in tf.parameter)
    problem = Problem.build(parse_case(_paper_assumed(), "paper-assumed"), tf)
    z = problem.space.to_unit(problem.space.values_in_case(problem.resolved))
    assert np.all((z >= 0.0) & (z <= 1.0))


def _paper_assumed() -> str:
    presets = {"vehicle": "tatra815-assumed", "slab": "paper", "foundation": "paper", "study": "paper"}
    return "\n".join(f'[{s}]\npreset = "{p}"' for s, p in presets.items())


def test_cli_calibrate_writes_its_outputs(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from pavedyn.cli import main

    case = tmp_path / "two.toml"
    case.write_text(TWO_FORCES, encoding="utf-8")
    targets = tmp_path / "targets.toml"
    targets.write_text(
        TWO_FORCES_TARGETS.replace("max_nfev = 20", "max_nfev = 3\npolish_nfev = 2"), encoding="utf-8"
    )
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["calibrate", str(case), "--targets", str(targets), "--out", str(out)])
    assert res.exit_code == 0, res.output
    files = ("identified.toml", "targets.csv", "starts.csv", "spread.csv", "identifiability.json")
    files += ("report.md", "case.calibrated.toml")
    for name in files:
        assert (out / name).is_file(), name
    res = CliRunner().invoke(main, ["calibrate", str(case), "--targets", str(targets), "--out", str(out)])
    assert res.exit_code == 2
    starts = (out / "starts.csv").read_text(encoding="utf-8").splitlines()
    assert len(starts) == 3  # header, the start, its polish
    assert "polish of start 0" in (out / "report.md").read_text(encoding="utf-8")
