"""Issue 13, point 9: the IRI of a 10 km profile at 25 mm spacing (400 001 stations) in under 0.5 s.

Times :func:`pavedyn.profiles.iri` on an ISO 8608 class C profile, best of ``--repeat`` after a first
call (printed separately), wall and CPU time;
also the generation of the profile and, for reference, ASTM E1926's recursion written as a Python loop
over the first 20 000 intervals (extrapolated to the whole profile).

    .venv/bin/python benchmarks/bench_iri.py
    .venv/bin/python benchmarks/bench_iri.py --quick    # 1 km, once: checks the script runs
"""

from __future__ import annotations

import time

import numpy as np
from _timing import arguments, best_of

from pavedyn.profiles import iri, iso8608
from pavedyn.profiles.roughness import transition

TARGET_S = 0.5
"""Issue 13's target for the 10 km profile [s]."""


def main() -> None:
    args = arguments(__doc__, "1 km, once (the tests run this)", 5)
    length, dx = (1000.0, 0.025) if args.quick else (10_000.0, 0.025)
    repeat = 1 if args.quick else args.repeat
    spectrum = iso8608.ISO8608.of_class("C")

    w0 = time.perf_counter()
    p = iso8608.generate(spectrum, length, dx, seed=1)
    took = time.perf_counter() - w0
    print(f"generate ISO 8608 class C, {length / 1000:g} km at {dx * 1000:g} mm: {took:.3f} s")
    x, z = p.stations, p.elevations[0]

    w0 = time.perf_counter()
    result = iri(x, z, segment=100.0)
    print(f"first call: {time.perf_counter() - w0:.3f} s")
    wall, cpu = best_of(lambda: iri(x, z, segment=100.0), repeat)
    verdict = "" if args.quick else f" (target < {TARGET_S:g} s: {'met' if wall < TARGET_S else 'MISSED'})"
    print(
        f"IRI of {x.size} stations ({length / 1000:g} km), best of {repeat}: {wall:.4f} s wall, "
        f"{cpu:.4f} s CPU{verdict}; IRI {result.iri_m_per_km:.3f} m/km"
    )

    # The recursion as ASTM E1926 writes it, for scale.
    st, pr = transition(dx)
    k = round(0.25 / dx)
    slope = (z[k:] - z[:-k]) / (k * dx)
    steps = min(20_000, slope.size)
    state = np.zeros(4)
    w0 = time.perf_counter()
    for u in slope[:steps]:
        state = st @ state + pr * u
    loop = (time.perf_counter() - w0) * slope.size / steps
    print(f"the same recursion as a Python loop (extrapolated from {steps} steps): {loop:.2f} s")


if __name__ == "__main__":
    main()
