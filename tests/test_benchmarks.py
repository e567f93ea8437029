"""Every benchmark script runs, in its tiny ``--quick`` mode (as scikit-fem runs its examples).

The scripts print figures rather than assert them (the machine's speed drifts); what a test can hold
them to is that each one still runs against the current code and prints what it says it measures.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
SCRIPTS = sorted(p.name for p in BENCHMARKS.glob("bench_*.py"))


def test_every_benchmark_script_is_listed() -> None:
    """A new script is picked up by the glob; this fails if the folder moved or was emptied."""
    assert {"bench_study.py", "bench_modal.py", "bench_jobs.py", "bench_first_run.py"} <= set(SCRIPTS)


@pytest.mark.parametrize("script", SCRIPTS)
def test_benchmark_runs_in_quick_mode(script: str) -> None:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(BENCHMARKS), os.environ.get("PYTHONPATH", "")]))
    r = subprocess.run(
        [sys.executable, script, "--quick"],
        cwd=BENCHMARKS,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, f"{script} --quick failed:\n{r.stdout}\n{r.stderr}"
    lines = r.stdout.splitlines()
    assert lines and lines[0].startswith("machine:"), r.stdout
    # Each prints at least one measured figure: a time in s or µs, or a speed-up such as "642x".
    figure = re.compile(r"\d+(\.\d+)?(e[-+]?\d+)?\s*(s|µs)\b|\d(\.\d+)?x\b")
    assert any(figure.search(ln) for ln in lines[1:]), r.stdout
