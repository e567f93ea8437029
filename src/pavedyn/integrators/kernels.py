"""Compiled kernels: the coupled right-hand side and the fixed-step RK4 passage.

This module holds the only copy of the coupled equations of motion (MODEL.md §1–3); both the RK4
kernel and the adaptive ``solve_ivp`` path call :func:`rhs`.

State layout: ``y = [r (n), ṙ (n), q (M·N), q̇ (M·N)]`` with ``q`` stored row-major as (M, N).
Vehicle arrays (``veh``): mass⁻¹, B, k, b, friction, ḋc, member_axle, tyre_of_axle, G, offsets.
Slab arrays (``slab``): kx (M,), Yc (n_axles, N) = Y_n(y_track of each axle), ω² (M, N),
1/modal mass (M, N), 2·ω_b (M, N).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def rhs(t, y, eps, v, veh, slab, friction_tanh, dy, P, ws):
    """Write ẏ into ``dy`` and the axle loads P_j (downwards positive) [N] into ``P``.

    ``eps[j]`` is 1.0 while axle j is on the slab, else 0.0 (constant over an integration segment).
    ``ws`` is scratch of length ≥ n_axles·(2·M + 2) + n_members.
    """
    minv, B, k, b, fric, fdc, member_axle, tyre_of_axle, G, offsets = veh
    kx, Yc, omega2, inv_mass, damp = slab
    n = minv.size
    nm = k.size
    na = G.size
    M = kx.size
    N = omega2.shape[1]
    MN = M * N
    o_q = 2 * n
    o_qd = o_q + MN

    X = ws[: na * M].reshape((na, M))
    dX = ws[na * M : 2 * na * M].reshape((na, M))
    u = ws[2 * na * M : 2 * na * M + na]
    ud = ws[2 * na * M + na : 2 * na * M + 2 * na]
    s = ws[2 * na * M + 2 * na : 2 * na * M + 2 * na + nm]

    # Road surface under each axle: u = -w on the slab, 0 on rigid ground; u̇ = -(∂w/∂t + v·∂w/∂x).
    for j in range(na):
        u[j] = 0.0
        ud[j] = 0.0
        if eps[j] == 0.0:
            continue
        xj = v * t - offsets[j]
        w = 0.0
        wd = 0.0
        for m in range(M):
            sm = np.sin(kx[m] * xj)
            cm = kx[m] * np.cos(kx[m] * xj)
            X[j, m] = sm
            dX[j, m] = cm
            a = 0.0
            ad = 0.0
            for nn in range(N):
                a += y[o_q + m * N + nn] * Yc[j, nn]
                ad += y[o_qd + m * N + nn] * Yc[j, nn]
            w += sm * a
            wd += sm * ad + v * cm * a
        u[j] = -w
        ud[j] = -wd

    # Member forces, tension positive.
    for i in range(nm):
        d = 0.0
        dd = 0.0
        for l in range(n):  # noqa: E741
            d += B[i, l] * y[l]
            dd += B[i, l] * y[n + l]
        ja = member_axle[i]
        if ja >= 0:
            d -= u[ja]
            dd -= ud[ja]
        f = k[i] * d + b[i] * dd
        if fric[i] != 0.0:
            z = dd / fdc[i]
            if friction_tanh:
                f += fric[i] * np.tanh(z)
            else:
                f += fric[i] * min(1.0, max(-1.0, z))
        s[i] = f

    # Vehicle: M·r̈ = -Bᵀ·s.
    for l in range(n):  # noqa: E741
        dy[l] = y[n + l]
        acc = 0.0
        for i in range(nm):
            acc -= B[i, l] * s[i]
        dy[n + l] = acc * minv[l]

    for j in range(na):
        it = tyre_of_axle[j]
        P[j] = G[j] - s[it] if it >= 0 else G[j]

    # Slab modes: q̈ = Σ_j ε_j·P_j·φ(x_j, y_j)/m - 2ω_b·q̇ - ω²·q.
    for m in range(M):
        for nn in range(N):
            idx = m * N + nn
            qv = y[o_q + idx]
            qdv = y[o_qd + idx]
            force = 0.0
            for j in range(na):
                if eps[j] != 0.0:
                    force += P[j] * X[j, m] * Yc[j, nn]
            dy[o_q + idx] = qdv
            dy[o_qd + idx] = force * inv_mass[m, nn] - damp[m, nn] * qdv - omega2[m, nn] * qv


@njit(cache=True)
def scratch_size(n_axles, n_members, M):
    return n_axles * (2 * M + 2) + n_members


@njit(cache=True)
def _mid_deflection(y, o_q, Xmid, Ymid):
    M = Xmid.size
    N = Ymid.size
    w = 0.0
    for m in range(M):
        a = 0.0
        for nn in range(N):
            a += y[o_q + m * N + nn] * Ymid[nn]
        w += Xmid[m] * a
    return w


@njit(cache=True)
def passage_rk4(y0, breaks, seg_eps, seg_steps, v, veh, slab, Xmid, Ymid, friction_tanh):
    """Fixed-step RK4 over the segments ``[breaks[s], breaks[s+1]]`` with ``seg_steps[s]`` steps each.

    Steps land on every break (entry and exit of each axle), so no load switches inside a step.
    Observations are taken at every grid point of every segment, including both ends of each segment
    (the left and right limits at a break).

    Returns (t, w_mid, P, r, segment, status): ``status`` is -1 on success, else the index of the
    first observation at which the state stopped being finite.
    """
    n = veh[0].size
    na = veh[8].size
    nm = veh[2].size
    M = slab[0].size
    ny = y0.size
    o_q = 2 * n
    n_obs = 0
    for sgi in range(seg_steps.size):
        n_obs += seg_steps[sgi] + 1
    t_out = np.empty(n_obs)
    w_out = np.empty(n_obs)
    P_out = np.empty((n_obs, na))
    r_out = np.empty((n_obs, n))
    seg_out = np.empty(n_obs, dtype=np.int64)

    y = y0.copy()
    yt = np.empty(ny)
    k1 = np.empty(ny)
    k2 = np.empty(ny)
    k3 = np.empty(ny)
    k4 = np.empty(ny)
    P = np.empty(na)
    Pt = np.empty(na)
    ws = np.empty(scratch_size(na, nm, M))
    iobs = 0
    for sgi in range(seg_steps.size):
        eps = seg_eps[sgi]
        t0 = breaks[sgi]
        t1 = breaks[sgi + 1]
        ns = seg_steps[sgi]
        h = (t1 - t0) / ns
        for i in range(ns + 1):
            t = t1 if i == ns else t0 + i * h
            rhs(t, y, eps, v, veh, slab, friction_tanh, k1, P, ws)
            t_out[iobs] = t
            w_out[iobs] = _mid_deflection(y, o_q, Xmid, Ymid)
            for j in range(na):
                P_out[iobs, j] = P[j]
            for l in range(n):  # noqa: E741
                r_out[iobs, l] = y[l]
            seg_out[iobs] = sgi
            total = 0.0
            for l in range(ny):  # noqa: E741
                total += y[l]
            for j in range(na):
                total += P[j]
            if not np.isfinite(total):
                return t_out, w_out, P_out, r_out, seg_out, iobs
            iobs += 1
            if i == ns:
                break
            for l in range(ny):  # noqa: E741
                yt[l] = y[l] + 0.5 * h * k1[l]
            rhs(t + 0.5 * h, yt, eps, v, veh, slab, friction_tanh, k2, Pt, ws)
            for l in range(ny):  # noqa: E741
                yt[l] = y[l] + 0.5 * h * k2[l]
            rhs(t + 0.5 * h, yt, eps, v, veh, slab, friction_tanh, k3, Pt, ws)
            for l in range(ny):  # noqa: E741
                yt[l] = y[l] + h * k3[l]
            rhs(t + h, yt, eps, v, veh, slab, friction_tanh, k4, Pt, ws)
            for l in range(ny):  # noqa: E741
                y[l] += h / 6.0 * (k1[l] + 2.0 * k2[l] + 2.0 * k3[l] + k4[l])
    return t_out, w_out, P_out, r_out, seg_out, -1


@njit(cache=True)
def observe(ts, Y, eps, v, veh, slab, Xmid, Ymid, friction_tanh):
    """Mid-slab deflection and axle loads at the states ``Y[:, i]`` (shape (ny, n_t)) at times ``ts``."""
    n = veh[0].size
    na = veh[8].size
    nm = veh[2].size
    M = slab[0].size
    ny = Y.shape[0]
    nt = ts.size
    w_out = np.empty(nt)
    P_out = np.empty((nt, na))
    dy = np.empty(ny)
    P = np.empty(na)
    ws = np.empty(scratch_size(na, nm, M))
    y = np.empty(ny)
    for i in range(nt):
        for l in range(ny):  # noqa: E741
            y[l] = Y[l, i]
        rhs(ts[i], y, eps, v, veh, slab, friction_tanh, dy, P, ws)
        w_out[i] = _mid_deflection(y, 2 * n, Xmid, Ymid)
        for j in range(na):
            P_out[i, j] = P[j]
    return w_out, P_out
