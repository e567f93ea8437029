"""Issue 11, point 6: each contact point on its own lateral path (``CoupledSystem.wheel_paths``)."""

import numpy as np
import pytest

from conftest import PAPER_FOUNDATION, PAPER_PLATE, TATRA_ASSUMED
from pavedyn.coupling import CoupledSystem
from pavedyn.integrators import integrate_ivp, integrate_rk4
from pavedyn.slab import SineBasis
from pavedyn.vehicles import tatra815

R0 = (-0.01, 0.003, 0.0, 0.0, 0.0)
PATHS = (0.9, 1.5, 2.4)


def _system(**kw: object) -> CoupledSystem:
    basis = SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 3, 3)
    return CoupledSystem(tatra815(TATRA_ASSUMED).assemble(), basis, 1.5, **kw)  # type: ignore[arg-type]


def test_equal_wheel_paths_are_the_shared_path() -> None:
    """Every contact point on y = 1.5 m through wheel_paths: the same passage, bit for bit, as
    y_track = 1.5 m."""
    v = 90 / 3.6
    a = integrate_rk4(_system(), v, R0, 1e-4, dt_out=1e-3)
    b = integrate_rk4(_system(wheel_paths=(1.5, 1.5, 1.5)), v, R0, 1e-4, dt_out=1e-3)
    for attr in ("w", "P", "r", "w_wheel"):
        np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr), err_msg=attr)


@pytest.mark.parametrize("integrator", ["rk4", "scipy"])
def test_each_contact_point_rides_on_its_own_path(integrator: str) -> None:
    """The deflection under each contact point is the basis's w(x_j, y_j) of the stored q on its own
    path (1e-12 of the peak), and the paths change the passage: the contact points off y = 1.5 m (near
    the slab's centre line, 1.875 m) see at least 5 % less deflection."""
    system = _system(wheel_paths=PATHS)
    v = 90 / 3.6
    if integrator == "scipy":
        raw = integrate_ivp(system, v, R0, 1e-3, store_q=True)
    else:
        raw = integrate_rk4(system, v, R0, 1e-4, dt_out=1e-3, store_q=True)
    assert raw.q is not None and raw.w_wheel is not None
    x = raw.schedule.positions(raw.t, system.vehicle.offsets)
    on = raw.schedule.on_slab[raw.segment] != 0.0
    q = raw.q.reshape(-1, 3, 3)
    want = np.stack(
        [system.basis.deflection(q, x[:, j], np.full(raw.t.size, y)) for j, y in enumerate(PATHS)], axis=1
    )
    peak = np.abs(want).max()
    assert peak > 1e-5
    np.testing.assert_allclose(raw.w_wheel[on], want[on], rtol=0, atol=1e-12 * peak)
    shared = integrate_rk4(_system(), v, R0, 1e-4, dt_out=1e-3)
    assert raw.stats is not None and shared.stats is not None
    change = raw.stats.maximum("wheel") / shared.stats.maximum("wheel") - 1.0
    assert change[0] < -0.05 and change[2] < -0.05  # 0.9 and 2.4 m lie 0.6 and 0.9 m off y = 1.5 m


def test_what_needs_shared_paths_refuses_wheel_paths() -> None:
    # The modal integrator and the stresses take a path per contact point (tests/test_wheel_paths_bases.py).
    with pytest.raises(ValueError, match="one y per contact point"):
        _system(wheel_paths=(1.0, 2.0))
    with pytest.raises(ValueError, match=r"wheel_paths = 4\.0 m lies outside the slab"):
        _system(wheel_paths=(1.0, 2.0, 4.0))
