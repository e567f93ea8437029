"""``pavedyn calibrate``: identify case parameters from target study results."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import click

from pavedyn.errors import PavedynError


class _Progress:
    """One line per residual evaluation and per finished start, on stderr."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.t0 = time.perf_counter()

    def __call__(self, e: dict[str, Any]) -> None:
        if self.quiet:
            return
        t = time.perf_counter() - self.t0
        if e["event"] == "start":
            click.echo(f"[{t:7.1f} s] start {e['start']}", err=True)
        elif e["event"] == "eval":
            failed = f"  (failed: {e['failed'].splitlines()[0]})" if e.get("failed") else ""
            click.echo(
                f"[{t:7.1f} s]   start {e['start']} eval {e['nfev']:3d}: cost {e['cost']:.4g}, "
                f"largest target residual {100 * e['max_rel']:.3g} %{failed}",
                err=True,
            )
        elif e["event"] == "done":
            click.echo(
                f"[{t:7.1f} s] start {e['start']} done: cost {e['cost']:.4g}, "
                f"largest target residual {100 * e['max_rel']:.3g} %",
                err=True,
            )


@click.command()
@click.argument("case")
@click.option(
    "--targets",
    "targets",
    required=True,
    help="Targets file (TOML), or the name of a bundled one (`paper`).",
)
@click.option("--out", "out", type=click.Path(path_type=Path), required=True, help="Output directory.")
@click.option("--overwrite", is_flag=True, help="Replace the files of a non-empty output directory.")
@click.option("--jobs", type=click.IntRange(min=1), default=1, show_default=True, help="Parallel processes.")
@click.option("--starts", type=click.IntRange(min=1), default=None, help="Override [fit] starts.")
@click.option("--max-nfev", type=click.IntRange(min=1), default=None, help="Override [fit] max_nfev.")
@click.option("--quiet", "-q", is_flag=True, help="No progress lines.")
def calibrate(
    case: str,
    targets: str,
    out: Path,
    overwrite: bool,
    jobs: int,
    starts: int | None,
    max_nfev: int | None,
    quiet: bool,
) -> None:
    """Fit parameters of CASE to the targets of TARGETS by bounded least squares from several starts.

    Writes identified.toml, targets.csv, starts.csv, spread.csv, identifiability.json and report.md
    into the output directory.
    """
    from pavedyn.calibration.fit import calibrate as run_fit
    from pavedyn.calibration.output import target_rows, write_calibration
    from pavedyn.calibration.problem import Problem
    from pavedyn.calibration.targets import load_targets
    from pavedyn.io.case import load_case
    from pavedyn.study import process_executor

    t0 = time.perf_counter()
    try:
        tfile = load_targets(targets)
        overrides = {k: v for k, v in (("starts", starts), ("max_nfev", max_nfev)) if v is not None}
        if overrides:
            tfile = tfile.model_copy(update={"fit": tfile.fit.model_copy(update=overrides)})
        if out.exists() and any(out.iterdir()) and not overwrite:
            raise _input_error(f"output directory {out} is not empty; pass --overwrite to replace its files")
        problem = Problem.build(load_case(case), tfile)
        with process_executor(jobs) as ex:
            result = run_fit(problem, executor=ex, progress=_Progress(quiet))
        elapsed = time.perf_counter() - t0
        write_calibration(
            result, out, command=["pavedyn", *sys.argv[1:]], elapsed_s=elapsed, overwrite=overwrite
        )
    except PavedynError as err:
        click.echo(f"error: {err}", err=True)
        sys.exit(err.exit_code)
    if not quiet:
        best = result.best_start
        click.echo(
            f"best start {best.index}: largest target residual {100 * best.max_rel:.3g} % "
            f"({sum(s.reached for s in result.starts)}/{len(result.starts)} starts within "
            f"{100 * problem.options.tolerance:g} %), {elapsed / 60:.1f} min; results in {out}"
        )
        for r in target_rows(result):
            click.echo(
                f"  {r['variant']} {r['quantity']:>14}: target {r['target']:.5g}, ours {r['ours']:.5g} "
                f"({r['diff_pct']:+.3f} %), at {r['target_speed_kmh']:g} / {r['our_speed_kmh']:g} km/h"
            )


def _input_error(message: str) -> PavedynError:
    from pavedyn.errors import InputError

    return InputError(message)
