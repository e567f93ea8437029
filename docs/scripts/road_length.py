"""How much a road passage depends on the slabs beyond the vehicle (docs/road.md, "The road's length").

The bundled ``road`` case (five dowelled slabs, the identified Tatra 815 on tyre patches, modal, dt = 1 ms)
against the same road with one slab more, over the stretch where both carry the vehicle on the same
slabs: until the first axle leaves slab ``--until`` (so every wheel is on slabs 1 to ``--until``). The
largest difference of each axle's tyre force over that stretch, relative to that axle's range there,
and of the deflection under the wheels, relative to its largest value; at the paper's ω_b and at a
larger ``--omega-b``, or with a damping ratio ``--zeta`` of every mode (``[slab] zeta``, on top of the
paper's ω_b).

    .venv/bin/python docs/scripts/road_length.py
    .venv/bin/python docs/scripts/road_length.py --zeta 0.02
"""

from __future__ import annotations

import argparse

import numpy as np

from pavedyn.io.case import Case, load_case
from pavedyn.study import run_passage


def road(slabs: int, omega_b: float | None, zeta: float | None = None) -> Case:
    """The bundled road with ``slabs`` slabs (and ω_b, ζ if given)."""
    values = {"road.slabs": slabs, "slab.omega_b": omega_b, "slab.zeta": zeta}
    return load_case("road").with_values({k: v for k, v in values.items() if v is not None})


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--slabs", type=int, default=5)
    ap.add_argument("--until", type=int, default=3, help="the last slab the first axle is on")
    ap.add_argument("--speeds", type=float, nargs="+", default=[30.0, 80.0, 130.0])
    ap.add_argument("--omega-b", type=float, nargs="+", default=[0.1, 20.0])
    ap.add_argument(
        "--zeta", type=float, default=None, help="[slab] zeta of every slab (default: the case's, 0)"
    )
    args = ap.parse_args()
    print(
        "| ω_b [rad/s] | ζ | km/h | variant | tyre force, axles 3/4/5 [% of range] "
        "| deflection under the wheels [% of max] |"
    )
    print("|---|---|---|---|---|---|")
    for omega_b in args.omega_b:
        cases = [road(n, omega_b, args.zeta) for n in (args.slabs, args.slabs + 1)]
        systems = [c.system() for c in cases]
        spec = cases[0].study()
        basis = systems[0].basis
        x_end = basis.road.slabs[0].plate.lx * args.until + sum(basis.road.gaps[: args.until - 1])
        for kmh in args.speeds:
            for variant in spec.variants:
                res = [run_passage(s, c.study(), variant, kmh) for s, c in zip(systems, cases, strict=True)]
                n = min(r.t.size for r in res)
                keep = res[0].x_front[:n] < x_end
                F = [r.F[:n][keep] for r in res]
                ww = [r.w_wheel[:n][keep] for r in res]
                rng = F[0].max(0) - F[0].min(0)
                dF = np.abs(F[0] - F[1]).max(0) / rng
                dw = np.abs(ww[0] - ww[1]).max() / np.abs(ww[0]).max()
                print(
                    f"| {omega_b:g} | {args.zeta or 0.0:g} | {kmh:g} | {variant.name} | "
                    + " / ".join(f"{100 * d:.1f}" for d in dF)
                    + f" | {100 * dw:.1f} |"
                )


if __name__ == "__main__":
    main()
