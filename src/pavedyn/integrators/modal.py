"""Exact modal propagation: an integrator whose step is not limited by the highest slab mode.

Each slab mode is a damped oscillator q̈ + 2ω_b·q̇ + ω²·q = g(t) (docs/model.md#slab). Over a step
[t, t + h] the load g is replaced by its quadratic interpolant through t, t + h/2 and t + h, and the
oscillator is propagated exactly under it (coefficients precomputed per mode and step length):
for any ω·h the propagator of the free oscillator has eigenvalues of modulus e^{-ω_b·h} ≤ 1, so the
slab part is unconditionally stable and no mode needs a small step.

The vehicle (a handful of non-stiff dofs) is advanced by classical RK4 on the road under its axles,
taken from the slab's propagated state at t + h/2 and t + h. The two are coupled through the axle
loads P at t + h/2 and t + h, which the slab's forcing needs and the vehicle's step produces: a
fixed-point iteration on these 2·n_axles numbers per step. Its contraction factor is the tyre's
stiffness and damping times the contact point's compliance over one step, about
(k_tyre·h + b_tyre)/(8·√(D·μ)) ~ 10⁻³ here, bounded whatever the number of modes because a plate's
point impedance 8·√(D·μ) is finite. P(t + h/2) uses the vehicle state by cubic Hermite interpolation
between the step's ends. The scheme is third order in h (the quadratic load interpolant), exact for
the free slab, and its step is limited only by the vehicle (:func:`pavedyn.integrators.stability.
check_modal_step`).

Cost per step: one pass over the M×N modes (update, the y-contractions needed at the next step),
one per observation point and O(M·n_axles) per iteration: each mode shape is X_m(x)·Y_n(y), so the
contact deflections are Σ_m X_m(x_j)·(Σ_n Y_n·q_mn), and the load enters a mode as Y_n·Σ_j P_j·X_m(x_j).
All axles must share the same y-factors: a tabulated basis has none (N = 1, each contact point's own
path is in its tables); the sine basis with a path per contact point runs as tabulated, its M·N
shapes φ_mn = X_m·Y_n tabulated per path (:func:`pavedyn.integrators.arrays.slab_arrays` ``flat``).
That is the simpler of the two ways: generalising the y-contractions per path would keep, per step,
one contraction per distinct path (n_paths·M·N instead of M·N) and per-path contact coefficients,
and change the loop and its coefficients for one case. The flat form reuses the tabulated path whole;
its cost is the table, M·N·(nodes)·16 bytes per path (25 × 25 modes, 3001 nodes: 30 MB per path),
and a step interpolates M·N x-factors per contact point instead of rotating M (work of the order of
the update of the M·N modes every step does anyway; not benchmarked). Checked against solve_ivp on
the analytic per-path y-factors: tests/test_wheel_paths_bases.py.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from pavedyn.integrators.arrays import I_N, I_NA, I_NM
from pavedyn.integrators.equations import piece
from pavedyn.integrators.jit import jit_inline
from pavedyn.integrators.kernels import (
    RESYNC_STEPS,
    advance_x_factors,
    axle_offsets,
    axle_tables,
    axle_x_factors,
    copy_x_factors,
    jit_borrow,
    member_forces,
    new_stats,
    observation_buffers,
    observe_step,
    road_under_axles,
    stat_rows,
    surface_fields,
    surface_under_axles,
    vehicle_rates,
)
from pavedyn.integrators.specialised import loop

# Entries of the per-mode coefficient array (its last axis), per segment.
#  0-3  Φ(h):   q' = A11·q + A12·q̇,  q̇' = A21·q + A22·q̇ (free response)
#  4-6  q' load terms for F0, F½, F1 (Y_n/m_mn folded in)
#  7-9  q̇' load terms
# 10-13 Y_n·Φ(h/2)   (y-contraction of the free response at the next step's midpoint)
# 14-17 Y_n·Φ(h)     (the same at the next step's end)
N_COEF = 18

# Lagrange basis on the nodes 0, h/2, h as polynomials in s/h: L_k = Σ_p C[k, p]·(s/h)^p.
_LAGRANGE = np.array([[1.0, -3.0, 2.0], [0.0, 4.0, -4.0], [0.0, -1.0, 2.0]])


@njit(cache=True, error_model="numpy")
def _phi123(z):
    """φ₁, φ₂, φ₃ of z: φ_k(z) = Σ_j z^j/(j+k)!, by series for |z| < 1 (the closed forms cancel),
    else by φ₁ = (e^z − 1)/z, φ_{k+1} = (φ_k − 1/k!)/z."""
    if abs(z) < 1.0:
        out = [0j, 0j, 0j]
        fact = 1.0
        for k in range(1, 4):
            fact *= k
            term = 1.0 / fact + 0j
            acc = term
            for j in range(1, 25):
                term = term * z / (j + k)
                acc += term
            out[k - 1] = acc
        return out[0], out[1], out[2]
    p1 = (np.exp(z) - 1.0) / z
    p2 = (p1 - 1.0) / z
    p3 = (p2 - 0.5) / z
    return p1, p2, p3


@njit(cache=True, error_model="numpy")
def _oscillator(omega2, c, tau, h, Phi, Gam):
    """:func:`oscillator_coefficients` mode by mode (flat ``omega2``, ``c``; ``Phi`` (2, 2, K),
    ``Gam`` (2, 3, K))."""
    for i in range(omega2.size):
        disc = np.sqrt(complex(0.25 * c[i] ** 2 - omega2[i]))
        l1 = -0.5 * c[i] + disc
        l2 = -0.5 * c[i] - disc
        dl = l1 - l2
        e1 = np.exp(l1 * tau)
        e2 = np.exp(l2 * tau)
        Phi[0, 0, i] = ((l1 * e2 - l2 * e1) / dl).real
        Phi[0, 1, i] = ((e1 - e2) / dl).real
        Phi[1, 0, i] = (l1 * l2 * (e2 - e1) / dl).real
        Phi[1, 1, i] = ((l1 * e1 - l2 * e2) / dl).real
        a1, a2, a3 = _phi123(l1 * tau)
        b1, b2, b3 = _phi123(l2 * tau)
        # ∫₀^τ e^{λ(τ−s)}·(s/h)^p ds for p = 0, 1, 2
        I1 = (tau * a1, tau**2 * a2 / h, 2.0 * tau**3 * a3 / h**2)
        I2 = (tau * b1, tau**2 * b2 / h, 2.0 * tau**3 * b3 / h**2)
        for k in range(3):
            J1 = _LAGRANGE[k, 0] * I1[0] + _LAGRANGE[k, 1] * I1[1] + _LAGRANGE[k, 2] * I1[2]
            J2 = _LAGRANGE[k, 0] * I2[0] + _LAGRANGE[k, 1] * I2[1] + _LAGRANGE[k, 2] * I2[2]
            Gam[0, k, i] = ((J1 - J2) / dl).real
            Gam[1, k, i] = ((l1 * J1 - l2 * J2) / dl).real


def oscillator_coefficients(
    omega2: NDArray[np.float64], c: NDArray[np.float64], tau: float, h: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact propagator of q̈ + c·q̇ + ω²·q = g over [0, τ] with g quadratic through g(0), g(h/2), g(h).

    Returns (Phi, Gam): ``Phi`` of shape (2, 2, *ω².shape) with (q, q̇)(τ) = Phi·(q, q̇)(0) + …, and
    ``Gam`` of shape (2, 3, *ω².shape), the response of (q, q̇)(τ) to each of the three load samples.
    With the roots λ₁,₂ of λ² + c·λ + ω² (distinct: the oscillator is not critically damped),
    q = η₁ + η₂, η̇_i = λ_i·η_i ± g/(λ₁ − λ₂), and ∫₀^τ e^{λ(τ−s)}·s^p ds = p!·τ^{p+1}·φ_{p+1}(λτ)
    (compiled, mode by mode: the NumPy form cost ~10 ms per 25×25 passage).
    """
    omega2 = np.asarray(omega2, dtype=np.float64)
    c = np.broadcast_to(np.asarray(c, dtype=np.float64), omega2.shape)
    disc = np.sqrt((0.25 * c**2 - omega2).astype(complex))
    if np.any(np.abs(disc) <= 1e-7 * np.sqrt(omega2)):
        raise ValueError("a slab mode is critically damped (ω = ω_b); exact propagation needs distinct roots")
    K = omega2.size
    Phi = np.empty((2, 2, K))
    Gam = np.empty((2, 3, K))
    _oscillator(np.ascontiguousarray(omega2.ravel()), np.ascontiguousarray(c.ravel()), tau, h, Phi, Gam)
    return Phi.reshape(2, 2, *omega2.shape), Gam.reshape(2, 3, *omega2.shape)


def segment_coefficients(
    omega2: NDArray[np.float64],
    damp: NDArray[np.float64],
    inv_mass: NDArray[np.float64],
    Y: NDArray[np.float64],
    h: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-mode coefficients (M, N, N_COEF) and contact coefficients (4, 3, M) for a step ``h`` [s].

    The contact coefficients give Σ_n Y_n·q_mn (rows 0, 2) and Σ_n Y_n·q̇_mn (rows 1, 3) at t + h/2
    (rows 0, 1) and t + h (rows 2, 3) per unit F_m = Σ_j P_j·X_m(x_j) at each load sample.
    """
    Ph, Gh = oscillator_coefficients(omega2, damp, 0.5 * h, h)
    P1, G1 = oscillator_coefficients(omega2, damp, h, h)
    Yw = Y[None, :]
    load = Yw * inv_mass
    coef = np.empty((N_COEF, *omega2.shape))
    coef[0:4] = P1.reshape(4, *omega2.shape)
    coef[4:7] = G1[0] * load
    coef[7:10] = G1[1] * load
    coef[10:14] = Ph.reshape(4, *omega2.shape) * Yw
    coef[14:18] = P1.reshape(4, *omega2.shape) * Yw
    contact = np.empty((4, 3, omega2.shape[0]))
    for row, (G, out) in enumerate(((Gh, 0), (Gh, 1), (G1, 0), (G1, 1))):
        contact[row] = np.einsum("kmn,mn,n->km", G[out], inv_mass, Y * Y)
    # Mode-major (M, N, N_COEF): a step reads each mode's coefficients from one place.
    return np.ascontiguousarray(np.moveaxis(coef, 0, -1)), np.ascontiguousarray(contact)


@jit_inline
def _propagated(cf, m, nn, k, kl, a0, b0, g0, gh, g1):
    """One row of the exact step of mode (m, nn): the free response through ``cf[m, nn, k:k + 2]``
    and the three load samples through ``cf[m, nn, kl:kl + 3]`` (:data:`N_COEF`)."""
    return (
        cf[m, nn, k] * a0
        + cf[m, nn, k + 1] * b0
        + cf[m, nn, kl] * g0
        + cf[m, nn, kl + 1] * gh
        + cf[m, nn, kl + 2] * g1
    )


@jit_borrow
def _update(q, qd, cf, f0, fh, f1, Y, A0q, A0d, Ahq, Ahd, A1q, A1d, propagate=True):
    """Propagate every mode over the step under the modal loads ``f0``, ``fh``, ``f1`` (M,) at its start,
    middle and end (``propagate``), fused with the y-contractions of the (new) state that the next step
    needs: A0 = Σ_n Y_n·(q, q̇)_mn, Ah and A1 those of the free response at h/2 and h (:data:`N_COEF`)."""
    M, N = q.shape
    for m in range(M):
        g0 = f0[m]
        gh = fh[m]
        g1 = f1[m]
        s0q = 0.0
        s0d = 0.0
        shq = 0.0
        shd = 0.0
        s1q = 0.0
        s1d = 0.0
        for nn in range(N):
            a = q[m, nn]
            b = qd[m, nn]
            if propagate:
                a0 = a
                b0 = b
                a = _propagated(cf, m, nn, 0, 4, a0, b0, g0, gh, g1)
                b = _propagated(cf, m, nn, 2, 7, a0, b0, g0, gh, g1)
                q[m, nn] = a
                qd[m, nn] = b
            s0q += Y[nn] * a
            s0d += Y[nn] * b
            shq += cf[m, nn, 10] * a + cf[m, nn, 11] * b
            shd += cf[m, nn, 12] * a + cf[m, nn, 13] * b
            s1q += cf[m, nn, 14] * a + cf[m, nn, 15] * b
            s1d += cf[m, nn, 16] * a + cf[m, nn, 17] * b
        A0q[m] = s0q
        A0d[m] = s0d
        Ahq[m] = shq
        Ahd[m] = shd
        A1q[m] = s1q
        A1d[m] = s1d


@jit_borrow
def _contract(q, qd, cf, Y, A0q, A0d, Ahq, Ahd, A1q, A1d):
    """The y-contractions of the state as it is (:func:`_update` without propagating: the loads it
    reads are then unused, any array of length M serves)."""
    _update(q, qd, cf, A0q, A0q, A0q, Y, A0q, A0d, Ahq, Ahd, A1q, A1d, False)


# F_m = Σ_j ε_j·P_j·X_m(x_j), generated per vehicle structure with the other pieces the loop calls
# (road_under_axles, member_forces, vehicle_rates, the x-factors): pavedyn.integrators.equations.
_modal_load = piece("_modal_load")


@jit_borrow
def _rows(base, c0, f0, c1, f1, c2, f2, dst):
    """dst[m] = base[m] + c0[m]·f0[m] + c1[m]·f1[m] + c2[m]·f2[m]: the y-contraction every axle reads
    (one row, not one per axle: with a road's hundreds of modes the copies cost a quarter of a step)."""
    M = base.size
    for m in range(M):
        dst[m] = base[m] + c0[m] * f0[m] + c1[m] * f1[m] + c2[m] * f2[m]


@loop("modal")
def passage_modal(
    y0,
    breaks,
    seg_eps,
    seg_steps,
    v,
    veh,
    slab,
    Xp,
    Yp,
    coefs,
    contacts,
    friction_tanh,
    obs_every,
    ref,
    tol,
    max_iter,
    q_out=None,
    q_every=1,
    q_at=None,
    surface=None,
    air=None,
    seg_tab=None,
    y_end=None,
):
    """One passage by exact modal propagation (module docstring); arguments as
    :func:`pavedyn.integrators.kernels.passage_rk4` (every axle on the same wheel paths: the
    y-factors ``Y`` (N,) are the first row of ``slab.Yc``), plus the per-segment coefficients of
    :func:`segment_coefficients` (``coefs`` (n_seg, M, N, N_COEF), ``contacts`` (n_seg, 4, 3, M)),
    the iteration's tolerance ``tol`` [N] and ``max_iter``; ``q_out``, ``q_every``, ``q_at``,
    ``surface``, ``air``, ``seg_tab`` and ``y_end`` as there (q row-major (M, N)).

    Returns (t, w, P, w_wheel, r, segment, stat, status, iterations): ``iterations`` = [total, max
    per step, steps that hit ``max_iter``].
    """
    fv = veh.fv
    iv = veh.iv
    kx = slab.kx
    phi_tab = slab.phi_tab
    dphi_tab = slab.dphi_tab
    tab_start = slab.tab_start
    tab_nx = slab.tab_nx
    tab_x0 = slab.tab_x0
    tab_dx = slab.tab_dx
    Y = slab.Yc[0].copy()
    n = iv[I_N]
    nm = iv[I_NM]
    na = iv[I_NA]
    offsets = axle_offsets(veh)
    M = kx.size
    N = Y.size
    o_q = 2 * n
    n_p = Xp.shape[0]
    t_out, w_out, P_out, wu_out, r_out, seg_out = observation_buffers(seg_steps, obs_every, n_p, na, n)
    stat = new_stats(stat_rows(n_p, na, n))
    wp = np.empty(n_p)
    iters = np.zeros(3, dtype=np.int64)

    yv = y0[:o_q].copy()
    q_flat = y0[o_q : o_q + M * N].copy()
    q = q_flat.reshape((M, N))  # a view: observe_step reads q_flat
    qd = y0[o_q + M * N :].copy().reshape((M, N))
    yt = np.empty(o_q)
    y1 = np.empty(o_q)
    ym = np.empty(o_q)
    k1 = np.empty(o_q)
    k2 = np.empty(o_q)
    k3 = np.empty(o_q)
    k4 = np.empty(o_q)
    d1 = np.empty(o_q)
    s = np.empty(nm)
    P0 = np.empty(na)
    Ph = np.empty(na)
    P1 = np.empty(na)
    Pn = np.empty(na)
    Pprev = np.empty(na)
    u0 = np.empty(na)
    ud0 = np.empty(na)
    uh = np.empty(na)
    udh = np.empty(na)
    u1 = np.empty(na)
    ud1 = np.empty(na)
    A0q = np.empty(M)
    A0d = np.empty(M)
    Ahq = np.empty(M)
    Ahd = np.empty(M)
    A1q = np.empty(M)
    A1d = np.empty(M)
    F0 = np.empty(M)
    Fh = np.empty(M)
    F1 = np.empty(M)
    Ra = np.empty(M)
    Rb = np.empty(M)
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
    zw = np.zeros(na)
    uw = np.empty(na)  # the slab's part of the road under each axle, −w: what the statistics observe
    iobs = 0
    iq = 0
    for sgi in range(seg_steps.size):
        eps = seg_eps[sgi].copy()
        tab = axle_tables(seg_tab, sgi, na)
        cf = coefs[sgi]
        G = contacts[sgi]
        t0 = breaks[sgi]
        t1 = breaks[sgi + 1]
        ns = seg_steps[sgi]
        h = (t1 - t0) / ns
        half = 0.5 * kx[0] * v * h
        cd = np.cos(half)
        sd = np.sin(half)
        _contract(q, qd, cf, Y, A0q, A0d, Ahq, Ahd, A1q, A1d)
        for i in range(ns + 1):
            t = t1 if i == ns else t0 + i * h
            if i % RESYNC_STEPS == 0 or i == ns:
                axle_x_factors(
                    t, v, kx, offsets, phi_tab, dphi_tab, tab_start, tab_nx, tab_x0, tab_dx, tab, X0, dX0, sc0
                )
            else:
                copy_x_factors(X1, dX1, sc1, X0, dX0, sc0)
            road_under_axles(X0, dX0, A0q, A0d, v, eps, u0, ud0, t, sfg, sfz, fv)
            member_forces(yv, u0, ud0, fv, iv, friction_tanh, s, P0)
            vehicle_rates(yv, s, fv, iv, k1)

            if sfz.shape[1] > 0:
                surface_under_axles(t, v, fv, sfg, sfz, zw)
            for j in range(na):
                uw[j] = u0[j] - zw[j]
            iobs, iq, finite = observe_step(
                i, ns, t, h, sgi, yv, q_flat, Xp, Yp, wp, P0, uw, eps, ref, stat, obs_every, iobs,
                t_out, w_out, P_out, wu_out, r_out, seg_out, q_out, q_every, q_at, iq, air,
            )  # fmt: skip
            if not finite:
                return t_out, w_out, P_out, wu_out, r_out, seg_out, stat, iobs, iters
            if i == ns:
                break

            t_next = t1 if i + 1 == ns else t0 + (i + 1) * h
            advance_x_factors(
                t_next, h, v, kx, offsets, phi_tab, dphi_tab, tab_start, tab_nx, tab_x0, tab_dx, tab, sc0, cd,
                sd, Xh, dXh, sch, X1, dX1, sc1,
            )  # fmt: skip
            _modal_load(P0, eps, X0, F0)
            for j in range(na):
                if i == 0:
                    Ph[j] = P0[j]
                    P1[j] = P0[j]
                else:
                    Ph[j] = 1.5 * P0[j] - 0.5 * Pprev[j]
                    P1[j] = 2.0 * P0[j] - Pprev[j]
            it = 0
            while True:
                it += 1
                _modal_load(Ph, eps, Xh, Fh)
                _modal_load(P1, eps, X1, F1)
                _rows(Ahq, G[0, 0], F0, G[0, 1], Fh, G[0, 2], F1, Ra)
                _rows(Ahd, G[1, 0], F0, G[1, 1], Fh, G[1, 2], F1, Rb)
                road_under_axles(Xh, dXh, Ra, Rb, v, eps, uh, udh, t_next - 0.5 * h, sfg, sfz, fv)
                _rows(A1q, G[2, 0], F0, G[2, 1], Fh, G[2, 2], F1, Ra)
                _rows(A1d, G[3, 0], F0, G[3, 1], Fh, G[3, 2], F1, Rb)
                road_under_axles(X1, dX1, Ra, Rb, v, eps, u1, ud1, t_next, sfg, sfz, fv)
                # Vehicle: RK4 on the road the slab gives at t + h/2 and t + h.
                for l in range(o_q):  # noqa: E741
                    yt[l] = yv[l] + 0.5 * h * k1[l]
                member_forces(yt, uh, udh, fv, iv, friction_tanh, s, Pn)
                vehicle_rates(yt, s, fv, iv, k2)
                for l in range(o_q):  # noqa: E741
                    yt[l] = yv[l] + 0.5 * h * k2[l]
                member_forces(yt, uh, udh, fv, iv, friction_tanh, s, Pn)
                vehicle_rates(yt, s, fv, iv, k3)
                for l in range(o_q):  # noqa: E741
                    yt[l] = yv[l] + h * k3[l]
                member_forces(yt, u1, ud1, fv, iv, friction_tanh, s, Pn)
                vehicle_rates(yt, s, fv, iv, k4)
                for l in range(o_q):  # noqa: E741
                    y1[l] = yv[l] + h / 6.0 * (k1[l] + 2.0 * k2[l] + 2.0 * k3[l] + k4[l])
                # New load samples: at the end state, and at the midpoint by cubic Hermite.
                member_forces(y1, u1, ud1, fv, iv, friction_tanh, s, Pn)
                vehicle_rates(y1, s, fv, iv, d1)
                change = 0.0
                for j in range(na):
                    change = max(change, abs(Pn[j] - P1[j]))
                    P1[j] = Pn[j]
                for l in range(o_q):  # noqa: E741
                    ym[l] = 0.5 * (yv[l] + y1[l]) + 0.125 * h * (k1[l] - d1[l])
                member_forces(ym, uh, udh, fv, iv, friction_tanh, s, Pn)
                for j in range(na):
                    change = max(change, abs(Pn[j] - Ph[j]))
                    Ph[j] = Pn[j]
                if change <= tol or it >= max_iter:
                    break
            iters[0] += it
            if it > iters[1]:
                iters[1] = it
            if change > tol:
                iters[2] += 1
            _modal_load(Ph, eps, Xh, Fh)
            _modal_load(P1, eps, X1, F1)
            _update(q, qd, cf, F0, Fh, F1, Y, A0q, A0d, Ahq, Ahd, A1q, A1d)
            for l in range(o_q):  # noqa: E741
                yv[l] = y1[l]
            for j in range(na):
                Pprev[j] = P0[j]
    if y_end is not None:
        for l in range(o_q):  # noqa: E741
            y_end[l] = yv[l]
        for l in range(M * N):  # noqa: E741
            y_end[o_q + l] = q_flat[l]
            y_end[o_q + M * N + l] = qd[l // N, l % N]
    return t_out, w_out, P_out, wu_out, r_out, seg_out, stat, -1, iters
