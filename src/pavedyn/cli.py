"""The command line: ``pavedyn run``, ``pavedyn validate``, ``pavedyn presets``.

Exit codes: 0 success; 2 bad input or usage (the message names the key and the value); 1 failure
while computing (e.g. a passage that diverged). Nothing is written on failure.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import click

from pavedyn._version import __version__
from pavedyn.calibration.command import calibrate as calibrate_command
from pavedyn.errors import PavedynError

DEFAULT_OUT = "runs/<case name>"
EXIT_OK, EXIT_FAILURE, EXIT_INPUT = 0, 1, 2


def _fail(err: PavedynError) -> None:
    click.echo(f"error: {err}", err=True)
    sys.exit(err.exit_code)


@contextmanager
def _progress(total: int, quiet: bool) -> Iterator[Callable[[int, int], None] | None]:
    """A progress bar over passages on a terminal; nothing when quiet or not a terminal."""
    if quiet or not sys.stderr.isatty():
        yield None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    with Progress("passages", BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), transient=True) as bar:
        task = bar.add_task("run", total=total)
        yield lambda done, _total: bar.update(task, completed=done)


@contextmanager
def _executor(jobs: int) -> Iterator[Executor | None]:
    if jobs <= 1:
        yield None
        return
    import multiprocessing

    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("fork")) as ex:
        yield ex


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="pavedyn")
def main() -> None:
    """pavedyn: a road vehicle crossing concrete pavement slabs.

    Exit codes: 0 success, 2 bad input or usage, 1 failure while computing.
    """


@main.command()
@click.argument("case")
@click.option(
    "--out",
    "out",
    type=click.Path(path_type=Path),
    default=None,
    help=f"Output directory [default: {DEFAULT_OUT}].",
)
@click.option("--overwrite", is_flag=True, help="Replace a non-empty output directory.")
@click.option("--jobs", type=click.IntRange(min=1), default=1, show_default=True, help="Parallel processes.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar and no tables on stdout.")
@click.option("--no-figures", is_flag=True, help="Skip the figures.")
def run(case: str, out: Path | None, overwrite: bool, jobs: int, quiet: bool, no_figures: bool) -> None:
    """Run CASE: a bundled case by name (`paper`) or a case file (TOML).

    Writes summary.csv, histories.nc, case.resolved.toml, run.json and figures/ into the output directory.
    """
    from pavedyn.io.case import load_case
    from pavedyn.io.output import check_target, write_study
    from pavedyn.study import run_study

    t0 = time.perf_counter()
    try:
        loaded = load_case(case)
        out_dir = out if out is not None else Path("runs") / loaded.name
        check_target(out_dir, overwrite)
        system = loaded.system()
        spec = loaded.study()
        t1 = time.perf_counter()
        with _progress(len(spec.tasks), quiet) as progress, _executor(jobs) as ex:
            result = run_study(
                system,
                spec,
                executor=ex,
                progress=progress,
                attrs={"case": loaded.name, "integrator": spec.integrator, "dt_s": spec.dt},
            )
        t2 = time.perf_counter()
        extra: dict[str, Callable[[Path], None]] = {}
        comparison = None
        if loaded.name == "paper":
            from pavedyn.compare import compare, paper_reported

            comparison = compare(result.summary(), paper_reported())
            extra["paper_comparison.csv"] = lambda p: comparison.to_csv(p, index=False, float_format="%.6g")
        timings = {"setup": t1 - t0, "compute": t2 - t1}
        write_study(
            result,
            out_dir,
            resolved_case=loaded.resolved,
            case_name=loaded.name,
            command=["pavedyn", *sys.argv[1:]],
            timings=timings,
            overwrite=overwrite,
            figures=not no_figures,
            extra_tables=extra,
        )
    except PavedynError as err:
        _fail(err)
        return
    if not quiet:
        _print_summary(result.summary(), comparison)
        click.echo(
            f"{len(result.passages)} passages in {t2 - t1:.2f} s (total {time.perf_counter() - t0:.2f} s); "
            f"results in {out_dir}"
        )


def _print_summary(summary: Any, comparison: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console(width=max(Console().width, 100))
    if comparison is None:
        cols = [c for c in summary.columns if c in ("variant", "speed_kmh", "w_max_mm") or c.startswith("dF")]
        table = Table(title="summary")
        for c in cols:
            table.add_column(c, justify="right")
        for _, row in summary[cols].iterrows():
            table.add_row(*[str(row[c]) if c == "variant" else f"{row[c]:.5g}" for c in cols])
        console.print(table)
        return
    table = Table(title="The paper's reported extremes beside ours (MODEL.md §5)")
    for c in ("variant", "quantity", "paper", "ours", "diff %", "paper at km/h", "ours at km/h"):
        table.add_column(c, justify="right")
    for _, r in comparison.iterrows():
        table.add_row(
            r["variant"],
            r["quantity"],
            f"{r['paper']:.5g}",
            f"{r['ours']:.5g}",
            f"{r['diff_pct']:+.2f}",
            f"{r['paper_speed_kmh']:g}",
            f"{r['our_speed_kmh']:g}",
        )
    console.print(table)


@main.command()
@click.argument("case")
def validate(case: str) -> None:
    """Check CASE without running it: every problem is reported, exit code 2 if any."""
    from pavedyn.integrators import check_rk4_step
    from pavedyn.io.case import load_case

    try:
        loaded = load_case(case)
        system = loaded.system()
        spec = loaded.study()
        limit = check_rk4_step(system, spec.dt) if spec.integrator == "rk4" else None
    except PavedynError as err:
        _fail(err)
        return
    msg = f"{case}: valid ({len(spec.variants)} variant(s) × {len(spec.speeds_kmh)} speed(s)"
    if limit is not None:
        msg += f"; RK4 step {spec.dt:g} s, stability limit {limit:.3g} s"
    click.echo(msg + ")")


@main.command()
def presets() -> None:
    """List the bundled presets with their sources."""
    from pavedyn.io.case import bundled_cases
    from pavedyn.io.case import presets as table

    for (section, name), p in table().items():
        click.echo(f"[{section}] {name}: {p.description}")
        if p.source:
            click.echo(f"    source: {p.source}")
        counts: dict[str, int] = {}
        for s in p.status.values():
            counts[s] = counts.get(s, 0) + 1
        if counts:
            click.echo("    values: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
    click.echo("bundled cases: " + ", ".join(sorted(bundled_cases())))


main.add_command(calibrate_command, name="calibrate")

if __name__ == "__main__":  # pragma: no cover
    main()
