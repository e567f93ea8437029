"""The active window of slabs against the whole road's modes, and the whole road against a road one slab
longer (docs/road.md, "Active window").

The bundled ``road`` case (dowelled [16, 10]-function slabs, the identified Tatra 815 on its tyre
patches, the modal integrator, dt = 1 ms) on roads of ``--slabs`` slabs at 30, 80 and 130 km/h, both
variants, at each damping ratio ``--zeta`` (``[slab] zeta``, on top of the paper's ω_b): every summary
column of the passage integrated in the whole road's modes and in the active window (``[road] window``
= each of ``--margin``), and the largest differences

- of the tyre forces F(t) (the histories, every ``output_dt``) and of their extremes (``Fmax``,
  ``Fmin``, every step), relative to the range of each axle's force over the whole road's passage;
- of the largest deflection under the wheels per slab (``w_wheel_max_mm_s<i>``) and at each slab's
  middle (``w_max_mm_s<i>``), relative to the value;
- of the LTEs (``lte_j<i>``), relative to the value.

The road's own truncation beside it: the same road against one slab longer (the whole road's modes
both), over what both share: the tyre forces while every wheel is on slabs 1 to n − 1 (relative to
their range there), the columns of slabs 1 to n − 1 and of joints 1 to n − 2 (``--longer``). The
window's error over the same stretch is given beside it (``…, 1..n−1``).

    .venv/bin/python docs/scripts/road_window_check.py --slabs 3 5 --margin 1 2 --zeta 0 0.01 0.02 0.05
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from pavedyn.io.case import Case, load_case
from pavedyn.study import run_passage

COLUMNS = ("w_wheel_max_mm_s", "w_max_mm_s", "lte_j")


def road_case(slabs: int, modes: list[int] | None = None, zeta: float = 0.0) -> Case:
    """The bundled road with ``slabs`` slabs, ζ = ``zeta`` (and ``modes`` if given)."""
    values = {"road.slabs": slabs, "slab.zeta": zeta} | ({} if modes is None else {"slab.modes": modes})
    return load_case("road").with_values(values)


def _columns(a: dict, b: dict, last_slab: int, last_joint: int) -> dict[str, float]:  # type: ignore[type-arg]
    """The largest relative difference of b's per-slab and per-joint columns from a's, per kind,
    over slabs 1…``last_slab`` and joints 1…``last_joint``."""
    out = {}
    for prefix in COLUMNS:
        limit = last_joint if prefix == "lte_j" else last_slab
        rel = [
            abs(float(b[k]) - float(a[k])) / abs(float(a[k]))
            for k in a
            if k.startswith(prefix) and int(k[len(prefix) :]) <= limit and float(a[k]) != 0.0
        ]
        if rel:
            out[prefix + "*"] = max(rel)
    return out


def _forces(a, b, keep: np.ndarray | None = None) -> float:  # type: ignore[no-untyped-def]
    """The largest difference of b's tyre forces from a's, relative to each axle's range in a (over
    the histories' instants ``keep``, all of a's if None)."""
    n = min(a.t.size, b.t.size)
    keep = np.ones(n, dtype=bool) if keep is None else keep[:n]
    Fa, Fb = a.F[:n][keep], b.F[:n][keep]
    rng = Fa.max(0) - Fa.min(0)
    return float((np.abs(Fa - Fb).max(0) / rng).max())


def _extremes(a: dict, b: dict) -> float:  # type: ignore[type-arg]
    """The largest difference of the force extremes (``Fmax<j>_kN``, ``Fmin<j>_kN``) relative to each
    axle's range in a."""
    out = 0.0
    for k in a:
        if k.startswith("Fmax"):
            j = k[4:-3]
            rng = float(a[k]) - float(a[f"Fmin{j}_kN"])
            for e in (k, f"Fmin{j}_kN"):
                out = max(out, abs(float(b[e]) - float(a[e])) / rng)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--slabs", type=int, nargs="+", default=[3, 5])
    ap.add_argument("--margin", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--zeta", type=float, nargs="+", default=[0.0], help="[slab] zeta of every slab")
    ap.add_argument("--speeds", type=float, nargs="+", default=[30.0, 80.0, 130.0])
    ap.add_argument("--modes", type=int, nargs=2, default=None)
    ap.add_argument("--no-longer", action="store_true", help="skip the road one slab longer")
    args = ap.parse_args()
    rows: list[tuple[float, int, str, dict[str, float]]] = []
    for zeta in args.zeta:
        for n in args.slabs:
            case = road_case(n, args.modes, zeta)
            system, spec = case.system(), case.study()
            longer = None if args.no_longer else road_case(n + 1, args.modes, zeta)
            long_system = None if longer is None else longer.system()
            basis = system.basis
            x_end = basis.road.intervals[n - 2][1]  # the end of slab n − 1: every wheel on slabs 1…n−1
            worst: dict[str, dict[str, float]] = {}
            for variant in spec.variants:
                for kmh in args.speeds:
                    c0 = time.process_time()
                    a = run_passage(system, spec, variant, kmh)
                    ta = time.process_time() - c0
                    stretch = a.x_front < x_end
                    found: dict[str, dict[str, float]] = {}
                    for m in args.margin:
                        c0 = time.process_time()
                        b = run_passage(system, replace(spec, window=m), variant, kmh)
                        tb = time.process_time() - c0
                        g = {
                            "F(t)": _forces(a, b),
                            "Fmax/Fmin": _extremes(a.summary, b.summary),
                            **_columns(a.summary, b.summary, n, n - 1),
                            "F(t), 1..n−1": _forces(a, b, stretch),
                            **{
                                k + ", 1..n−1": v
                                for k, v in _columns(a.summary, b.summary, n - 1, n - 2).items()
                            },
                        }
                        found[f"window m = {m}"] = g
                        print(
                            f"ζ {zeta:g}, {n} slabs, m {m}, {variant.name}, {kmh:g} km/h (CPU {ta:.1f} s "
                            f"whole, {tb:.1f} s window): " + ", ".join(f"{k} {v:.2e}" for k, v in g.items()),
                            flush=True,
                        )
                    if long_system is not None and longer is not None:
                        c = run_passage(long_system, longer.study(), variant, kmh)
                        g = {
                            "F(t), 1..n−1": _forces(a, c, stretch),
                            **{
                                k + ", 1..n−1": v
                                for k, v in _columns(a.summary, c.summary, n - 1, n - 2).items()
                            },
                        }
                        found["one slab longer"] = g
                        print(
                            f"ζ {zeta:g}, {n} slabs against {n + 1}, {variant.name}, {kmh:g} km/h: "
                            + ", ".join(f"{k} {v:.2e}" for k, v in g.items()),
                            flush=True,
                        )
                    for label, g in found.items():
                        acc = worst.setdefault(label, {})
                        for k, v in g.items():
                            acc[k] = max(acc.get(k, 0.0), v)
            for label, acc in worst.items():
                rows.append((zeta, n, label, acc))
    keys: list[str] = []
    for *_, acc in rows:
        keys += [k for k in acc if k not in keys]
    print("\n| ζ | slabs | against the whole road | " + " | ".join(keys) + " |")
    print("|---" * (3 + len(keys)) + "|")
    for zeta, n, label, acc in rows:
        cells = [f"{100 * acc[k]:.2g} %" if k in acc else "" for k in keys]
        print(f"| {zeta:g} | {n} | {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
