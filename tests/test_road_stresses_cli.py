"""Issue 12 pt 5 end to end: ``pavedyn run`` of a small road case with ``[output] stresses = true``
writes the per-slab stress columns (docs/case-files.md, docs/road.md "Stresses")."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pandas as pd
import tomli_w
from click.testing import CliRunner

from pavedyn.cli import main
from pavedyn.io.case import load_case


def test_pavedyn_run_of_a_road_with_stresses_writes_each_slabs_stress(tmp_path: Path) -> None:
    """The bundled road cut to two slabs ([6, 4] functions, a 40 × 30 reference, one speed): exit 0,
    every slab's column finite and positive, ``sigma_max_MPa`` the largest of them and placed on that
    slab, the probe's stress present (its stress map: tests/test_s9_road_fields.py)."""
    data = copy.deepcopy(load_case("road").resolved)
    data["road"]["slabs"] = 2
    data["slab"]["modes"] = [6, 4]
    data["study"]["speeds_kmh"] = [60.0]
    data["study"]["variants"] = data["study"]["variants"][:1]
    data.setdefault("output", {}).update(stresses=True, static_functions=[40, 30], probes=[[7.0, 1.0]])
    path = tmp_path / "road2.toml"
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["run", str(path), "--out", str(out), "-q"])
    assert r.exit_code == 0, r.output
    summary = pd.read_csv(out / "summary.csv")
    per_slab = summary[["sigma_max_MPa_s1", "sigma_max_MPa_s2"]].to_numpy()
    assert np.isfinite(per_slab).all() and (per_slab > 0.3).all()
    np.testing.assert_array_equal(summary["sigma_max_MPa"], per_slab.max(axis=1))
    best = per_slab.argmax(axis=1)[0]
    lo, hi = (0.0, 5.0) if best == 0 else (5.01, 10.01)
    assert lo - 1e-9 <= summary["x_sigma_max_m"][0] <= hi + 1e-9
    assert summary["sigma_max_MPa_p1"][0] > 0.0
