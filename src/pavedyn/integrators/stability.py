"""Stability limit of the fixed-step RK4 integrator over the eigenvalues of the coupled system."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pavedyn.coupling import CoupledSystem
from pavedyn.errors import StepTooLargeError
from pavedyn.integrators.tables import slab_tables


def rk4_amplification(z: NDArray[np.complex128]) -> NDArray[np.float64]:
    """|R(z)| of classical RK4, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24."""
    return np.abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0))))


def vehicle_eigenvalues(system: CoupledSystem) -> NDArray[np.complex128]:
    """Eigenvalues [1/s] of the linear vehicle on rigid ground; friction inside its band acts as the
    viscous damping f/ḋc (MODEL.md §1), the stiffest case for an explicit integrator."""
    v = system.vehicle
    n = v.n_dof
    if n == 0:
        return np.zeros(0, dtype=complex)
    minv = 1.0 / v.mass
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -minv[:, None] * v.stiffness_matrix()
    A[n:, n:] = -minv[:, None] * v.damping_matrix(include_friction=True)
    # numpy's eigvals (LAPACK geev, as scipy's): checking a step (`pavedyn validate`) needs no scipy
    return np.asarray(np.linalg.eigvals(A), dtype=complex)


def slab_eigenvalues(system: CoupledSystem) -> NDArray[np.complex128]:
    """Eigenvalues [1/s] of the slab modes, each stiffened and damped by every tyre standing on it
    at the crest of the mode (an upper bound of the coupling through the massless contact points).

    Taken from the kernels' slab arrays (ω², 1/modal mass, 2·ω_b), so any basis the kernels take is
    covered: the crest factor max φ² along the wheel path is 1 for the sine basis (|X_m·Y_n| ≤ 1) and
    the table's largest φ_k² for a tabulated one."""
    slab = system.slab_arrays
    omega2, inv_mass, damp = slab[2], slab[3], slab[4]
    phi_tab, _ = slab_tables(slab)
    crest = (phi_tab**2).max(axis=1)[:, None] if phi_tab.shape[1] > 0 else 1.0
    v = system.vehicle
    tyres = v.tyre_of_axle[v.tyre_of_axle >= 0]
    k_add = float(v.k[tyres].sum()) * crest * inv_mass
    c_add = float(v.b[tyres].sum()) * crest * inv_mass
    w2 = (omega2 + k_add).ravel()
    c = (damp + c_add).ravel()
    disc = np.sqrt((0.25 * c**2 - w2).astype(complex))
    return np.concatenate([-0.5 * c + disc, -0.5 * c - disc])


def rk4_step_limit(eigenvalues: NDArray[np.complex128]) -> float:
    """Largest step h [s] with |R(h·λ)| ≤ 1 for every eigenvalue λ (0 eigenvalues impose none)."""
    lam = eigenvalues[np.abs(eigenvalues) > 0.0]
    if lam.size == 0:
        return float("inf")
    # Along each ray h·λ the region is left at |h·λ| between 2.51 and 2.83: scan then bisect.
    scale = 1.0 / np.abs(lam)
    grid = np.linspace(0.0, 3.0, 3001)[1:]
    z = grid[None, :] * (lam / np.abs(lam))[:, None]
    bad = rk4_amplification(z) > 1.0 + 1e-12
    first = np.where(bad.any(axis=1), bad.argmax(axis=1), grid.size - 1)
    lo = np.where(first > 0, grid[np.maximum(first - 1, 0)], 0.0)
    hi = grid[first]
    unit = lam / np.abs(lam)
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        ok = rk4_amplification(mid * unit) <= 1.0 + 1e-12
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    return float(np.min(lo * scale))


def check_rk4_step(system: CoupledSystem, dt: float) -> float:
    """Refuse a step beyond the RK4 stability limit; returns the limit [s]."""
    limit = rk4_step_limit(np.concatenate([vehicle_eigenvalues(system), slab_eigenvalues(system)]))
    if dt > limit:
        raise StepTooLargeError(
            f"time step dt = {dt:g} s exceeds the RK4 stability limit {limit:.3g} s of this system "
            f"({system.n_modes} slab modes, vehicle {system.vehicle.model.name!r}, "
            "friction band included); reduce dt"
        )
    return limit


def check_modal_step(system: CoupledSystem, dt: float) -> float:
    """Refuse a step beyond the stability limit of :func:`pavedyn.integrators.passage.integrate_modal`;
    returns the limit [s].

    The slab modes are propagated exactly (no limit from them, whatever M×N); the vehicle is advanced
    by RK4, so its eigenvalues on rigid ground (the stiffest support: the slab only softens a tyre)
    with friction inside its band set the limit.
    """
    limit = rk4_step_limit(vehicle_eigenvalues(system))
    if dt > limit:
        raise StepTooLargeError(
            f"time step dt = {dt:g} s exceeds the stability limit {limit:.3g} s of the vehicle "
            f"{system.vehicle.model.name!r} (friction band included) under RK4; reduce dt"
        )
    return limit
