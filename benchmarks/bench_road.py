"""Issue 12, point 9: the bundled ``road`` study's time, and the cost of a passage against the slabs.

Runs the bundled case ``road`` as ``pavedyn run road`` would (5 slabs of [16, 10] functions, 800 road
modes, patch contact, the modal integrator, 2 variants × 26 speeds, no stresses, one process) in the
whole road's modes and in the active window (``[road] window = m``, docs/road.md), each with its
kernels compiled beforehand, and reports the time of building the system. Then one passage at 60 km/h
as a study runs it (``run_passage`` without histories: every output of the summary, the road's columns
and the space–time map) on roads of 1, 2, 5 and 10 such slabs, in the whole road's modes (a step costs
O(slabs), a passage O(slabs²)) and in the active window (a step costs O(window), a passage O(slabs)).

CPU times of this process (``time.process_time``); run it on one core's threads, e.g.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_road.py
    .venv/bin/python benchmarks/bench_road.py --quick       # [6, 4] functions, one speed: runs the script
    .venv/bin/python benchmarks/bench_road.py --no-study    # only the cost against the slabs
    .venv/bin/python benchmarks/bench_road.py --margin 1 2  # the windows timed (default: 1 and 2)
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import paper_case

from pavedyn.io.case import Case, load_case
from pavedyn.study import run_passage, run_study


def road_case(slabs: int, modes: list[int] | None = None, speeds: list[float] | None = None) -> Case:
    """The bundled road with ``slabs`` slabs (and ``modes``, ``speeds`` if given)."""
    values = {"road.slabs": slabs, "slab.modes": modes, "study.speeds_kmh": speeds}
    return load_case("road").with_values({k: v for k, v in values.items() if v is not None})


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="[6, 4] functions, one speed")
    ap.add_argument("--no-slabs", action="store_true", help="skip the cost against the number of slabs")
    ap.add_argument("--no-study", action="store_true", help="skip the bundled study (only the slabs' cost)")
    ap.add_argument("--margin", type=int, nargs="+", default=[1, 2], help="the active windows' margins")
    ap.add_argument("--slabs", type=int, nargs="+", default=[1, 2, 5, 10])
    args = ap.parse_args()
    print("machine:", paper_case.machine())
    modes = [6, 4] if args.quick else None
    speeds = [60.0] if args.quick else None
    if not args.no_study:
        study(modes, speeds, args.margin)
    if not args.no_slabs:
        slabs_cost(modes, args.margin, args.slabs)


def study(modes: list[int] | None, speeds: list[float] | None, margins: list[int]) -> None:
    """The bundled road study in one process, whole road and each window; the system built once (its
    build timed), the kernels of every passage loaded by a first run of the study at one speed."""
    case = road_case(5, modes, speeds)
    c0 = time.process_time()
    system = case.system()
    spec = case.study()
    run_passage(system, replace(spec, speeds_kmh=(60.0,)), spec.variants[0], 60.0, histories=False)
    build = time.process_time() - c0
    print(f"road study: {system.n_modes} modes; system built and a first passage in {build:.1f} s CPU")
    for m in (None, *margins):
        sp = replace(spec, window=m)
        run_study(system, replace(sp, speeds_kmh=(5.0, 60.0)), step_checked=True)  # every window's kernel
        c0, p0 = time.perf_counter(), time.process_time()
        result = run_study(system, sp, step_checked=True)
        wall, cpu = time.perf_counter() - c0, time.process_time() - p0
        n = len(result.passages)
        steps = sum(int(p.summary.get("steps", 0)) for p in result.passages)
        label = "whole road" if m is None else f"window m = {m}"
        print(
            f"road study, {label}: {n} passages in {wall:.1f} s wall, {cpu:.1f} s CPU (one process; "
            f"{steps:,} steps, {1e6 * cpu / max(steps, 1):.1f} µs per step); target ≤ 30 s",
            flush=True,
        )


def slabs_cost(modes: list[int] | None, margins: list[int], slab_counts: list[int]) -> None:
    """One passage at 60 km/h, variant a, as a study runs it (``run_passage(histories=False)``), on roads
    of ``slab_counts`` slabs, whole road and each window: the build (a fresh system: its eigenproblem
    and tables, and what the first passage builds: the windows, their maps, the static LTEs; the
    kernels compiled or loaded beforehand on another system, not counted: the first passage's CPU time
    less a passage's), the passage's CPU time (the least of the next three on the system), its steps,
    µs per step and s per passage per slab."""
    print(
        "\nslabs  modes  steps | how           | build [s]  passage [s]  µs/step  passage/slabs [s]",
        flush=True,
    )
    for slabs in slab_counts:
        for m in (None, *margins):
            warm = road_case(slabs, modes, [60.0])
            spec = replace(warm.study(), window=m)
            run_passage(warm.system(), spec, spec.variants[0], 60.0, histories=False)  # compile / load
            c = road_case(slabs, modes, [60.0])
            c0 = time.process_time()
            s = c.system()
            run_passage(s, spec, spec.variants[0], 60.0, histories=False)
            first = time.process_time() - c0
            times = []
            for _ in range(3):  # the least of three: the machine is shared
                p0 = time.process_time()
                r = run_passage(s, spec, spec.variants[0], 60.0, histories=False)
                times.append(time.process_time() - p0)
            cpu = min(times)
            steps = int(r.summary["steps"])
            how = "whole road" if m is None else f"window m = {m}"
            print(
                f"{slabs:5d}  {s.n_modes:5d}  {steps:5d} | {how:13s} | {first - cpu:9.2f}  {cpu:11.3f}  "
                f"{1e6 * cpu / steps:7.1f}  {cpu / slabs:17.4f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
