"""The active window with main's damping (issue 12, point 9; docs/road.md, "Active window").

A window's sub-road is damped as the whole road is: each of its modes k by 2·ω_b + 2·ζ·ω_k
(:func:`pavedyn.slab.plate.modal_damping`) plus its share of the joints' dashpots inside it, the
diagonal of V_wᵀ·C_w·V_w/m_w (:attr:`pavedyn.slab.road.RoadBasis.joint_modal_damping`): the road's own
formula for the window's own modes. A window of the whole road is the whole road, damping included.
"""

from __future__ import annotations

import copy
import tomllib

import numpy as np

from pavedyn.integrators.arrays import slab_arrays
from pavedyn.integrators.window import window
from pavedyn.io.case import case_from_dict
from pavedyn.io.presets import bundled_cases
from pavedyn.slab.plate import modal_damping

ZETA = 0.02


def _damped_system(slabs: int):  # type: ignore[no-untyped-def]
    """The bundled road with [6, 4] functions per slab, ζ = 0.02 and joint dashpots at half the limit
    the integrators take (:meth:`pavedyn.slab.road.Road.joint_damping_limits`)."""
    data = copy.deepcopy(tomllib.loads(bundled_cases()["road"]))
    data["road"]["slabs"] = slabs
    data["slab"]["modes"] = [6, 4]
    data["slab"]["zeta"] = ZETA
    undamped = case_from_dict(data, "probe").system()
    limit = min(undamped.basis.road.joint_damping_limits())
    data["road"]["joints"]["damping"] = 0.5 * limit
    return case_from_dict(data, f"road-{slabs}").system()


def test_a_windows_damping_is_the_roads_formula_for_its_own_modes() -> None:
    s = _damped_system(4)
    road = s.basis.road
    assert all(j.damping > 0.0 for j in road.joints) and road.slabs[0].plate.zeta == ZETA
    omega_b = road.slabs[0].plate.omega_b
    for first, last in ((0, 1), (1, 2), (1, 3)):
        w = window(s, first, last)
        b = w.basis
        assert b.road.slabs[0].plate.zeta == ZETA
        assert len(b.road.joints) == last - first and all(j.damping > 0.0 for j in b.road.joints)
        expected = modal_damping(b.omega2, omega_b, ZETA) + b.joint_modal_damping
        np.testing.assert_allclose(w.slab.damp[:, 0], expected, rtol=1e-12, atol=0.0)
        # Both terms present: ζ·ω_k dwarfs 2·ω_b, and the dashpots add to some modes.
        assert np.all(w.slab.damp[:, 0] > 2.0 * omega_b + 1.9 * ZETA * np.sqrt(b.omega2))
        assert np.max(b.joint_modal_damping) > 1e-3 * np.max(w.slab.damp)


def test_a_window_of_the_whole_road_is_damped_as_the_road() -> None:
    s = _damped_system(3)
    w = window(s, 0, 2)
    whole = slab_arrays(s)
    np.testing.assert_allclose(w.slab.damp, whole.damp, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(w.slab.omega2, whole.omega2, rtol=1e-12, atol=0.0)
