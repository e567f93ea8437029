"""Issue 13, point 9: a road profile adds at most 20 % to a passage's cost.

The paper's passage (Tatra 815, one-term slab, RK4, dt = 1e-4 s) at 60 km/h, variant a, on the flat road
and on an ISO 8608 class C profile (enveloped over 0.25 m), both in the same run, each kernel compiled
(or loaded) before it is timed; best of ``--repeat`` wall and CPU times of ``integrate_rk4``.

    .venv/bin/python benchmarks/bench_surface.py
    .venv/bin/python benchmarks/bench_surface.py --quick    # once each: checks the script runs
"""

from __future__ import annotations

from dataclasses import replace

import paper_case
from _timing import arguments, best_of

from pavedyn.integrators import integrate_rk4
from pavedyn.profiles import iso8608
from pavedyn.profiles.surface import RoadSurface

TARGET = 1.20
"""Issue 13's bound on the cost of a passage with a profile, relative to the flat road's."""


def main() -> None:
    args = arguments(__doc__, "once each (the tests run this)", 7)
    repeat = 1 if args.quick else args.repeat
    flat = paper_case.system()
    profile = iso8608.generate(iso8608.ISO8608.of_class("C"), 18.0, 0.02, seed=1, x_start=-6.0)
    rough = replace(flat, surface=RoadSurface(profile))
    v = 60.0 / 3.6
    r0 = paper_case.VARIANTS["a"]

    def run(system):  # type: ignore[no-untyped-def]
        return lambda: integrate_rk4(system, v, r0, paper_case.DT)

    for system in (flat, rough):  # compile or load both kernels, and build the surface tables
        run(system)()
    results = {}
    for name, system in (("flat road", flat), ("class C profile", rough)):
        wall, cpu = best_of(run(system), repeat)
        results[name] = wall
        print(f"{name}: best of {repeat}: {wall * 1e3:.2f} ms wall, {cpu * 1e3:.2f} ms CPU")
    ratio = results["class C profile"] / results["flat road"]
    verdict = "" if args.quick else f" (target ≤ {TARGET:.2f}: {'met' if ratio <= TARGET else 'MISSED'})"
    print(f"profile / flat: {ratio:.3f}x{verdict}")


if __name__ == "__main__":
    main()
