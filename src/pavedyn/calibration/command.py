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
        what = "polish of start" if e.get("stage") == "polish" else "start"
        if e["event"] == "start":
            click.echo(f"[{t:7.1f} s] {what} {e['start']}", err=True)
        elif e["event"] == "eval":
            failed = f"  (failed: {e['failed'].splitlines()[0]})" if e.get("failed") else ""
            click.echo(
                f"[{t:7.1f} s]   {what} {e['start']} eval {e['nfev']:3d} ({e['studies']} studies in all): "
                f"cost {e['cost']:.4g}, largest target residual {100 * e['max_rel']:.3g} %{failed}",
                err=True,
            )
        elif e["event"] == "done":
            click.echo(
                f"[{t:7.1f} s] {what} {e['start']} done: cost {e['cost']:.4g}, "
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
@click.option(
    "--starts",
    type=click.IntRange(min=1),
    metavar="K",
    default=None,
    help="K starts in all (overrides [fit] starts): start 0 from the initial values, the others from a Latin "
    "hypercube. The polish of the best start is not a start.",
)
@click.option(
    "--max-nfev",
    type=click.IntRange(min=1),
    metavar="N",
    default=None,
    help="At most N residual evaluations in each start and in the polish (overrides [fit] max_nfev and "
    "caps [fit] polish_nfev). Each Jacobian adds one study per parameter; report.md counts every study.",
)
@click.option(
    "--max-studies",
    type=click.IntRange(min=1),
    metavar="N",
    default=None,
    help="At most N studies (model evaluations: residuals at a point or one Jacobian column) in the whole "
    "calibration, the final Jacobian's included (overrides [fit] max_studies); the stage running when "
    "they are used up stops at its best point; a further start or the polish begins only if the budget "
    "left allows it one Jacobian.",
)
@click.option("--quiet", "-q", is_flag=True, help="No progress lines.")
def calibrate(
    case: str,
    targets: str,
    out: Path,
    overwrite: bool,
    jobs: int,
    starts: int | None,
    max_nfev: int | None,
    max_studies: int | None,
    quiet: bool,
) -> None:
    """Fit parameters of CASE to the targets of TARGETS by bounded least squares from several starts.

    Writes case.calibrated.toml (the case with the identified values, for `pavedyn run` as it is),
    identified.toml, targets.csv, starts.csv, spread.csv, identifiability.json and report.md into the
    output directory, all at once when complete.
    """
    from pavedyn.calibration.fit import calibrate as run_fit
    from pavedyn.calibration.output import CASE_FILE, target_rows, write_calibration
    from pavedyn.calibration.problem import Problem
    from pavedyn.calibration.targets import load_targets
    from pavedyn.io.case import load_case
    from pavedyn.io.output import check_target
    from pavedyn.study import process_executor

    t0 = time.perf_counter()
    command = ["pavedyn", "calibrate", case, "--targets", targets, "--out", str(out), "--jobs", str(jobs)]
    given = (("starts", starts), ("max_nfev", max_nfev), ("max_studies", max_studies))
    command += [f"--{k.replace('_', '-')}={v}" for k, v in given if v is not None]
    try:
        tfile = load_targets(targets)
        fit = tfile.fit
        overrides: dict[str, int] = {}
        if starts is not None:
            overrides["starts"] = starts
        if max_nfev is not None:
            overrides |= {"max_nfev": max_nfev, "polish_nfev": min(fit.polish_nfev, max_nfev)}
        if max_studies is not None:
            overrides["max_studies"] = max_studies
        if overrides:
            tfile = tfile.model_copy(update={"fit": fit.model_copy(update=overrides)})
        check_target(out, overwrite)
        problem = Problem.build(load_case(case), tfile, source=targets)
        with process_executor(jobs) as ex:
            result = run_fit(problem, executor=ex, progress=_Progress(quiet))
        elapsed = time.perf_counter() - t0
        write_calibration(result, out, command=command, elapsed_s=elapsed, overwrite=overwrite)
    except PavedynError as err:
        click.echo(f"error: {err}", err=True)
        sys.exit(err.exit_code)
    if not quiet:
        best, k = result.identified, len(result.starts)
        click.echo(
            f"identified ({best.label}): largest target residual {100 * best.max_rel:.3g} % "
            f"({sum(s.reached for s in result.starts)} of {k} start{'s' if k > 1 else ''} within "
            f"{100 * problem.options.tolerance:g} %), {result.studies} studies, {elapsed / 60:.1f} min; "
            f"results in {out}, the case to run: {out / CASE_FILE}"
        )
        for r in target_rows(result):
            ours = "failed" if r["ours"] is None else f"{r['ours']:.5g} ({r['diff_pct']:+.3f} %)"
            at = "" if r["target_speed_kmh"] is None else f"{r['target_speed_kmh']:g} / "
            where = "" if r["our_speed_kmh"] is None else f", at {at}{r['our_speed_kmh']:g} km/h"
            click.echo(f"  {r['variant']} {r['quantity']:>14}: target {r['target']:.5g}, ours {ours}{where}")
