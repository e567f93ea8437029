"""Issue 11, point 6: a core shaped for roads: the schedule over a rigid approach, loaded intervals and a
rigid exit; path tables sized from the path's length and the modes; the wheels' deflections as a history."""

import numpy as np
import pytest

from conftest import PAPER_FOUNDATION, PAPER_PLATE, TATRA_ASSUMED
from pavedyn.coupling import CoupledSystem, path_table_points, schedule
from pavedyn.integrators import integrate_modal, integrate_rk4
from pavedyn.slab import Plate, SineBasis
from pavedyn.study import StudySpec, Variant, run_study
from pavedyn.vehicles import tatra815


def _system(M: int, N: int, **kw: float) -> CoupledSystem:
    return CoupledSystem(
        tatra815(TATRA_ASSUMED).assemble(), SineBasis(PAPER_PLATE, PAPER_FOUNDATION, M, N), 1.2, **kw
    )


def test_schedule_over_approach_loaded_intervals_and_exit() -> None:
    """Axles at 0 and 3 m, 2 m/s, approach 4 m, two loaded intervals [0, 2] and [5, 6] of a 6 m path,
    exit 1 m: the front axle reaches ξ = 0 at 2 s, the rear one leaves ξ = 6 at (4 + 6 + 3)/2 = 6.5 s,
    the passage ends at (4 + 6 + 1 + 3)/2 = 7 s; entries and exits at (4 + edge + offset)/2."""
    s = schedule([0.0, 3.0], 6.0, 2.0, approach=4.0, exit=1.0, loaded=[(0.0, 2.0), (5.0, 6.0)])
    np.testing.assert_allclose(s.breaks, [0.0, 2.0, 3.0, 3.5, 4.5, 5.0, 6.0, 6.5, 7.0])
    want = [[0, 0], [1, 0], [0, 0], [0, 1], [1, 0], [0, 0], [0, 1], [0, 0]]
    np.testing.assert_array_equal(s.on_slab, want)
    assert s.x0 == -4.0 and s.start == -4.0 and s.kernel_shift == -2.0
    np.testing.assert_allclose(s.positions(2.0, [0.0, 3.0]), [0.0, -3.0])
    with pytest.raises(ValueError, match="approach and exit"):
        schedule([0.0], 6.0, 2.0, approach=-1.0)
    with pytest.raises(ValueError, match=r"exit = -1\.0 m"):
        _system(1, 1, exit=-1.0)


@pytest.mark.parametrize("integrate", [integrate_rk4, integrate_modal])
def test_an_approach_from_rest_shifts_the_passage_in_time(integrate) -> None:  # type: ignore[no-untyped-def]
    """A vehicle at rest (its static equilibrium) on a rigid approach stays at rest: the passage with an
    approach of 5 m is the one without, later by 5 m / v; the slab segments' steps equal up to round-off
    of the shifted breaks (1e-9 of each extreme). An exit of 2 m adds 2 m / v after the last axle has
    left, every axle on rigid ground; the steps before are the same, so is the mid-slab maximum (reached
    under the vehicle, not in the slab's decaying free vibration)."""
    v = 80 / 3.6
    plain = integrate(_system(3, 2), v, None, 1e-4, dt_out=1e-3)
    later = integrate(_system(3, 2, approach=5.0), v, None, 1e-4, dt_out=1e-3)
    assert plain.stats is not None and later.stats is not None
    assert later.stats.duration == pytest.approx(plain.stats.duration + 5.0 / v, rel=1e-14)
    for which in ("w", "P", "wheel", "r"):
        np.testing.assert_allclose(
            later.stats.maximum(which), plain.stats.maximum(which), rtol=1e-9, atol=1e-15
        )
        np.testing.assert_allclose(
            later.stats.minimum(which), plain.stats.minimum(which), rtol=1e-9, atol=1e-15
        )
    t_shift = later.stats.time_of_maximum("w") - plain.stats.time_of_maximum("w")
    np.testing.assert_allclose(t_shift, 5.0 / v, rtol=1e-9)
    assert later.schedule.on_slab[0].sum() == 0.0  # the approach: every axle on rigid ground
    longer = integrate(_system(3, 2, exit=2.0), v, None, 1e-4, dt_out=1e-3)
    assert longer.stats is not None
    assert longer.stats.duration == pytest.approx(plain.stats.duration + 2.0 / v, rel=1e-14)
    assert longer.schedule.on_slab[-1].sum() == 0.0
    assert longer.stats.w_mid_max == plain.stats.w_mid_max  # the same steps until the last axle leaves


def test_path_tables_are_sized_from_the_length_and_the_modes() -> None:
    """The bundled cases' tables keep their 3001 points; a long path with many functions along x gets
    the spacing h = λ/(2π)·(384·1e-8)^¼ of its shortest wave λ = 2·lx/M, and cubic Hermite
    interpolation of that wave on the grid errs by at most 1e-8 (the bound h⁴·k⁴/384, attained within a
    factor 2 at the cells' middles)."""
    assert path_table_points(6.0, SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 16, 10)) == 3001
    assert path_table_points(6.24, SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 16, 10)) == 3001
    basis = SineBasis(Plate(60.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1), PAPER_FOUNDATION, 160, 1)
    n = path_table_points(60.0, basis)
    lam = 2.0 * 60.0 / 160
    assert n == int(np.ceil(60.0 / (lam / (2 * np.pi) * (384e-8) ** 0.25))) + 1 > 3001
    x = np.linspace(0.0, 60.0, n)
    k = 2.0 * np.pi / lam
    h = x[1] - x[0]
    f, df = np.sin(k * x), k * np.cos(k * x)
    # cubic Hermite at the middle of every cell: (f0 + f1)/2 + h·(f0' − f1')/8
    mid = 0.5 * (f[:-1] + f[1:]) + h * (df[:-1] - df[1:]) / 8.0
    err = np.abs(mid - np.sin(k * (x[:-1] + 0.5 * h))).max()
    assert 0.5e-8 < err <= 1e-8


def test_histories_carry_the_deflection_under_each_wheel() -> None:
    """``w_wheel`` over (…, time, axle): 0 while an axle is off the slab, its maximum over the output
    grid within 1 % below the summary's every-step w_wheel_max_mm."""
    result = run_study(_system(2, 2), StudySpec(speeds_kmh=(60.0,), variants=(Variant("rest"),)))
    ds = result.to_xarray()
    w = ds["w_wheel"].sel(variant="rest", speed_kmh=60.0)
    assert w.dims == ("time", "axle") and ds["w_wheel"].attrs["units"] == "m"
    s = result.passages[0].summary
    peak = float(w.max()) * 1e3
    assert 0.99 * s["w_wheel_max_mm"] <= peak <= s["w_wheel_max_mm"]
    assert float(w.isel(time=0).sel(axle=5)) == 0.0  # the rear axle starts off the slab
