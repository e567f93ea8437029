"""Issue 5, item 3: the 25×25 paper study (modal integrator) through pavedyn's study layer, in this
process (jobs 1) and through a process pool of ``--jobs`` workers, side by side in one run.

The workers are started once, before the timing, and each loads the kernels from numba's on-disk
cache in its initializer (one tiny passage), so the timed run pays neither process start-up nor
compilation; ``pavedyn.study.run_study`` submits the slowest passages (lowest speeds) first. Prints
wall times, the speed-up, the time of the warm-up and whether the summaries are identical.

    .venv/bin/python benchmarks/bench_jobs.py            # --jobs 2 --modes 25
    .venv/bin/python benchmarks/bench_jobs.py --quick    # 3×3 modes, two speeds: checks the script runs
"""

from __future__ import annotations

import argparse
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import paper_case

import pavedyn
import pavedyn.study


def _case(modes: int) -> pavedyn.Case:
    return pavedyn.load_case("paper").with_values({"slab.modes": [modes, modes], "study.integrator": "modal"})


def _warm(modes: int) -> float:
    """Load (or compile) the kernels of a modal study in this process; returns the time taken [s]."""
    t0 = time.perf_counter()
    _case(modes).with_values({"study.speeds_kmh": [130.0]}).run()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--modes", type=int, default=25)
    ap.add_argument("--quick", action="store_true", help="3×3 modes, two speeds (the tests run this)")
    ap.add_argument(
        "--start-method",
        choices=("fork", "forkserver", "spawn"),
        default=None,
        help="the pool's start method [default: pavedyn's, pavedyn.study.default_start_method]",
    )
    args = ap.parse_args()
    default = getattr(pavedyn.study, "default_start_method", lambda: "fork")  # "fork" before issue 11
    method = args.start_method or default()
    print("machine:", paper_case.machine())
    print("start method:", method)
    case = _case(args.modes)
    if args.quick:
        args.modes = 3
        case = _case(3).with_values({"study.speeds_kmh": [60.0, 120.0]})
    print(f"warm-up in the main process: {_warm(args.modes):.2f} s")

    w0 = time.perf_counter()
    serial = case.run().summary()
    t1 = time.perf_counter() - w0
    print(f"jobs 1: {t1:6.2f} s wall ({len(serial)} passages)")

    s0 = time.perf_counter()
    context = multiprocessing.get_context(method)
    with ProcessPoolExecutor(args.jobs, context, initializer=_warm, initargs=(args.modes,)) as pool:
        # Wait until every worker has run its initializer (the pool starts them lazily).
        list(pool.map(time.sleep, [0.0] * args.jobs))
        list(pool.map(time.sleep, [0.2] * args.jobs))
        start = time.perf_counter() - s0
        w0 = time.perf_counter()
        parallel = case.run(executor=pool).summary()
        tn = time.perf_counter() - w0
    print(f"pool of {args.jobs} started and warm in {start:.2f} s (not timed below)")
    print(f"jobs {args.jobs}: {tn:6.2f} s wall; speed-up {t1 / tn:.2f}x")
    num = serial.select_dtypes("number")
    identical = serial.equals(parallel)
    print(
        "summaries identical:",
        identical,
        "" if identical else f"(largest difference {np.abs(num - parallel[num.columns]).max().max():.1e})",
    )


if __name__ == "__main__":
    main()
