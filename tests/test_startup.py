"""`pavedyn --help`, `presets` and `validate` start fast: they import none of the heavy libraries.

Checked by the modules a fresh interpreter holds after the command (deterministic, unlike a time
bound on a shared machine); benchmarks/bench_startup.py measures the times.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("numba", "scipy.integrate", "scipy.optimize", "matplotlib", "xarray", "pandas", "h5py", "rich")

PROBE = """
import json, sys
from pavedyn.cli import main
try:
    main(sys.argv[1:])
except SystemExit as e:
    code = e.code
print(json.dumps({"code": code, "modules": sorted(sys.modules)}))
"""


def _modules_after(*args: str) -> tuple[int, set[str]]:
    r = subprocess.run([sys.executable, "-c", PROBE, *args], capture_output=True, text=True, check=True)
    out = json.loads(r.stdout.strip().splitlines()[-1])
    return out["code"], set(out["modules"])


@pytest.mark.parametrize(
    ("args", "allowed_numpy"),
    [(["--help"], False), (["presets"], False), (["validate", "paper"], True)],
    ids=["help", "presets", "validate"],
)
def test_quick_commands_import_no_heavy_library(args: list[str], allowed_numpy: bool) -> None:
    code, modules = _modules_after(*args)
    assert code in (0, None)
    heavy = sorted(m for m in modules if any(m == h or m.startswith(h + ".") for h in HEAVY))
    assert heavy == []
    assert ("numpy" in modules) == allowed_numpy  # validate builds the system; the others need no numpy
    assert "pydantic" not in modules or args[0] == "validate"
