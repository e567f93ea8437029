"""Writing an identification: identified values, residuals, starts and identifiability.

The one place of :mod:`pavedyn.calibration` that touches the file system. ``DIR`` receives:

- ``identified.toml``: the identified case values, and a ready preset section (values rounded to 5
  significant digits, each marked ``identified``);
- ``targets.csv``: every target with its value, ours, the relative difference and the speeds;
- ``starts.csv``: every start, its initial and final parameter values, cost and whether it reached the
  tolerance; ``spread.csv``: per parameter, the spread over the starts that reached it;
- ``identifiability.json`` and ``report.md``: the SVD of the Jacobian at the optimum and its reading.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from pavedyn.calibration.fit import CalibrationResult
from pavedyn.errors import InputError


def round_sig(x: float, digits: int = 5) -> float:
    """x rounded to ``digits`` significant digits."""
    if x == 0.0 or not math.isfinite(x):
        return float(x)
    return float(round(x, digits - 1 - math.floor(math.log10(abs(x)))))


def target_rows(result: CalibrationResult) -> list[dict[str, Any]]:
    p = result.problem
    ev = result.best_start.evaluation
    rel = p.value_residuals(ev)
    rows = []
    for t, v, at, r in zip(p.targets, ev.values, ev.speeds, rel, strict=True):
        rows.append(
            {
                "variant": t.variant,
                "quantity": f"{t.stat} {t.column}",
                "target": t.value,
                "ours": float(v),
                "diff_pct": 100.0 * float(r),
                "target_speed_kmh": t.speed_kmh if t.speed_kmh is not None else float("nan"),
                "our_speed_kmh": float(at),
                "weight": t.weight,
                "speed_weight": t.speed_weight,
            }
        )
    return rows


def identified_values(result: CalibrationResult, digits: int = 5) -> dict[str, float]:
    """The identified case values ("section.key" → value), rounded to ``digits`` significant digits."""
    p = result.problem
    values = np.array([round_sig(v, digits) for v in result.best_start.values])
    return {k: round_sig(v, digits) for k, v in p.space.case_values(values).items()}


def _csv(path: Path, rows: list[dict[str, Any]]) -> None:
    import pandas as pd

    pd.DataFrame(rows).to_csv(path, index=False, float_format="%.8g")


def write_calibration(
    result: CalibrationResult, out_dir: Path, *, command: list[str], elapsed_s: float, overwrite: bool = False
) -> None:
    """Write the outcome of an identification into ``out_dir`` (created; refused if not empty unless
    ``overwrite``)."""
    out_dir = Path(out_dir)
    if out_dir.exists() and any(out_dir.iterdir()) and not overwrite:
        raise InputError(f"output directory {out_dir} is not empty; pass --overwrite to replace its files")
    out_dir.mkdir(parents=True, exist_ok=True)
    p = result.problem
    names = p.space.names
    ident = result.identifiability
    best = result.best_start

    values = identified_values(result)
    sections: dict[str, dict[str, float]] = {}
    for key, v in values.items():
        section, name = key.split(".")
        sections.setdefault(section, {})[name] = v
    doc = {
        "identified": {
            "case": p.name,
            "command": " ".join(command),
            "best_start": best.index,
            "max_rel_residual": best.max_rel,
            "cost": best.cost,
            "starts_reaching_tolerance": sum(s.reached for s in result.starts),
            "starts": len(result.starts),
            "tolerance": p.options.tolerance,
            "fit_dt_s": p.options.dt if p.options.dt is not None else p.resolved["study"]["dt"],
        },
        "values": sections,
        "parameters": {n: round_sig(float(v), 5) for n, v in zip(names, best.values, strict=True)},
    }
    (out_dir / "identified.toml").write_text(tomli_w.dumps(doc), encoding="utf-8")

    _csv(out_dir / "targets.csv", target_rows(result))
    start_rows = []
    for s in result.starts:
        row: dict[str, Any] = {"start": s.index, "cost": s.cost, "max_rel": s.max_rel, "reached": s.reached}
        row["polished_from"] = s.polished_from if s.polished_from is not None else ""
        row.update({f"{n}_0": float(v) for n, v in zip(names, p.space.to_values(s.z0), strict=True)})
        row.update({n: float(v) for n, v in zip(names, s.values, strict=True)})
        row.update({"nfev": s.nfev, "status": s.status})
        start_rows.append(row)
    _csv(out_dir / "starts.csv", start_rows)
    spread = result.spread()
    _csv(out_dir / "spread.csv", [{"parameter": n, **spread[n]} for n in names])

    ident_doc = {
        "parameters": list(names),
        "sigma": ident.sigma,
        "singular_values": ident.singular_values.tolist(),
        "right_singular_vectors": ident.vectors.tolist(),
        "sensitivity": ident.sensitivity.tolist(),
        "std_unit": [float(x) if np.isfinite(x) else None for x in ident.std_z],
        "std_rel": [float(x) if np.isfinite(x) else None for x in ident.std_rel],
        "pinned": [bool(x) for x in ident.pinned],
        "weak_directions": [
            {"singular_value": float(ident.singular_values[k]), "combination": ident.combination(k)}
            for k in ident.weak
        ],
        "jacobian": result.jacobian.tolist(),
    }
    (out_dir / "identifiability.json").write_text(json.dumps(ident_doc, indent=2), encoding="utf-8")
    (out_dir / "report.md").write_text(report(result, elapsed_s, command), encoding="utf-8")


def report(result: CalibrationResult, elapsed_s: float, command: list[str]) -> str:
    """A Markdown account of an identification."""
    p = result.problem
    ident = result.identifiability
    best = result.best_start
    spread = result.spread()
    n_reached = sum(s.reached for s in result.starts)
    lines = [
        f"# Identification of `{p.name}`",
        "",
        f"Command: `{' '.join(command)}` ({elapsed_s / 60:.1f} min).",
        "",
        f"Best start {best.index}: cost {best.cost:.4g}, largest relative residual of a target value "
        f"{100 * best.max_rel:.3g} %; {n_reached} of {len(result.starts)} starts reached the tolerance "
        f"({100 * p.options.tolerance:g} %).",
        "",
        *[
            f"Start {s.index} is the polish of start {s.polished_from} (not an independent start)."
            for s in result.starts
            if s.polished_from is not None
        ],
        "",
        "## Identified parameters",
        "",
        "| parameter | identified | bounds | spread over starts reaching the tolerance | approx. std |",
        "|---|---|---|---|---|",
    ]
    for i, spec in enumerate(p.space.specs):
        sp = spread[spec.name]
        pin = "" if ident.pinned[i] else " (not pinned)"
        std = ident.std_rel[i]
        std_s = f"±{100 * std:.3g} %" if np.isfinite(std) else "∞"
        lines.append(
            f"| {spec.name} | {sp['best']:.5g} | [{spec.lower:g}, {spec.upper:g}] {spec.scale} | "
            f"{sp['min']:.4g} … {sp['max']:.4g} ({100 * sp['rel_spread']:.3g} %) | {std_s}{pin} |"
        )
    lines += [
        "",
        "## Targets",
        "",
        "| variant | quantity | target | ours | diff % | target at km/h | ours at km/h |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in target_rows(result):
        lines.append(
            f"| {r['variant']} | {r['quantity']} | {r['target']:.5g} | {r['ours']:.5g} | "
            f"{r['diff_pct']:+.3f} | {r['target_speed_kmh']:g} | {r['our_speed_kmh']:g} |"
        )
    lines += [
        "",
        "## Identifiability (SVD of the Jacobian at the optimum, unit coordinates)",
        "",
        f"Residual uncertainty σ = {ident.sigma:g}. A parameter is *pinned* when its approximate standard "
        f"deviation is below {ident.pin_z:g} of its unit range; a direction is *weak* when moving "
        f"{ident.weak_z:g} of the unit box along it changes the residuals by less than σ.",
        "",
        "Singular values: " + ", ".join(f"{s:.3g}" for s in ident.singular_values) + ".",
        "",
    ]
    if ident.weak:
        lines.append("Weak directions (combinations the targets cannot tell apart):")
        lines.append("")
        for k in ident.weak:
            lines.append(f"- s = {ident.singular_values[k]:.3g}: {ident.combination(k)}")
    else:
        lines.append("No weak direction: the targets pin down every combination of the parameters.")
    lines += [
        "",
        "| parameter | sensitivity |∂r/∂z| | std of z | pinned |",
        "|---|---|---|---|",
    ]
    for i, n in enumerate(ident.names):
        pinned = "yes" if ident.pinned[i] else "no"
        lines.append(f"| {n} | {ident.sensitivity[i]:.3g} | {ident.std_z[i]:.3g} | {pinned} |")
    return "\n".join(lines) + "\n"
