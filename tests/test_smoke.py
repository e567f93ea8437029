"""The coupled passage runs and both integrators agree (a first check; physics tests elsewhere)."""

import numpy as np

from pavedyn.coupling import CoupledSystem
from pavedyn.integrators import integrate_ivp, integrate_rk4
from pavedyn.slab import Foundation, Plate, SineBasis
from pavedyn.vehicles import QuarterCarParams, quarter_car


def test_rk4_and_ivp_agree_for_quarter_car() -> None:
    veh = quarter_car(QuarterCarParams(4000.0, 500.0, 3e5, 1e4, 1.6e6, 1e3)).assemble()
    plate = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
    system = CoupledSystem(veh, SineBasis(plate, Foundation(171.8e6), 2, 2), 1.875)
    a = integrate_rk4(system, 20.0, [0.01, 0.0], 1e-4)
    b = integrate_ivp(system, 20.0, [0.01, 0.0], 1e-4)
    # Same grid; RK4 at dt = 1e-4 s against rtol 1e-8: agreement to 1e-6 relative (round-off band).
    np.testing.assert_allclose(a.t, b.t)
    np.testing.assert_allclose(a.P, b.P, rtol=1e-6)
    assert np.max(np.abs(a.w_mid - b.w_mid)) < 1e-6 * np.max(np.abs(a.w_mid))
