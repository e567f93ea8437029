"""Running a sweep (pavedyn.sweep.run): a row is the case's passage, local processes give the same
table as this process, rows are written in chunks and a sweep resumes after an interruption, a pool
worker killed mid-sweep or a passage that fails numerically does not stop it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

import pavedyn
from conftest import case_text, write_sweep
from pavedyn.errors import InputError
from pavedyn.sweep import LocalProcesses, SweepExecutor, load_sweep, run_sweep, validate_points
from pavedyn.sweep.run import WINDOW_PER_WORKER

PAVEDYN = Path(sys.executable).with_name("pavedyn")
needs_script = pytest.mark.skipif(not PAVEDYN.exists(), reason="the pavedyn script is not installed")

QUARTER_CAR = case_text(variants=[("a", [0.0, 0.0]), ("b", [0.01, 0.0])])

GRID = """
chunk = 3
[grid]
"slab.h" = [0.22, 0.26, 0.30]
"study.variants[1].r0[1]" = [0.0, 0.002]
"study.speeds_kmh" = [50.0, 100.0]
"""
"""3 × 2 points × 2 variants × 2 speeds = 24 passages."""


def _write(tmp_path: Path, body: str, base: str = QUARTER_CAR) -> Path:
    return write_sweep(tmp_path, body, base)


def _run(path: Path, out: Path, ex: SweepExecutor | None = None, **kw: Any) -> tuple[pd.DataFrame, Any]:
    stats = run_sweep(
        validate_points(load_sweep(path), histories=kw.get("histories", False)),
        out,
        ex or SweepExecutor(),
        **kw,
    )
    return pd.read_parquet(out / "results.parquet"), stats


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, pd.DataFrame]:
    """The grid's sweep in this process: the table every other run of it must equal."""
    tmp = tmp_path_factory.mktemp("reference")
    path = _write(tmp, GRID)
    table, stats = _run(path, tmp / "out")
    assert stats.computed == 24 and stats.failed == 0
    return path, table


def test_each_row_is_the_passage_of_the_case_with_the_points_values(
    reference: tuple[Path, pd.DataFrame],
) -> None:
    path, table = reference
    assert list(table["passage"]) == list(range(24))
    assert list(table.columns[:8]) == [
        "passage", "point", "slab.h", "study.variants[1].r0[1]", "variant", "speed_kmh", "status", "error"
    ]  # fmt: skip
    variants = [{"name": "a", "r0": [0.0, 0.0]}, {"name": "b", "r0": [0.01, 0.002]}]
    case = pavedyn.load_case(path.parent / "qc.toml").with_values(
        {"slab.h": 0.26, "study.variants": variants, "study.speeds_kmh": [50.0, 100.0]}
    )
    expected = case.run().summary()
    rows = table[(table["slab.h"] == 0.26) & (table["study.variants[1].r0[1]"] == 0.002)]
    assert list(rows["point"].unique()) == [3]
    got = rows[expected.columns].reset_index(drop=True)
    # The same code on the same inputs: equal to the bit, not to a tolerance.
    pd.testing.assert_frame_equal(got, expected, check_exact=True)
    assert (table["status"] == "ok").all() and (table["error"] == "").all()
    assert (
        (Path(path.parent / "out" / "results.csv"))
        .read_text()
        .splitlines()[0]
        .startswith("passage,point,slab.h")
    )


def test_local_processes_give_the_same_table(reference: tuple[Path, pd.DataFrame], tmp_path: Path) -> None:
    path, expected = reference
    ex = LocalProcesses(2)
    try:
        table, stats = _run(path, tmp_path / "out", ex)
    finally:
        ex.close()
    assert stats.workers == 2
    pd.testing.assert_frame_equal(table, expected, check_exact=True)


def test_a_killed_pool_worker_is_replaced_and_its_passages_rerun(
    reference: tuple[Path, pd.DataFrame], tmp_path: Path
) -> None:
    path, expected = reference
    ex = LocalProcesses(2)
    killed: list[int] = []

    def progress(done: int, total: int) -> None:
        if done == 5 and not killed:
            killed.append(ex.pids()[0])
            os.kill(killed[0], signal.SIGKILL)
            # Wait for the pool to see the death before more passages are sent. Its manager thread
            # looks at the workers only when no result is waiting, so while the other worker streams
            # results it may not notice the death until the sweep is over (CI met that once). An idle
            # worker's death then needs no rerun, and the test would prove nothing.
            deadline = time.monotonic() + 30
            while not ex._ex._broken:  # type: ignore[union-attr]
                assert time.monotonic() < deadline, "the pool never saw its worker die"
                time.sleep(0.005)

    try:
        # Two tasks in flight at most: passages remain to be sent once the pool is broken.
        table, stats = _run(path, tmp_path / "out", ex, progress=progress, window=2)
    finally:
        ex.close()
    assert killed and stats.restarts >= 1
    pd.testing.assert_frame_equal(table, expected, check_exact=True)


def test_a_worker_killed_while_it_sends_a_result_is_seen_and_the_sweep_goes_on(
    reference: tuple[Path, pd.DataFrame], tmp_path: Path
) -> None:
    """A worker killed in the middle of sending its result: the pool's manager thread waits for the
    rest of the message for ever and fails no future, so the sweep must see the death itself. The
    state is made here as the kill leaves it: a message's header and its first bytes in the pipe."""
    import faulthandler
    import struct

    path, expected = reference
    ex = LocalProcesses(2)
    killed: list[int] = []

    def progress(done: int, total: int) -> None:
        if done == 3 and not killed:
            # Both workers: a live one would send results that complete the broken message into
            # garbage, which the pool does notice.
            killed.extend(ex.pids())
            for pid in killed:
                os.kill(pid, signal.SIGKILL)
            pipe = ex._ex._result_queue._writer  # type: ignore[union-attr]
            os.write(pipe.fileno(), struct.pack("!i", 1 << 20) + bytes(10))

    faulthandler.dump_traceback_later(120, exit=True)  # a hang ends this test process, not the suite
    try:
        table, stats = _run(path, tmp_path / "out", ex, progress=progress, window=2)
    finally:
        faulthandler.cancel_dump_traceback_later()
        ex.close()
    assert killed and stats.restarts >= 1
    pd.testing.assert_frame_equal(table, expected, check_exact=True)


def test_a_passage_that_fails_numerically_is_recorded_and_the_sweep_goes_on(tmp_path: Path) -> None:
    base = case_text(
        'model = "moving_force"\nforces_N = [1.0e5]\noffsets_m = [0.0]', speeds_kmh=(80.0, 120.0)
    )
    # 1e10 N deflects the slab far beyond its thickness: the study refuses the passage as diverged.
    path = _write(tmp_path, '[grid]\n"vehicle.forces_N" = [[1.0e5], [1.0e10], [2.0e5]]\n', base)
    table, stats = _run(path, tmp_path / "out")
    assert stats.failed == 2
    assert list(table["status"]) == ["ok", "ok", "failed", "failed", "ok", "ok"]
    assert table.loc[2, "error"].startswith("passage diverged")
    assert np.isnan(table.loc[2, "w_max_mm"]) and table.loc[4, "w_max_mm"] > table.loc[0, "w_max_mm"]
    failures = pd.read_csv(tmp_path / "out" / "failures.csv")
    assert list(failures["passage"]) == [2, 3] and list(failures.columns)[-1] == "error"
    if PAVEDYN.exists():
        r = subprocess.run(
            [str(PAVEDYN), "sweep", str(path), "--out", str(tmp_path / "cli")], capture_output=True, text=True
        )
        assert r.returncode == 1, r.stderr
        assert "2 passages of 6 failed" in r.stderr
        assert (tmp_path / "cli" / "results.parquet").exists()


class _Delayed(SweepExecutor):
    """Passages in two threads, each finishing after a short wait: counts how many are in flight."""

    workers = 2

    def __init__(self) -> None:
        self.pool = ThreadPoolExecutor(2)
        self.in_flight = 0
        self.most = 0
        self.lock = threading.Lock()

    def submit(self, fn: Any, arg: Any) -> Future[Any]:
        with self.lock:
            self.in_flight += 1
            self.most = max(self.most, self.in_flight)

        def call() -> Any:
            time.sleep(0.01)
            try:
                return fn(arg)
            finally:
                with self.lock:
                    self.in_flight -= 1

        return self.pool.submit(call)


def test_passages_in_flight_are_bounded_and_rows_are_written_a_chunk_at_a_time(
    reference: tuple[Path, pd.DataFrame], tmp_path: Path
) -> None:
    path, expected = reference
    ex = _Delayed()
    table, _ = _run(path, tmp_path / "out", ex)
    ex.pool.shutdown()
    assert ex.most == WINDOW_PER_WORKER * 2
    chunks = sorted((tmp_path / "out" / "chunks").glob("part-*.parquet"))
    assert len(chunks) == 8  # 24 passages, chunk = 3
    assert all(len(pd.read_parquet(c)) == 3 for c in chunks)
    pd.testing.assert_frame_equal(table, expected, check_exact=True)


def test_resume_skips_what_is_done_and_refuses_a_changed_design(
    reference: tuple[Path, pd.DataFrame], tmp_path: Path
) -> None:
    path, expected = reference
    out = tmp_path / "out"
    _run(path, out)
    # As if interrupted after three chunks: the others are gone.
    chunks = sorted((out / "chunks").glob("part-*.parquet"))
    for c in chunks[3:]:
        c.unlink()
    (out / "results.parquet").unlink()
    table, stats = _run(path, out, resume=True)
    assert (stats.skipped, stats.computed) == (9, 15)
    pd.testing.assert_frame_equal(table, expected, check_exact=True)
    with pytest.raises(InputError, match="holds a sweep: --resume to continue it"):
        _run(path, out)
    changed = _write(tmp_path, GRID.replace("0.30", "0.31"))
    with pytest.raises(InputError, match="started from another design"):
        _run(changed, out, resume=True)
    table, stats = _run(changed, out, overwrite=True)
    assert stats.skipped == 0 and stats.computed == 24 and 0.31 in set(table["slab.h"])
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not empty and holds no sweep"):
        _run(path, tmp_path / "other", overwrite=True)
    assert (tmp_path / "other" / "notes.txt").read_text() == "mine"


def _wait_for_chunks(out: Path, proc: subprocess.Popen[str], n: int, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while len(list((out / "chunks").glob("part-*.parquet"))) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the sweep wrote no chunk in time"
        time.sleep(0.02)


SLOW_GRID = """
chunk = 2
[grid]
"slab.h" = [0.20, 0.22, 0.24, 0.26, 0.28, 0.30]
"study.speeds_kmh" = [10.0, 20.0, 30.0]
"""
"""6 points × 2 variants × 3 speeds = 36 passages, slow enough (tens of ms each) to stop in the middle."""


@needs_script
@pytest.mark.parametrize(("jobs", "how"), [(2, signal.SIGINT), (1, signal.SIGKILL)])
def test_an_interrupted_sweep_resumes_to_the_table_of_an_uninterrupted_one(
    tmp_path: Path, jobs: int, how: signal.Signals
) -> None:
    path = _write(tmp_path, SLOW_GRID)
    expected, _ = _run(path, tmp_path / "reference")
    out = tmp_path / "out"
    cmd = [str(PAVEDYN), "sweep", str(path), "--out", str(out), "--jobs", str(jobs), "-q"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_chunks(out, proc, 3)
    proc.send_signal(how)
    _, stderr = proc.communicate(timeout=120)
    if how == signal.SIGINT:
        assert proc.returncode == 130, stderr
        assert "--resume" in stderr
    else:
        assert proc.returncode == -signal.SIGKILL
    assert not (out / "results.parquet").exists()
    kept = len(pd.concat([pd.read_parquet(c) for c in (out / "chunks").glob("part-*.parquet")]))
    assert 6 <= kept < 36
    r = subprocess.run([*cmd, "--resume"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"), expected, check_exact=True)
    assert pd.read_csv(out / "results.csv").shape == expected.shape


def test_histories_are_written_per_passage_into_one_zarr_store(tmp_path: Path) -> None:
    pytest.importorskip("zarr")
    import xarray as xr

    path = _write(tmp_path, '[grid]\n"slab.h" = [0.22, 0.30]\n"study.speeds_kmh" = [60.0, 120.0]\n')
    ex = LocalProcesses(2)
    try:
        table, _ = _run(path, tmp_path / "out", ex, histories=True)
    finally:
        ex.close()
    ds = xr.open_zarr(tmp_path / "out" / "histories.zarr", consolidated=False)
    assert ds.sizes["passage"] == len(table) == 8
    case = pavedyn.load_case(path.parent / "qc.toml").with_values(
        {"slab.h": 0.30, "study.speeds_kmh": [60.0, 120.0]}
    )
    direct = case.run()
    for n in (4, 7):  # point 1 (h = 0.30): variant a at 60 km/h, variant b at 120 km/h
        row = table.loc[n]
        p = direct.passage(row["variant"], row["speed_kmh"])
        w = ds["w_mid"].isel(passage=n).values
        m = p.t.size
        np.testing.assert_array_equal(w[:m], p.w_mid.astype(np.float32))
        assert np.isnan(w[m:]).all()  # padded past its end (the 60 km/h passage is the longest)
        np.testing.assert_array_equal(ds["F"].isel(passage=n).values[:m, 0], p.F[:, 0].astype(np.float32))


def test_points_with_other_vehicles_have_their_own_columns_in_one_table(tmp_path: Path) -> None:
    base = case_text()
    path = _write(
        tmp_path, '[grid]\n"vehicle.preset" = ["tatra815-static", "quarter-car-front-axle"]\n', base
    )
    table, _ = _run(path, tmp_path / "out")
    (tmp_path / "forces.toml").write_text(case_text('preset = "tatra815-static"'))
    forces = pavedyn.load_case(tmp_path / "forces.toml")
    quarter = pavedyn.load_case(path.parent / "qc.toml")
    first, second = forces.run().summary(), quarter.run().summary()
    # The columns of the first point in its order, then those only the second has (dF1 is both's).
    extra = [c for c in second.columns if c not in first.columns]
    assert list(table.columns[7:]) == [c for c in first.columns if c not in ("variant", "speed_kmh")] + extra
    pd.testing.assert_frame_equal(
        table.loc[:1, first.columns].reset_index(drop=True), first, check_exact=True
    )
    got = table.loc[2:, second.columns].reset_index(drop=True)
    pd.testing.assert_frame_equal(got, second, check_exact=True)
    assert table.loc[2:, "dF3_kN"].isna().all()  # a quarter car has one axle


def test_the_table_assembled_in_small_blocks_is_the_same(
    reference: tuple[Path, pd.DataFrame], tmp_path: Path
) -> None:
    from pavedyn.sweep import store

    path, expected = reference
    out = tmp_path / "out"
    _run(path, out)
    done = store.write_table(out, ("slab.h", "study.variants[1].r0[1]"), 24, block=5)
    assert (done.rows, done.failed) == (24, 0)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"), expected, check_exact=True)
    assert len(pd.read_csv(out / "results.csv")) == 24
    next(iter(sorted((out / "chunks").glob("part-*.parquet")))).unlink()
    with pytest.raises(Exception, match="the sweep is incomplete"):
        store.write_table(out, ("slab.h", "study.variants[1].r0[1]"), 24, block=5)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"), expected, check_exact=True)


def test_points_that_differ_only_in_their_study_share_a_system_recipe(tmp_path: Path) -> None:
    from pavedyn.sweep.run import system_recipe

    path = _write(tmp_path, '[grid]\n"study.dt" = [2e-4, 1e-4]\n"slab.h" = [0.24, 0.25]\n')
    design = validate_points(load_sweep(path))
    keys = [system_recipe(design.case(p)).key for p in range(4)]  # (dt, h): (2e-4, .24), (2e-4, .25), …
    assert keys[0] == keys[2] and keys[1] == keys[3]
    assert keys[0] != keys[1]


def test_progress_counts_passages_from_those_already_done(
    reference: tuple[Path, pd.DataFrame], tmp_path: Path
) -> None:
    path, _ = reference
    calls: list[tuple[int, int]] = []
    _run(path, tmp_path / "out", progress=lambda done, total: calls.append((done, total)))
    assert calls[0] == (0, 24) and calls[-1] == (24, 24)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    for c in sorted((tmp_path / "out" / "chunks").glob("part-*.parquet"))[2:]:
        c.unlink()
    calls.clear()
    _run(path, tmp_path / "out", resume=True, progress=lambda done, total: calls.append((done, total)))
    assert calls[0] == (6, 24) and calls[-1] == (24, 24)
