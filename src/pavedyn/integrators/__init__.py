"""Time integration of a passage: the compiled kernels, RK4, exact modal propagation and
``solve_ivp`` drivers, stability.

The names are imported on first use (PEP 562): the kernels import numba and the drivers scipy.integrate,
which checking a case's step (``pavedyn validate``) does not need.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pavedyn._lazy import lazy_names

if TYPE_CHECKING:
    from pavedyn.integrators.arrays import (
        SlabArrays,
        VehicleArrays,
        slab_arrays,
        tabulated_slab_arrays,
        vehicle_arrays,
    )
    from pavedyn.integrators.passage import (
        PassageStats,
        RawPassage,
        integrate_ivp,
        integrate_modal,
        integrate_rk4,
    )
    from pavedyn.integrators.stability import check_modal_step, check_rk4_step, rk4_step_limit

_MODULE_OF = {
    "SlabArrays": "arrays",
    "VehicleArrays": "arrays",
    "slab_arrays": "arrays",
    "tabulated_slab_arrays": "arrays",
    "vehicle_arrays": "arrays",
    "PassageStats": "passage",
    "RawPassage": "passage",
    "integrate_ivp": "passage",
    "integrate_modal": "passage",
    "integrate_rk4": "passage",
    "check_modal_step": "stability",
    "check_rk4_step": "stability",
    "rk4_step_limit": "stability",
}

__all__ = [
    "PassageStats",
    "RawPassage",
    "SlabArrays",
    "VehicleArrays",
    "check_modal_step",
    "check_rk4_step",
    "integrate_ivp",
    "integrate_modal",
    "integrate_rk4",
    "rk4_step_limit",
    "slab_arrays",
    "tabulated_slab_arrays",
    "vehicle_arrays",
]


__getattr__, __dir__ = lazy_names(__name__, _MODULE_OF, __all__)
