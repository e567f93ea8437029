"""The timing scaffold the benchmark scripts share: their command line and the best of repeated calls."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import paper_case


def arguments(doc: str, quick_help: str, repeat: int) -> argparse.Namespace:
    """The options ``--quick`` (``quick_help``: what it shrinks to) and ``--repeat`` (default ``repeat``)
    of a script whose docstring is ``doc``, parsed; prints the machine line the figures come from."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=quick_help)
    ap.add_argument("--repeat", type=int, default=repeat)
    args = ap.parse_args()
    print("machine:", paper_case.machine())
    return args


def best_of(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """Best wall and CPU time [s] of ``repeat`` calls of ``fn``."""
    wall, cpu = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return min(wall), min(cpu)
