"""The builder (pavedyn.io.build): a case builds its system, study and stress options once per run,
and the step's stability check runs once (issue 11, point 5)."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

import pavedyn.coupling
import pavedyn.integrators.stability as stability
from pavedyn.cli import main


def _count(monkeypatch: pytest.MonkeyPatch, owner: object, name: str) -> list[int]:
    calls = [0]
    original = getattr(owner, name)

    def counted(*args: object, **kwargs: object) -> object:
        calls[0] += 1
        return original(*args, **kwargs)

    monkeypatch.setattr(owner, name, counted)
    return calls


def test_run_paper_builds_the_system_once(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    # Counted in `pavedyn run paper` (figures off for time): every caller — validation, the size line,
    # the run, the report's case overview — takes the one built system; 4 before the builder.
    systems = _count(monkeypatch, pavedyn.coupling.CoupledSystem, "__post_init__")
    checks = _count(monkeypatch, stability, "slab_eigenvalues")  # once per check_rk4_step
    r = CliRunner().invoke(main, ["run", "paper", "--out", str(tmp_path / "out"), "--no-figures", "-q"])
    assert r.exit_code == 0, r.output
    assert systems[0] == 1
    assert checks[0] == 1


def test_validate_builds_the_system_once(monkeypatch: pytest.MonkeyPatch) -> None:
    systems = _count(monkeypatch, pavedyn.coupling.CoupledSystem, "__post_init__")
    checks = _count(monkeypatch, stability, "slab_eigenvalues")  # once per check_rk4_step
    r = CliRunner().invoke(main, ["validate", "paper"])
    assert r.exit_code == 0, r.output
    assert "stability limit" in r.output
    assert systems[0] == 1
    assert checks[0] == 1
