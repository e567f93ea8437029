"""The active window of slabs against the whole road's modes (docs/road.md, "Active window").

The bundled ``road`` case (dowelled [16, 10]-function slabs, the identified Tatra 815 on its tyre
patches, the modal integrator, dt = 1 ms) on roads of ``--slabs`` slabs at 30, 80 and 130 km/h, both
variants: every summary column of the passage integrated in the whole road's modes and in the active
window (``[road] window = margin``), and the largest differences relative to each quantity's range:
the tyre forces (the range of each axle's load over the passage, from the observations every step),
the deflection under each wheel per slab (``w_wheel_max_mm_s<i>``, against its own value) and the
LTEs (``lte_j<i>``, against the value).

    .venv/bin/python docs/scripts/road_window_check.py --slabs 3 5 --margin 1
"""

from __future__ import annotations

import argparse
import copy
import time
import tomllib
from dataclasses import replace

import numpy as np

from pavedyn.io.case import case_from_dict
from pavedyn.io.presets import bundled_cases
from pavedyn.study import _integrate, run_passage


def road_case(slabs: int, modes: list[int] | None = None):  # type: ignore[no-untyped-def]
    data = copy.deepcopy(tomllib.loads(bundled_cases()["road"]))
    data["road"]["slabs"] = slabs
    if modes is not None:
        data["slab"]["modes"] = modes
    return case_from_dict(data, f"road-{slabs}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--slabs", type=int, nargs="+", default=[3, 5])
    ap.add_argument("--margin", type=int, default=1)
    ap.add_argument("--speeds", type=float, nargs="+", default=[30.0, 80.0, 130.0])
    ap.add_argument("--modes", type=int, nargs=2, default=None)
    args = ap.parse_args()
    for n in args.slabs:
        case = road_case(n, args.modes)
        system, spec = case.system(), case.study()
        win = replace(spec, window=args.margin)
        worst: dict[str, float] = {}
        for variant in spec.variants:
            for kmh in args.speeds:
                cols = {}
                for label, sp in (("whole", spec), ("window", win)):
                    c0 = time.process_time()
                    res = run_passage(system, sp, variant, kmh)
                    raw = _integrate(system, sp, variant, kmh / 3.6, every_step=True)
                    cols[label] = (res.summary, raw, time.process_time() - c0)
                (a, ra, ta), (b, rb, tb) = cols["whole"], cols["window"]
                P_rng = ra.P.max(0) - ra.P.min(0)
                dP = np.abs(ra.P - rb.P).max(0) / P_rng
                dPk = np.abs(ra.stats.P_max - rb.stats.P_max) / P_rng
                dPm = np.abs(ra.stats.P_min - rb.stats.P_min) / P_rng
                rel = {
                    k: abs(float(b[k]) - float(a[k])) / abs(float(a[k]))
                    for k in a
                    if k.startswith(("w_wheel_max_mm_s", "lte_j", "w_max_mm_s", "dF", "P_peak"))
                    and isinstance(a[k], float) and a[k] != 0.0
                }  # fmt: skip
                groups = {
                    "P(t) over the range": float(dP.max()),
                    "P max/min over the range": float(max(dPk.max(), dPm.max())),
                    "w_wheel_max_mm_s*": max(v for k, v in rel.items() if k.startswith("w_wheel_max_mm_s")),
                    "w_max_mm_s*": max(v for k, v in rel.items() if k.startswith("w_max_mm_s")),
                }
                if n > 1:
                    groups["lte_j*"] = max(v for k, v in rel.items() if k.startswith("lte_j"))
                dF = [k for k in rel if k.startswith("dF")]
                if dF:
                    groups["dF*_kN"] = max(rel[k] for k in dF)
                for k, v in groups.items():
                    worst[k] = max(worst.get(k, 0.0), v)
                line = ", ".join(f"{k} {v:.2e}" for k, v in groups.items())
                print(
                    f"{n} slabs, {variant.name}, {kmh:g} km/h (CPU {ta:.1f} s whole, {tb:.1f} s window): "
                    f"{line}"
                )
        print(
            f"{n} slabs, margin {args.margin}, worst: " + ", ".join(f"{k} {v:.2e}" for k, v in worst.items())
        )


if __name__ == "__main__":
    main()
