"""Writing a study's results into an output directory, all or nothing.

Everything is written into a temporary sibling of the target, which is renamed onto the target only once
complete: an interrupted or failed run leaves no half result, and an existing non-empty directory is
replaced only when asked to (``overwrite``).
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import tomli_w

from pavedyn._version import __version__
from pavedyn.errors import InputError
from pavedyn.results import StudyResult

SUMMARY_FLOAT_FORMAT = "%.10g"


def check_target(out: Path, overwrite: bool) -> None:
    """Refuse an existing non-empty directory (or a file) unless ``overwrite``."""
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {str(out)!r} exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        raise InputError(f"--out {str(out)!r} exists and is not empty; pass --overwrite to replace it")


@contextlib.contextmanager
def staged_directory(out: Path, overwrite: bool) -> Iterator[Path]:
    """A temporary sibling of ``out`` to write into; renamed onto ``out`` if the block completes."""
    check_target(out, overwrite)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    umask = os.umask(0)
    os.umask(umask)
    tmp.chmod(0o777 & ~umask)  # mkdtemp's 0o700 would otherwise become the result's mode
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    if out.exists():
        old = out.parent / f".{out.name}.old-{os.getpid()}"
        out.rename(old)
    tmp.rename(out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_summary(result: StudyResult, path: Path) -> None:
    result.summary().to_csv(path, index=False, float_format=SUMMARY_FLOAT_FORMAT)


def write_histories(result: StudyResult, path: Path) -> None:
    """Time histories as NetCDF-4 (compressed), variant × speed × sample."""
    ds = result.to_xarray()
    encoding = {name: {"zlib": True, "complevel": 4, "dtype": "float32"} for name in ds.data_vars}
    ds.to_netcdf(path, engine="h5netcdf", encoding=encoding)


def write_resolved_case(resolved: dict[str, Any], path: Path, header: str) -> None:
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
        "command": command,
        "timings_s": timings,
        **extra,
    }


def write_json(data: dict[str, Any], path: Path) -> None:
    path.write_text(json.dumps(data, indent=2, default=str) + "\n", encoding="utf-8")


def save_figure(fig: Any, stem: Path) -> list[Path]:
    """Save a matplotlib figure as PNG and SVG next to each other; closes it."""
    import matplotlib.pyplot as plt

    paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
    fig.savefig(paths[0], dpi=120)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths


def write_figures(result: StudyResult, folder: Path, speed_kmh: float | None = None) -> list[Path]:
    """The paper's Figs. 4–11 (one file per variant) and the time courses at one speed."""
    import matplotlib

    matplotlib.use("Agg")
    from pavedyn import plotting

    folder.mkdir(exist_ok=True)
    summary = result.summary()
    paths: list[Path] = []
    for v in result.variants:
        paths += save_figure(plotting.study_figure(summary, v, result.axle_ids), folder / f"speed_{v}")
    speeds = result.speeds_kmh
    at = speed_kmh if speed_kmh is not None else min(speeds, key=lambda s: abs(s - 60.0))
    for v in result.variants:
        p = result.passage(v, at)
        paths += save_figure(plotting.passage_figure(p, result.axle_ids), folder / f"passage_{v}_{at:g}kmh")
    return paths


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
    extra_tables: dict[str, Callable[[Path], None]] | None = None,
) -> Path:
    """Write summary.csv, histories.nc, case.resolved.toml, run.json and figures into ``out``."""
    with staged_directory(out, overwrite) as tmp:
        write_summary(result, tmp / "summary.csv")
        write_histories(result, tmp / "histories.nc")
        write_resolved_case(
            resolved_case, tmp / "case.resolved.toml", f"case {case_name!r} with presets resolved"
        )
        for name, writer in (extra_tables or {}).items():
            writer(tmp / name)
        if figures:
            write_figures(result, tmp / "figures")
        write_json(run_metadata(command, timings, {"case": case_name, **result.attrs}), tmp / "run.json")
    return out
