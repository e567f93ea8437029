"""Writing a study's results into an output directory, all or nothing.

Everything is written into a temporary sibling of the target, which is renamed onto the target only once
complete: an interrupted or failed run leaves no half result. An existing non-empty directory is replaced
only when asked to (``overwrite``) and only if pavedyn wrote it (it holds a ``run.json`` of pavedyn's):
anything else is never deleted.
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pavedyn._version import __version__
from pavedyn.errors import InputError, OutputError
from pavedyn.io.names import clashing_names, name_problem

if TYPE_CHECKING:
    import pandas as pd

    from pavedyn.io.drawing import Drawer
    from pavedyn.results import PassageResult, StudyResult
    from pavedyn.road_outputs import RoadMap

SUMMARY_FLOAT_FORMAT = "%.10g"


@dataclass(frozen=True)
class Wording:
    """How errors name the output directory and the overwrite switch: the command line's options, or the
    Python API's arguments."""

    out: str
    overwrite: str


CLI = Wording(out="--out", overwrite="--overwrite")
API = Wording(out="out", overwrite="overwrite=True")


def is_pavedyn_output(folder: Path) -> bool:
    """Whether ``folder`` is an output directory pavedyn wrote: it holds pavedyn's run.json."""
    try:
        meta = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return False
    return isinstance(meta, dict) and "pavedyn" in meta and "command" in meta


def check_target(out: Path, overwrite: bool, wording: Wording = CLI) -> None:
    """Refuse a file, a place where no directory can be made, and an existing non-empty directory
    unless ``overwrite`` and pavedyn wrote it: checked before a run computes anything."""
    if out.exists() and not out.is_dir():
        raise InputError(f"{wording.out} {str(out)!r} exists and is not a directory")
    ancestor = out.absolute().parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(f"{wording.out} {str(out)!r}: {str(ancestor)!r} is not a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise InputError(f"{wording.out} {str(out)!r}: no permission to write into {str(ancestor)!r}")
    try:
        empty = not out.is_dir() or not any(out.iterdir())
    except OSError as err:
        raise OutputError(f"{wording.out} {str(out)!r}: cannot read the directory: {err}") from None
    if empty:
        return
    if not is_pavedyn_output(out):
        raise InputError(
            f"{wording.out} {str(out)!r} exists, is not empty and was not written by pavedyn (no run.json "
            f"of pavedyn's): it is never replaced, not even with {wording.overwrite}; choose another one"
        )
    if not overwrite:
        raise InputError(
            f"{wording.out} {str(out)!r} holds a previous result; pass {wording.overwrite} to replace it"
        )


def check_names(result: StudyResult) -> None:
    """Refuse variant names that cannot be file-name stems (a result built without a case file)."""
    problems = [f"variant {v!r}: {why}" for v in result.variants if (why := name_problem(v)) is not None]
    clashes = clashing_names(result.variants)
    problems += [f"variant {v!r}: differs from {other!r} only in case" for _, v, other in clashes]
    if problems:
        raise InputError("; ".join(problems))


@contextlib.contextmanager
def staged_directory(
    out: Path,
    overwrite: bool,
    *,
    wording: Wording = CLI,
    before_publish: Callable[[], None] | None = None,
) -> Iterator[Path]:
    """A temporary sibling of ``out`` to write into; renamed onto ``out`` if the block completes.

    ``before_publish()`` is called just before the rename and may raise to stop it (the command line's
    check that no interrupt arrived meanwhile); after it returns the result is published.
    """
    check_target(out, overwrite, wording)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    except OSError as err:
        raise OutputError(f"cannot create the output directory {str(out)!r}: {err}") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        tmp.chmod(0o777 & ~umask)  # mkdtemp's 0o700 would otherwise become the result's mode
        yield tmp
        if before_publish is not None:
            before_publish()
        _publish(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _publish(tmp: Path, out: Path) -> None:
    """Rename ``tmp`` onto ``out``; a previous result there is set aside first and put back on failure."""
    old = None
    if out.exists():
        old = out.parent / f".{out.name}.old-{os.getpid()}"
        out.rename(old)
    try:
        tmp.rename(out)
    except BaseException:
        if old is not None:
            old.rename(out)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_summary(result: StudyResult, path: Path) -> None:
    result.summary().to_csv(path, index=False, float_format=SUMMARY_FLOAT_FORMAT)


def write_summary_stats(result: StudyResult, path: Path) -> None:
    """summary_stats.csv of a study over seeds: per (variant, speed) the mean, standard deviation (n − 1)
    and 95th percentile (numpy's linear) across seeds (:func:`pavedyn.results.seed_statistics`)."""
    result.summary_stats().to_csv(path, index=False, float_format=SUMMARY_FLOAT_FORMAT)


def write_histories(result: StudyResult, path: Path) -> None:
    """Time histories as NetCDF-4 through xarray (compressed, float32): variant × speed × time on the
    output grid k·output_dt, units as attributes."""
    ds = result.to_xarray()
    # complevel 1: a third faster to write than 4 for 3 % more bytes (float32 histories compress little more)
    encoding = {name: {"zlib": True, "complevel": 1, "dtype": "float32"} for name in ds.data_vars}
    ds.to_netcdf(path, engine="h5netcdf", encoding=encoding)


def write_resolved_case(resolved: dict[str, Any], path: Path, header: str) -> None:
    import tomli_w

    text = tomli_w.dumps(resolved)
    path.write_text(f"# {header}\n{text}", encoding="utf-8")


def run_metadata(command: list[str], timings: dict[str, float], extra: dict[str, Any]) -> dict[str, Any]:
    import numba
    import numpy
    import scipy

    return {
        "pavedyn": __version__,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "machine": platform.machine(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "started_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": command,
        "timings_s": timings,
        **extra,
    }


def write_json(data: dict[str, Any], path: Path) -> None:
    path.write_text(json.dumps(data, indent=2, default=str) + "\n", encoding="utf-8")


FIGURE_DPI = 100
"""Resolution of the PNG figures: 1000 px across a 10 in figure, the report's width."""


def save_figure(fig: Any, stem: Path) -> bytes:
    """Save a matplotlib figure as ``stem``.png and ``stem``.svg; returns the PNG's bytes (for the report).

    Call inside ``matplotlib.rc_context(plotting.STYLE)`` so that both files use the style it was drawn in.
    """
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=FIGURE_DPI)
    png = buffer.getvalue()
    stem.with_suffix(".png").write_bytes(png)
    fig.savefig(stem.with_suffix(".svg"), format="svg", metadata={"Date": None})
    return png


def _nearest_speeds(available: tuple[float, ...], wanted: list[float] | None) -> list[float]:
    wanted = [60.0] if not wanted else wanted
    picked = [min(available, key=lambda s: abs(s - w)) for w in wanted]
    return list(dict.fromkeys(picked))


def _reported(comparison: pd.DataFrame | None) -> list[tuple[str, str, float, float]]:
    """The published extremes of a comparison table (:func:`pavedyn.compare.compare`) as points to overlay."""
    if comparison is None:
        return []
    return [
        (
            str(r["variant"]),
            str(r["quantity"]).split(" ", 1)[1],
            float(r["paper_speed_kmh"]),
            float(r["paper"]),
        )
        for _, r in comparison.iterrows()
    ]


@dataclass(frozen=True)
class FigureInputs:
    """What the speed and passage figures are drawn from, without the modal states: small and picklable,
    so that a drawing process (:mod:`pavedyn.io.drawing`) can take it.

    Attributes:
        summary: the study's summary table.
        axle_ids, G: the contact points' ids and static loads [N].
        reported: the published extremes to overlay, (variant, column, speed [km/h], value).
        w_static_mm: the quasi-static deflection of the figures' reference [mm], or None.
        passages: (speed [km/h], the passages of every variant at it) for each passage figure.
        road: over a road of slabs, (variant, speed [km/h], its space–time map, the static LTE of
            each joint) of the first variant at the first passage figure's speed; else None.
        stats: in a study over seeds, the statistics across seeds (summary_stats.csv): the DLC figure's;
            the speed figure then shows the mean over seeds of each column, the passage figures the first
            seed's passages. None otherwise.
    """

    summary: pd.DataFrame
    axle_ids: tuple[int, ...]
    G: tuple[float, ...]
    reported: list[tuple[str, str, float, float]]
    w_static_mm: float | None
    passages: list[tuple[float, list[PassageResult]]]
    road: tuple[str, float, RoadMap, tuple[float, ...]] | None = None
    stats: pd.DataFrame | None = None


def figure_inputs(
    result: StudyResult, passage_speeds_kmh: list[float] | None = None, comparison: pd.DataFrame | None = None
) -> FigureInputs:
    """The inputs of :func:`draw_figures` for ``result``: passage figures at the speeds nearest to
    ``passage_speeds_kmh`` (default 60 km/h), ``comparison``'s published values overlaid."""
    from dataclasses import replace

    speeds = _nearest_speeds(result.speeds_kmh, passage_speeds_kmh)
    passages = [
        (at, [replace(result.passage(v, at), states=None, road=None) for v in result.variants])
        for at in speeds
    ]
    road = None
    shown = result.passage(result.variants[0], speeds[0]) if result.passages else None
    if shown is not None and shown.road is not None:
        road = (shown.variant, shown.speed_kmh, shown.road.map, shown.road.lte_static)
    return FigureInputs(
        summary=result.summary(),
        axle_ids=tuple(int(a) for a in result.axle_ids),
        G=tuple(float(g) for g in result.G),
        reported=_reported(comparison),
        w_static_mm=result.w_static_max_mm,
        passages=passages,
        road=road,
        stats=result.summary_stats() if result.seeds else None,
    )


def draw_figures(inputs: FigureInputs, folder: Path) -> list[tuple[str, str, bytes]]:
    """figures/speed (extremes against speed, every variant in one figure, the paper's Figs. 4–11, with the
    published values overlaid) and figures/passage_<speed>kmh (time courses, every variant in one figure),
    PNG and SVG, into ``folder``. Returns (caption, path relative to ``folder``'s parent, PNG bytes) of
    each."""
    import matplotlib

    from pavedyn import plotting

    folder.mkdir(exist_ok=True)
    summary = inputs.summary
    if inputs.stats is not None:  # over seeds: each column's mean across seeds per (variant, speed)
        by = summary.drop(columns="seed").groupby(["variant", "speed_kmh"], sort=False)
        summary = by.mean().reset_index()
    out: list[tuple[str, str, bytes]] = []
    quasi_static = "w_qs_max_mm" in summary or inputs.w_static_mm is not None
    style: Any = plotting.STYLE  # matplotlib's stubs want literal rcParams keys
    with matplotlib.rc_context(style):
        fig = plotting.speeds_figure(summary, inputs.axle_ids, inputs.G, inputs.reported, inputs.w_static_mm)
        caption = (
            "Extremes of each passage against speed: the largest mid-slab deflection w max and the "
            "dispersion ΔF of each contact force"
            + (", the largest bottom-fibre stress" if "sigma_max_MPa" in summary else "")
            + (", the dynamic amplification factors" if "daf_w" in summary else "")
            + ". Each y axis starts at 0 (a DAF axis includes 1)"
            + ("; dashed: the quasi-static values" if quasi_static else "")
            + ("; open diamonds: the paper's reported extremes." if inputs.reported else ".")
        )
        if inputs.stats is not None:
            caption = "Mean over the seeds of each passage's extremes: " + caption[0].lower() + caption[1:]
        out.append((caption, f"{folder.name}/speed.png", save_figure(fig, folder / "speed")))
        if inputs.stats is not None:
            out.append(_dlc_figure(inputs.stats, inputs.axle_ids, folder))
        for at, passages in inputs.passages:
            fig = plotting.passages_figure(passages, inputs.axle_ids, inputs.G, inputs.w_static_mm)
            stem = f"passage_{at:g}kmh"
            caption = (
                f"Passage at {at:g} km/h: mid-slab deflection and contact forces against time. Dashed: "
                "the static axle loads −G"
                + (" and the quasi-static w max" if quasi_static else "")
                + "; shaded: while the axle is on the slab; dotted: axle entry and exit."
            )
            out.append((caption, f"{folder.name}/{stem}.png", save_figure(fig, folder / stem)))
        if inputs.road is not None:
            out.extend(_road_figures(inputs.road, summary, folder))
    return out


def _dlc_figure(stats: pd.DataFrame, axle_ids: tuple[int, ...], folder: Path) -> tuple[str, str, bytes]:
    """figures/dlc_speed: the DLC against speed across seeds (inside the style's context)."""
    from matplotlib.figure import Figure

    from pavedyn import plotting

    fig = Figure(figsize=(8.0, 4.6), layout="constrained")
    plotting.dlc_vs_speed(stats, axle_ids, ax=fig.add_subplot())
    n = int(stats["n_seeds"].max())
    caption = (
        f"Dynamic load coefficient DLC = std F / G of each axle against speed over {n} realisations of the "
        "random road profile (study.seeds): the mean (solid) and the band up to the 95th percentile "
        "(shaded; summary_stats.csv)."
    )
    return caption, f"{folder.name}/dlc_speed.png", save_figure(fig, folder / "dlc_speed")


def _road_figures(
    road: tuple[str, float, RoadMap, tuple[float, ...]], summary: pd.DataFrame, folder: Path
) -> list[tuple[str, str, bytes]]:
    """figures/road_space_time_<variant>_<speed>kmh and figures/road_lte (inside the style's context)."""
    from matplotlib.figure import Figure

    from pavedyn import plotting

    variant, at, m, static = road
    out = []
    fig = Figure(figsize=(8.0, 4.6), layout="constrained")  # no pyplot: nothing registered to close
    plotting.road_space_time(
        m.x, m.t, m.w, m.gaps, m.x_front, ax=fig.add_subplot(),
        title=f"Variant {variant} at {at:g} km/h: deflection on the first axle's wheel path y = {m.y:g} m",
    )  # fmt: skip
    stem = f"road_space_time_{variant}_{at:g}kmh"
    caption = (
        f"Variant {variant} at {at:g} km/h: the deflection along the road's wheel path (y = {m.y:g} m) "
        "against time, from the stored modal states; dotted: the joints; dashed: the first axle."
    )
    out.append((caption, f"{folder.name}/{stem}.png", save_figure(fig, folder / stem)))
    fig = Figure(figsize=(8.0, 4.4), layout="constrained")
    plotting.lte_vs_speed(summary, static, ax=fig.add_subplot())
    caption = (
        "Load transfer efficiency of each joint, w(leave face)/w(approach face) on the first axle's "
        "wheel path as that axle reaches the joint, against speed; long dashes: the static LTE under "
        "the first axle's static load at the same place."
    )
    out.append((caption, f"{folder.name}/road_lte.png", save_figure(fig, folder / "road_lte")))
    return out


def write_figures(
    result: StudyResult,
    folder: Path,
    passage_speeds_kmh: list[float] | None = None,
    comparison: pd.DataFrame | None = None,
) -> list[tuple[str, str, bytes]]:
    """The figures of :func:`draw_figures`, and with stresses the peak stress map
    (:func:`write_stress_map`), PNG and SVG, into ``folder``.

    Returns (caption, path relative to ``folder``'s parent, PNG bytes) of each figure.
    """
    out = draw_figures(figure_inputs(result, passage_speeds_kmh, comparison), folder)
    return out + _stress_maps(result, folder)


def _stress_maps(result: StudyResult, folder: Path) -> list[tuple[str, str, bytes]]:
    """The stress map with stresses (drawn where the modal states are: in this process)."""
    if result.stress_model is None or not result.passages:
        return []
    import matplotlib

    from pavedyn import plotting

    folder.mkdir(exist_ok=True)
    style: Any = plotting.STYLE
    with matplotlib.rc_context(style):
        return [write_stress_map(result, folder)]


def _lap(phases: dict[str, float], name: str, since: float) -> float:
    now = time.perf_counter()
    phases[name] = now - since
    return now


def write_stress_map(result: StudyResult, folder: Path) -> tuple[str, str, bytes]:
    """The peak bottom-fibre stress map of the passage with the largest ``sigma_max_MPa``
    (:meth:`StudyResult.peak_stress_map`) as ``stress_map_<variant>_<speed>kmh``, PNG and SVG: (caption,
    path of the PNG in the output directory, its bytes), as :func:`write_figures` gives each figure.
    Over a road of slabs, the road's map (:func:`pavedyn.plotting.road_stress_map`)."""
    from matplotlib.figure import Figure

    from pavedyn import plotting

    peak = result.peak_stress_map()
    v, at = peak.attrs["variant"], peak.attrs["speed_kmh"]
    if "slab_starts_m" in peak.attrs:  # over a road of slabs
        return _road_stress_map(peak, folder)
    fig = Figure(figsize=(8.0, 4.4), layout="constrained")  # no pyplot: nothing registered to close
    plotting.stress_map(
        peak["x"].values,
        peak["y"].values,
        peak.values,
        peak.attrs["lx_m"],
        peak.attrs["ly_m"],
        peak.attrs["paths_m"],
        ax=fig.add_subplot(),
        title=f"Variant {v} at {at:g} km/h\nlargest bottom-fibre stress at each point over the passage",
    )
    stem = f"stress_map_{v}_{at:g}kmh"
    png = save_figure(fig, folder / stem)
    caption = (
        f"Variant {v} at {at:g} km/h (the passage with the largest sigma_max_MPa): the largest "
        "bottom-fibre principal stress at each point of the slab over the passage"
    )
    return caption, f"{folder.name}/{stem}.png", png


def _road_stress_map(peak: Any, folder: Path) -> tuple[str, str, bytes]:
    """:func:`write_stress_map` over a road: the map along the whole road, its joints and slabs."""
    import numpy as np
    from matplotlib.figure import Figure

    from pavedyn import plotting

    v, at = peak.attrs["variant"], peak.attrs["speed_kmh"]
    slabs = list(zip(peak.attrs["slab_starts_m"], peak.attrs["slab_ends_m"], strict=True))
    fig = Figure(figsize=(10.0, 3.6), layout="constrained")  # no pyplot: nothing registered to close
    plotting.road_stress_map(
        peak["x"].values, peak["y"].values, peak.values, slabs, peak.attrs["ly_m"], peak.attrs["paths_m"],
        ax=fig.add_subplot(),
        title=f"Variant {v} at {at:g} km/h: largest bottom-fibre stress at each point of the road over the "
        "passage",
    )  # fmt: skip
    stem = f"stress_map_{v}_{at:g}kmh"
    png = save_figure(fig, folder / stem)
    top = peak.where(peak["slab"] > 0)
    i = int(np.nanargmax(top.values)) // top.shape[1]
    caption = (
        f"Variant {v} at {at:g} km/h (the passage with the largest sigma_max_MPa): the largest "
        "bottom-fibre principal stress at each point of the road over the passage; dotted: the joints; "
        f"dashed: the wheel paths; +: the largest, {float(top.max()) * 1e-6:.3f} MPa on slab "
        f"{int(peak['slab'].values[i])} at x = {float(peak['x'].values[i]):.2f} m"
    )
    return caption, f"{folder.name}/{stem}.png", png


FILE_DESCRIPTIONS = {
    "summary.csv": "one row per variant and speed (and seed): the extremes of each passage",
    "summary_stats.csv": "per variant and speed, across the seeds: mean, std (n − 1), 95th percentile",
    "histories.nc": "time histories (NetCDF-4): variant × speed (× seed) × time",
    "case.resolved.toml": "the case with its presets resolved: runs again as it is",
    "run.json": "versions, platform, command, timings",
    "report.html": "this page (self-contained)",
    "paper_comparison.csv": "the paper's reported extremes beside pavedyn's",
}


def _describe(name: str) -> str:
    if name in FILE_DESCRIPTIONS:
        return FILE_DESCRIPTIONS[name]
    if name.startswith("figures/"):
        return "figure, " + ("vector (SVG)" if name.endswith(".svg") else "bitmap (PNG), shown above")
    return ""


def write_report(
    folder: Path,
    *,
    result: StudyResult,
    case_name: str,
    case_overview: list[tuple[str, Any]],
    comparison: pd.DataFrame | None,
    figures: list[tuple[str, str, bytes]],
    metadata: dict[str, Any],
) -> None:
    """report.html in ``folder``, listing every file of the folder (and run.json, written after it)."""
    from pavedyn.report import Figure, build_report

    present = {p.relative_to(folder).as_posix(): p.stat().st_size for p in folder.rglob("*") if p.is_file()}
    names = sorted({*present, "report.html", "run.json"}, key=lambda n: (n.count("/"), n))
    text = build_report(
        case_name=case_name,
        summary=result.summary(),
        case_overview=case_overview,
        metadata=metadata,
        resolved_case_toml=(folder / "case.resolved.toml").read_text(encoding="utf-8"),
        figures=[Figure(caption, png, path) for caption, path, png in figures],
        comparison=comparison,
        files=[(n, present.get(n), _describe(n)) for n in names],
    )
    (folder / "report.html").write_text(text, encoding="utf-8")


@contextlib.contextmanager
def _ending_on_failure(drawer: Drawer | None) -> Iterator[None]:
    try:
        yield
    except BaseException:
        if drawer is not None:
            drawer.abort()
        raise


def write_study(
    result: StudyResult,
    out: Path,
    *,
    resolved_case: dict[str, Any],
    case_name: str,
    command: list[str],
    timings: dict[str, float],
    overwrite: bool = False,
    figures: bool = True,
    histories: bool = True,
    report: bool = True,
    passage_speeds_kmh: list[float] | None = None,
    case_overview: list[tuple[str, Any]] | None = None,
    comparison: pd.DataFrame | None = None,
    extra_tables: dict[str, Callable[[Path], None]] | None = None,
    metadata: dict[str, Any] | None = None,
    wording: Wording = CLI,
    before_publish: Callable[[], None] | None = None,
    drawer: Drawer | None = None,
    clock: tuple[float, float] | None = None,
) -> Path:
    """Write summary.csv, histories.nc, case.resolved.toml, run.json, figures/ and report.html into
    ``out``, all or nothing (:func:`staged_directory`). ``comparison`` is written as
    paper_comparison.csv and shown in the report. ``command`` is recorded in run.json as given.

    run.json's ``timings_s`` are ``timings`` (the run's phases before the writing, [s]), then ``write``:
    from here, or with ``clock`` = (the run's start, the end of its last phase) on ``time.perf_counter``
    from that end, so that the phases follow each other without a gap; and with ``clock`` also
    ``total``, the run's wall time until run.json is written (the sum of the phases).

    Raises :class:`InputError` for a target that may not be replaced or a variant name that cannot be
    a file name (before anything is written), :class:`OutputError` if writing fails. With ``drawer``
    (:func:`pavedyn.io.drawing.figure_process`) the speed and passage figures are drawn in that process while
    this one writes the tables and histories."""
    check_names(result)
    t0 = time.perf_counter() if clock is None else clock[1]

    def timed() -> dict[str, float]:
        now = time.perf_counter()
        return {**timings, "write": now - t0, **({} if clock is None else {"total": now - clock[0]})}

    try:
        # The drawing process ends before a failed run's directory is removed: it draws into it.
        with (
            staged_directory(out, overwrite, wording=wording, before_publish=before_publish) as tmp,
            _ending_on_failure(drawer),
        ):
            phases: dict[str, float] = {}  # where the writing's time goes (run.json's write_s)
            tick = time.perf_counter()
            drawing = (
                figures
                and drawer is not None
                and drawer.submit(figure_inputs(result, passage_speeds_kmh, comparison), tmp / "figures")
            )
            write_summary(result, tmp / "summary.csv")
            if result.seeds:
                write_summary_stats(result, tmp / "summary_stats.csv")
            tick = _lap(phases, "summary", tick)
            if histories:
                write_histories(result, tmp / "histories.nc")
                tick = _lap(phases, "histories", tick)
            header = f"case {case_name!r} with presets resolved"
            write_resolved_case(resolved_case, tmp / "case.resolved.toml", header)
            if comparison is not None:
                comparison.to_csv(tmp / "paper_comparison.csv", index=False, float_format="%.6g")
            for name, writer in (extra_tables or {}).items():
                writer(tmp / name)
            tick = time.perf_counter()
            if drawing and drawer is not None:
                figs = drawer.collect() + _stress_maps(result, tmp / "figures")
            elif figures:
                figs = write_figures(result, tmp / "figures", passage_speeds_kmh, comparison)
            else:
                figs = []
            tick = _lap(phases, "figures", tick) if figures else tick
            meta = run_metadata(command, timings, {"case": case_name, **(metadata or {}), **result.attrs})
            if report:
                meta["timings_s"] = timed()
                write_report(
                    tmp,
                    result=result,
                    case_name=case_name,
                    case_overview=case_overview or [],
                    comparison=comparison,
                    figures=figs,
                    metadata=meta,
                )
                _lap(phases, "report", tick)
            meta["timings_s"] = timed()
            meta["write_s"] = phases
            write_json(meta, tmp / "run.json")
    except OSError as err:
        raise OutputError(f"cannot write the outputs into {str(out)!r}: {err}; nothing was written") from None
    return out
