"""The numbers of the README's faulting paragraph: the paper's lorry over three slabs of the bundled road
with every joint faulted 3 mm (the leave slab lower) against the same road without faults.

    python docs/scripts/fault_readme.py

The bundled `road` case cut to three slabs, with stresses, at four speeds, the lorry from rest (a variant
named "a" without r0, not the paper's variant a). Prints a Markdown
table; nothing is written.
"""

from __future__ import annotations

import copy
import time

from pavedyn.io.case import Case, load_case

SPEEDS = [30.0, 60.0, 90.0, 120.0]
FAULT_M = 0.003


def _case(fault_m: float) -> Case:
    base = load_case("road")
    joints = copy.deepcopy(base.resolved["road"]["joints"])
    joints["fault_m"] = fault_m
    return base.with_values(
        {
            "road.slabs": 3,
            "road.joints": joints,
            "output.stresses": True,
            "study.speeds_kmh": SPEEDS,
            "study.variants": [{"name": "a"}],
        }
    )


def _row(label: str, values: list[float], fmt: str = "{:.3f}") -> str:
    return f"| {label} | " + " | ".join(fmt.format(v) for v in values) + " |"


def main() -> None:
    t0 = time.perf_counter()
    flat, faulted = (_case(f).run().summary() for f in (0.0, FAULT_M))
    print(f"<!-- {len(flat) + len(faulted)} passages in {time.perf_counter() - t0:.0f} s -->\n")
    print("| | " + " | ".join(f"{v:g} km/h" for v in SPEEDS) + " |")
    print("|---|" + "---|" * len(SPEEDS))
    for axle in (3, 4, 5):
        print(_row(f"ΔF{axle} [kN], no fault", list(flat[f"dF{axle}_kN"]), "{:.2f}"))
        print(_row(f"ΔF{axle} [kN], 3 mm faults", list(faulted[f"dF{axle}_kN"]), "{:.2f}"))
    for name, label in (("w_wheel_max_mm", "w max under the wheels [mm]"), ("sigma_max_MPa", "σ max [MPa]")):
        print(_row(f"{label}, no fault", list(flat[name])))
        print(_row(f"{label}, 3 mm faults", list(faulted[name])))
    for s in (1, 2, 3):
        col = f"sigma_max_MPa_s{s}"
        print(_row(f"slab {s}: σ max [MPa], no fault", list(flat[col])))
        print(_row(f"slab {s}: σ max [MPa], 3 mm faults", list(faulted[col])))


if __name__ == "__main__":
    main()
