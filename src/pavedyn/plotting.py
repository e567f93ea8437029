"""Figures. The panel functions take ``ax=None`` (a new pyplot figure then), return the Axes and never
show; the figure functions (:func:`speeds_figure`, :func:`passages_figure`) build a whole
``matplotlib.figure.Figure`` without pyplot, for files (draw them inside ``matplotlib.rc_context(STYLE)``).

matplotlib is imported inside the functions so that the rest of pavedyn does not need it.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from itertools import pairwise
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from pavedyn.results import PassageResult, StudyResult

_COLUMN_LABELS: tuple[tuple[str, str], ...] = (
    # (summary column as a regular expression, its label; {0} is the axle or probe number)
    (r"variant", "variant"),
    (r"speed_kmh", "speed [km/h]"),
    (r"w_max_mm", "w max [mm]"),
    (r"w_min_mm", "w min [mm]"),
    (r"t_w_max_s", "time of w max [s]"),
    (r"dF(\d+)_kN", "ΔF{0} [kN]"),
    (r"Fmax(\d+)_kN", "F{0} max [kN]"),
    (r"Fmin(\d+)_kN", "F{0} min [kN]"),
    (r"stdF(\d+)_kN", "std F{0} [kN]"),
    (r"dlc(\d+)", "DLC{0} [–]"),
    (r"P_peak(\d+)_kN", "peak load P{0} [kN]"),
    (r"w_wheel_max_mm", "w max under the wheels [mm]"),
    (r"w_slab_max_mm", "w max over the slab [mm]"),
    (r"sigma_max_MPa", "σ max [MPa]"),
    (r"x_sigma_max_m", "x of σ max [m]"),
    (r"y_sigma_max_m", "y of σ max [m]"),
    (r"w_max_mm_p(\d+)", "w max at probe {0} [mm]"),
    (r"sigma_max_MPa_p(\d+)", "σ max at probe {0} [MPa]"),
    (r"w_qs_max_mm", "quasi-static w max [mm]"),
    (r"sigma_qs_max_MPa", "quasi-static σ max [MPa]"),
    (r"daf_w", "DAF of w [–]"),
    (r"daf_sigma", "DAF of σ [–]"),
    (r"w_wheel_max_mm_s(\d+)", "w max under the wheels, slab {0} [mm]"),
    (r"w_probe_max_mm_s(\d+)", "w max at the probes, slab {0} [mm]"),
    (r"sigma_max_MPa_s(\d+)", "σ max, slab {0} [MPa]"),
    (r"lte_j(\d+)", "LTE of joint {0} [–]"),
    (r"joint_shear_max_kN_per_m_j(\d+)", "shear max, joint {0} [kN/m]"),
    (r"dowel_force_max_kN_j(\d+)", "dowel force max, joint {0} [kN]"),
    (r"duration_s", "duration [s]"),
    (r"steps", "steps"),
)
_UNITS = {"mm": "mm", "kN": "kN", "MPa": "MPa", "m": "m", "s": "s", "kmh": "km/h", "pct": "%", "N": "N"}


def column_label(column: str) -> str:
    """A readable label with its unit for a summary column (``"dF3_kN"`` → ``"ΔF3 [kN]"``), for the
    figures' axes and the report's table headers; an unknown column is spelled out from its unit
    suffix (``"w_edge_max_mm"`` → ``"w edge max [mm]"``)."""
    for pattern, label in _COLUMN_LABELS:
        if m := re.fullmatch(pattern, column):
            return label.format(*m.groups())
    stem, _, unit = column.rpartition("_")
    if stem and unit in _UNITS:
        return f"{stem.replace('_', ' ')} [{_UNITS[unit]}]"
    return column.replace("_", " ")


# Okabe–Ito colours (distinguishable with the common colour-vision deficiencies), one per variant.
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")
MARKERS = ("o", "s", "^", "v", "D", "P", "X")
REFERENCE: dict[str, Any] = {"color": "0.25", "ls": "--", "lw": 1.0}
PAPER_LABEL = "paper (reported extreme)"

STYLE: dict[str, Any] = {
    "font.size": 9.0,
    "axes.titlesize": 9.0,
    "axes.labelsize": 9.0,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "legend.frameon": False,
    "legend.fontsize": 8.5,
    "lines.linewidth": 1.3,
    "svg.fonttype": "none",  # text stays text: smaller files, written faster
    "svg.hashsalt": "pavedyn",  # the same figure gives the same SVG
}
"""rcParams of the written figures (applied with ``matplotlib.rc_context`` around drawing and saving)."""


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, new = plt.subplots(figsize=(6.0, 4.0), layout="constrained")
    return new


def summary_vs_speed(
    summary: pd.DataFrame, column: str, ax: Axes | None = None, variants: Sequence[str] | None = None
) -> Axes:
    """``column`` of a study's summary table against speed, one line per variant."""
    ax = _axes(ax)
    for name, rows in summary.groupby("variant", sort=False):
        if variants is not None and name not in variants:
            continue
        ax.plot(rows["speed_kmh"], rows[column], marker="o", ms=3, label=f"variant {name}")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel(column_label(column))
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def time_course(
    passage: PassageResult, axle_ids: Sequence[int], quantity: str = "w_mid", ax: Axes | None = None
) -> Axes:
    """Time course of one passage: ``"w_mid"`` [mm] or ``"F<axle>"`` [kN] (compression negative)."""
    ax = _axes(ax)
    if quantity == "w_mid":
        ax.plot(passage.t, passage.w_mid * 1e3, lw=1.0)
        ax.set_ylabel("mid-slab deflection w [mm]")
    elif quantity.startswith("F") and quantity[1:].isdigit() and int(quantity[1:]) in axle_ids:
        j = list(axle_ids).index(int(quantity[1:]))
        ax.plot(passage.t, passage.F[:, j] * 1e-3, lw=1.0)
        ax.set_ylabel(f"contact force {quantity} [kN]")
    else:
        valid = ["w_mid", *[f"F{a}" for a in axle_ids]]
        raise ValueError(f"quantity must be one of {valid}, got {quantity!r}")
    ax.set_xlabel("time [s]")
    ax.set_title(f"variant {passage.variant}, {passage.speed_kmh:g} km/h")
    ax.grid(True, alpha=0.3)
    return ax


def plot_summary(result: StudyResult, column: str = "w_max_mm", ax: Axes | None = None) -> Axes:
    """A summary column of a study against speed, one line per variant; raises
    :class:`~pavedyn.errors.InputError` (a ValueError) naming the columns for an unknown one."""
    summary = result.summary()
    if column not in summary.columns or column in ("variant", "speed_kmh"):
        from pavedyn.errors import InputError

        valid = ", ".join(c for c in summary.columns if c not in ("variant", "speed_kmh"))
        raise InputError(f"plot_summary: column {column!r} is not in the summary; valid columns: {valid}")
    return summary_vs_speed(summary, column, ax=ax)


def plot_passage(
    result: StudyResult, variant: str, speed_kmh: float, quantity: str = "w_mid", ax: Axes | None = None
) -> Axes:
    """Time course of ``w_mid`` or ``F<axle>`` for one passage of a study (:func:`time_course`)."""
    return time_course(result.passage(variant, speed_kmh), result.axle_ids, quantity, ax=ax)


Reported = tuple[str, str, float, float]
"""A published extreme to overlay: (variant, summary column, speed [km/h], value in the column's unit)."""


def _grid(
    n: int,
    ncols: int,
    panel_h: float,
    xlabel: str,
    *,
    width: float = 10.0,
    top: float = 0.75,
    sharex: bool = True,
) -> tuple[Figure, list[Axes]]:
    """A figure of ``n`` panels on ``ncols`` columns with fixed margins [in] (no layout engine: solving
    constrained layout cost more than drawing), x tick labels and the x label only on the lowest panel
    of each column. Made without pyplot: nothing is registered, nothing needs closing."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    left, right, bottom, wgap, hgap = 0.8, 0.2, 0.5, 0.85, 0.5
    nrows = -(-n // ncols)
    panel_w = (width - left - right - (ncols - 1) * wgap) / ncols
    height = top + bottom + nrows * panel_h + (nrows - 1) * hgap
    fig = Figure(figsize=(width, height))
    grid = fig.add_gridspec(
        nrows,
        ncols,
        left=left / width,
        right=1.0 - right / width,
        bottom=bottom / height,
        top=1.0 - top / height,
        wspace=wgap / panel_w,
        hspace=hgap / panel_h,
    )
    axes: list[Axes] = []
    for i in range(n):
        ax = fig.add_subplot(grid[i // ncols, i % ncols], sharex=axes[0] if axes and sharex else None)
        ax.yaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 5, 10]))
        if i + ncols < n:  # not the lowest panel of its column
            ax.xaxis.set_tick_params(labelbottom=False)
        else:
            ax.set_xlabel(xlabel)
        axes.append(ax)
    return fig, axes


def _title(ax: Axes, text: str) -> None:
    # A fixed title position: matplotlib's automatic one measures every shared axis's ticks at each draw.
    ax.set_title(text, loc="left", y=1.0, pad=4.0)


def _heading(fig: Figure, title: str, handles: dict[str, Any]) -> None:
    """Title and one legend for the whole figure, above the panels."""
    width, height = fig.get_size_inches()
    x = 0.8 / width
    fig.text(x, 1.0 - 0.1 / height, title, ha="left", va="top", fontsize=10.5, fontweight="bold")
    fig.legend(
        list(handles.values()),
        list(handles.keys()),
        loc="upper left",
        bbox_to_anchor=(x, 1.0 - 0.33 / height),
        ncol=min(len(handles), 5),
        borderaxespad=0.0,
        handlelength=2.0,
        columnspacing=1.6,
    )


def _include_zero(ax: Axes) -> None:
    """Extend the y range to 0 (with some room beyond the data on the other side), so that a variation
    of a few per cent looks like a few per cent."""
    lo, hi = ax.get_ylim()
    if lo > 0.0:
        ax.set_ylim(0.0, hi + 0.06 * (hi - lo) + 0.04 * hi)
    elif hi < 0.0:
        ax.set_ylim(lo - 0.06 * (hi - lo) + 0.04 * lo, 0.0)


def _around(ax: Axes, reference: float, share: float) -> None:
    """Extend the y range to at least ``reference`` ± ``share``·|``reference``|: a variation of 4 % of
    the reference then spans at most 4 % / (2·``share``) of the axis instead of all of it."""
    lo, hi = ax.get_ylim()
    half = share * abs(reference)
    ax.set_ylim(min(lo, reference - half), max(hi, reference + half))


def speeds_figure(
    summary: pd.DataFrame,
    axle_ids: Sequence[int],
    G: Sequence[float],
    reported: Sequence[Reported] = (),
    w_static_mm: float | None = None,
) -> Figure:
    """Extremes of each passage against speed, every variant in one figure: w_max and ΔF_j (the paper's
    Figs. 4–11), σ_max with stresses, the DAFs with quasi-static data. Each y range includes 0 (1 for a
    DAF) and the static reference; ``reported`` values are overlaid as markers (the paper's, say).

    Args:
        summary: the study's summary table.
        axle_ids: the vehicle's axle ids.
        G: static axle loads [N], in the order of ``axle_ids``.
        reported: published extremes to overlay, labelled ``PAPER_LABEL``.
        w_static_mm: the quasi-static w max [mm], the same at every speed (a dashed line on w max), when
            the summary has no ``w_qs_max_mm`` column.
    """
    from matplotlib.lines import Line2D

    columns = ["w_max_mm", *[f"dF{a}_kN" for a in axle_ids]]
    references = {"w_max_mm": "w_qs_max_mm", "sigma_max_MPa": "sigma_qs_max_MPa"}
    if "sigma_max_MPa" in summary:
        columns.append("sigma_max_MPa")
    dafs = [c for c in ("daf_w", "daf_sigma") if c in summary]
    n = len(columns) + (1 if dafs else 0)
    fig, axes = _grid(n, 2, 2.6, "speed [km/h]", top=0.85)
    handles: dict[str, Any] = {}
    groups = list(summary.groupby("variant", sort=False))
    colour = {name: COLOURS[i % len(COLOURS)] for i, (name, _) in enumerate(groups)}
    titles = {
        "w_max_mm": "largest mid-slab deflection over the passage",
        "sigma_max_MPa": "largest bottom-fibre principal stress over the slab and the passage",
    }
    for j, a in enumerate(axle_ids):
        titles[f"dF{a}_kN"] = (
            f"axle {a}: ΔF{a} = max F{a} − min F{a}  (static load G{a} = {G[j] * 1e-3:.1f} kN)"
        )
    for ax, col in zip(axes, columns, strict=False):
        for i, (name, rows) in enumerate(groups):
            (line,) = ax.plot(
                rows["speed_kmh"], rows[col], color=colour[name], marker=MARKERS[i % len(MARKERS)], ms=3.5
            )
            handles.setdefault(f"variant {name}", line)
        ref = references.get(col)
        if ref in summary:
            first = groups[0][1]
            (line,) = ax.plot(first["speed_kmh"], first[ref], **REFERENCE)
            handles.setdefault("quasi-static (static loads moving)", line)
        elif col == "w_max_mm" and w_static_mm is not None:
            handles.setdefault("quasi-static (static loads moving)", ax.axhline(w_static_mm, **REFERENCE))
        for variant, column, speed, value in reported:
            if column == col and variant in colour:
                ax.plot(
                    speed, value, ls="none", marker="D", ms=6.5, mfc="white", mec=colour[variant], mew=1.5
                )
                handles.setdefault(
                    PAPER_LABEL,
                    Line2D([], [], ls="none", marker="D", ms=6.5, mfc="white", mec="0.3", mew=1.5),
                )
        _include_zero(ax)
        ax.set_ylabel(column_label(col))
        _title(ax, titles[col])
    if dafs:
        ax = axes[-1]
        for name, rows in groups:
            for col, ls in zip(dafs, ("-", ":"), strict=False):
                (line,) = ax.plot(rows["speed_kmh"], rows[col], color=colour[name], ls=ls)
                handles.setdefault(f"variant {name}", line)
        ax.axhline(1.0, **REFERENCE)
        _around(ax, 1.0, 0.1)
        ax.set_ylabel("DAF [–]")
        _title(
            ax,
            "dynamic amplification: "
            + ", ".join(
                f"{column_label(c).removesuffix(' [–]')} ({'solid' if k == 0 else 'dotted'})"
                for k, c in enumerate(dafs)
            ),
        )
    _heading(fig, "Extremes of each passage against speed", handles)
    return fig


def passages_figure(
    passages: Sequence[PassageResult],
    axle_ids: Sequence[int],
    G: Sequence[float],
    w_static_mm: float | None = None,
) -> Figure:
    """Time courses of passages at one speed (one line per variant): the mid-slab deflection (its y range
    from 0, the quasi-static maximum as reference if the summary has it) and each contact force, with
    the static load −G_j as reference (its y range at least −G_j ± 15 %), the interval each axle is on
    the slab shaded on its force, and its entry and exit marked above the deflection.

    Args:
        passages: passages at the same speed (their schedules are the same).
        axle_ids: the vehicle's axle ids.
        G: static axle loads [N], in the order of ``axle_ids``.
        w_static_mm: the quasi-static w max [mm], the reference where the summary has no ``w_qs_max_mm``.
    """
    from matplotlib.patches import Patch

    first = passages[0]
    fig, axes = _grid(1 + len(axle_ids), 1, 1.45, "time [s]", top=1.0)
    handles: dict[str, Any] = {}
    for i, p in enumerate(passages):
        c = COLOURS[i % len(COLOURS)]
        (line,) = axes[0].plot(p.t, p.w_mid * 1e3, color=c)
        handles.setdefault(f"variant {p.variant}", line)
        for j, ax in enumerate(axes[1:]):
            ax.plot(p.t, p.F[:, j] * 1e-3, color=c)
    w_qs = first.summary.get("w_qs_max_mm", w_static_mm)
    reference = "static load −G" if w_qs is None else "static load −G, quasi-static w max"
    if w_qs is not None:
        axes[0].axhline(w_qs, **REFERENCE)
    axes[0].set_ylabel("w mid-slab [mm]")
    for j, (a, ax) in enumerate(zip(axle_ids, axes[1:], strict=True)):
        handles.setdefault(reference, ax.axhline(-G[j] * 1e-3, **REFERENCE))
        ax.set_ylabel(f"F{a} [kN]")
    marks = axes[0].get_xaxis_transform()
    for j, (a, ax) in enumerate(zip(axle_ids, axes[1:], strict=True)):
        if j >= first.on_slab_s.shape[0] or not np.all(np.isfinite(first.on_slab_s[j])):
            continue
        t_in, t_out = first.on_slab_s[j]
        ax.axvspan(t_in, t_out, color="0.9", lw=0, zorder=0)
        handles.setdefault("axle on the slab", Patch(color="0.9"))
        for t, what in ((t_in, "in"), (t_out, "out")):
            axes[0].axvline(t, color="0.55", lw=0.8, ls=":")
            axes[0].text(
                t, 1.02, f"{a} {what}", transform=marks, ha="center", va="bottom", fontsize=7, color="0.3"
            )
    _include_zero(axes[0])
    for j, ax in enumerate(axes[1:]):
        _around(ax, -G[j] * 1e-3, 0.15)
    axes[0].set_xlim(0.0, max(float(p.t[-1]) for p in passages))
    _heading(
        fig, f"Passage at {first.speed_kmh:g} km/h: time courses (axle entry and exit marked above)", handles
    )
    return fig


def stress_map(
    x: ArrayLike,
    y: ArrayLike,
    sigma: ArrayLike,
    lx: float,
    ly: float,
    paths: Sequence[float] = (),
    ax: Axes | None = None,
    title: str | None = None,
) -> Axes:
    """Contours of a bottom-fibre stress field σ [Pa] (shape (nx, ny)) on the grid x (nx,) × y (ny,) [m]
    of an lx × ly slab [m], drawn in MPa with the slab's outline, the wheel paths y [m] (dashed) and
    the largest value marked (e.g. :meth:`pavedyn.results.StudyResult.peak_stress_map`)."""
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8.0, 4.4), layout="constrained")
    xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    s = _stress_contours(ax, xs, ys, sigma)
    ax.plot([0.0, lx, lx, 0.0, 0.0], [0.0, 0.0, ly, ly, 0.0], color="k", lw=1.2)
    for k, yp in enumerate(paths):
        ax.plot([0.0, lx], [yp, yp], color="w", ls="--", lw=1.0, label="wheel path" if k == 0 else None)
    i, j = np.unravel_index(int(np.argmax(s)), s.shape)
    ax.plot(xs[i], ys[j], "r+", ms=10, mew=2, clip_on=False, label=f"max {s[i, j]:.3f} MPa")
    ax.set_xlabel("x along the slab [m]")
    ax.set_ylabel("y across the slab [m]")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize="small", framealpha=0.8)
    if title is not None:
        ax.set_title(title)
    return ax


def _stress_contours(ax: Axes, xs: ArrayLike, ys: ArrayLike, sigma: ArrayLike) -> Any:
    """Filled contours of σ [Pa] (nx, ny) on xs × ys [m] in MPa, their lines and the colour bar, for
    :func:`stress_map` and :func:`road_stress_map`; returns σ in MPa."""
    s = np.asarray(sigma, dtype=float) * 1e-6
    filled = ax.contourf(xs, ys, s.T, levels=20, cmap="viridis")
    ax.contour(xs, ys, s.T, levels=filled.levels, colors="k", linewidths=0.3, alpha=0.4)
    ax.figure.colorbar(filled, ax=ax, shrink=0.85, label="bottom-fibre stress σ1 [MPa]")
    return s


def road_stress_map(
    x: ArrayLike,
    y: ArrayLike,
    sigma: ArrayLike,
    slabs: Sequence[tuple[float, float]],
    ly: float,
    paths: Sequence[float] = (),
    ax: Axes | None = None,
    title: str | None = None,
) -> Axes:
    """Contours of a bottom-fibre stress field σ [Pa] (shape (nx, ny)) over a road of slabs, on the
    road's lines x (nx,) [m] (NaN columns in the joints) × y (ny,) [m], drawn in MPa: each slab's
    outline ``slabs`` (x_start, x_end) [m], the joints dotted as on :func:`road_space_time`, the wheel
    paths y [m] (dashed) and the largest value marked with its slab (e.g.
    :meth:`pavedyn.results.StudyResult.peak_stress_map` over a road: ``slab_starts_m``,
    ``slab_ends_m``)."""
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(10.0, 3.6), layout="constrained")
    xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    s = _stress_contours(ax, xs, ys, sigma)
    for lo, hi in slabs:
        ax.plot([lo, hi, hi, lo, lo], [0.0, 0.0, ly, ly, 0.0], color="k", lw=1.0)
    for k, ((_, hi), (lo, _)) in enumerate(pairwise(slabs)):
        ax.axvline(0.5 * (hi + lo), color="k", lw=0.8, ls=":", label="joint" if k == 0 else None)
    x_end = float(slabs[-1][1]) if slabs else float(np.nanmax(xs))
    for k, yp in enumerate(paths):
        ax.plot([0.0, x_end], [yp, yp], color="w", ls="--", lw=1.0, label="wheel path" if k == 0 else None)
    i, j = np.unravel_index(int(np.nanargmax(s)), s.shape)
    on = next((n for n, (lo, hi) in enumerate(slabs, start=1) if lo <= xs[i] <= hi), 0)
    ax.plot(
        xs[i], ys[j], "r+", ms=10, mew=2, clip_on=False,
        label=f"max {s[i, j]:.3f} MPa, slab {on} (x = {xs[i]:.2f} m)",
    )  # fmt: skip
    ax.set_xlabel("x along the road [m]")
    ax.set_ylabel("y across [m]")
    ax.grid(False)
    ax.legend(loc="upper right", fontsize="small", framealpha=0.8)
    if title is not None:
        ax.set_title(title)
    return ax


def road_space_time(
    x: ArrayLike,
    t: ArrayLike,
    w: ArrayLike,
    gaps: Sequence[tuple[float, float]] = (),
    x_front: ArrayLike | None = None,
    ax: Axes | None = None,
    title: str | None = None,
) -> Axes:
    """The deflection w [m] (shape (nt, nx)) under a wheel path along the road, x (nx,) [m], against
    time t (nt,) [s], drawn in mm as a space–time map, each joint's opening ``gaps`` (x_start, x_end)
    [m] marked, and the first axle's position ``x_front`` (nt,) [m] (dashed) if given
    (:class:`pavedyn.road_outputs.RoadMap`)."""
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8.0, 4.4), layout="constrained")
    xs, ts = np.asarray(x, dtype=float), np.asarray(t, dtype=float)
    wm = np.asarray(w, dtype=float) * 1e3
    top = float(np.nanmax(np.abs(wm))) or 1.0
    mesh = ax.pcolormesh(xs, ts, wm, shading="nearest", cmap="RdBu_r", vmin=-top, vmax=top, rasterized=True)
    ax.figure.colorbar(mesh, ax=ax, shrink=0.85, label="deflection w [mm] (downwards positive)")
    for k, (lo, hi) in enumerate(gaps):
        ax.axvline(0.5 * (lo + hi), color="k", lw=0.8, ls=":", label="joint" if k == 0 else None)
    if x_front is not None:
        ax.plot(np.asarray(x_front, dtype=float), ts, color="k", lw=0.8, ls="--", label="first axle")
    ax.set_xlim(float(xs[0]), float(xs[-1]))
    ax.set_ylim(float(ts[0]), float(ts[-1]))
    ax.set_xlabel("x along the road [m]")
    ax.set_ylabel("time [s]")
    ax.grid(False)
    if gaps or x_front is not None:
        ax.legend(loc="upper left", fontsize="small", framealpha=0.8, frameon=True)
    if title is not None:
        ax.set_title(title)
    return ax


def lte_vs_speed(
    summary: pd.DataFrame,
    static: Sequence[float] = (),
    ax: Axes | None = None,
) -> Axes:
    """The load transfer efficiency ``lte_j<i>`` of each joint against speed, one colour per joint, one
    line style per variant; ``static`` (one per joint): the static LTE under the first axle's static
    load, drawn dashed."""
    ax = _axes(ax)
    joints = sorted(int(c[5:]) for c in summary.columns if re.fullmatch(r"lte_j\d+", c))
    styles = ["-", "--", ":", "-."]
    colours = [f"C{i % 10}" for i in range(len(joints))]
    for v, (name, rows) in enumerate(summary.groupby("variant", sort=False)):
        for i, j in enumerate(joints):
            ax.plot(
                rows["speed_kmh"], rows[f"lte_j{j}"], marker="o", ms=2.5, color=colours[i],
                ls=styles[v % len(styles)], label=f"joint {j}, variant {name}",
            )  # fmt: skip
    for i, value in enumerate(static[: len(joints)]):
        ax.axhline(value, color=colours[i], lw=0.8, ls=(0, (6, 3)), alpha=0.7)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("LTE = w(leave face)/w(approach face) [–]")
    values = summary[[f"lte_j{j}" for j in joints]].to_numpy(dtype=float) if joints else np.zeros(1)
    top = float(np.nanmax(values, initial=0.0))
    ax.set_ylim(0.0, max(1.05, top + 0.05))  # a moving LTE may exceed 1 (the other axles, vibration)
    ax.legend(fontsize="small", ncol=2)
    return ax


def dlc_vs_speed(stats: pd.DataFrame, axle_ids: Sequence[int], ax: Axes | None = None) -> Axes:
    """The dynamic load coefficient of each axle against speed across the seeds of a study over seeds
    (``stats``: :func:`pavedyn.results.seed_statistics`): the mean (solid, markers) and the band up to the
    95th percentile (shaded, its edge dashed), one colour per axle, one line style per variant."""
    ax = _axes(ax)
    styles = ["-", "--", ":", "-."]
    groups = list(stats.groupby("variant", sort=False))
    for v, (name, rows) in enumerate(groups):
        speed = rows["speed_kmh"].to_numpy(dtype=float)
        for i, a in enumerate(axle_ids):
            colour = f"C{i % 10}"
            mean = rows[f"dlc{a}_mean"].to_numpy(dtype=float)
            p95 = rows[f"dlc{a}_p95"].to_numpy(dtype=float)
            label = f"axle {a}" + (f", variant {name}" if len(groups) > 1 else "")
            ax.plot(speed, mean, marker="o", ms=2.5, color=colour, ls=styles[v % len(styles)], label=label)
            ax.fill_between(speed, mean, p95, color=colour, alpha=0.15, lw=0)
            ax.plot(speed, p95, color=colour, lw=0.7, ls=(0, (4, 2)))
    seeds = int(stats["n_seeds"].max()) if len(stats) else 0
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("DLC = std F / G [–]")
    ax.set_title(f"DLC over {seeds} profile realisations: mean, band to the 95th percentile")
    _include_zero(ax)
    ax.legend(fontsize="small", ncol=2)
    return ax
