"""Time integration of a passage: the compiled kernels, RK4 and ``solve_ivp`` drivers, stability."""

from pavedyn.integrators.passage import RawPassage, integrate_ivp, integrate_rk4
from pavedyn.integrators.stability import check_rk4_step, rk4_step_limit

__all__ = ["RawPassage", "check_rk4_step", "integrate_ivp", "integrate_rk4", "rk4_step_limit"]
