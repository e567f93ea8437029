"""The command line: init, presets, run (outputs, --overwrite, --jobs, divergence, interruption)."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from conftest import case_text
from pavedyn.cli import main
from pavedyn.io.case import presets

# A quarter car on a short slab, 2 variants × 3 speeds, coarse step: a run takes well under a second.
TINY = case_text(
    speeds_kmh=(40.0, 80.0, 120.0),
    dt=5e-4,
    lx=3.0,
    variants=[("rest", None), ("up", [0.01, 0.0])],
    extra="[output]\nfigures = false\n",
)

# Forces near the largest float on a small slab: the statistics of the passage overflow.
DIVERGING = """
[vehicle]
model = "moving_force"
forces_N = [1.7e308]
offsets_m = [0.0]

[slab]
preset = "paper"
lx = 0.5
ly = 0.5
y_track = 0.25

[foundation]
preset = "paper"

[study]
speeds_kmh = [50.0, 80.0]
dt = 1e-4
"""


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.toml"
    path.write_text(TINY, encoding="utf-8")
    return path


def _siblings(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_presets_lists_every_preset_with_its_source() -> None:
    r = CliRunner().invoke(main, ["presets"])
    assert r.exit_code == 0
    for (section, name), p in presets().items():
        assert f"[{section}] {name}: {p.description}" in r.stdout
        if p.source:
            assert p.source in r.stdout
    assert "bundled cases: paper" in r.stdout


@pytest.mark.parametrize(
    "names",
    [[], *[[n] for _, n in presets()], ["vehicle.tatra815-static", "study.rest"]],
    ids=lambda n: "+".join(n) or "default",
)
def test_init_writes_a_case_that_validates(tmp_path: Path, names: list[str]) -> None:
    path = tmp_path / "case.toml"
    args = ["init", *[a for n in names for a in ("--preset", n)], str(path)]
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 0, r.output
    text = path.read_text(encoding="utf-8")
    assert text.startswith("# pavedyn case file")
    assert "docs/case-files.md" in text
    r = CliRunner().invoke(main, ["validate", str(path)])
    assert r.exit_code == 0, r.output


def test_init_comments_every_key_so_overriding_is_uncommenting(tmp_path: Path) -> None:
    path = tmp_path / "case.toml"
    CliRunner().invoke(main, ["init", str(path)])
    text = path.read_text(encoding="utf-8")
    for key in ("m1", "k1", "friction_law", "lx", "nu", "y_track", "K", "speeds_kmh", "output_dt", "figures"):
        assert f"\n# {key} = " in text, key
    edited = text.replace("# nu = 0.2 ", "nu = 0.3 ")
    path.write_text(edited, encoding="utf-8")
    from pavedyn.io.case import load_case

    assert load_case(path).model.slab.nu == 0.3


def test_init_keeps_an_existing_file(tmp_path: Path) -> None:
    path = tmp_path / "case.toml"
    path.write_text("mine", encoding="utf-8")
    r = CliRunner().invoke(main, ["init", str(path)])
    assert r.exit_code == 2
    assert "--overwrite" in r.stderr
    assert path.read_text(encoding="utf-8") == "mine"


def test_init_unknown_preset(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["init", "--preset", "lorry", str(tmp_path / "c.toml")])
    assert r.exit_code == 2
    assert "--preset 'lorry'" in r.stderr and "tatra815-assumed" in r.stderr
    assert _siblings(tmp_path) == []


def test_validate_reports_the_stability_limit(tiny: Path) -> None:
    r = CliRunner().invoke(main, ["validate", str(tiny)])
    assert r.exit_code == 0
    assert "2 variants × 3 speeds" in r.stdout and "stability limit" in r.stdout


def test_run_writes_every_output(tiny: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["run", str(tiny), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert _siblings(out) == ["case.resolved.toml", "histories.nc", "report.html", "run.json", "summary.csv"]
    assert "6 passages" in r.stdout
    # the resolved case reproduces the run
    again = tmp_path / "again"
    r = CliRunner().invoke(main, ["run", str(out / "case.resolved.toml"), "--out", str(again), "-q"])
    assert r.exit_code == 0, r.output
    assert (again / "summary.csv").read_bytes() == (out / "summary.csv").read_bytes()
    assert r.stdout == ""  # --quiet, and no progress bar when stderr is not a terminal
    assert r.stderr == ""


def test_jobs_give_a_byte_identical_summary(tiny: Path, tmp_path: Path) -> None:
    for jobs in ("1", "2"):
        r = CliRunner().invoke(main, ["run", str(tiny), "--out", str(tmp_path / jobs), "--jobs", jobs, "-q"])
        assert r.exit_code == 0, r.output
    assert (tmp_path / "1" / "summary.csv").read_bytes() == (tmp_path / "2" / "summary.csv").read_bytes()


def test_overwrite_replaces_a_previous_result(tiny: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["run", str(tiny), "--out", str(out), "-q"])
    assert r.exit_code == 0, r.output
    (out / "old.txt").write_text("old")  # a file of the previous result (e.g. of an older version)
    r = CliRunner().invoke(main, ["run", str(tiny), "--out", str(out), "--overwrite", "-q"])
    assert r.exit_code == 0, r.output
    assert "old.txt" not in _siblings(out) and "summary.csv" in _siblings(out)
    assert _siblings(tmp_path) == ["out", "tiny.toml"]  # no temporary sibling left


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_diverging_passage_stops_the_run_and_publishes_nothing(tmp_path: Path, jobs: str) -> None:
    case = tmp_path / "div.toml"
    case.write_text(DIVERGING, encoding="utf-8")
    r = CliRunner().invoke(main, ["run", str(case), "--out", str(tmp_path / "out"), "--jobs", jobs, "-q"])
    assert r.exit_code == 1, r.output
    assert "variant 'rest'" in r.stderr and "km/h" in r.stderr
    assert "Traceback" not in r.output
    assert _siblings(tmp_path) == ["div.toml"]


def test_non_finite_state_names_speed_and_variant(
    tiny: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The kernel's non-finite flag (a state gone NaN) stops the run like an overflow."""
    import dataclasses

    from pavedyn import integrators

    real = integrators.integrate_rk4

    def nan_at_80(system, speed, r0, dt, **options):  # type: ignore[no-untyped-def]
        raw = real(system, speed, r0, dt, **options)
        if abs(speed * 3.6 - 80.0) > 1e-9:
            return raw
        w = raw.w.copy()
        w[10:] = float("nan")
        return dataclasses.replace(raw, w=w, failed_at=10, stats=None)

    monkeypatch.setattr(integrators, "integrate_rk4", nan_at_80)
    r = CliRunner().invoke(main, ["run", str(tiny), "--out", str(tmp_path / "out"), "-q"])
    assert r.exit_code == 1
    assert "diverged" in r.stderr and "variant 'rest'" in r.stderr and "80 km/h" in r.stderr
    assert _siblings(tmp_path) == ["tiny.toml"]


def test_interrupted_run_leaves_no_half_result(
    tiny: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from pavedyn.io import output

    def interrupted(*args: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(output, "write_histories", interrupted)
    r = CliRunner().invoke(main, ["run", str(tiny), "--out", str(tmp_path / "out"), "-q"])
    assert r.exit_code == 130
    assert "interrupted" in r.stderr
    assert _siblings(tmp_path) == ["tiny.toml"]


def test_unexpected_error_is_one_line_without_traceback(
    tiny: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from pavedyn.io import output

    def broken(*args: object) -> None:
        raise RuntimeError("disk gremlin")

    monkeypatch.setattr(output, "write_histories", broken)
    r = CliRunner().invoke(main, ["run", str(tiny), "--out", str(tmp_path / "out"), "-q"])
    assert r.exit_code == 1
    assert "internal error" in r.stderr and "disk gremlin" in r.stderr
    assert "Traceback" not in r.output
    assert _siblings(tmp_path) == ["tiny.toml"]


def test_progress_bar_only_on_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    from pavedyn.cli import _progress

    with _progress(4, quiet=False) as p:
        assert p is None  # pytest's stderr is not a terminal
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    with _progress(4, quiet=True) as p:
        assert p is None
    with _progress(4, quiet=False) as p:
        assert p is not None
        p(2, 4)


def test_an_error_after_a_signal_is_an_interruption(
    tiny: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A SIGINT whose KeyboardInterrupt is raised inside compiled code can come out as another
    exception (numba's dispatcher: "SystemError: ... returned a result with an exception set", seen in
    tests/test_interrupt.py under load): once a signal was received, the run ends as interrupted, 130."""
    import signal as signals

    from pavedyn import cli, integrators

    def interrupted_inside(*args, **kwargs):  # type: ignore[no-untyped-def]
        cli._interrupts.received = signals.SIGINT  # what the handler records
        raise SystemError("CPUDispatcher(...) returned a result with an exception set")

    monkeypatch.setattr(integrators, "integrate_rk4", interrupted_inside)
    r = CliRunner().invoke(main, ["run", str(tiny), "--out", str(tmp_path / "out"), "-q"])
    assert r.exit_code == 130, r.output
    assert "interrupted" in r.stderr and "internal error" not in r.stderr
    assert _siblings(tmp_path) == ["tiny.toml"]
