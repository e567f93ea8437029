"""Time integration of a passage: the compiled kernels, RK4, exact modal propagation and
``solve_ivp`` drivers, stability."""

from pavedyn.integrators.kernels import tabulated_slab_arrays
from pavedyn.integrators.passage import (
    PassageStats,
    RawPassage,
    integrate_ivp,
    integrate_modal,
    integrate_rk4,
)
from pavedyn.integrators.stability import check_modal_step, check_rk4_step, rk4_step_limit

__all__ = [
    "PassageStats",
    "RawPassage",
    "check_modal_step",
    "check_rk4_step",
    "integrate_ivp",
    "integrate_modal",
    "integrate_rk4",
    "rk4_step_limit",
    "tabulated_slab_arrays",
]
