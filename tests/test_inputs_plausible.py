"""Plausible values (notes on values far outside what their quantity takes) and the stability error
that names what sets the limit."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from pavedyn.cli import main
from pavedyn.integrators import check_rk4_step
from pavedyn.integrators.stability import rk4_step_limit, rk4_step_limits
from pavedyn.io.case import (
    CaseError,
    bundled_cases,
    load_case,
    plausibility_notes,
    plausible_ranges,
    presets,
)
from pavedyn.slab import Foundation, Plate, SineBasis
from pavedyn.vehicles import moving_force


def _paper() -> dict:
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in load_case("paper").resolved.items()}


def test_every_bundled_case_and_preset_is_plausible() -> None:
    """The bounds do not flag the values the package ships (so a note means something)."""
    for name in bundled_cases():
        assert load_case(name).notes() == [], name
    for (section, name), p in presets().items():
        assert plausibility_notes({section: p.values}) == [], (section, name)


def test_every_range_is_ordered_and_sourced() -> None:
    for key, p in plausible_ranges().items():
        assert 0.0 <= p.low < p.high and math.isfinite(p.high), key
        assert p.unit and len(p.source) > 10, key


@pytest.mark.parametrize(
    ("key", "value", "factor"),
    [
        ("slab.E", 37500.0, "×10⁶"),  # MPa typed for Pa
        ("slab.h", 240.0, "×10⁻³"),  # mm typed for m
        ("foundation.K", 171.8, "×10⁶"),  # MN/m³ typed for N/m³
        ("slab.rho", 2.5, "×10³"),  # t/m³ typed for kg/m³
        ("vehicle.k3", 1500.0, "×10³"),  # kN/m typed for N/m
        ("vehicle.m1", 11.475, "×10³"),  # t typed for kg
    ],
)
def test_a_value_in_the_wrong_unit_gets_a_note(key: str, value: float, factor: str) -> None:
    data = _paper()
    section, name = key.split(".")
    data[section][name] = value
    notes = plausibility_notes(data)
    assert len(notes) == 1 and notes[0].startswith(f"{key} = {value:g} ") and factor in notes[0], notes


def test_e_in_mpa_runs_with_a_note_and_exit_code_zero(tmp_path: Path) -> None:
    """E = 37500 (MPa typed for Pa) validates (the plate then has almost no bending stiffness: +25 %
    deflection on the paper's one-term slab), so the note is the only warning: on stderr, exit 0."""
    path = tmp_path / "e.toml"
    path.write_text(
        bundled_cases()["paper"].replace('preset = "paper"\n', 'preset = "paper"\nE = 37500.0\n', 1)
    )
    r = CliRunner().invoke(main, ["validate", str(path)])
    assert r.exit_code == 0, r.output
    assert "note: slab.E = 37500 Pa is far below the plausible" in r.stderr


def test_h_in_mm_fails_on_the_step_and_the_error_names_h_and_the_mode(tmp_path: Path) -> None:
    """h = 240 m: the slab mode (1, 1) is 42 kHz, the RK4 limit 11 µs; the error names the mode, the
    keys that set it, suggests the modal integrator, and carries the note on h."""
    path = tmp_path / "h.toml"
    path.write_text(
        bundled_cases()["paper"].replace('preset = "paper"\n', 'preset = "paper"\nh = 240.0\n', 1)
    )
    r = CliRunner().invoke(main, ["validate", str(path)])
    assert r.exit_code == 2
    err = r.stderr
    assert "study.dt = 0.0001" in err and "slab mode (m, n) = (1, 1)" in err and "slab.h" in err
    assert 'integrator = "modal"' in err
    assert "note: slab.h = 240 m is far above the plausible" in err


def test_many_modes_name_the_highest_mode_and_suggest_modal() -> None:
    with pytest.raises(CaseError) as err:
        load_case("paper").with_values({"slab.modes": [25, 25]})
    msg = str(err.value)
    assert "625 slab modes" in msg and "(m, n) = (25, 25)" in msg and "highest mode" in msg
    assert 'study.integrator = "modal"' in msg


def test_a_step_beyond_the_vehicle_names_the_vehicle_and_does_not_suggest_modal() -> None:
    """dt = 50 ms is beyond the vehicle's own limit (3 ms: the friction band f2/ḋc of the rear
    suspension, an overdamped mode of the bogie); the modal integrator would not help."""
    with pytest.raises(CaseError) as err:
        load_case("paper").with_values({"study.dt": 0.05})
    msg = str(err.value)
    assert "1 slab mode," in msg and "vehicle mode mostly in r4" in msg and "friction band" in msg
    assert "modal" not in msg


def test_the_limit_is_the_smallest_of_the_per_eigenvalue_limits() -> None:
    """For λ = −a real, RK4's region ends at h·a = 2.7853 (the real root of R(−x) = 1 beyond 0:
    1 − x + x²/2 − x³/6 + x⁴/24 = 1, x ≈ 2.785293563, Hairer & Wanner, Solving ODE II, §IV.2);
    for λ = ±iω at h·ω = 2√2."""
    lim = rk4_step_limits(np.array([-1.0 + 0j, 2j, 0j]))
    assert lim[0] == pytest.approx(2.785293563, rel=1e-8)
    assert lim[1] == pytest.approx(np.sqrt(2.0), rel=1e-8)
    assert lim[2] == np.inf
    assert rk4_step_limit(np.array([-1.0 + 0j, 2j])) == lim[1]


def test_a_moving_force_on_many_modes_names_the_mode() -> None:
    plate = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
    from pavedyn.coupling import CoupledSystem

    system = CoupledSystem(
        moving_force([50e3], [0.0]).assemble(), SineBasis(plate, Foundation(171.8e6), 9, 9), 1.875
    )
    with pytest.raises(Exception, match=r"\(m, n\) = \(9, 9\).*integrator = \"modal\""):
        check_rk4_step(system, 5e-3)
