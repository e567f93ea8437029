"""Issue 10, point 15: how long the command line takes, end to end, beside `python -c "import numpy"`.

Each command runs as a fresh process, best of ``--repeat``; shown are its wall time and its CPU time
(user + system of the process and its children: on a loaded machine the wall time mostly measures the
other processes, the CPU time what the command costs). ``pavedyn run paper`` runs once before it is
timed, so that numba's cache is warm; its run.json then tells where the time of the best run went.

    .venv/bin/python benchmarks/bench_startup.py            # best of 5
    .venv/bin/python benchmarks/bench_startup.py --quick    # once each, and a two-speed case to run
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import paper_case

BIN = Path(sys.executable).parent
PAVEDYN = str(BIN / "pavedyn")

# --quick: the paper's vehicle and slab at two speeds (the run's fixed costs: imports, files, figures).
QUICK_CASE = """
[vehicle]
preset = "tatra815-identified"

[slab]
preset = "paper"

[foundation]
preset = "paper"

[study]
preset = "paper"
speeds_kmh = [60.0, 100.0]
"""


def timed(cmd: list[str], cwd: Path) -> tuple[float, float]:
    """(wall, CPU) seconds of one run of ``cmd``; fails loudly if the command fails."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def best(cmd: list[str], cwd: Path, repeat: int) -> tuple[float, float]:
    runs = [timed(cmd, cwd) for _ in range(repeat)]
    return min(w for w, _ in runs), min(c for _, c in runs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5, help="runs of each command; the best is shown")
    ap.add_argument("--quick", action="store_true", help="once each; `run` on a two-speed case")
    args = ap.parse_args()
    repeat = 1 if args.quick else args.repeat
    with tempfile.TemporaryDirectory(prefix="bench-startup-") as folder:
        cwd = Path(folder)
        case = "paper"
        if args.quick:
            (cwd / "quick.toml").write_text(QUICK_CASE, encoding="utf-8")
            case = "quick.toml"
        run = [PAVEDYN, "run", case, "--out", "out", "--overwrite", "-q"]
        timed(run, cwd)  # numba's cache, and the files' first writing
        rows = [
            ('python -c "import numpy"', [sys.executable, "-c", "import numpy"]),
            ("pavedyn --help", [PAVEDYN, "--help"]),
            ("pavedyn presets", [PAVEDYN, "presets"]),
            ("pavedyn validate paper", [PAVEDYN, "validate", "paper"]),
            (f"pavedyn run {case} (warm)", run),
        ]
        print("machine:", paper_case.machine())
        print(f"best of {repeat}; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
        print(f"{'command':34} {'wall':>9} {'CPU':>9}")
        for label, cmd in rows:
            wall, cpu = best(cmd, cwd, repeat)
            print(f"{label:34} {wall:7.3f} s {cpu:7.3f} s")
        meta = json.loads((cwd / "out" / "run.json").read_text(encoding="utf-8"))
        t = meta["timings_s"]
        parts = ", ".join(f"{k} {v:.3f}" for k, v in meta.get("write_s", {}).items())
        print(
            f"last run, inside the process [s]: setup {t['setup']:.3f}, compute {t['compute']:.3f}, "
            f"write {t['write']:.3f} ({parts}); the rest of the wall time is the start (imports)"
        )


if __name__ == "__main__":
    main()
