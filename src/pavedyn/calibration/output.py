"""Writing an identification: identified values, a ready case, residuals, starts and identifiability.

The one place of :mod:`pavedyn.calibration` that touches the file system. ``DIR`` receives, all at once
when complete (through :func:`pavedyn.io.output.staged_directory`, as ``pavedyn run`` writes):

- ``case.calibrated.toml``: the case as it was given, presets written out, with the identified values
  (5 significant digits) applied and the case's own time step; ``pavedyn run`` accepts it as it is;
- ``identified.toml``: the identified case values by section (``[values.vehicle]`` …, to paste into a
  case's sections, where they override its preset), the fitted parameters, and what the run was;
- ``targets.csv``: every target with its value, ours, the relative difference and the speeds;
- ``starts.csv``: every start and the polish, initial and final parameter values, cost, whether it
  reached the tolerance, its evaluations; ``spread.csv``: per parameter, the spread over the starts
  that reached it;
- ``identifiability.json`` and ``report.md``: the SVD of the Jacobian at the optimum and its reading.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from pavedyn.calibration.fit import CalibrationResult, StartResult
from pavedyn.calibration.problem import set_case_value
from pavedyn.errors import ComputationError, InputError
from pavedyn.io.case import parse_case
from pavedyn.text import plural

CASE_FILE = "case.calibrated.toml"
DIGITS = 5
"""Significant digits of the identified values written out."""


def round_sig(x: float, digits: int = DIGITS) -> float:
    """x rounded to ``digits`` significant digits."""
    if x == 0.0 or not math.isfinite(x):
        return float(x)
    return float(round(x, digits - 1 - math.floor(math.log10(abs(x)))))


def target_rows(result: CalibrationResult) -> list[dict[str, Any]]:
    """One row per target at the identified point; ``target_speed_kmh`` None where the target gives no
    speed, ``ours`` and ``diff_pct`` None where the point's passages failed."""
    p = result.problem
    ev = result.identified.evaluation
    rel = p.value_residuals(ev)
    rows = []
    for t, v, at, r in zip(p.targets, ev.values, ev.speeds, rel, strict=True):
        rows.append(
            {
                "variant": t.variant,
                "quantity": f"{t.stat} {t.column}",
                "target": t.value,
                "ours": float(v) if math.isfinite(v) else None,
                "diff_pct": 100.0 * float(r) if math.isfinite(r) else None,
                "target_speed_kmh": t.speed_kmh,
                "our_speed_kmh": float(at) if math.isfinite(at) else None,
                "weight": t.weight,
                "speed_weight": t.speed_weight,
            }
        )
    return rows


def identified_values(result: CalibrationResult, digits: int = DIGITS) -> dict[str, float]:
    """The identified case values ("section.key" → value), rounded to ``digits`` significant digits."""
    p = result.problem
    values = np.array([round_sig(v, digits) for v in result.identified.values])
    return {k: round_sig(v, digits) for k, v in p.space.case_values(values).items()}


def calibrated_case(result: CalibrationResult, command: list[str]) -> str:
    """The text of ``case.calibrated.toml``: the resolved case with the identified values applied,
    checked to be a valid case as written."""
    p = result.problem
    resolved = copy.deepcopy(p.resolved)
    for key, value in identified_values(result).items():
        set_case_value(resolved, key, value)
    fit_dt = p.options.dt
    dt_note = (
        f"the fit ran with dt = {fit_dt:g} s ([fit] dt); the study keeps the case's dt"
        if fit_dt is not None and fit_dt != resolved["study"].get("dt")
        else "the study's dt is the one the fit used"
    )
    header = "\n".join(
        [
            f"# Case {p.name!r} with the values identified by `{' '.join(command)}`",
            f"# (rounded to {DIGITS} significant digits), every preset written out; {dt_note}.",
            "# Run it as it is:  pavedyn run case.calibrated.toml --out runs/<name>",
            "# The fitted keys: " + ", ".join(identified_values(result)),
            "",
        ]
    )
    text = header + tomli_w.dumps(resolved)
    try:
        parse_case(text, source=CASE_FILE)
    except InputError as err:
        raise ComputationError(f"the case with the identified values applied is not valid: {err}") from None
    return text


def _csv(path: Path, rows: list[dict[str, Any]]) -> None:
    import pandas as pd

    pd.DataFrame(rows).to_csv(path, index=False, float_format="%.8g")


def write_calibration(
    result: CalibrationResult, out_dir: Path, *, command: list[str], elapsed_s: float, overwrite: bool = False
) -> None:
    """Write the outcome of an identification into ``out_dir``, all files at once when every one is
    complete (refused if the directory is not empty unless ``overwrite``)."""
    from pavedyn.io.output import run_metadata, staged_directory, write_json

    case_text = calibrated_case(result, command)
    with staged_directory(Path(out_dir), overwrite) as tmp:
        # run.json marks the directory as pavedyn's, so that --overwrite may replace it later
        write_json(run_metadata(command, {"total": elapsed_s}, {"studies": result.studies}), tmp / "run.json")
        (tmp / CASE_FILE).write_text(case_text, encoding="utf-8")
        (tmp / "identified.toml").write_text(_identified_toml(result, command), encoding="utf-8")
        _csv(tmp / "targets.csv", target_rows(result))
        _csv(tmp / "starts.csv", _start_rows(result))
        _csv(tmp / "spread.csv", _spread_rows(result))
        (tmp / "identifiability.json").write_text(
            json.dumps(_identifiability_doc(result), indent=2), encoding="utf-8"
        )
        (tmp / "report.md").write_text(report(result, elapsed_s, command), encoding="utf-8")


def _run_facts(result: CalibrationResult) -> dict[str, Any]:
    """What ran, as identified.toml records it (the report says the same in words)."""
    p, best = result.problem, result.identified
    facts: dict[str, Any] = {
        "case": p.name,
        "targets": p.targets_source,
        "starts": len(result.starts),
        "starts_requested": p.options.starts,
        "starts_reaching_tolerance": sum(s.reached for s in result.starts),
        "best_start": result.best,
        "polished": result.polish is not None,
        "max_rel_residual": best.max_rel,
        "cost": best.cost,
        "tolerance": p.options.tolerance,
        "max_nfev": p.options.max_nfev,
        "studies": result.studies,
        "stopped_by_max_studies": result.stopped_by_budget,
        "fit_dt_s": p.options.dt if p.options.dt is not None else p.resolved["study"]["dt"],
    }
    if result.polish is not None:
        facts["polish_nfev"] = p.options.polish_nfev
    if p.options.max_studies is not None:
        facts["max_studies"] = p.options.max_studies
    return facts


def _identified_toml(result: CalibrationResult, command: list[str]) -> str:
    sections: dict[str, dict[str, float]] = {}
    for key, v in identified_values(result).items():
        section, name = key.split(".")
        sections.setdefault(section, {})[name] = v
    names = result.problem.space.names
    doc = {
        "identified": {**_run_facts(result), "command": " ".join(command), "case_file": CASE_FILE},
        "values": sections,
        "parameters": {n: round_sig(float(v)) for n, v in zip(names, result.identified.values, strict=True)},
    }
    header = (
        "# [values.<section>]: the identified case values. Paste a table's keys into that section of a case\n"
        "# (they override its preset), or run case.calibrated.toml, the whole case with them applied.\n"
        "# [parameters]: the fitted parameters by name; [identified]: what ran.\n"
    )
    return header + tomli_w.dumps(doc)


def _start_rows(result: CalibrationResult) -> list[dict[str, Any]]:
    p = result.problem
    names = p.space.names
    rows = []
    for s in result.stages:
        row: dict[str, Any] = {
            "stage": "polish" if s.polish else "start",
            "start": s.index,
            "cost": s.cost,
            "max_rel": s.max_rel,
            "reached": s.reached,
        }
        row.update({f"{n}_0": float(v) for n, v in zip(names, p.space.to_values(s.z0), strict=True)})
        row.update({n: float(v) for n, v in zip(names, s.values, strict=True)})
        row.update({"nfev": s.nfev, "studies": s.studies, "status": s.status, "message": s.message})
        rows.append(row)
    return rows


def _spread_rows(result: CalibrationResult) -> list[dict[str, Any]]:
    spread = result.spread()
    rows = []
    for n, v in zip(result.problem.space.names, result.identified.values, strict=True):
        sp = spread[n]
        rows.append(
            {
                "parameter": n,
                "identified": float(v),
                "starts_reaching_tolerance": sp.n,
                "min": sp.min,
                "max": sp.max,
                "spread_of_bounds_width": sp.width_fraction,
                "note": sp.describe(),
            }
        )
    return rows


def _identifiability_doc(result: CalibrationResult) -> dict[str, Any]:
    ident = result.identifiability
    return {
        "parameters": list(ident.names),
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


def _std_text(result: CalibrationResult, i: int) -> str:
    """The approximate standard deviation of parameter i in words: relative for a log parameter, in the
    parameter's unit and as a fraction of the bounds for a linear one (its value may be near 0)."""
    ident, space = result.identifiability, result.problem.space
    std_z = float(ident.std_z[i])
    if not math.isfinite(std_z) or std_z >= 1.0:
        return "spans the bounds"
    if space.log[i]:  # a std of ln p: a factor, read as ± % while it is small
        factor = math.exp(std_z * float(space.span()[i]))
        return f"±{100 * (factor - 1.0):.3g} %" if factor < 2.0 else f"a factor of {factor:.3g} either way"
    return f"±{std_z * float(space.span()[i]):.4g} ({100 * std_z:.3g} % of the bounds' width)"


def _stage_text(s: StartResult) -> str:
    return (
        f"{s.label}: largest target residual {100 * s.max_rel:.3g} %, cost {s.cost:.4g}, "
        f"{plural(s.nfev, 'residual evaluation')}, {plural(s.studies, 'study')} ({s.message.rstrip('.')})"
    )


def _num(x: float | None, fmt: str = ".5g", none: str = "—") -> str:
    return none if x is None else format(x, fmt)


def report(result: CalibrationResult, elapsed_s: float, command: list[str]) -> str:
    """A Markdown account of an identification."""
    p = result.problem
    ident = result.identifiability
    best = result.identified
    spread = result.spread()
    n_reached = sum(s.reached for s in result.starts)
    k = len(result.starts)
    polish = result.polish
    opts = p.options
    how = (
        f"{k} start{'s' if k > 1 else ''} (start 0 from the parameters' `initial` values, the case's where "
        "a parameter has none"
        + (f", starts 1–{k - 1} from a Latin hypercube, seed {opts.seed})" if k > 1 else ")")
        + f", each at most {opts.max_nfev} residual evaluations"
        + (f", of {opts.starts} requested" if k < opts.starts else "")
        + (
            f"; then the best, start {result.best}, polished: at most {opts.polish_nfev} more, "
            f"difference step {opts.polish_diff_step:g} of the bounds' width"
            if polish is not None
            else ""
        )
        + "."
    )
    if result.stopped_by_budget:
        left = []
        if k < opts.starts:
            left.append(
                f"start{'s' if opts.starts - k > 1 else ''} {', '.join(map(str, range(k, opts.starts)))}"
            )
        if opts.polish_nfev > 0 and polish is None:
            left.append("the polish")
        how += (
            f" The budget of {opts.max_studies} studies (max_studies) stopped the calibration"
            + (f"; not run: {' and '.join(left)}" if left else "")
            + "."
        )
    lines = [
        f"# Identification of `{p.name}`",
        "",
        f"Command: `{' '.join(command)}` ({elapsed_s / 60:.1f} min). Targets: `{p.targets_source}`.",
        "",
        how,
        f"{result.studies} studies in all (one per residual evaluation or Jacobian column, each point "
        f"once; {result.jacobian_studies} for the final Jacobian).",
        "",
        f"Identified: {best.label}, largest relative residual of a target value {100 * best.max_rel:.3g} %; "
        f"{n_reached} of {k} start{'s' if k > 1 else ''} reached the tolerance "
        f"({100 * p.options.tolerance:g} %).",
        "",
        *[f"- {_stage_text(s)}" for s in result.stages],
        "",
        "## Using the result",
        "",
        f"`{CASE_FILE}` is the case `{p.name}` with the identified values applied (rounded to {DIGITS} "
        "significant digits, presets written out); run it as it is:",
        "",
        "```bash",
        f"pavedyn run {CASE_FILE} --out runs/{p.name}-calibrated",
        "```",
        "",
        "`identified.toml` holds the same values by section (`[values.vehicle]` …): paste a table's keys "
        "into that section of another case, where they override its preset.",
        "",
        "## Identified parameters",
        "",
        "| parameter | identified | bounds | spread over the starts reaching the tolerance | approx. std |",
        "|---|---|---|---|---|",
    ]
    for i, spec in enumerate(p.space.specs):
        pin = "" if ident.pinned[i] else " (not pinned)"
        lines.append(
            f"| {spec.name} | {best.values[i]:.5g} | [{spec.lower:g}, {spec.upper:g}] {spec.scale} | "
            f"{spread[spec.name].describe()} | {_std_text(result, i)}{pin} |"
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
            f"| {r['variant']} | {r['quantity']} | {r['target']:.5g} | {_num(r['ours'], none='failed')} | "
            f"{_num(r['diff_pct'], '+.3f', 'failed')} | {_num(r['target_speed_kmh'], 'g', 'not given')} | "
            f"{_num(r['our_speed_kmh'], 'g')} |"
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
        for j in ident.weak:
            lines.append(f"- s = {ident.singular_values[j]:.3g}: {ident.combination(j)}")
    else:
        lines.append("No weak direction: the targets pin down every combination of the parameters.")
    lines += [
        "",
        "| parameter | sensitivity |∂r/∂z| | std of z | pinned |",
        "|---|---|---|---|",
    ]
    for i, n in enumerate(ident.names):
        pinned = "yes" if ident.pinned[i] else "no"
        std_z = ident.std_z[i]
        std = f"{std_z:.3g}" if std_z < 1.0 else "≥ 1: spans the bounds"
        lines.append(f"| {n} | {ident.sensitivity[i]:.3g} | {std} | {pinned} |")
    return "\n".join(lines) + "\n"
