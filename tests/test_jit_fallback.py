"""Without numba's private ``_nrt`` option the kernels compile with plain ``njit`` and give the same
numbers (pavedyn.integrators.jit): the option changes the reference counting of array arguments, not
one floating-point operation, so the comparison is bit for bit."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pavedyn
from pavedyn.integrators import jit

SCRIPT = """
import json, sys
import pavedyn
from pavedyn.integrators import jit
case = pavedyn.load_case("paper").with_values({"study.speeds_kmh": [40.0, 110.0]})
rk4 = case.run().summary()
json.dump({"no_nrt": jit.NO_NRT, "rk4": rk4.to_dict("list")}, sys.stdout)
"""


def test_this_numba_has_the_private_option() -> None:
    """numba 0.59–0.68 (the tested range) have it: the fast path is the one in use."""
    assert jit.NO_NRT


def test_plain_njit_fallback_gives_the_same_numbers(tmp_path: Path) -> None:
    # Empty caches: numba's cache index does not record the option, so a cached build must not serve.
    # The RK4 study runs the generated kernel, whose pieces are all compiled by jit_borrow.
    env = dict(
        os.environ,
        PAVEDYN_NUMBA_NRT="1",
        NUMBA_CACHE_DIR=str(tmp_path / "numba"),
        PAVEDYN_CACHE_DIR=str(tmp_path / "pavedyn"),
    )
    r = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    fallback = json.loads(r.stdout)
    assert fallback["no_nrt"] is False
    case = pavedyn.load_case("paper").with_values({"study.speeds_kmh": [40.0, 110.0]})
    rk4 = case.run().summary()
    assert rk4.to_dict("list") == fallback["rk4"]
