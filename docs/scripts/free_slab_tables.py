"""The numbers of docs/slab.md, "Passages on the free slab: results", and of the README's free-edge table:
the paper's study on the free slab and on the converged sine basis, and the convergence of one passage
in the free-edge basis.

    python docs/scripts/free_slab_tables.py table [ROW ...]     # the table's rows (all by default)
    python docs/scripts/free_slab_tables.py convergence [PART ...]

``table``: the bundled case ``paper-free`` (identified Tatra 815, the paper's speeds 5–130 km/h and
variants a, b, modal integrator, dt = 0.1 ms, output every 1 ms, stresses with ``quasi_static``) with
``slab.edges``, ``slab.modes``, ``slab.contact`` and ``slab.y_track`` set per row; each column is the
largest over the study (w_max_mm, dF3–5_kN, sigma_max_MPa, daf_w, daf_sigma). The rows, by name:

    sine-point-centre   25×25 sine, point contact, centre line
    free-point-centre   free edges 16×10, point contact, centre line
    sine-patch-centre   25×25 sine, patch contact, centre line
    free-patch-centre   free edges 16×10, patch contact, centre line (paper-free as bundled)
    sine-point-edge     25×25 sine, point contact, path 0.5 m from the edge (slab.y_track = 0.5)
    free-point-edge     free edges 16×10, point contact, path 0.5 m from the edge
    sine-patch-edge     25×25 sine, patch contact, path 0.5 m from the edge
    free-patch-edge     free edges 16×10, patch contact, path 0.5 m from the edge

``convergence``: one passage of ``paper-free`` (variant b, 100 km/h) for growing free-edge bases:

    patch      patch contact, centre line, 8×6 … 48×30 functions (sigma_max_MPa, w_max_mm)
    edge       patch contact, path 0.5 m from the edge, 16×10 and 32×20
    output     patch contact, centre line, output every 0.1 ms instead of 1 ms, 16×10 and 32×20
    point      point contact, centre line, 16×10 … 48×30 (and where and when the peak is)
    sine       the simply supported slab, point contact, 9×9, 16×10, 25×25 sine modes

Prints Markdown; nothing is written.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from pavedyn.io.case import Case, load_case

SINE = {"slab.edges": "simply_supported", "slab.modes": [25, 25]}
FREE = {"slab.edges": "free", "slab.modes": [16, 10]}
POINT = {"slab.contact": "point"}
PATCH = {"slab.contact": "patch"}
EDGE = {"slab.y_track": 0.5}

ROWS: dict[str, tuple[str, dict[str, Any]]] = {
    "sine-point-centre": ("25×25 sine (converged), centre line", SINE | POINT),
    "free-point-centre": ("free edges 16×10, point contact, centre line", FREE | POINT),
    "sine-patch-centre": ("25×25 sine, patch contact, centre line", SINE | PATCH),
    "free-patch-centre": ("**free edges 16×10, patch contact, centre line**", FREE | PATCH),
    "sine-point-edge": ("25×25 sine, wheel path 0.5 m from the edge", SINE | POINT | EDGE),
    "free-point-edge": ("free edges 16×10, point contact, path 0.5 m from the edge", FREE | POINT | EDGE),
    "sine-patch-edge": ("25×25 sine, patch contact, path 0.5 m from the edge", SINE | PATCH | EDGE),
    "free-patch-edge": ("**free edges 16×10, patch contact, path 0.5 m from the edge**", FREE | PATCH | EDGE),
}

# Variant b with its initial state: a variant given by name alone would start from rest.
PASSAGE = {
    "study.speeds_kmh": [100.0],
    "study.variants": [v for v in load_case("paper-free").resolved["study"]["variants"] if v["name"] == "b"],
    "output.quasi_static": False,
}
FREE_SIZES = [[8, 6], [12, 8], [16, 10], [24, 14], [32, 20], [48, 30]]
POINT_SIZES = [[16, 10], [24, 14], [32, 20], [40, 24], [48, 30]]
SINE_SIZES = [[9, 9], [16, 10], [25, 25]]


def _case(values: dict[str, Any]) -> Case:
    return load_case("paper-free").with_values(values)


def table(rows: list[str]) -> None:
    print("| model | w_max | ΔF3 | ΔF4 | ΔF5 | σ max (bottom) | DAF of w | DAF of σ |")
    print("|---|---|---|---|---|---|---|---|")
    for name in rows:
        label, values = ROWS[name]
        t0 = time.perf_counter()
        s = _case(values).run().summary()
        # the variant and speed of the largest stress, to say where the table's maximum comes from
        i = s["sigma_max_MPa"].idxmax()
        print(
            f"| {label} | {s['w_max_mm'].max():.4f} mm | {s['dF3_kN'].max():.3f} kN | "
            f"{s['dF4_kN'].max():.3f} kN | {s['dF5_kN'].max():.3f} kN | {s['sigma_max_MPa'].max():.4f} MPa | "
            f"{s['daf_w'].max():.3f} | {s['daf_sigma'].max():.4f} |"
            f" <!-- {name}: σ max at variant {s.loc[i, 'variant']}, {s.loc[i, 'speed_kmh']:g} km/h, "
            f"x = {s.loc[i, 'x_sigma_max_m']:.3f} m, y = {s.loc[i, 'y_sigma_max_m']:.3f} m; "
            f"{time.perf_counter() - t0:.0f} s -->",
            flush=True,
        )


def _passage(values: dict[str, Any]) -> str:
    t0 = time.perf_counter()
    s = _case(PASSAGE | values).run().summary().iloc[0]
    return (
        f"sigma_max {s['sigma_max_MPa']:.4f} MPa at x = {s['x_sigma_max_m']:.3f} m, "
        f"y = {s['y_sigma_max_m']:.3f} m; w_max {s['w_max_mm']:.4f} mm ({time.perf_counter() - t0:.0f} s)"
    )


def convergence(parts: list[str]) -> None:
    for part in parts:
        print(f"\n{part}:", flush=True)
        if part == "patch":
            for m in FREE_SIZES:
                print(f"  {m[0]}×{m[1]}: {_passage(FREE | PATCH | {'slab.modes': m})}", flush=True)
        elif part == "edge":
            for m in ([16, 10], [32, 20]):
                print(f"  {m[0]}×{m[1]}: {_passage(FREE | PATCH | EDGE | {'slab.modes': m})}", flush=True)
        elif part == "output":
            for m in ([16, 10], [32, 20]):
                v = FREE | PATCH | {"slab.modes": m, "study.output_dt": 1e-4}
                print(f"  {m[0]}×{m[1]}: {_passage(v)}", flush=True)
        elif part == "point":
            for m in POINT_SIZES:
                print(f"  {m[0]}×{m[1]}: {_passage(FREE | POINT | {'slab.modes': m})}", flush=True)
        elif part == "sine":
            for m in SINE_SIZES:
                v = {"slab.edges": "simply_supported", "slab.modes": m} | POINT
                print(f"  {m[0]}×{m[1]} sine: {_passage(v)}", flush=True)
        else:
            raise SystemExit(f"convergence: unknown part {part!r}; give patch, edge, output, point or sine")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    t = sub.add_parser("table")
    t.add_argument("rows", nargs="*", help=f"rows of {', '.join(ROWS)} (all by default)")
    c = sub.add_parser("convergence")
    c.add_argument("parts", nargs="*", default=["patch", "edge", "output", "point", "sine"])
    args = parser.parse_args()
    if args.what == "table":
        unknown = [r for r in args.rows if r not in ROWS]
        if unknown:
            parser.error(f"table: unknown rows {unknown}; give {', '.join(ROWS)}")
        table(args.rows or list(ROWS))
    else:
        convergence(args.parts)


if __name__ == "__main__":
    main()
