"""Integrators of one passage: fixed-step RK4 (the paper's) and adaptive ``solve_ivp`` (a cross-check).

Both integrate segment by segment between the instants at which axles enter or leave the slab
(:func:`pavedyn.coupling.schedule`), so that every load switch and every jump of a tyre damper force
falls on a segment end, and both call the one right-hand side :func:`pavedyn.integrators.kernels.rhs`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from pavedyn.coupling import CoupledSystem, Schedule
from pavedyn.errors import ComputationError
from pavedyn.integrators import kernels

IvpMethod = Literal["RK45", "DOP853", "Radau", "BDF", "LSODA"]


@dataclass(frozen=True)
class RawPassage:
    """Observations of a passage at every integration grid point.

    Attributes:
        t: time [s], shape (n,); a segment end appears twice (left and right limit).
        w_mid: deflection at the middle of the slab [m], downwards positive, shape (n,).
        P: load of each axle on the road [N], downwards positive, shape (n, n_axles).
        r: vehicle coordinates, shape (n, n_dof).
        segment: index of the segment of each observation, shape (n,).
        schedule: the passage's segments.
        failed_at: index of the first non-finite observation, or None.
    """

    t: NDArray[np.float64]
    w_mid: NDArray[np.float64]
    P: NDArray[np.float64]
    r: NDArray[np.float64]
    segment: NDArray[np.int64]
    schedule: Schedule
    failed_at: int | None = None


def integrate_rk4(system: CoupledSystem, speed: float, r0: ArrayLike | None, dt: float) -> RawPassage:
    """One passage at ``speed`` [m/s] by fixed-step RK4 with steps of at most ``dt`` [s]; each
    segment between load switches is cut into equal steps."""
    sched = system.schedule(speed)
    steps = sched.steps(dt)
    Xmid, Ymid = system.mid_factors
    t, w, P, r, seg, status = kernels.passage_rk4(
        system.initial_state(r0),
        sched.breaks,
        np.ascontiguousarray(sched.on_slab),
        steps,
        float(speed),
        system.vehicle_arrays,
        system.slab_arrays,
        Xmid,
        Ymid,
        system.friction_law == "tanh",
    )
    failed = None if status < 0 else int(status)
    end = t.size if failed is None else failed + 1
    return RawPassage(t[:end], w[:end], P[:end], r[:end], seg[:end], sched, failed)


def integrate_ivp(
    system: CoupledSystem,
    speed: float,
    r0: ArrayLike | None,
    dt_obs: float,
    *,
    method: IvpMethod = "RK45",
    rtol: float = 1e-8,
    atol: float = 1e-12,
    max_step: float = 1e-3,
) -> RawPassage:
    """One passage by ``scipy.integrate.solve_ivp``, restarted at each load switch; observed on the
    grid that :func:`integrate_rk4` would use with step ``dt_obs`` (dense output), so that extremes
    are taken at the same resolution."""
    sched = system.schedule(speed)
    steps = sched.steps(dt_obs)
    veh, slab = system.vehicle_arrays, system.slab_arrays
    Xmid, Ymid = system.mid_factors
    tanh = system.friction_law == "tanh"
    n_axles = system.vehicle.offsets.size
    ws = np.empty(kernels.scratch_size(n_axles, system.vehicle.k.size, system.basis.M))
    P = np.empty(n_axles)
    y = system.initial_state(r0)
    ts, ws_, Ps, rs, segs = [], [], [], [], []
    for s, ns in enumerate(steps):
        eps = np.ascontiguousarray(sched.on_slab[s])
        t0, t1 = sched.breaks[s], sched.breaks[s + 1]

        def f(t: float, yy: NDArray[np.float64], eps: NDArray[np.float64] = eps) -> NDArray:
            dy = np.empty_like(yy)
            kernels.rhs(t, yy, eps, float(speed), veh, slab, tanh, dy, P, ws)
            return dy

        sol = solve_ivp(
            f,
            (t0, t1),
            y,
            method=method,
            rtol=rtol,
            atol=atol,
            max_step=max_step,
            dense_output=True,
        )
        if not sol.success:
            raise ComputationError(f"solve_ivp failed in segment {s} [{t0:g}, {t1:g}] s: {sol.message}")
        grid = np.linspace(t0, t1, int(ns) + 1)
        Y = np.ascontiguousarray(sol.sol(grid))
        Y[:, -1] = sol.y[:, -1]
        w, Pg = kernels.observe(grid, Y, eps, float(speed), veh, slab, Xmid, Ymid, tanh)
        ts.append(grid)
        ws_.append(w)
        Ps.append(Pg)
        rs.append(Y[: system.n_dof].T)
        segs.append(np.full(grid.size, s, dtype=np.int64))
        y = sol.y[:, -1].copy()
    return RawPassage(
        np.concatenate(ts),
        np.concatenate(ws_),
        np.concatenate(Ps),
        np.concatenate(rs),
        np.concatenate(segs),
        sched,
    )
