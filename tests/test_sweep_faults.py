"""A sweep's executors when things go wrong at the start or the end: a pool stopped with passages
still queued in it leaves no traceback in the pool's threads, and a bad --scheduler address fails at
once, naming it, with exit code 2 and nothing written. And the batching of passages into tasks."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from conftest import case_text, write_sweep
from pavedyn.errors import InputError
from pavedyn.sweep import LocalProcesses, load_sweep, run_sweep, validate_points
from pavedyn.sweep.run import TASKS_PER_WORKER, _tasks, batch_size

PAVEDYN = Path(sys.executable).with_name("pavedyn")

QUARTER_CAR = case_text()

SWEEP = """
chunk = 4
[grid]
"slab.h" = [0.22, 0.24, 0.26, 0.28, 0.30, 0.32]
"study.speeds_kmh" = [50.0, 60.0, 70.0, 80.0]
"""
"""6 points × 4 speeds = 24 passages."""


@pytest.fixture
def sweep_file(tmp_path: Path) -> Path:
    return write_sweep(tmp_path, SWEEP, QUARTER_CAR)


def test_a_pool_stopped_with_queued_passages_leaves_no_traceback_in_its_threads(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An interrupt while passages wait in the pool (2 workers, 8 tasks in flight: at most 2 running
    and 3 in the pool's call queue, the others still cancellable), and the workers dead before the
    pool is shut down. Cancelling the waiting passages made the pool's manager thread raise
    InvalidStateError (CPython 3.11's terminate_broken sets an exception on every pending future):
    a traceback that a user saw now and then on Ctrl-C."""
    raised: list[BaseException | None] = []
    monkeypatch.setattr(threading, "excepthook", lambda args: raised.append(args.exc_value))
    calls = 0

    def check() -> None:
        nonlocal calls
        calls += 1
        if calls == 1:
            raise KeyboardInterrupt

    # Passages of a second or more (5 km/h, dt = 10 µs): none has finished at the first check, 0.5 s in.
    (tmp_path / "slow.toml").write_text(case_text(dt=1e-5), encoding="utf-8")
    slow = tmp_path / "slow-sweep.toml"
    slow.write_text(
        'base = "slow.toml"\n[grid]\n"slab.h" = [0.22, 0.24, 0.26, 0.28, 0.30]\n'
        '"study.speeds_kmh" = [5.0, 5.5]\n',
        encoding="utf-8",
    )
    design = validate_points(load_sweep(slow))
    ex = LocalProcesses(2)
    pids = ex.pids()
    try:
        with pytest.raises(KeyboardInterrupt):
            run_sweep(design, tmp_path / "out", ex, check=check, window=8, batch=1)
        # The workers die before the pool is told to shut down (the race that a terminated worker's
        # exit wins now and then), so that the pool's manager thread finds them dead.
        for pid in pids:
            os.kill(pid, signal.SIGKILL)
        manager = ex._ex._executor_manager_thread  # type: ignore[union-attr]
        manager.join(timeout=30)
        assert not manager.is_alive()
    finally:
        ex.close(KeyboardInterrupt())  # as sweep_executor does on an interrupt
    assert calls == 1
    assert not list((tmp_path / "out" / "chunks").glob("part-*.parquet"))  # none had finished
    assert raised == []


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])  # closed again on leaving: nothing listens there


def test_a_scheduler_address_where_nothing_listens_fails_at_once_naming_it() -> None:
    pytest.importorskip("distributed")
    from pavedyn.sweep import DaskExecutor

    address = f"tcp://127.0.0.1:{_closed_port()}"
    t0 = time.monotonic()
    with pytest.raises(InputError, match="cannot connect") as err:
        DaskExecutor(scheduler=address)
    assert time.monotonic() - t0 < 5.0  # was the client's 30 s of retries
    assert repr(address) in str(err.value)


@pytest.mark.parametrize("address", ["tcp://localhost", "127.0.0.1"])
def test_a_scheduler_address_without_a_port_is_refused_naming_it(address: str) -> None:
    pytest.importorskip("distributed")
    from pavedyn.sweep import DaskExecutor

    with pytest.raises(InputError, match="not an address") as err:
        DaskExecutor(scheduler=address)
    assert repr(address) in str(err.value)


@pytest.mark.skipif(not PAVEDYN.exists(), reason="the pavedyn script is not installed beside python")
def test_the_command_with_a_bad_scheduler_exits_2_and_writes_nothing(
    sweep_file: Path, tmp_path: Path
) -> None:
    pytest.importorskip("distributed")
    address = f"tcp://127.0.0.1:{_closed_port()}"
    out = tmp_path / "out"
    t0 = time.monotonic()
    r = subprocess.run(
        [str(PAVEDYN), "sweep", str(sweep_file), "--out", str(out), "--scheduler", address],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    assert address in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()
    assert time.monotonic() - t0 < 60.0  # the interpreter's start and the design's validation


@pytest.mark.parametrize(
    ("todo", "workers", "largest", "expected"),
    [
        (24, 2, 16, 1),  # a small sweep: a passage per task, as before batching
        (10_036, 2, 16, 16),  # the benchmark's sweep: the executor's largest batch
        (10_036, 80, 32, 7),  # many workers: 80 × 16 tasks of 7 or 8 passages
        (3, 4, 32, 1),
    ],
)
def test_batches_keep_every_worker_in_tasks(todo: int, workers: int, largest: int, expected: int) -> None:
    b = batch_size(todo, workers, largest)
    assert b == expected
    assert b == 1 or todo // b >= workers * TASKS_PER_WORKER


def test_a_points_passages_are_split_into_tasks_of_equal_size(sweep_file: Path, tmp_path: Path) -> None:
    """A point's passages in parts of equal size (to one), each passage once, in the design's order."""
    import numpy as np

    design = validate_points(load_sweep(sweep_file))
    tasks = list(_tasks(design, np.zeros(design.total, dtype=bool), None, 3))
    sizes: dict[int, list[int]] = {}
    for t in tasks:
        sizes.setdefault(t.point, []).append(len(t.passages))
    assert all(s == [2, 2] for s in sizes.values())  # 4 passages of a point, at most 3 a task
    order: list[Any] = [p for t in tasks for p in t.passages]
    assert order == list(range(design.total))
