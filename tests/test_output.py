"""The output directory of a run: files, their content, and the all-or-nothing staging."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from pavedyn.cli import main
from pavedyn.io.case import parse_case
from pavedyn.io.output import staged_directory

TINY = """
[vehicle]
preset = "tatra815-assumed"

[slab]
preset = "paper"

[foundation]
preset = "paper"

[study]
preset = "paper"
speeds_kmh = [50.0, 100.0]
dt = 2e-4
output_dt = 2e-3

[output]
passage_speeds_kmh = [100.0]
"""


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("run")
    (folder / "case.toml").write_text(TINY, encoding="utf-8")
    out = folder / "out"
    r = CliRunner().invoke(main, ["run", str(folder / "case.toml"), "--out", str(out), "-q"])
    assert r.exit_code == 0, r.output
    return out


def test_files(run_dir: Path) -> None:
    names = sorted(p.name for p in run_dir.iterdir())
    assert names == [
        "case.resolved.toml",
        "figures",
        "histories.nc",
        "report.html",
        "run.json",
        "summary.csv",
    ]
    figures = sorted(p.name for p in (run_dir / "figures").iterdir())
    stems = ["passage_100kmh", "speed"]  # every variant in one figure
    assert figures == sorted(f"{s}.{ext}" for s in stems for ext in ("png", "svg"))


def test_histories(run_dir: Path) -> None:
    with xr.open_dataset(run_dir / "histories.nc", engine="h5netcdf") as ds:
        assert ds["w_mid"].dims == ("variant", "speed_kmh", "time")
        assert ds["F"].dims == ("variant", "speed_kmh", "time", "axle")
        assert list(ds["variant"].values) == ["a", "b"]
        assert list(ds["speed_kmh"].values) == [50.0, 100.0]
        assert list(ds["axle"].values) == [3, 4, 5]
        for name, unit in (("w_mid", "m"), ("F", "N"), ("x_front", "m"), ("G", "N"), ("time", "s")):
            assert ds[name].attrs["units"] == unit
        t = ds["time"].values
        np.testing.assert_allclose(t, np.arange(t.size) * 2e-3, atol=1e-12)  # the documented grid
        # the faster passage ends earlier: NaN after its end, values before
        w100 = ds["w_mid"].sel(variant="a", speed_kmh=100.0).values
        duration = (6.0 + 4.425 + 0.725) / (100.0 / 3.6)
        assert np.isfinite(w100[t <= duration - 2e-3]).all() and np.isnan(w100[t > duration + 2e-3]).all()
        # The summary's maximum is taken at every step; the stored history interpolates between steps,
        # so its maximum is never above it, and with 2 ms samples (about 6 per period of the slab's
        # 85 Hz mode) within 1 % of it.
        summary = np.loadtxt(run_dir / "summary.csv", delimiter=",", skiprows=1, usecols=(2,))
        stored = ds["w_mid"].max(dim="time").values.ravel() * 1e3
        assert (stored <= summary * (1 + 1e-6)).all()
        np.testing.assert_allclose(stored, summary, rtol=1e-2)


def test_run_json(run_dir: Path) -> None:
    meta = json.loads((run_dir / "run.json").read_text(encoding="utf-8"))
    for key in ("pavedyn", "python", "platform", "numpy", "command", "started_utc", "jobs", "case"):
        assert key in meta, key
    assert meta["command"][:2] == ["pavedyn", "run"] or meta["command"][0] == "pavedyn"
    assert set(meta["timings_s"]) == {"setup", "compute", "write"}


def test_resolved_case_has_no_presets_and_validates(run_dir: Path) -> None:
    text = (run_dir / "case.resolved.toml").read_text(encoding="utf-8")
    data = tomllib.loads(text)
    assert all("preset" not in section for section in data.values())
    assert data["vehicle"]["m1"] == 11475.0
    assert parse_case(text).study().speeds_kmh == (50.0, 100.0)


def test_staging_removes_the_partial_directory_on_failure(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with pytest.raises(RuntimeError), staged_directory(out, overwrite=False) as tmp:
        (tmp / "summary.csv").write_text("half")
        raise RuntimeError("stop")
    assert list(tmp_path.iterdir()) == []


def test_staging_replaces_only_when_complete(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("old")
    with pytest.raises(RuntimeError), staged_directory(out, overwrite=True) as tmp:
        (tmp / "new.txt").write_text("new")
        raise RuntimeError("stop")
    assert [p.name for p in out.iterdir()] == ["old.txt"]  # a failed overwrite keeps the old result
    with staged_directory(out, overwrite=True) as tmp:
        (tmp / "new.txt").write_text("new")
    assert [p.name for p in tmp_path.iterdir()] == ["out"]
    assert [p.name for p in out.iterdir()] == ["new.txt"]
