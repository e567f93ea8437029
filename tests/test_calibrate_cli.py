"""`pavedyn calibrate` as a user meets it (issue 10, point 7): the starts it counts and writes are the
starts it ran, ``--max-nfev`` bounds every stage and the report counts every study, the report has no
``nan`` and no spread relative to a value near 0, a case lacking the fitted keys gets one error, and the
output directory holds a case that ``pavedyn run`` accepts as it is.

All on the cheap two-forces case of tests/test_calibrate.py (two speeds, dt = 2 ms, no dynamics): a
study takes milliseconds.
"""

from __future__ import annotations

import csv
import re
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from click.testing import CliRunner

from pavedyn.calibration import Problem, calibrate, parse_targets
from pavedyn.calibration.output import report
from pavedyn.cli import main
from pavedyn.io.case import parse_case
from test_calibrate import QUARTER_CAR, TWO_FORCES, TWO_FORCES_TARGETS

# The two-forces targets with a polish, so that --starts and --max-nfev meet it.
POLISHED = TWO_FORCES_TARGETS.replace(
    "starts = 1\nmax_nfev = 20", "starts = 2\nmax_nfev = 20\npolish_nfev = 12"
)


def _calibrate(tmp_path: Path, *args: str, targets: str = POLISHED) -> tuple[Path, CliRunner, object]:
    case = tmp_path / "two.toml"
    case.write_text(TWO_FORCES, encoding="utf-8")
    tfile = tmp_path / "targets.toml"
    tfile.write_text(targets, encoding="utf-8")
    out = tmp_path / "out"
    runner = CliRunner()
    res = runner.invoke(main, ["calibrate", str(case), "--targets", str(tfile), "--out", str(out), *args])
    assert res.exit_code == 0, res.output
    return out, runner, res


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("k", [1, 3])
def test_starts_option_is_the_number_of_starts_everywhere(tmp_path: Path, k: int) -> None:
    """--starts K: K starts ran, and stdout, identified.toml, starts.csv and report.md all say K (the
    polish is not a start). Before: --starts 1 printed "0/2 starts" and wrote starts = 2."""
    out, _, res = _calibrate(tmp_path, "--starts", str(k), "--max-nfev", "2")
    ident = tomllib.loads((out / "identified.toml").read_text(encoding="utf-8"))["identified"]
    assert ident["starts"] == k
    assert ident["polished"] is True
    rows = _rows(out / "starts.csv")
    assert [r["stage"] for r in rows] == ["start"] * k + ["polish"]
    assert [int(r["start"]) for r in rows[:k]] == list(range(k))
    text = (out / "report.md").read_text(encoding="utf-8")
    assert f"of {k} start{'s' if k > 1 else ''} reached the tolerance" in text
    assert f"of {k} start{'s' if k > 1 else ''} within" in res.output  # type: ignore[attr-defined]


def test_max_nfev_bounds_every_stage_and_every_study_is_counted(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """--max-nfev 3 with polish_nfev = 12 in the file: no stage makes more than 3 residual evaluations
    (before, the polish made 12), and the studies the report and identified.toml give are the model
    evaluations actually run, counted here by wrapping Problem.evaluate (jobs = 1: in this process)."""
    calls: list[bytes] = []
    original = Problem.evaluate

    def counting(self, z):  # type: ignore[no-untyped-def]
        calls.append(np.asarray(z, dtype=float).tobytes())
        return original(self, z)

    monkeypatch.setattr(Problem, "evaluate", counting)
    out, _, _ = _calibrate(tmp_path, "--max-nfev", "3")
    rows = _rows(out / "starts.csv")
    assert [r["stage"] for r in rows] == ["start", "start", "polish"]
    assert all(1 <= int(r["nfev"]) <= 3 for r in rows), rows
    ident = tomllib.loads((out / "identified.toml").read_text(encoding="utf-8"))["identified"]
    assert ident["max_nfev"] == 3 and ident["polish_nfev"] == 3
    assert ident["studies"] == len(calls)
    assert len(set(calls)) == len(calls)  # each point run once
    stage_studies = sum(int(r["studies"]) for r in rows)
    text = (out / "report.md").read_text(encoding="utf-8")
    m = re.search(r"(\d+) studies in all .*?; (\d+) for the final Jacobian", text)
    assert m is not None, text
    assert int(m.group(1)) == len(calls) == stage_studies + int(m.group(2))


def _no_nonsense(text: str) -> None:
    """No nan or inf printed, no number of 1e10 or more (a std of 7e16 in unit coordinates), and no
    percentage beyond 1000 % (a spread relative to a value near 0)."""
    assert not re.search(r"\bnan\b|\binf\b|e\+[1-9]\d", text, re.IGNORECASE), text
    for pct in re.findall(r"([-+]?[\d.]+(?:e[-+]?\d+)?) ?%", text):
        assert abs(float(pct)) <= 1000.0, (pct, text)


def test_report_without_any_start_reaching_the_tolerance_says_so(tmp_path: Path) -> None:
    """The w_min target (-0.002 mm, unreachable by a positive force train at rest) keeps every start
    above the 1 % tolerance: the spread is "no start reached the tolerance", not "nan … nan (nan %)",
    and the (numerically) zero singular value of F1 - F2 gives a std of z beyond the bounds, said in
    words. A target given without its speed reads "not given"."""
    targets = POLISHED + '\n[[target]]\nvariant = "rest"\ncolumn = "w_max_mm"\nstat = "max"\nvalue = 0.07\n'
    out, _, _ = _calibrate(tmp_path, "--starts", "1", "--max-nfev", "3", targets=targets)
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "0 of 1 start reached" in text
    assert text.count("no start reached the tolerance") == 3
    assert text.count("| ≥ 1: spans the bounds | no |") >= 2  # F1 and F2
    assert "| not given |" in text
    _no_nonsense(text)
    spread = _rows(out / "spread.csv")
    assert all(r["note"] == "no start reached the tolerance" and r["min"] == "" for r in spread)


SPREAD_TARGETS = TWO_FORCES_TARGETS.replace("lower = 1.0e4\nupper = 5.0e4", "lower = -2.0e4\nupper = 2.0e4")


def test_spread_is_relative_to_the_bounds_and_one_start_has_none() -> None:
    """Two starts that reached the tolerance with F3 = 1e-3 N and 8000 N on bounds [-2e4, 2e4] (linear):
    the spread is 8000/40000 = 20 % of the bounds' width (before: relative to the best value, 1e-3 N,
    i.e. 8e8 %). With one start reaching it: "one start: no spread"."""
    problem = Problem.build(parse_case(TWO_FORCES, "two-forces"), parse_targets(SPREAD_TARGETS))
    result = calibrate(problem)
    s0 = result.starts[0]

    def at(f3: float, index: int) -> object:
        values = np.array([40000.0, 40000.0, f3])
        return replace(s0, index=index, values=values, z=problem.space.to_unit(values), reached=True)

    two = replace(result, starts=(at(1e-3, 0), at(8000.0, 1)), best=0, polish=None)
    sp = two.spread()["F3"]
    assert sp.n == 2 and sp.width_fraction == pytest.approx((8000.0 - 1e-3) / 4e4, rel=1e-12)
    text = report(two, 1.0, ["pavedyn", "calibrate"])  # type: ignore[arg-type]
    assert "20 % of the bounds' width" in text
    assert "0 % of the bounds' width" in text  # F1, F2: the same in both starts
    _no_nonsense(text)
    one = replace(result, starts=(at(1e-3, 0), replace(s0, index=1, reached=False)), best=0, polish=None)
    text = report(one, 1.0, ["pavedyn", "calibrate"])  # type: ignore[arg-type]
    assert text.count("one start: no spread") == 3
    _no_nonsense(text)


def test_case_without_the_fitted_keys_gets_one_error_naming_them(tmp_path: Path) -> None:
    """The paper's targets (Tatra 815 keys) on a quarter car: exit 2 and one error naming the targets
    file, the vehicle model and the keys it lacks, and no value (the fit's trial values are not the
    user's). Before: 15 lines "vehicle.k1 = 387298.33…: unknown key (did you mean 'kt'?)"."""
    case = tmp_path / "qc.toml"
    case.write_text(QUARTER_CAR, encoding="utf-8")
    res = CliRunner().invoke(
        main, ["calibrate", str(case), "--targets", "paper", "--out", str(tmp_path / "o")]
    )
    assert res.exit_code == 2, res.output
    err = res.output
    assert err.count("error:") == 1 and len(err.strip().splitlines()) == 1, err
    assert "targets file paper" in err and "'quarter_car'" in err
    for key in ("k1", "k45", "b2", "f2", "dc", "c"):
        assert re.search(rf"\b{key}\b", err), key
    assert "has no k1, k2, k3, k4, k5, b1, b2, b3, b4, b5, f2, dc, a, b, c" in err
    assert "did you mean" not in err
    assert not re.search(r"\d\.\d{3,}|\d{5,}", err), err  # no trial values
    assert not (tmp_path / "o").exists()


def test_run_directory_holds_a_case_that_pavedyn_run_accepts(tmp_path: Path) -> None:
    """case.calibrated.toml validates through the CLI as it is, and one speed of it runs and gives the
    w_max that targets.csv reports at the identified point, within the rounding of the written forces
    to 5 significant digits (w is linear in the forces: ≤ 5e-5 relative; 1e-4 allowed)."""
    out, runner, _ = _calibrate(tmp_path, "--starts", "1", "--max-nfev", "4")
    case_file = out / "case.calibrated.toml"
    res = runner.invoke(main, ["validate", str(case_file)])  # type: ignore[attr-defined]
    assert res.exit_code == 0, res.output
    doc = tomllib.loads(case_file.read_text(encoding="utf-8"))
    ident = tomllib.loads((out / "identified.toml").read_text(encoding="utf-8"))
    assert doc["vehicle"]["forces_N"] == [ident["parameters"][n] for n in ("F1", "F2", "F3")]
    assert doc["study"]["dt"] == 2.0e-3
    doc["study"]["speeds_kmh"] = [30.0]
    one = tmp_path / "one-speed.toml"
    one.write_text(tomli_w.dumps(doc), encoding="utf-8")
    run_out = tmp_path / "run"
    res = runner.invoke(main, ["run", str(one), "--out", str(run_out), "--no-figures", "-q"])  # type: ignore[attr-defined]
    assert res.exit_code == 0, res.output
    ours = next(
        float(r["ours"])
        for r in _rows(out / "targets.csv")
        if r["quantity"] == "at w_max_mm" and float(r["target_speed_kmh"]) == 30.0
    )
    w = float(_rows(run_out / "summary.csv")[0]["w_max_mm"])
    assert w == pytest.approx(ours, rel=1e-4)
    report_text = (out / "report.md").read_text(encoding="utf-8")
    assert "pavedyn run case.calibrated.toml" in report_text


def test_max_studies_bounds_the_whole_calibration(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """--max-studies 10 with 2 starts of up to 20 evaluations and a polish of 12 (far more than 10
    studies): the studies actually run (counted by wrapping Problem.evaluate) are at most 10, final
    Jacobian included, equal to what identified.toml and report.md give, and the report says what the
    budget left unrun. Too small a budget for the final Jacobian is an input error (exit 2)."""
    calls: list[bytes] = []
    original = Problem.evaluate

    def counting(self, z):  # type: ignore[no-untyped-def]
        calls.append(np.asarray(z, dtype=float).tobytes())
        return original(self, z)

    monkeypatch.setattr(Problem, "evaluate", counting)
    out, runner, _ = _calibrate(tmp_path, "--max-studies", "10")
    assert 0 < len(calls) <= 10
    ident = tomllib.loads((out / "identified.toml").read_text(encoding="utf-8"))["identified"]
    assert ident["studies"] == len(calls)
    assert ident["stopped_by_max_studies"] is True and ident["max_studies"] == 10
    rows = _rows(out / "starts.csv")
    assert ident["starts"] == sum(r["stage"] == "start" for r in rows) and ident["starts_requested"] == 2
    assert any(int(r["status"]) == -10 for r in rows)
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "The budget of 10 studies (max_studies) stopped the calibration" in text
    assert f"{len(calls)} studies in all" in text
    args = ["calibrate", str(tmp_path / "two.toml"), "--targets", str(tmp_path / "targets.toml")]
    res = runner.invoke(main, [*args, "--out", str(tmp_path / "o2"), "--max-studies", "3"])  # type: ignore[attr-defined]
    assert res.exit_code == 2, res.output
    assert "max_studies = 3" in res.output and "so 4" in res.output


def test_overwrite_replaces_an_earlier_calibration_but_no_other_directory(tmp_path: Path) -> None:
    """A calibration directory is pavedyn's (it holds run.json), so --overwrite replaces it; a directory
    of the user's is refused even with --overwrite, its files untouched (exit 2)."""
    out, runner, _ = _calibrate(tmp_path, "--starts", "1", "--max-nfev", "2")
    assert (out / "run.json").is_file()
    args = ["calibrate", str(tmp_path / "two.toml"), "--targets", str(tmp_path / "targets.toml")]
    again = runner.invoke(main, [*args, "--out", str(out), "--starts", "1", "--max-nfev", "2"])
    assert again.exit_code == 2 and "--overwrite" in again.output
    again = runner.invoke(main, [*args, "--out", str(out), "--starts", "1", "--max-nfev", "2", "--overwrite"])
    assert again.exit_code == 0, again.output
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me", encoding="utf-8")
    refused = runner.invoke(
        main, [*args, "--out", str(mine), "--starts", "1", "--max-nfev", "2", "--overwrite"]
    )
    assert refused.exit_code == 2, refused.output
    assert (mine / "notes.txt").read_text(encoding="utf-8") == "keep me"
