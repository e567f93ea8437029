"""Property-based checks of case validation (hypothesis).

Random valid cases — any vehicle model, slab, foundation and study within physical ranges, with a time
step below the RK4 stability limit — validate with exit code 0; random corruptions of them, each chosen
to be invalid whatever else the case holds, fail with exit code 2 and a message, never a traceback.
"""

from __future__ import annotations

import copy
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import annotated_types
import numpy as np
import tomli_w
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import vehicle_preset
from pavedyn.cli import main
from pavedyn.integrators import rk4_step_limit
from pavedyn.integrators.stability import slab_eigenvalues, vehicle_eigenvalues
from pavedyn.io.case import VEHICLE_MODELS, Case, CaseModel, SlabSection, StudySection

# PAVEDYN_HYPOTHESIS_EXAMPLES=2000 for a longer search (1500 of each pass in about 40 s).
SETTINGS = settings(
    max_examples=int(os.environ.get("PAVEDYN_HYPOTHESIS_EXAMPLES", "60")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def _uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def _scaled(value: float) -> st.SearchStrategy[float]:
    return _uniform(0.5, 2.0).map(lambda f: value * f)


# The assumed preset's values, each scaled by 0.5–2 below; c is drawn on its own range.
TATRA = {k: v for k, v in vehicle_preset("tatra815-assumed").items() if k != "c"}

tatra815 = st.fixed_dictionaries(
    {"model": st.just("tatra815"), **{k: _scaled(v) for k, v in TATRA.items()}, "c": _uniform(0.3, 1.0)},
    optional={"friction_law": st.sampled_from(["clip", "tanh"])},
)
quarter_car = st.fixed_dictionaries(
    {
        "model": st.just("quarter_car"),
        "ms": _uniform(200.0, 20000.0),
        "mu_s": _uniform(20.0, 2000.0),
        "ks": _uniform(1e4, 1e6),
        "cs": _uniform(0.0, 5e4),
        "kt": _uniform(1e5, 5e6),
        "ct": _uniform(0.0, 1e4),
    }
)


@st.composite
def moving_force(draw: st.DrawFn) -> dict[str, Any]:
    n = draw(st.integers(1, 4))
    gaps = draw(st.lists(_uniform(0.0, 3.0), min_size=n - 1, max_size=n - 1))
    return {
        "model": "moving_force",
        "forces_N": draw(st.lists(_uniform(-1e5, 1e6), min_size=n, max_size=n)),
        "offsets_m": [0.0, *np.cumsum(gaps).tolist()],
    }


@st.composite
def slab(draw: st.DrawFn) -> dict[str, Any]:
    ly = draw(_uniform(1.0, 6.0))
    return {
        "lx": draw(_uniform(1.0, 10.0)),
        "ly": ly,
        "h": draw(_uniform(0.1, 0.5)),
        "E": draw(_uniform(1e9, 5e10)),
        "nu": draw(_uniform(-0.9, 0.49)),
        "rho": draw(_uniform(1000.0, 3000.0)),
        "omega_b": draw(_uniform(0.0, 5.0)),
        "modes": [draw(st.integers(1, 3)), draw(st.integers(1, 3))],
        "y_track": draw(_uniform(0.05, 0.95)) * ly,
    }


speeds = st.one_of(
    st.lists(_uniform(20.0, 150.0), min_size=1, max_size=3),
    st.tuples(_uniform(20.0, 60.0), _uniform(0.0, 60.0), _uniform(5.0, 30.0)).map(
        lambda t: {"start": t[0], "stop": t[0] + t[1], "step": t[2]}
    ),
)


def _stability_limit(case: dict[str, Any]) -> float:
    model = CaseModel.model_validate(case)
    system = Case("probe", case, model).system()
    return rk4_step_limit(np.concatenate([vehicle_eigenvalues(system), slab_eigenvalues(system)]))


@st.composite
def valid_case(draw: st.DrawFn) -> dict[str, Any]:
    vehicle = draw(st.one_of(tatra815, quarter_car, moving_force()))
    study: dict[str, Any] = {
        "speeds_kmh": draw(speeds),
        "dt": 1.0,  # replaced below, once the system is known
        "integrator": draw(st.sampled_from(["rk4", "scipy"])),
    }
    n_dof = len(VEHICLE_MODELS[vehicle["model"]].dof_names)
    if n_dof and draw(st.booleans()):
        n = draw(st.integers(1, 2))
        study["variants"] = [
            {"name": f"v{i}", "r0": draw(st.lists(_uniform(-0.02, 0.02), min_size=n_dof, max_size=n_dof))}
            for i in range(n)
        ]
    if draw(st.booleans()):
        study["output_dt"] = draw(_uniform(1e-4, 1e-2))
    case = {
        "vehicle": vehicle,
        "slab": draw(slab()),
        "foundation": {"K": draw(_uniform(1e6, 5e8))},
        "study": study,
    }
    case["study"]["dt"] = min(draw(_uniform(0.1, 0.9)) * _stability_limit(case), 1e-3)
    return case


def _validate(text: str) -> Any:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "case.toml"
        path.write_text(text, encoding="utf-8")
        result = CliRunner().invoke(main, ["validate", str(path)])
        assert sorted(p.name for p in Path(tmp).iterdir()) == ["case.toml"]
    return result


@SETTINGS
@given(valid_case())
def test_random_valid_cases_validate(case: dict[str, Any]) -> None:
    r = _validate(tomli_w.dumps(case))
    assert r.exit_code == 0, r.output
    assert "valid" in r.stdout


def _positive_keys(cls: type) -> list[str]:
    return [
        k
        for k, f in cls.model_fields.items()
        if any(isinstance(m, annotated_types.Gt) and m.gt == 0.0 for m in f.metadata)
    ]


SYNTAX_ERRORS = ["= 1", "[slab", "x = = 2", 'name = "open', "[[study.variants]\n", "k = [1, 2", "a.b. = 3"]


@st.composite
def corrupted(draw: st.DrawFn) -> tuple[str, str]:
    """A valid case broken in one way: (TOML text, what was done)."""
    case = draw(valid_case())
    bad = copy.deepcopy(case)
    vehicle_cls = VEHICLE_MODELS[case["vehicle"]["model"]]
    classes = {"vehicle": vehicle_cls, "slab": SlabSection, "study": StudySection}
    kinds = [
        "syntax",
        "delete",
        "string",
        "nonfinite",
        "nonpositive",
        "unknown",
        "nu",
        "track",
        "speed",
        "modes",
    ]
    if case["study"]["integrator"] == "rk4":
        kinds.append("dt")
    if case["study"].get("variants"):
        kinds.append("r0")
    kind = draw(st.sampled_from(kinds))
    section = draw(st.sampled_from(["vehicle", "slab", "foundation", "study"]))
    if kind == "syntax":
        lines = tomli_w.dumps(case).splitlines()
        at = draw(st.integers(0, len(lines)))
        lines.insert(at, draw(st.sampled_from(SYNTAX_ERRORS)))
        return "\n".join(lines) + "\n", kind
    if kind == "delete":
        required = {
            "vehicle": [k for k, f in vehicle_cls.model_fields.items() if f.is_required()],
            "slab": [k for k, f in SlabSection.model_fields.items() if f.is_required()],
            "foundation": ["K"],
            "study": ["speeds_kmh", "dt"],
        }[section]
        key = draw(st.sampled_from(required))
        del bad[section][key]
    elif kind in ("string", "nonfinite", "nonpositive"):
        if section == "vehicle" and case["vehicle"]["model"] == "moving_force":
            section = "slab"  # its values are lists; the entries are corrupted by other kinds
        if kind == "nonpositive":
            pool = {"foundation": ["K"], "study": ["dt"]}.get(section) or _positive_keys(classes[section])
        else:
            pool = [k for k, v in bad[section].items() if isinstance(v, float)]
        key = draw(st.sampled_from(pool))
        if kind == "string":
            bad[section][key] = draw(st.sampled_from(["", "1.0", "abc", "1e3"]))
        elif kind == "nonfinite":
            bad[section][key] = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        else:
            bad[section][key] = -draw(_uniform(0.0, 1e6))
    elif kind == "unknown":
        bad[section]["zz_" + draw(st.text("abcxyz", min_size=1, max_size=6))] = 1.0
    elif kind == "nu":
        bad["slab"]["nu"] = draw(st.one_of(_uniform(0.5, 10.0), _uniform(-10.0, -1.0)))
    elif kind == "track":
        ly = bad["slab"]["ly"]
        bad["slab"]["y_track"] = draw(st.one_of(_uniform(ly, 3 * ly), _uniform(-ly, 0.0)))
    elif kind == "speed":
        bad["study"]["speeds_kmh"] = (
            [*case["study"]["speeds_kmh"], -draw(_uniform(0.0, 100.0))]
            if isinstance(case["study"]["speeds_kmh"], list)
            else {**case["study"]["speeds_kmh"], "step": 0.0}
        )
    elif kind == "modes":
        bad["slab"]["modes"] = [0, 1] if draw(st.booleans()) else [1, -2]
    elif kind == "dt":
        bad["study"]["dt"] = _stability_limit(case) * draw(_uniform(1.01, 100.0))
    elif kind == "r0":
        r0 = bad["study"]["variants"][0]["r0"]
        bad["study"]["variants"][0]["r0"] = [*r0, 0.0] if draw(st.booleans()) else r0[:-1]
    return tomli_w.dumps(bad), kind


@SETTINGS
@given(corrupted())
def test_random_corruptions_fail_cleanly(corruption: tuple[str, str]) -> None:
    text, kind = corruption
    r = _validate(text)
    assert r.exit_code == 2, f"{kind}: {r.output}\n{text}"
    assert r.exception is None or isinstance(r.exception, SystemExit)
    assert "Traceback" not in r.output and "internal error" not in r.output
    assert r.stderr.startswith("error: ") and "problem" in r.stderr
