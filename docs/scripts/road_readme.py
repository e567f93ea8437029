"""The numbers of the README's road section: the paper's isolated slab against the jointed road, and the
LTE against the dimensionless joint stiffness k/(K·ℓ) beside Crovetti's fit.

    python docs/scripts/road_readme.py

The bundled cases as they are (tyre patches, [16, 10] functions per slab, the modal integrator), the
lorry from its static equilibrium (a variant named "a" with no ``r0``, not the paper's variant a with its
initial displacements) at four speeds; the static LTE table needs no passage. Prints Markdown tables; nothing is written.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pavedyn.io.case import Case, load_case
from pavedyn.slab.loads import Load
from pavedyn.slab.road import RoadSlab, lte_curve
from pavedyn.slab.westergaard import crovetti_lte

SPEEDS = [30.0, 60.0, 90.0, 120.0]
K_OVER_KL = [0.1, 0.3, 1.0, 3.0, 10.0, 30.0]


def _cases() -> tuple[Case, Case]:
    common: dict[str, object] = {"study.speeds_kmh": SPEEDS, "study.variants": [{"name": "a"}]}
    isolated = load_case("paper-free").with_values(
        common | {"output.stresses": False, "output.quasi_static": False}
    )
    road = load_case("road").with_values(common)
    return isolated, road


def _row(label: str, values: list[float], fmt: str = "{:.3f}") -> str:
    return f"| {label} | " + " | ".join(fmt.format(v) for v in values) + " |"


def comparison() -> None:
    isolated, road = _cases()
    t0 = time.perf_counter()
    a = isolated.run().summary()
    b = road.run().summary()
    print(f"<!-- {len(a) + len(b)} passages in {time.perf_counter() - t0:.0f} s -->\n")
    print("| | " + " | ".join(f"{v:g} km/h" for v in SPEEDS) + " |")
    print("|---|" + "---|" * len(SPEEDS))
    print(_row("isolated 6 m slab: w max under the wheels [mm]", list(a["w_wheel_max_mm"])))
    n_slabs = sum(c.startswith("w_wheel_max_mm_s") for c in b.columns)
    for s in range(1, n_slabs + 1):
        print(_row(f"road, slab {s}: w max under the wheels [mm]", list(b[f"w_wheel_max_mm_s{s}"])))
    for axle in (3, 4, 5):
        print(_row(f"isolated: ΔF{axle} [kN]", list(a[f"dF{axle}_kN"]), "{:.2f}"))
        print(_row(f"road: ΔF{axle} [kN]", list(b[f"dF{axle}_kN"]), "{:.2f}"))
    n_joints = sum(c.startswith("lte_j") for c in b.columns)
    for j in range(1, n_joints + 1):
        print(_row(f"road, joint {j}: LTE", list(b[f"lte_j{j}"])))
    for j in range(1, n_joints + 1):
        print(
            _row(f"road, joint {j}: largest dowel force [kN]", list(b[f"dowel_force_max_kN_j{j}"]), "{:.2f}")
        )
    print()


def lte_table() -> None:
    """The static LTE against k/(Kℓ) on two slabs of the bundled road (no passage)."""
    road = load_case("road")
    built = road.system().basis
    slab: RoadSlab = built.road.slabs[0]  # type: ignore[attr-defined]
    y = float(road.model.slab.y_track)  # type: ignore[arg-type]
    G = road.system().vehicle.G
    patch = road.system().contact_patch
    x_end = slab.plate.lx - 1e-9
    if patch is None:
        load = Load(float(G.max()), x_end, y)
    else:
        load = Load(float(G.max()), x_end - 0.5 * patch[0], y, patch[0], patch[1])
    static = lte_curve(slab, K_OVER_KL, y, load=load)
    print("| k/(Kℓ) | static LTE, heaviest axle at the face | Crovetti |")
    print("|---|---|---|")
    for r, v in zip(K_OVER_KL, static, strict=True):
        print(f"| {r:g} | {v:.3f} | {crovetti_lte(r):.3f} |")
    print()


def main() -> None:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0]).parse_args()
    np.set_printoptions(precision=4)
    lte_table()
    comparison()


if __name__ == "__main__":
    main()
