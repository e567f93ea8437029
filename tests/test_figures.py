"""The figures of a run: what each shows (variants together, reference lines, y ranges, the paper's
extremes, axle entry and exit), the files written, and the column labels shared with the report.

The figures are inspected through matplotlib's artists (lines, patches, limits), not pixels.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from pavedyn import plotting
from pavedyn.coupling import schedule
from pavedyn.io.output import FIGURE_DPI, write_figures
from pavedyn.results import PassageResult, StudyResult, on_slab_intervals

AXLES = (3, 4, 5)
G = (33.2e3, 47.2e3, 47.2e3)
SPEEDS = np.arange(5.0, 131.0, 5.0)


def _summary(**extra: np.ndarray) -> pd.DataFrame:
    """A summary of two variants whose w_max varies by 4 % over the speeds (as the paper's does)."""
    rows = []
    for name, phase in (("a", 0.0), ("b", 1.0)):
        for k, v in enumerate(SPEEDS):
            row = {
                "variant": name,
                "speed_kmh": v,
                "w_max_mm": 0.0740 + 0.0015 * np.sin(k + phase),  # 0.0725 … 0.0755: ±2 %
                **{f"dF{a}_kN": 2.3 + 0.05 * np.cos(k + phase) for a in AXLES},
            }
            row.update({key: float(values[k]) for key, values in extra.items()})
            rows.append(row)
    return pd.DataFrame(rows)


def _visible(fig: Figure) -> list[Axes]:
    return [ax for ax in fig.axes if ax.get_visible()]


def _legend_texts(fig: Figure) -> list[str]:
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


def _data_lines(ax: Axes) -> list[matplotlib.lines.Line2D]:
    """The lines of one variant each (solid, not the dashed references)."""
    return [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]


@pytest.mark.parametrize(
    ("column", "label"),
    [
        ("w_max_mm", "w max [mm]"),
        ("speed_kmh", "speed [km/h]"),
        ("dF3_kN", "ΔF3 [kN]"),
        ("stdF12_kN", "std F12 [kN]"),
        ("dlc4", "DLC4 [–]"),
        ("sigma_max_MPa_p2", "σ max at probe 2 [MPa]"),
        ("P_peak5_kN", "peak load P5 [kN]"),
        ("w_slab_max_mm", "w max over the slab [mm]"),
        ("w_edge_max_mm", "w edge max [mm]"),  # unknown: spelled out from its unit suffix
        ("steps", "steps"),
    ],
)
def test_column_labels(column: str, label: str) -> None:
    assert plotting.column_label(column) == label


def test_variants_share_one_speed_figure_whose_axes_start_at_zero() -> None:
    summary = _summary()
    fig = plotting.speeds_figure(summary, AXLES, G)
    axes = _visible(fig)
    assert len(axes) == 1 + len(AXLES)  # w_max and ΔF_j; no stress or DAF panel without those columns
    for ax in axes:
        assert len(_data_lines(ax)) == 2, "one line per variant, both in the same panel"
        lo, hi = ax.get_ylim()
        assert lo == 0.0
        # the ±2 % variation of w_max takes a few per cent of the axis, not all of it
        col = ax.get_ylabel()
        values = summary["w_max_mm" if col == "w max [mm]" else "dF3_kN"]
        assert (values.max() - values.min()) / (hi - lo) < 0.1
    assert _legend_texts(fig)[:2] == ["variant a", "variant b"]
    assert plotting.PAPER_LABEL not in _legend_texts(fig)
    # one x label per column of panels, on the lowest
    assert [ax.get_xlabel() for ax in axes] == ["", "", "speed [km/h]", "speed [km/h]"]


def test_reported_extremes_are_overlaid_and_labelled_as_the_papers() -> None:
    reported = [("a", "w_max_mm", 120.0, 0.07562), ("b", "dF4_kN", 85.0, 2.31), ("a", "dF9_kN", 5.0, 1.0)]
    fig = plotting.speeds_figure(_summary(), AXLES, G, reported)
    assert plotting.PAPER_LABEL in _legend_texts(fig)
    by_label = {ax.get_ylabel(): ax for ax in _visible(fig)}
    for label, (speed, value) in (("w max [mm]", (120.0, 0.07562)), ("ΔF4 [kN]", (85.0, 2.31))):
        marks = [ln for ln in by_label[label].get_lines() if ln.get_marker() == "D"]
        assert len(marks) == 1
        assert list(marks[0].get_xdata()) == [speed] and list(marks[0].get_ydata()) == [value]
    assert not [ln for ln in by_label["ΔF3 [kN]"].get_lines() if ln.get_marker() == "D"]


def test_stress_and_daf_panels_with_their_references() -> None:
    n = SPEEDS.size
    summary = _summary(
        sigma_max_MPa=np.linspace(1.50, 1.56, n),
        sigma_qs_max_MPa=np.full(n, 1.49),
        w_qs_max_mm=np.full(n, 0.0730),
        daf_w=np.linspace(1.00, 1.04, n),
        daf_sigma=np.linspace(1.01, 1.05, n),
    )
    fig = plotting.speeds_figure(summary, AXLES, G)
    by_label = {ax.get_ylabel(): ax for ax in _visible(fig)}
    assert set(by_label) == {"w max [mm]", "ΔF3 [kN]", "ΔF4 [kN]", "ΔF5 [kN]", "σ max [MPa]", "DAF [–]"}
    for label, ref in (("w max [mm]", 0.0730), ("σ max [MPa]", 1.49)):
        dashed = [ln for ln in by_label[label].get_lines() if ln.get_linestyle() == "--"]
        assert len(dashed) == 1 and np.allclose(dashed[0].get_ydata(), ref)
        assert by_label[label].get_ylim()[0] == 0.0
    daf = by_label["DAF [–]"]
    assert [ln.get_linestyle() for ln in daf.get_lines()].count("--") == 1  # DAF = 1
    lo, hi = daf.get_ylim()
    assert lo <= 0.9 and hi >= 1.1
    assert len(daf.get_lines()) == 2 * 2 + 1  # daf_w and daf_sigma per variant, and the reference


def _passage(variant: str, sched_speed: float, offsets: tuple[float, ...], sign: float) -> PassageResult:
    sched = schedule(offsets, 6.0, sched_speed)
    t = np.linspace(0.0, sched.duration, 200)
    F = -np.asarray(G) * (1.0 + sign * 0.04 * np.sin(8.0 * t))[:, None]
    return PassageResult(
        variant=variant,
        speed_kmh=sched_speed * 3.6,
        summary={},
        t=t,
        x_front=sched_speed * t,
        w_mid=7e-5 * np.sin(np.pi * t / t[-1]),
        F=F,
        r=np.zeros((t.size, 5)),
        on_slab_s=on_slab_intervals(sched),
    )


def test_on_slab_intervals_are_offset_over_speed() -> None:
    """Axle j enters at offset_j / v and leaves at (offset_j + lx) / v (point contact, x0 = 0)."""
    offsets, lx, v = (0.0, 3.85, 5.2), 6.0, 10.0
    got = on_slab_intervals(schedule(offsets, lx, v))
    expected = [[o / v, (o + lx) / v] for o in offsets]
    np.testing.assert_allclose(got, expected, rtol=1e-12)


def test_passage_figure_marks_entry_exit_and_static_loads() -> None:
    offsets = (0.0, 3.85, 5.2)
    passages = [_passage("a", 16.0, offsets, 1.0), _passage("b", 16.0, offsets, -1.0)]
    fig = plotting.passages_figure(passages, AXLES, G)
    axes = _visible(fig)
    assert len(axes) == 1 + len(AXLES)
    assert [ax.get_xlabel() for ax in axes] == ["", "", "", "time [s]"]  # one time axis label
    intervals = passages[0].on_slab_s
    for j, ax in enumerate(axes[1:]):
        assert len(_data_lines(ax)) == 2
        refs = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
        assert len(refs) == 1 and np.allclose(refs[0].get_ydata(), -G[j] * 1e-3)
        lo, hi = ax.get_ylim()
        # a ±4 % force variation is not blown up to the whole axis: at least −G ± 15 % is shown
        assert lo <= -G[j] * 1e-3 * 1.15 and hi >= -G[j] * 1e-3 * 0.85
        (span,) = ax.patches
        x0, x1 = span.get_x(), span.get_x() + span.get_width()
        np.testing.assert_allclose([x0, x1], intervals[j], rtol=1e-12)
    marks = sorted(t.get_text() for t in axes[0].texts)
    assert marks == sorted(f"{a} {w}" for a in AXLES for w in ("in", "out"))
    vertical = [ln for ln in axes[0].get_lines() if ln.get_linestyle() == ":"]
    np.testing.assert_allclose(sorted(ln.get_xdata()[0] for ln in vertical), np.sort(intervals.ravel()))
    assert axes[0].get_ylim()[0] <= 0.0  # the deflection from 0


def test_write_figures_one_file_pair_per_figure(tmp_path: Path) -> None:
    offsets = (0.0, 3.85, 5.2)
    passages = tuple(
        _passage(v, s / 3.6, offsets, sign) for v, sign in (("a", 1.0), ("b", -1.0)) for s in (36.0, 72.0)
    )
    summary_rows = _summary()
    for p in passages:  # every summary column the figures read
        row = summary_rows[(summary_rows["variant"] == p.variant)].iloc[0]
        p.summary.update(
            {k: float(row[k]) for k in summary_rows.columns if k not in ("variant", "speed_kmh")}
        )
    result = StudyResult(passages=passages, axle_ids=AXLES, dof_names=("a",) * 5, G=G)
    figures = write_figures(result, tmp_path / "figures", [70.0])
    names = sorted(p.name for p in (tmp_path / "figures").iterdir())
    assert names == ["passage_72kmh.png", "passage_72kmh.svg", "speed.png", "speed.svg"]
    assert [path for _, path, _ in figures] == ["figures/speed.png", "figures/passage_72kmh.png"]
    for _, path, png in figures:
        assert (tmp_path / path).read_bytes() == png
        from PIL import Image

        with Image.open(tmp_path / path) as im:
            assert im.size[0] == 10 * FIGURE_DPI
    svg = (tmp_path / "figures" / "speed.svg").read_text(encoding="utf-8")
    assert "<dc:date>" not in svg  # reproducible: no date in the metadata
    assert "variant a" in svg  # text kept as text (svg.fonttype none)
