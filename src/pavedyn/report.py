"""report.html: one self-contained page with a run's tables and figures.

Everything the page shows is inside it (figures as base64 PNG, tables as HTML, styles inline): it can be
mailed or archived on its own. This module only builds the text; :mod:`pavedyn.io.output` writes it.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from pavedyn.text import plural

if TYPE_CHECKING:
    import pandas as pd

    from pavedyn.coupling import CoupledSystem
    from pavedyn.io.case import Case

SUMMARY_COLUMNS_FIRST = ("variant", "speed_kmh", "w_max_mm")


def _paths(y_track: float | list[float]) -> str:
    ys = y_track if isinstance(y_track, list) else [y_track]
    return ", ".join(f"{y:g}" for y in ys) + " m"


_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2rem auto; max-width: 72rem;
       padding: 0 1rem; color: #222; line-height: 1.4; }
h1 { font-size: 1.6rem; margin-bottom: 0.2rem; }
h2 { font-size: 1.25rem; margin-top: 2rem; border-bottom: 1px solid #ccc; }
.meta { color: #555; }
table { border-collapse: collapse; font-size: 0.85rem; margin: 0.5rem 0; }
th, td { border: 1px solid #ddd; padding: 0.2rem 0.5rem; text-align: right; }
th { background: #f3f3f3; }
td:first-child, th:first-child { text-align: left; }
.kv td { text-align: left; }
.scroll { overflow-x: auto; }
figure { margin: 1rem 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { color: #555; font-size: 0.9rem; }
pre { background: #f7f7f7; padding: 0.75rem; overflow-x: auto; font-size: 0.8rem; }
"""


@dataclass(frozen=True)
class Figure:
    """A figure of the report: its caption and its PNG bytes."""

    caption: str
    png: bytes


def _table(df: pd.DataFrame, float_format: str = "{:.5g}") -> str:
    body = df.to_html(
        index=False,
        border=0,
        float_format=lambda v: float_format.format(v),
        na_rep="",
        escape=True,
    )
    return f'<div class="scroll">{body}</div>'


def _kv_table(items: Sequence[tuple[str, Any]]) -> str:
    rows = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(str(v))}</td></tr>" for k, v in items)
    return f'<table class="kv">{rows}</table>'


def _figure(fig: Figure) -> str:
    data = base64.b64encode(fig.png).decode("ascii")
    caption = html.escape(fig.caption)
    return (
        f'<figure><img src="data:image/png;base64,{data}" alt="{caption}">'
        f"<figcaption>{caption}</figcaption></figure>"
    )


def build_report(
    *,
    case_name: str,
    summary: pd.DataFrame,
    case_overview: Sequence[tuple[str, Any]],
    metadata: dict[str, Any],
    resolved_case_toml: str,
    figures: Sequence[Figure] = (),
    comparison: pd.DataFrame | None = None,
    files: Sequence[str] = (),
) -> str:
    """The text of report.html.

    Args:
        case_name: the case's name (title).
        summary: the study's summary table (all columns are shown).
        case_overview: (label, value) pairs describing the case (vehicle, slab, speeds, …).
        metadata: run.json's content (versions, platform, command, timings).
        resolved_case_toml: the case with presets resolved, shown verbatim.
        figures: figures to embed, in order.
        comparison: a table of reported values beside computed ones (the paper case), if any.
        files: the other files of the output directory, listed for reference.
    """
    title = f"pavedyn — {case_name}"
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(title)}</title>",
        f"<style>{_STYLE}</style>",
        "</head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f'<p class="meta">pavedyn {html.escape(str(metadata.get("pavedyn", "")))}, '
        f"run {html.escape(str(metadata.get('started_utc', '')))}, "
        f"<code>{html.escape(' '.join(str(c) for c in metadata.get('command', [])))}</code></p>",
        "<h2>Case</h2>",
        _kv_table(case_overview),
    ]
    if comparison is not None:
        parts += ["<h2>Reported values beside computed ones</h2>", _table(comparison, "{:.5g}")]
    parts += [
        "<h2>Summary</h2>",
        "<p>One row per variant and speed. Deflection w downwards positive [mm]; contact forces F with "
        "the paper's sign, compression negative [kN]; ΔF<sub>j</sub> = max F<sub>j</sub> − min "
        "F<sub>j</sub> over the whole passage.</p>",
        _table(summary),
    ]
    if figures:
        parts.append("<h2>Figures</h2>")
        parts += [_figure(f) for f in figures]
    timings = metadata.get("timings_s", {})
    run_items: list[tuple[str, Any]] = [
        (k, metadata[k])
        for k in ("pavedyn", "python", "platform", "numpy", "scipy", "numba", "jobs")
        if k in metadata
    ]
    run_items += [(f"time: {k} [s]", f"{v:.3f}") for k, v in timings.items()]
    parts += ["<h2>Run</h2>", _kv_table(run_items)]
    if files:
        parts.append("<p>Files of this run: " + ", ".join(f"<code>{html.escape(f)}</code>" for f in files))
    parts += [
        "<h2>Resolved case</h2>",
        f"<pre>{html.escape(resolved_case_toml)}</pre>",
        "</body></html>",
    ]
    return "\n".join(parts) + "\n"


def _dofs_text(system: CoupledSystem) -> str:
    """The vehicle's dofs as the paper counts them: the mass dofs and one massless dof per tyre
    contact point (the Tatra 815: 5 + 3 = the paper's 8 DOF, its section 2)."""
    n, names = system.n_dof, system.vehicle.model.dofs
    if n == 0:
        return "no dofs: constant forces"
    contacts = int((system.vehicle.tyre_of_axle >= 0).sum())
    mass = f"{plural(n, 'mass dof')} ({', '.join(d.name for d in names)})"
    return f"{plural(n + contacts, 'dof')}: {mass} and {plural(contacts, 'massless contact dof')}"


def case_overview(case: Case) -> list[tuple[str, Any]]:
    """(label, value) pairs describing a case, for the report."""
    m = case.model
    spec = case.study()
    system = case.system()
    speeds = spec.speeds_kmh
    return [
        ("case", case.name),
        (
            "vehicle",
            f"{m.vehicle.model} ({_dofs_text(system)}, axles {', '.join(map(str, system.vehicle.axle_ids))})",
        ),
        ("slab", f"{m.slab.lx:g} × {m.slab.ly:g} × {m.slab.h:g} m, E = {m.slab.E:.4g} Pa, ν = {m.slab.nu:g}"),
        ("slab modes", f"{m.slab.modes[0]} × {m.slab.modes[1]}"),
        ("wheel path y_track", _paths(m.slab.y_track)),
        ("foundation K", f"{m.foundation.K:.4g} N/m³"),
        ("speeds", f"{len(speeds)} from {min(speeds):g} to {max(speeds):g} km/h"),
        ("variants", ", ".join(v.name for v in spec.variants)),
        ("integrator, time step", f"{spec.integrator}, dt = {spec.dt:g} s"),
        ("time histories", f"every {spec.output_dt:g} s"),
    ]
