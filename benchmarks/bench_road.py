"""Issue 12, point 9: the bundled ``road`` study's time, and the cost of a passage against the slabs.

Runs the bundled case ``road`` as ``pavedyn run road`` would (5 slabs of [16, 10] functions, 800 road
modes, patch contact, the modal integrator, 2 variants × 26 speeds, no stresses, one process), once
with its kernel compiled beforehand and the system built (the figure the target is about: ≤ 30 s on
one core), and reports the time of building the system (road eigenproblem, tables). Then the cost of
one passage at 60 km/h on roads of 1, 2, 5 and 10 such slabs, in the whole road's modes (a step costs
O(slabs), a passage O(slabs²)) and in the active window of slabs (``[road] window``, docs/road.md: a
step costs O(window), a passage O(slabs)).

    .venv/bin/python benchmarks/bench_road.py
    .venv/bin/python benchmarks/bench_road.py --quick     # [6, 4] functions, one speed: runs the script
    .venv/bin/python benchmarks/bench_road.py --also 1e-4   # also the study at another dt, same run
    .venv/bin/python benchmarks/bench_road.py --no-study    # only the cost against the slabs
"""

from __future__ import annotations

import argparse
import copy
import time
import tomllib

import numpy as np
import paper_case

from pavedyn.integrators.arrays import slab_arrays
from pavedyn.io.case import case_from_dict
from pavedyn.io.presets import bundled_cases


def road_case(  # type: ignore[no-untyped-def]
    slabs: int, modes: list[int] | None = None, speeds: list[float] | None = None, dt: float | None = None
):
    data = copy.deepcopy(tomllib.loads(bundled_cases()["road"]))
    data["road"]["slabs"] = slabs
    if dt is not None:
        data["study"]["dt"] = dt
    if modes is not None:
        data["slab"]["modes"] = modes
    if speeds is not None:
        data["study"]["speeds_kmh"] = speeds
    return case_from_dict(data, f"road-{slabs}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="[6, 4] functions, one speed")
    ap.add_argument("--also", type=float, help="also time the study at this dt [s]")
    ap.add_argument("--no-slabs", action="store_true", help="skip the cost against the number of slabs")
    ap.add_argument("--no-study", action="store_true", help="skip the bundled study (only the slabs' cost)")
    ap.add_argument("--margin", type=int, default=1, help="the active window's margin [slabs]")
    args = ap.parse_args()
    print("machine:", paper_case.machine())
    modes = [6, 4] if args.quick else None
    speeds = [60.0] if args.quick else None
    if args.no_study:
        slabs_cost(modes, args.margin)
        return

    case = road_case(5, modes, speeds)
    c0 = time.perf_counter()
    system = case.system()
    slab = slab_arrays(system)
    build = time.perf_counter() - c0
    print(
        f"road study: {system.n_modes} modes, {len(system.loaded)} loaded intervals, tables "
        f"{slab.phi_tab.nbytes * 2 / 1e6:.0f} MB; built in {build:.1f} s"
    )
    warm = road_case(5, modes, [60.0])  # compiles (or loads) the kernel of this structure
    warm.run()
    runs = [(case, "the case's")]
    if args.also is not None:
        other = road_case(5, modes, speeds, args.also)
        slab_arrays(other.system())
        runs.append((other, "another"))
    for c, label in runs:
        dt = c.model.study.dt  # type: ignore[attr-defined]
        c0, p0 = time.perf_counter(), time.process_time()
        result = c.run()
        wall, cpu = time.perf_counter() - c0, time.process_time() - p0
        n = len(result.passages)
        steps = sum(int(p.summary.get("steps", 0)) for p in result.passages)
        print(
            f"road study, {label} dt = {dt:g} s: {n} passages in {wall:.1f} s wall, {cpu:.1f} s CPU (one "
            f"process; {steps:,} steps, {1e6 * cpu / max(steps, 1):.1f} µs per step); target ≤ 30 s"
        )
    if args.no_slabs:
        return
    slabs_cost(modes, args.margin)


def slabs_cost(modes: list[int] | None, margin: int) -> None:
    """One passage at 60 km/h (the study's integrator, states every output_dt, no post-processing) on
    roads of 1, 2, 5 and 10 slabs: in the whole road's modes, and in the active window of ``margin``
    slabs (``[road] window``): the build (the road's eigenproblem and tables; for the window the road's
    eigenproblem and the windows' own), the passage's CPU time, its steps and µs per step; and the
    window's passage with its states left in the slabs' coordinates (``slab_states``: O(window) per
    state, where mapping them to the road's modes for the outputs costs O(road)), and with no states
    stored (the integration alone). The kernels are
    compiled (or loaded) by a first passage, not counted."""
    from pavedyn.integrators.passage import integrate_modal
    from pavedyn.integrators.window import integrate_windowed, segment_windows, window

    print(
        "\nslabs  modes  road [m]  steps | whole: build [s]  passage [s]  µs/step | window: largest  "
        "build [s]  passage [s]  µs/step | states in slab coordinates: passage [s]  µs/step | no states: "
        "passage [s]  µs/step"
    )
    for slabs in (1, 2, 5, 10):
        c = road_case(slabs, modes, [60.0])
        spec = c.study()
        kept = {"dt_out": None, "store_q": True, "q_dt_out": spec.output_dt}
        v = 60.0 / 3.6
        c0 = time.process_time()
        s = c.system()
        slab_arrays(s)
        built = time.process_time() - c0
        integrate_modal(s, v, None, spec.dt, **kept)  # compile / load this size's kernel
        p0 = time.process_time()
        r = integrate_modal(s, v, None, spec.dt, **kept)
        cpu = time.process_time() - p0
        steps = int(r.stats.steps) if r.stats is not None else 0
        cw = road_case(slabs, modes, [60.0])
        c0 = time.process_time()
        sw = cw.system()
        _ = sw.basis.vectors  # the whole road's modes: the outputs read the states in them
        wins = np.unique(segment_windows(sw, sw.schedule(v), margin), axis=0)
        for a, b in wins:
            window(sw, int(a), int(b))
        built_w = time.process_time() - c0
        largest = int(max(b - a + 1 for a, b in wins))
        integrate_windowed(sw, v, None, spec.dt, margin=margin, **kept)  # compile / load
        p0 = time.process_time()
        rw = integrate_windowed(sw, v, None, spec.dt, margin=margin, **kept)
        cpu_w = time.process_time() - p0
        p0 = time.process_time()
        integrate_windowed(sw, v, None, spec.dt, margin=margin, slab_states=True, **kept)
        cpu_p = time.process_time() - p0
        integrate_windowed(sw, v, None, spec.dt, margin=margin, dt_out=None)  # its own kernel: no q_out
        p0 = time.process_time()
        integrate_windowed(sw, v, None, spec.dt, margin=margin, dt_out=None)
        cpu_n = time.process_time() - p0
        assert rw.stats is not None and int(rw.stats.steps) == steps
        print(
            f"{slabs:5d}  {s.n_modes:5d}  {s.basis.plate.lx:8.2f}  {steps:5d} | {built:15.1f}  {cpu:11.3f}  "
            f"{1e6 * cpu / steps:7.1f} | {largest:7d}  {built_w:9.1f}  {cpu_w:11.3f}  "
            f"{1e6 * cpu_w / steps:7.1f} | {cpu_p:11.3f}  {1e6 * cpu_p / steps:7.1f} | {cpu_n:11.3f}  "
            f"{1e6 * cpu_n / steps:7.1f}"
        )


if __name__ == "__main__":
    main()
