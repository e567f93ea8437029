"""Figures. Each function takes ``ax=None`` (a new figure then), returns the Axes and never shows.

matplotlib is imported inside the functions so that the rest of pavedyn does not need it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from pavedyn.results import PassageResult

LABELS = {
    "w_max_mm": "max mid-slab deflection w_max [mm]",
    "w_min_mm": "min mid-slab deflection [mm]",
}


def _label(column: str) -> str:
    if column in LABELS:
        return LABELS[column]
    if column.startswith("dF") and column.endswith("_kN"):
        return f"dispersion of contact force ΔF{column[2:-3]} [kN]"
    if column.startswith("stdF") and column.endswith("_kN"):
        return f"std of contact force F{column[4:-3]} [kN]"
    return column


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
    ax.set_ylabel(_label(column))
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


def study_figure(summary: pd.DataFrame, variant: str, axle_ids: Sequence[int]) -> Figure:
    """The paper's Figs. 4–7 (variant a) or 8–11 (variant b): w_max and ΔF_j against speed."""
    import matplotlib.pyplot as plt

    columns = ["w_max_mm", *[f"dF{a}_kN" for a in axle_ids]]
    ncols = 2
    nrows = int(np.ceil(len(columns) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(10.0, 3.6 * nrows), layout="constrained", squeeze=False)
    for ax, col in zip(axes.flat, columns, strict=False):
        summary_vs_speed(summary, col, ax=ax, variants=[variant])
        ax.get_legend().remove()
    for ax in list(axes.flat)[len(columns) :]:
        ax.set_visible(False)
    fig.suptitle(f"Variant {variant}: maxima over each passage against speed")
    return fig


def passage_figure(passage: PassageResult, axle_ids: Sequence[int]) -> Figure:
    """Time courses of one passage: mid-slab deflection and every contact force."""
    import matplotlib.pyplot as plt

    names = ["w_mid", *[f"F{a}" for a in axle_ids]]
    fig, axes = plt.subplots(
        len(names), 1, figsize=(8.0, 2.2 * len(names)), sharex=True, layout="constrained"
    )
    for ax, q in zip(np.atleast_1d(axes), names, strict=True):
        time_course(passage, axle_ids, q, ax=ax)
        ax.set_title("")
    fig.suptitle(f"Variant {passage.variant}, {passage.speed_kmh:g} km/h")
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
    s = np.asarray(sigma, dtype=float) * 1e-6
    filled = ax.contourf(xs, ys, s.T, levels=20, cmap="viridis")
    ax.contour(xs, ys, s.T, levels=filled.levels, colors="k", linewidths=0.3, alpha=0.4)
    ax.figure.colorbar(filled, ax=ax, shrink=0.85, label="bottom-fibre stress σ1 [MPa]")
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
