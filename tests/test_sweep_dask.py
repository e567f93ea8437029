"""A sweep on a Dask cluster (a LocalCluster of 2 single-threaded worker processes on 127.0.0.1):
the same table as in this process, a worker killed mid-sweep replaced with its passages rerun, and a
clear error naming the extra when dask.distributed is missing."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pandas as pd
import pytest

from conftest import case_text, write_sweep
from pavedyn.sweep import DaskExecutor, SweepExecutor, load_sweep, run_sweep, validate_points

distributed = pytest.importorskip("distributed")

BASE = case_text()

SWEEP = """
chunk = 4
[grid]
"study.speeds_kmh" = [50.0, 100.0]
[sample]
n = 6
seed = 3
"foundation.K" = { low = 5e7, high = 5e8, log = true }
"""
"""6 sampled points × 2 speeds = 12 passages."""


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("dask")
    return write_sweep(tmp, SWEEP, BASE)


@pytest.fixture(scope="module")
def reference(sweep_file: Path) -> pd.DataFrame:
    out = sweep_file.parent / "reference"
    run_sweep(validate_points(load_sweep(sweep_file)), out, SweepExecutor())
    return pd.read_parquet(out / "results.parquet")


@pytest.fixture(scope="module")
def cluster() -> Iterator[DaskExecutor]:
    ex = DaskExecutor(local=2)
    yield ex
    ex.close()


def test_a_local_cluster_gives_the_table_of_this_process(
    sweep_file: Path, reference: pd.DataFrame, cluster: DaskExecutor, tmp_path: Path
) -> None:
    assert cluster.workers == 2
    assert all(addr.startswith("tcp://127.0.0.1:") for addr in cluster.client.nthreads())
    stats = run_sweep(validate_points(load_sweep(sweep_file)), tmp_path / "out", cluster)
    assert stats.computed == 12 and cluster.batch == 32  # a small sweep: a passage per task (batch_size)
    table = pd.read_parquet(tmp_path / "out" / "results.parquet")
    pd.testing.assert_frame_equal(table, reference, check_exact=True)
    batched = run_sweep(validate_points(load_sweep(sweep_file)), tmp_path / "batched", cluster, batch=5)
    assert batched.computed == 12  # 6 tasks of 2 passages, one per point
    pd.testing.assert_frame_equal(
        pd.read_parquet(tmp_path / "batched" / "results.parquet"), reference, check_exact=True
    )


def test_the_local_cluster_s_workers_keep_glibc_s_malloc_and_run_no_profiler(cluster: DaskExecutor) -> None:
    """Dask's MALLOC_TRIM_THRESHOLD_ fixed glibc's mmap threshold in its workers: about 330 page faults
    per passage of the paper's case instead of 4 (docs/sweeps.md, "Measured")."""
    import dask

    def settings() -> tuple[str | None, bool]:
        return os.environ.get("MALLOC_TRIM_THRESHOLD_"), dask.config.get("distributed.worker.profile.enabled")

    assert set(cluster.client.run(settings).values()) == {(None, False)}


def test_a_killed_dask_worker_is_replaced_and_its_passages_rerun(
    sweep_file: Path, reference: pd.DataFrame, cluster: DaskExecutor, tmp_path: Path
) -> None:
    pids = sorted(cluster.client.run(os.getpid).values())
    killed: list[int] = []

    def progress(done: int, total: int) -> None:
        if done >= 2 and not killed:  # the first task back: both workers hold others
            killed.append(pids[0])
            os.kill(pids[0], signal.SIGKILL)

    design = validate_points(load_sweep(sweep_file))
    stats = run_sweep(design, tmp_path / "out", cluster, progress=progress, batch=2)
    assert killed and stats.failed == 0
    table = pd.read_parquet(tmp_path / "out" / "results.parquet")
    pd.testing.assert_frame_equal(table, reference, check_exact=True)
    cluster.client.wait_for_workers(2, timeout=60)  # the nanny has started a new worker
    assert pids[0] not in cluster.client.run(os.getpid).values()


def test_without_distributed_the_error_names_the_extra(tmp_path: Path) -> None:
    # A child interpreter in which dask.distributed cannot be imported.
    code = (
        "import sys; sys.modules['distributed'] = None\n"
        "from pavedyn.sweep import DaskExecutor\n"
        "try:\n    DaskExecutor(local=1)\n"
        "except Exception as e:\n    print(type(e).__name__, e)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert "InputError" in r.stdout and "pip install 'pavedyn[dask]'" in r.stdout, r.stdout + r.stderr


PAVEDYN = Path(sys.executable).with_name("pavedyn")


@pytest.mark.skipif(not PAVEDYN.exists(), reason="the pavedyn script is not installed beside python")
def test_ctrl_c_ends_a_dask_sweep_with_130_and_quiet_workers(sweep_file: Path, tmp_path: Path) -> None:
    import time

    out = tmp_path / "out"
    cmd = [str(PAVEDYN), "sweep", str(sweep_file), "--out", str(out), "--dask-local", "2", "--batch", "1"]
    # Ctrl-C: SIGINT to the whole process group, the sweep's process and the cluster's workers.
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    deadline = time.monotonic() + 120
    while not list((out / "chunks").glob("part-*.parquet")):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "--resume" in stderr and "KeyboardInterrupt" not in stderr
    r = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert len(pd.read_parquet(out / "results.parquet")) == 12
