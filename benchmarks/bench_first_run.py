"""Issue 5, item 1: ``pavedyn run paper`` end to end, first with empty compile caches, then warm.

Each run is a fresh process. The caches are redirected to an empty temporary directory
(``NUMBA_CACHE_DIR`` for numba's, ``PAVEDYN_CACHE_DIR`` for the generated kernels), so the first run
compiles everything it needs and the second reuses what the first stored; the caches of the checkout
and of the user are not touched.

    .venv/bin/python benchmarks/bench_first_run.py [--repeat 2]
    .venv/bin/python benchmarks/bench_first_run.py --quick     # one speed: checks the script runs
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import paper_case

QUICK_CASE = """\
[vehicle]
preset = "tatra815-identified"
[slab]
preset = "paper"
[foundation]
preset = "paper"
[study]
preset = "paper"
speeds_kmh = [60.0]
[output]
figures = false
"""


def run(env: dict[str, str], out: Path, case: str = "paper") -> float:
    cmd = [sys.executable, "-m", "pavedyn", "run", case, "--out", str(out), "--quiet"]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2, help="warm runs (the best is printed)")
    ap.add_argument("--quick", action="store_true", help="the paper's case at one speed (the tests run this)")
    args = ap.parse_args()
    print("machine:", paper_case.machine())
    with tempfile.TemporaryDirectory() as tmp:
        case = "paper"
        if args.quick:  # the bundled case with one speed, no figures: what the script does, in seconds
            case = f"{tmp}/paper-quick.toml"
            Path(case).write_text(QUICK_CASE, encoding="utf-8")
            args.repeat = 1
        env = dict(os.environ, NUMBA_CACHE_DIR=f"{tmp}/numba", PAVEDYN_CACHE_DIR=f"{tmp}/pavedyn")
        first = run(env, Path(tmp) / "run-cold", case)
        print(f"pavedyn run {Path(case).stem}, empty caches (compiles): {first:6.2f} s wall")
        warm = min(run(env, Path(tmp) / f"run-warm-{i}", case) for i in range(args.repeat))
        print(f"pavedyn run {Path(case).stem}, warm caches          : {warm:6.2f} s wall")


if __name__ == "__main__":
    main()
