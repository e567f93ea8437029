"""The passage loops of the RK4 integrators, written once, and the helpers they share (no equations here).

The coupled equations (docs/model.md: vehicle, slab, coupling) are written once, as templates in
:mod:`pavedyn.integrators.equations`, which writes for each vehicle structure the pieces the loops call:
``axle_x_factors``, ``advance_x_factors``, ``copy_x_factors`` (the x-factors X_m(x_j) and ∂X_m/∂x at
each axle), ``rhs_x`` (the whole coupled right-hand side at given x-factors) and ``rk4_stages``, and for
the modal integrator ``road_under_axles``, ``member_forces``, ``vehicle_rates``. Here those names are
placeholders (:class:`pavedyn.integrators.equations.Piece`).

The loops marked ``@loop("rk4")`` are compiled only inside the modules that
:mod:`pavedyn.integrators.specialised` generates, against the pieces written for one structure:

- :func:`passage_rk4`: the fast fixed-step RK4 passage (x-factors advanced by rotation, statistics
  accumulated at every step, observations every ``obs_every`` steps);
- :func:`passage_rk4_plain`: the plain reference loop (every stage through :func:`rhs`, x-factors
  evaluated directly, every grid point stored), which the tests and the benchmark compare with;
- :func:`rhs`: the right-hand side at time ``t`` (the adaptive ``solve_ivp`` path);
- :func:`observe`: observations at given states.

Called from Python, a loop runs as compiled for its vehicle's dense structure (the generic path); the
integrators (:mod:`pavedyn.integrators.passage`) run the one compiled for the vehicle's own structure.
Only :func:`x_factors_table` (the tabulated basis) and the observation helpers are compiled here.

State layout: ``y = [r (n), ṙ (n), q (M·N), q̇ (M·N)]`` with ``q`` stored row-major as (M, N).
The passage loops take the vehicle as :class:`pavedyn.integrators.arrays.VehicleArrays` (``veh``)
and the slab as :class:`pavedyn.integrators.arrays.SlabArrays` (``slab``, either basis), both built
by :mod:`pavedyn.integrators.arrays` only. The pieces take the vehicle's two flat arrays ``fv``, ``iv``
and the slab's fields one by one: arrays passed alone cost no reference count where numba allows it
(:mod:`.jit`).
"""

from __future__ import annotations

import numpy as np

from pavedyn.coupling import hermite_basis
from pavedyn.integrators.arrays import I_N, I_NA, I_NM, I_OFFSETS
from pavedyn.integrators.equations import piece
from pavedyn.integrators.jit import jit as _jit
from pavedyn.integrators.jit import jit_borrow, jit_inline
from pavedyn.integrators.specialised import loop

# Observation statistics accumulated in the kernels, per quantity (rows: :func:`stat_rows`), in these
# columns: max, min, ∫(f - f_ref) dt, ∫(f - f_ref)² dt, t of the max, t of the min, with trapezoid weights
# inside each segment; the first of equal extremes is kept. Readers index by these names.
STAT_MAX, STAT_MIN, STAT_SUM, STAT_SUM_SQ, STAT_T_MAX, STAT_T_MIN = range(6)
N_STAT = 6

# Steps between exact re-evaluations of the rotated x-factors (bounds the drift of the rotation to
# a few hundred round-offs).
RESYNC_STEPS = 256

# The pieces the loops call, generated per vehicle structure (pavedyn.integrators.equations).
axle_x_factors = piece("axle_x_factors")
advance_x_factors = piece("advance_x_factors")
copy_x_factors = piece("copy_x_factors")
rhs_x = piece("rhs_x")
rk4_stages = piece("rk4_stages")
road_under_axles = piece("road_under_axles")
surface_under_axles = piece("surface_under_axles")
member_forces = piece("member_forces")
vehicle_rates = piece("vehicle_rates")


# The one cubic Hermite basis (pavedyn.coupling), compiled into the interpolation below.
_hermite_basis = jit_inline(hermite_basis)


@jit_borrow
def x_factors_table(t, v, offsets, phi, dphi, tab_start, tab_nx, tab_x0, tab_dx, tab, X, dX):
    """X[j, k] = φ_k(ξ_j), dX[j, k] = ∂φ_k/∂ξ(ξ_j) at ξ_j = v·t - offset_j by cubic Hermite
    interpolation (:func:`pavedyn.coupling.hermite_basis`) of axle j's table ``tab[j]`` of the stack
    (:class:`pavedyn.integrators.arrays.SlabArrays`: nodes ``tab_x0 + i·tab_dx`` [m], rows
    ``tab_start + i`` of ``phi``, ``dphi``); dX is the derivative of the same interpolant. Positions off
    the table are clamped to its ends (an axle there is leaving or entering the interval exactly at a
    segment end); an axle without a table (``tab[j]`` < 0, on rigid ground: ε_j = 0, its factors never
    used) gets zeros."""
    M = phi.shape[1]
    for j in range(offsets.size):
        k = tab[j]
        if k < 0:
            for m in range(M):
                X[j, m] = 0.0
                dX[j, m] = 0.0
            continue
        nx = tab_nx[k]
        dx = tab_dx[k]
        z = (v * t - offsets[j] - tab_x0[k]) / dx
        i = int(np.floor(z))
        if i < 0:
            i = 0
        elif i > nx - 2:
            i = nx - 2
        s = min(1.0, max(0.0, z - i))
        h00, h10, h01, h11, g01, g10, g11 = _hermite_basis(s, dx)
        r = tab_start[k] + i
        for m in range(M):
            a = phi[r, m]
            b = phi[r + 1, m]
            da = dphi[r, m]
            db = dphi[r + 1, m]
            X[j, m] = h00 * a + h10 * da + h01 * b + h11 * db
            dX[j, m] = g01 * (b - a) + g10 * da + g11 * db


@_jit
def axle_tables(seg_tab, sgi, na):
    """The table of each axle in segment ``sgi`` (a copy of ``seg_tab[sgi]``), or table 0 for every
    axle without ``seg_tab`` (None: one table, shared; a loop called without a schedule's tables)."""
    tab = np.zeros(na, dtype=np.int64)
    if seg_tab is not None:
        for j in range(na):
            tab[j] = seg_tab[sgi, j]
    return tab


@_jit
def axle_offsets(veh):
    """A copy of the axle offsets [m] of a packed vehicle (compiled code's accessor)."""
    start = veh.iv[I_OFFSETS]
    return veh.fv[start : start + veh.iv[I_NA]].copy()


@_jit
def scratch_size(n_axles, n_members, M):
    return n_axles * (2 * M + 2) + n_members


@_jit
def surface_fields(surface, n_axles):
    """(grid, z) of a :class:`~pavedyn.integrators.arrays.SurfaceArrays`, or of the flat road for None."""
    if surface is None:
        return np.zeros(2), np.zeros((n_axles, 0))
    return surface.grid, surface.z


@_jit
def new_liftoff(n_axles):
    """The lift-off accumulators of :func:`liftoff_step`, one row per axle: [time in the air [s],
    lift-offs, in the air at the last grid point (1, 0, −1 before the first), its time [s]]."""
    air = np.zeros((n_axles, 4))
    for j in range(n_axles):
        air[j, 2] = -1.0
    return air


@jit_inline
def liftoff_step(air, t, P):
    """One grid point into the lift-off accumulators ``air`` (:func:`new_liftoff`): axle j is in the air
    where its load ``P[j]`` is exactly 0 (the unilateral tyre, docs/model.md#coupling). Each interval
    between grid points counts by the trapezoid rule, so a contact loss or touchdown inside it is placed at
    its middle: the time in the air is within h/2 per event of the grid's (h the step)."""
    for j in range(P.size):
        now = 1.0 if P[j] == 0.0 else 0.0
        prev = air[j, 2]
        if prev >= 0.0:
            air[j, 0] += 0.5 * (t - air[j, 3]) * (prev + now)
            if prev == 0.0 and now == 1.0:
                air[j, 1] += 1.0
        air[j, 2] = now
        air[j, 3] = t


@_jit
def liftoff_observations(air, t, P):
    """The lift-off accumulators over observations at every grid point (the ``scipy`` path): ``t`` (n,),
    ``P`` (n, n_axles)."""
    for i in range(t.size):
        liftoff_step(air, t[i], P[i])


@loop("rk4")
def rhs(t, y, eps, v, veh, slab, friction_tanh, dy, P, ws, surface=None, tab=None):
    """Write ẏ at time ``t`` [s] into ``dy`` and the axle loads P_j (downwards positive) [N] into ``P``.

    ``veh`` and ``slab``: :func:`pavedyn.integrators.arrays.vehicle_arrays` and ``slab_arrays`` of
    the system. ``eps[j]`` is 1.0 while axle j is on the slab, else 0.0
    (constant over an integration segment); ``tab``: each axle's table in the segment
    (:func:`pavedyn.integrators.arrays.segment_tables`; None: table 0). ``ws``: scratch of length ≥
    :func:`scratch_size`. ``surface``: :func:`pavedyn.integrators.arrays.surface_arrays`, None for the
    flat road.
    """
    fv = veh.fv
    iv = veh.iv
    kx = slab.kx
    nm = iv[I_NM]
    na = iv[I_NA]
    M = kx.size
    offsets = fv[iv[I_OFFSETS] : iv[I_OFFSETS] + na]
    X = np.empty((na, M))
    dX = np.empty((na, M))
    sc = np.empty((na, 2))
    if tab is None:
        tb = np.zeros(na, dtype=np.int64)
    else:
        tb = tab
    axle_x_factors(
        t, v, kx, offsets, slab.phi_tab, slab.dphi_tab, slab.tab_start, slab.tab_nx, slab.tab_x0, slab.tab_dx,
        tb, X, dX, sc,
    )  # fmt: skip
    A = ws[: na * M].reshape((na, M))
    Ad = ws[na * M : 2 * na * M].reshape((na, M))
    u = ws[2 * na * M : 2 * na * M + na]
    ud = ws[2 * na * M + na : 2 * na * M + 2 * na]
    s = ws[2 * na * M + 2 * na : 2 * na * M + 2 * na + nm]
    sfg, sfz = surface_fields(surface, na)
    rhs_x(
        y, X, dX, eps, v, fv, iv, slab.Yc, slab.omega2, slab.inv_mass, slab.damp, friction_tanh, dy, P, A, Ad,
        u, ud, s, t, sfg, sfz,
    )  # fmt: skip


@jit_inline
def point_deflections(y, o_q, Xp, Yp, w):
    """w[p] = Σ_m Xp[p, m]·Σ_n q_mn·Yp[p, n] [m] at each observation point p, q row-major (M, N) in
    ``y[o_q:]``; ``Xp``, ``Yp`` (n_points, M), (n_points, N) the points' shape factors
    (:meth:`pavedyn.coupling.CoupledSystem.point_factors`)."""
    M = Xp.shape[1]
    N = Yp.shape[1]
    for p in range(Xp.shape[0]):
        wp = 0.0
        for m in range(M):
            a = 0.0
            for nn in range(N):
                a += y[o_q + m * N + nn] * Yp[p, nn]
            wp += Xp[p, m] * a
        w[p] = wp


@_jit
def n_observations(seg_steps, obs_every):
    """Observations kept: every ``obs_every``-th grid point of each segment and both its ends."""
    total = 0
    for sgi in range(seg_steps.size):
        total += (seg_steps[sgi] - 1) // obs_every + 2
    return total


@_jit
def stat_rows(n_points, n_axles, n_dof):
    """Rows of the statistics: the deflection at each observation point, each axle load (extremes and
    sums), the deflection under each axle (its extremes while the axle is on the slab), each vehicle
    coordinate (its extremes)."""
    return n_points + 2 * n_axles + n_dof


@jit_inline
def extremes(stat, i, f, t):
    """Running max and min of row ``i`` (and their times ``t`` [s]; the first of equal ones is kept)."""
    if f > stat[i, STAT_MAX]:
        stat[i, STAT_MAX] = f
        stat[i, STAT_T_MAX] = t
    if f < stat[i, STAT_MIN]:
        stat[i, STAT_MIN] = f
        stat[i, STAT_T_MIN] = t


@jit_inline
def accumulate(stat, i, f, ref, weight, t):
    """:func:`extremes` and the ``weight``-ed [s] sums of ``f - ref`` and of its square."""
    extremes(stat, i, f, t)
    g = f - ref
    stat[i, STAT_SUM] += weight * g
    stat[i, STAT_SUM_SQ] += weight * g * g


@jit_inline
def accumulate_step(stat, t, w, P, u, eps, y, ref, weight):
    """One grid point into the statistics (rows :func:`stat_rows`): the point deflections ``w`` and the
    axle loads ``P`` (extremes and sums), the deflection −u under each axle on the slab (ε_j ≠ 0) and
    the coordinates ``y[:n_dof]`` (extremes only)."""
    n_p = w.size
    na = P.size
    for p in range(n_p):
        accumulate(stat, p, w[p], ref[p], weight, t)
    for j in range(na):
        accumulate(stat, n_p + j, P[j], ref[n_p + j], weight, t)
    for j in range(na):
        if eps[j] != 0.0:
            extremes(stat, n_p + na + j, -u[j], t)
    o_r = n_p + 2 * na
    for l in range(stat.shape[0] - o_r):  # noqa: E741
        extremes(stat, o_r + l, y[l], t)


@_jit
def observation_buffers(seg_steps, obs_every, n_points, n_axles, n_dof):
    """(t, w, P, w_wheel, r, segment) arrays for the observations of a passage
    (:func:`n_observations`); ``w`` (n_obs, n_points) the deflection at the observation points."""
    n_obs = n_observations(seg_steps, obs_every)
    return (
        np.empty(n_obs),
        np.empty((n_obs, n_points)),
        np.empty((n_obs, n_axles)),
        np.empty((n_obs, n_axles)),
        np.empty((n_obs, n_dof)),
        np.empty(n_obs, dtype=np.int64),
    )


@jit_inline
def store_observation(iobs, t, w, P, u, y, sgi, t_out, w_out, P_out, wu_out, r_out, seg_out):
    """Observation ``iobs``: time ``t``, the deflections ``w`` at the observation points, axle loads
    ``P``, the deflection under each axle −u (``u`` the road under the axles that the step's loads came
    from, 0 on rigid ground), the vehicle's coordinates ``y[:n_dof]`` and the segment ``sgi``."""
    t_out[iobs] = t
    for p in range(w.size):
        w_out[iobs, p] = w[p]
    for j in range(P.size):
        P_out[iobs, j] = P[j]
        wu_out[iobs, j] = -u[j]
    for l in range(r_out.shape[1]):  # noqa: E741
        r_out[iobs, l] = y[l]
    seg_out[iobs] = sgi


@jit_borrow
def observe_step(
    i, ns, t, h, sgi, state, q, Xp, Yp, wp, P, u, eps, ref, stat, obs_every, iobs,
    t_out, w_out, P_out, wu_out, r_out, seg_out, q_out, q_every, q_at, iq, air,
):  # fmt: skip
    """Grid point ``i`` of the ``ns`` steps ``h`` [s] of segment ``sgi``, at time ``t`` [s]: what both
    passage loops do at every grid point once its axle loads ``P`` and the road under the axles ``u``
    are known.

    The deflections ``wp`` at the observation points (:func:`point_deflections` of the modal
    coordinates ``q``, flat (M·N)), a finiteness check of ``wp``, ``state`` (the loop's state vector,
    its first n_dof entries the vehicle's coordinates) and ``P``, the statistics
    (:func:`accumulate_step`, trapezoid weight ``h/2`` at the segment's ends), and every
    ``obs_every``-th grid point, the segment's end and a non-finite state stored as observation
    ``iobs`` (:func:`store_observation`), with ``q`` into ``q_out`` every ``q_every``-th grid point
    (:func:`passage_rk4`); with ``air`` (:func:`new_liftoff`; None: not counted) the grid point enters
    the lift-off accumulators (:func:`liftoff_step`). Returns (iobs, iq, finite): the next observation's
    and q's indices, the failing observation's index if not ``finite``.
    """
    point_deflections(q, 0, Xp, Yp, wp)
    total = 0.0
    for p in range(wp.size):
        total += wp[p]
    for l in range(state.size):  # noqa: E741
        total += state[l]
    for j in range(P.size):
        total += P[j]
    finite = np.isfinite(total)
    weight = 0.5 * h if (i == 0 or i == ns) else h
    accumulate_step(stat, t, wp, P, u, eps, state, ref, weight)
    if i % obs_every == 0 or i == ns or not finite:
        store_observation(iobs, t, wp, P, u, state, sgi, t_out, w_out, P_out, wu_out, r_out, seg_out)
        if q_out is not None:
            if i % q_every == 0 or i == ns or not finite:
                for l in range(q_out.shape[1]):  # noqa: E741
                    q_out[iq, l] = q[l]
                q_at[iq] = iobs
                iq += 1
        if finite:
            iobs += 1
    if air is not None:
        liftoff_step(air, t, P)
    return iobs, iq, finite


@_jit
def new_stats(n_quantities):
    stat = np.zeros((n_quantities, N_STAT))
    for i in range(n_quantities):
        stat[i, STAT_MAX] = -np.inf
        stat[i, STAT_MIN] = np.inf
        stat[i, STAT_T_MAX] = np.nan
        stat[i, STAT_T_MIN] = np.nan
    return stat


@_jit
def accumulate_observations(stat, t, w, P, wu, r, on, ref, weights):
    """The statistics of observations at every grid point (the ``scipy`` path, hand-made observations):
    row by row as the passage kernels accumulate them, with the trapezoid ``weights`` [s]; ``on``
    (n, n_axles) the axles' ε of each observation, ``wu`` the deflection under each axle."""
    u = np.empty(P.shape[1])
    for i in range(t.size):
        for j in range(u.size):
            u[j] = -wu[i, j]
        accumulate_step(stat, t[i], w[i], P[i], u, on[i], r[i], ref, weights[i])


@loop("rk4")
def passage_rk4(
    y0,
    breaks,
    seg_eps,
    seg_steps,
    v,
    veh,
    slab,
    Xp,
    Yp,
    friction_tanh,
    obs_every,
    ref,
    q_out=None,
    q_every=1,
    q_at=None,
    surface=None,
    air=None,
    seg_tab=None,
    y_end=None,
):
    """Fixed-step RK4 over the segments ``[breaks[s], breaks[s+1]]`` with ``seg_steps[s]`` steps each.

    Steps land on every break (entry and exit of each axle), so no load switches inside a step. The
    x-factors are advanced by rotation (exactly re-evaluated every :data:`RESYNC_STEPS` steps).

    Every grid point of every segment, both ends included (the left and right limits at a break),
    enters the statistics ``stat`` (rows :func:`stat_rows`; columns see :data:`N_STAT`; ``ref`` holds
    the reference subtracted in the sums, one per row); every ``obs_every``-th grid point and the
    segment ends are stored as observations. ``Xp``, ``Yp``: the shape factors of the observation
    points (:func:`point_deflections`).

    Returns (t, w, P, w_wheel, r, segment, stat, status): ``w`` (n_obs, n_points) the deflection [m]
    at each observation point, ``w_wheel`` (n_obs, n_axles) the deflection [m] under each axle (0 off
    the slab); ``status`` is -1 on success, else the index of
    the stored observation at which the state stopped being finite (the last one stored). With
    ``q_out`` (shape (n_observations(seg_steps, q_every), n_modes)) the modal coordinates q of every
    ``q_every``-th grid point and of the segment ends are written into it, and into ``q_at`` (int64,
    same length, filled with -1 beforehand) the index of the observation each was taken at;
    ``q_every`` must be a multiple of ``obs_every``. ``surface``: the road surface
    (:func:`pavedyn.integrators.arrays.surface_arrays`, None: flat); with ``air``
    (:func:`new_liftoff`) every grid point enters the lift-off accumulators (:func:`liftoff_step`).
    ``seg_tab`` (n_seg, n_axles) int64: each axle's table of a tabulated basis in each segment
    (:func:`pavedyn.integrators.arrays.segment_tables`; None: table 0 for every axle). ``y_end``
    (size of ``y0``): the state at the end of the last segment is written into it (a passage integrated
    in pieces, :mod:`pavedyn.integrators.window`).
    """
    fv = veh.fv
    iv = veh.iv
    kx = slab.kx
    Yc = slab.Yc
    omega2 = slab.omega2
    inv_mass = slab.inv_mass
    damp = slab.damp
    phi_tab = slab.phi_tab
    dphi_tab = slab.dphi_tab
    tab_start = slab.tab_start
    tab_nx = slab.tab_nx
    tab_x0 = slab.tab_x0
    tab_dx = slab.tab_dx
    n = iv[I_N]
    nm = iv[I_NM]
    na = iv[I_NA]
    offsets = axle_offsets(veh)
    M = kx.size
    ny = y0.size
    o_q = 2 * n
    n_p = Xp.shape[0]
    t_out, w_out, P_out, wu_out, r_out, seg_out = observation_buffers(seg_steps, obs_every, n_p, na, n)
    stat = new_stats(stat_rows(n_p, na, n))
    wp = np.empty(n_p)

    y = y0.copy()
    q_now = y[o_q:]  # a view: the modal coordinates (then their rates), updated in place
    yt = np.empty(ny)
    k1 = np.empty(ny)
    k2 = np.empty(ny)
    k3 = np.empty(ny)
    k4 = np.empty(ny)
    P = np.empty(na)
    Pt = np.empty(na)
    A = np.zeros((na, M))
    Ad = np.zeros((na, M))
    u = np.empty(na)
    ud = np.empty(na)
    s = np.empty(nm)
    X0 = np.empty((na, M))
    dX0 = np.empty((na, M))
    Xh = np.empty((na, M))
    dXh = np.empty((na, M))
    X1 = np.empty((na, M))
    dX1 = np.empty((na, M))
    sc0 = np.empty((na, 2))
    sch = np.empty((na, 2))
    sc1 = np.empty((na, 2))
    sfg, sfz = surface_fields(surface, na)
    iobs = 0
    iq = 0
    for sgi in range(seg_steps.size):
        eps = seg_eps[sgi].copy()
        tab = axle_tables(seg_tab, sgi, na)
        t0 = breaks[sgi]
        t1 = breaks[sgi + 1]
        ns = seg_steps[sgi]
        h = (t1 - t0) / ns
        half = 0.5 * kx[0] * v * h
        cd = np.cos(half)
        sd = np.sin(half)
        for i in range(ns + 1):
            t = t1 if i == ns else t0 + i * h
            if i % RESYNC_STEPS == 0 or i == ns:
                axle_x_factors(
                    t, v, kx, offsets, phi_tab, dphi_tab, tab_start, tab_nx, tab_x0, tab_dx, tab, X0, dX0, sc0
                )
            else:
                copy_x_factors(X1, dX1, sc1, X0, dX0, sc0)
            rhs_x(
                y, X0, dX0, eps, v, fv, iv, Yc, omega2, inv_mass, damp, friction_tanh, k1, P, A, Ad, u, ud, s,
                t, sfg, sfz,
            )  # fmt: skip
            iobs, iq, finite = observe_step(
                i, ns, t, h, sgi, y, q_now, Xp, Yp, wp, P, u, eps, ref, stat, obs_every, iobs,
                t_out, w_out, P_out, wu_out, r_out, seg_out, q_out, q_every, q_at, iq, air,
            )  # fmt: skip
            if not finite:
                return t_out, w_out, P_out, wu_out, r_out, seg_out, stat, iobs
            if i == ns:
                break
            t_next = t1 if i + 1 == ns else t0 + (i + 1) * h
            advance_x_factors(
                t_next, h, v, kx, offsets, phi_tab, dphi_tab, tab_start, tab_nx, tab_x0, tab_dx, tab, sc0, cd,
                sd, Xh, dXh, sch, X1, dX1, sc1,
            )  # fmt: skip
            rk4_stages(
                y, yt, k1, k2, k3, k4, h, Xh, dXh, X1, dX1, eps, v, fv, iv, Yc, omega2, inv_mass, damp,
                friction_tanh, Pt, A, Ad, u, ud, s, t, sfg, sfz,
            )  # fmt: skip
    if y_end is not None:
        for l in range(ny):  # noqa: E741
            y_end[l] = y[l]
    return t_out, w_out, P_out, wu_out, r_out, seg_out, stat, -1


@loop("rk4")
def passage_rk4_plain(
    y0, breaks, seg_eps, seg_steps, v, veh, slab, Xp, Yp, friction_tanh, surface=None, seg_tab=None
):
    """The straightforward fixed-step RK4 loop (every stage through :func:`rhs`, every grid point
    stored): the reference the fast kernel is tested against. Returns (t, w, P, r), ``w`` (n, n_points)
    at the observation points ``Xp``, ``Yp``; ``surface``, ``seg_tab`` as :func:`passage_rk4`'s."""
    iv = veh.iv
    n = iv[I_N]
    nm = iv[I_NM]
    na = iv[I_NA]
    M = slab.kx.size
    ny = y0.size
    o_q = 2 * n
    n_obs = 0
    for sgi in range(seg_steps.size):
        n_obs += seg_steps[sgi] + 1
    t_out = np.empty(n_obs)
    w_out = np.empty((n_obs, Xp.shape[0]))
    wp = np.empty(Xp.shape[0])
    P_out = np.empty((n_obs, na))
    r_out = np.empty((n_obs, n))
    y = y0.copy()
    yt = np.empty(ny)
    k1 = np.empty(ny)
    k2 = np.empty(ny)
    k3 = np.empty(ny)
    k4 = np.empty(ny)
    P = np.empty(na)
    Pt = np.empty(na)
    ws = np.zeros(scratch_size(na, nm, M))
    iobs = 0
    for sgi in range(seg_steps.size):
        eps = seg_eps[sgi]
        tab = axle_tables(seg_tab, sgi, na)
        t0 = breaks[sgi]
        t1 = breaks[sgi + 1]
        ns = seg_steps[sgi]
        h = (t1 - t0) / ns
        for i in range(ns + 1):
            t = t1 if i == ns else t0 + i * h
            rhs(t, y, eps, v, veh, slab, friction_tanh, k1, P, ws, surface, tab)
            t_out[iobs] = t
            point_deflections(y, o_q, Xp, Yp, wp)
            for p in range(wp.size):
                w_out[iobs, p] = wp[p]
            for j in range(na):
                P_out[iobs, j] = P[j]
            for l in range(n):  # noqa: E741
                r_out[iobs, l] = y[l]
            iobs += 1
            if i == ns:
                break
            for l in range(ny):  # noqa: E741
                yt[l] = y[l] + 0.5 * h * k1[l]
            rhs(t + 0.5 * h, yt, eps, v, veh, slab, friction_tanh, k2, Pt, ws, surface, tab)
            for l in range(ny):  # noqa: E741
                yt[l] = y[l] + 0.5 * h * k2[l]
            rhs(t + 0.5 * h, yt, eps, v, veh, slab, friction_tanh, k3, Pt, ws, surface, tab)
            for l in range(ny):  # noqa: E741
                yt[l] = y[l] + h * k3[l]
            rhs(t + h, yt, eps, v, veh, slab, friction_tanh, k4, Pt, ws, surface, tab)
            for l in range(ny):  # noqa: E741
                y[l] += h / 6.0 * (k1[l] + 2.0 * k2[l] + 2.0 * k3[l] + k4[l])
    return t_out, w_out, P_out, r_out


@loop("rk4")
def observe(ts, Y, eps, v, veh, slab, Xp, Yp, friction_tanh, surface=None, tab=None):
    """The deflections at the observation points (n_t, n_points), axle loads and the deflection under
    each axle (0 off the slab) at the states ``Y[:, i]`` (shape (ny, n_t)) at times ``ts`` on the road
    ``surface`` (as :func:`passage_rk4`'s); ``tab`` the axles' tables (:func:`rhs`)."""
    iv = veh.iv
    n = iv[I_N]
    nm = iv[I_NM]
    na = iv[I_NA]
    M = slab.kx.size
    ny = Y.shape[0]
    nt = ts.size
    w_out = np.empty((nt, Xp.shape[0]))
    wp = np.empty(Xp.shape[0])
    P_out = np.empty((nt, na))
    wu_out = np.empty((nt, na))
    dy = np.empty(ny)
    P = np.empty(na)
    ws = np.zeros(scratch_size(na, nm, M))
    u = ws[2 * na * M : 2 * na * M + na]  # where rhs leaves the road under the axles
    y = np.empty(ny)
    for i in range(nt):
        for l in range(ny):  # noqa: E741
            y[l] = Y[l, i]
        rhs(ts[i], y, eps, v, veh, slab, friction_tanh, dy, P, ws, surface, tab)
        point_deflections(y, 2 * n, Xp, Yp, wp)
        for p in range(wp.size):
            w_out[i, p] = wp[p]
        for j in range(na):
            P_out[i, j] = P[j]
            wu_out[i, j] = -u[j]
    return w_out, P_out, wu_out
