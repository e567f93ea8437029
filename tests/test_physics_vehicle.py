"""Physics of the vehicles: static loads, natural frequencies, free vibration on (effectively) rigid ground.

A passage always includes the slab, so "rigid ground" is a slab on a foundation of K = 1e12 N/m³ (one
mode, ω_11 = 4.1e4 rad/s, damped with ω_b = 1e4 rad/s): under the Tatra's axle loads it deflects by
~6e-9 m, 1e-6 of the 1e-2 m free-vibration amplitudes, and the error it causes scales with 1/K
(checked while writing the test: K = 1e11 gives 10× the error).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy import linalg

from conftest import PAPER_PLATE, TATRA, TATRA_LINEAR_DAMPED, TATRA_LINEAR_UNDAMPED
from pavedyn.coupling import CoupledSystem
from pavedyn.integrators import check_rk4_step, integrate_rk4
from pavedyn.slab import Foundation, SineBasis
from pavedyn.vehicles import GRAVITY, QuarterCarParams, Tatra815Params, quarter_car, tatra815

RIGID = SineBasis(replace(PAPER_PLATE, omega_b=1.0e4), Foundation(1.0e12), 1, 1)
R0_TATRA = np.array([-0.01, 0.003, 0.002, -0.002, 0.001])


def tatra_matrices(p: Tatra815Params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, K, C of the Tatra on rigid ground written out from the equations of motion of docs/model.md#vehicle
    (d1 = r1 − a·r2 − r3, d2 = r1 + b·r2 − r4, d3 = r3, d4 = r4 − c·r5, d5 = r4 + c·r5), by hand,
    independently of the assembly in :mod:`pavedyn.vehicles.model`."""
    a, b, c = p.a, p.b, p.c

    def matrix(x1: float, x2: float, x3: float, x4: float, x5: float) -> np.ndarray:
        return np.array(
            [
                [x1 + x2, -a * x1 + b * x2, -x1, -x2, 0.0],
                [-a * x1 + b * x2, a**2 * x1 + b**2 * x2, a * x1, -b * x2, 0.0],
                [-x1, a * x1, x1 + x3, 0.0, 0.0],
                [-x2, -b * x2, 0.0, x2 + x4 + x5, c * (x5 - x4)],
                [0.0, 0.0, 0.0, c * (x5 - x4), c**2 * (x4 + x5)],
            ]
        )

    M = np.diag([p.m1, p.Iy1, p.m2, p.m3, p.Iy3])
    return M, matrix(p.k1, p.k2, p.k3, p.k4, p.k5), matrix(p.b1, p.b2, p.b3, p.b4, p.b5)


def test_tatra_static_loads() -> None:
    """Static axle loads of the Tatra (docs/model.md#vehicle, the paper's eq. (2)): G3 = g·(m1·b/s + m2),
    G4 = G5 = ½·g·(m1·a/s + m3). The assembly gets them from a static solve of Bᵀ·s0 = −m·g, a
    different route, so agreement to 1e-12 (round-off of a 5×5 solve) checks both."""
    veh = tatra815(TATRA).assemble()
    p = TATRA
    s = p.a + p.b
    G3 = GRAVITY * (p.m1 * p.b / s + p.m2)
    G45 = 0.5 * GRAVITY * (p.m1 * p.a / s + p.m3)
    np.testing.assert_allclose(veh.G, [G3, G45, G45], rtol=1e-12)
    assert veh.axle_ids == (3, 4, 5)
    # Total load equals the weight whatever the springs (statically determinate vehicle).
    np.testing.assert_allclose(veh.G.sum(), GRAVITY * (p.m1 + p.m2 + p.m3), rtol=1e-12)
    stiffer = tatra815(replace(TATRA, k1=9e6, k4=3e5)).assemble()
    np.testing.assert_allclose(stiffer.G, veh.G, rtol=1e-12)


def test_tatra_static_loads_reproduce_paper() -> None:
    """The paper's G3 = 33 208 N and G4 = G5 = 47 161 N (section 4) with g = 9.81 m/s² and
    b/s = 0.25535 (docs/model.md#vehicle). Tolerance 1e-4: the paper rounds to whole newtons and b/s is given
    to 5 digits here (5e-6 of b/s moves G3 by 5.6e-6·m1·g ≈ 0.6 N)."""
    s = 4.0
    veh = tatra815(replace(TATRA, a=(1 - 0.25535) * s, b=0.25535 * s)).assemble()
    np.testing.assert_allclose(veh.G, [33208.0, 47161.0, 47161.0], rtol=1e-4)


def test_tatra_assembled_matrices_match_equations_of_motion() -> None:
    """Kᵥ = Bᵀ·diag(k)·B and Cᵥ of the assembly equal the matrices written out by hand from docs/model.md
    §1, and the mass diagonal is (m1, Iy1, m2, m3, Iy3); exact to round-off (1e-12 relative)."""
    veh = tatra815(TATRA_LINEAR_DAMPED).assemble()
    M, K, C = tatra_matrices(TATRA_LINEAR_DAMPED)
    np.testing.assert_allclose(np.diag(veh.mass), M, rtol=1e-12)
    np.testing.assert_allclose(veh.stiffness_matrix(), K, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    np.testing.assert_allclose(veh.damping_matrix(), C, rtol=1e-12, atol=1e-12 * np.abs(C).max())


def test_tatra_free_vibration_shows_eigh_frequencies() -> None:
    """Undamped linear Tatra (f2 = 0, all b_i = 0) released from r0 on rigid ground.

    Reference: modal superposition r(t) = Σ_i φ_i·(φ_iᵀ·M·r0)·cos(ω_i·t), with ω_i², φ_i from
    ``scipy.linalg.eigh(K, M)`` (docs/model.md#verification "vehicle alone") of the hand-written K, M. Over
    2.1 s, 3 to 23 periods of the five modes (1.6 to 11.1 Hz), so a frequency off by 1e-4 would show.

    Tolerance 1e-4 of max|r_i| per dof: the stiff slab's compliance leaves 1.0e-5 (measured, worst
    dof; it scales with 1/K), RK4 at dt = half the stability limit adds < 1e-12.
    """
    veh = tatra815(TATRA_LINEAR_UNDAMPED).assemble()
    system = CoupledSystem(veh, RIGID, 1.875)
    dt = 0.5 * check_rk4_step(system, 1e-9)
    res = integrate_rk4(system, 5.0, R0_TATRA, dt)
    M, K, _ = tatra_matrices(TATRA_LINEAR_UNDAMPED)
    w2, phi = linalg.eigh(K, M)
    freqs = np.sqrt(w2) / (2 * np.pi)
    assert freqs.min() > 1.0 and freqs.max() < 15.0
    r_exact = np.cos(np.outer(res.t, np.sqrt(w2))) * (phi.T @ M @ R0_TATRA) @ phi.T
    scale = np.abs(r_exact).max(axis=0)
    assert np.all(np.abs(res.r - r_exact).max(axis=0) < 1e-4 * scale)


def test_tatra_single_mode_stays_in_its_shape() -> None:
    """Released in the shape φ_i of one mode, the undamped Tatra oscillates as φ_i·cos(ω_i·t) at the
    eigh frequency (highest mode, 11.1 Hz, 23 periods). Same tolerance and error budget as above."""
    veh = tatra815(TATRA_LINEAR_UNDAMPED).assemble()
    system = CoupledSystem(veh, RIGID, 1.875)
    M, K, _ = tatra_matrices(TATRA_LINEAR_UNDAMPED)
    w2, phi = linalg.eigh(K, M)
    mode = phi[:, -1] * 0.01 / np.abs(phi[:3, -1]).max()
    res = integrate_rk4(system, 5.0, mode, 0.5 * check_rk4_step(system, 1e-9))
    r_exact = np.outer(np.cos(np.sqrt(w2[-1]) * res.t), mode)
    assert np.abs(res.r - r_exact).max() < 1e-4 * np.abs(mode).max()


def test_tatra_damped_free_vibration_matches_state_space_eigenvalues() -> None:
    """Damped linear Tatra (f2 = 0, b_i ≠ 0) released from r0 on rigid ground.

    Reference: roots λ of the quadratic eigenvalue problem det(λ²·M + λ·C + K) = 0, i.e. the
    eigenvalues of the state matrix A = [[0, I], [−M⁻¹K, −M⁻¹C]] (docs/model.md#verification), and
    x(t) = V·diag(e^{λt})·V⁻¹·x0 from its eigenvectors; hand-written M, K, C. Tolerance 1e-4 of
    max|r_i| as in the undamped case (measured 7.7e-6); all dampers 1 % stronger would change the
    response by 4.3e-3 of max|r_i|, 43× the tolerance.
    """
    veh = tatra815(TATRA_LINEAR_DAMPED).assemble()
    system = CoupledSystem(veh, RIGID, 1.875)
    res = integrate_rk4(system, 5.0, R0_TATRA, 0.5 * check_rk4_step(system, 1e-9))
    M, K, C = tatra_matrices(TATRA_LINEAR_DAMPED)
    n = 5
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-linalg.solve(M, K), -linalg.solve(M, C)]])
    lam, V = linalg.eig(A)
    assert np.all(lam.real < 0.0)
    # λ solves the quadratic eigenvalue problem itself, not only the linearisation.
    for i in range(2 * n):
        q = V[:n, i]
        residual = (lam[i] ** 2 * M + lam[i] * C + K) @ q
        assert np.linalg.norm(residual) < 1e-9 * np.linalg.norm(K) * np.linalg.norm(q)
    coeff = linalg.solve(V, np.concatenate([R0_TATRA, np.zeros(n)]))
    r_exact = np.real((np.exp(np.outer(res.t, lam)) * coeff) @ V[:n].T)
    scale = np.abs(r_exact).max(axis=0)
    assert np.all(np.abs(res.r - r_exact).max(axis=0) < 1e-4 * scale)


QC = QuarterCarParams(ms=4000.0, mu_s=500.0, ks=3.0e5, cs=0.0, kt=1.6e6, ct=0.0)


def quarter_car_frequencies(p: QuarterCarParams) -> np.ndarray:
    """ω1 < ω2 [rad/s] of the undamped quarter car: roots in ω² of the characteristic biquadratic
    ms·mu·ω⁴ − (ms·(ks + kt) + mu·ks)·ω² + ks·kt = 0 of det(K − ω²M)."""
    a = p.ms * p.mu_s
    b = p.ms * (p.ks + p.kt) + p.mu_s * p.ks
    c = p.ks * p.kt
    disc = np.sqrt(b * b - 4 * a * c)
    return np.sqrt(np.array([(b - disc) / (2 * a), (b + disc) / (2 * a)]))


def test_quarter_car_frequencies_closed_form_vs_eigh() -> None:
    """Closed-form quarter car frequencies (biquadratic) equal eigh(Kᵥ, M) of the assembled model
    to 1e-12 (round-off: both are exact)."""
    veh = quarter_car(QC).assemble()
    w2 = linalg.eigh(veh.stiffness_matrix(), np.diag(veh.mass), eigvals_only=True)
    np.testing.assert_allclose(np.sqrt(w2), quarter_car_frequencies(QC), rtol=1e-12)


@pytest.mark.parametrize("r0", [[0.01, 0.0], [0.0, 0.005]])
def test_quarter_car_free_vibration(r0: list[float]) -> None:
    """Undamped quarter car released from r0 on rigid ground: closed-form modal superposition with
    the biquadratic's ω1, ω2 (1.26 Hz and 9.83 Hz here) and mode shapes (1, 1 − ms·ω²/ks), over 2 s
    (2.5 and 19.7 periods).

    The quarter car has one axle, always on the slab during a passage, so the slab stiffness is
    the only error: tolerance 1e-4 of the amplitude (measured 1.6e-6 and 7.5e-6)."""
    system = CoupledSystem(quarter_car(QC).assemble(), RIGID, 1.875)
    res = integrate_rk4(system, 3.0, r0, 0.5 * check_rk4_step(system, 1e-9))
    omega = quarter_car_frequencies(QC)
    shapes = np.array([[1.0, 1.0], 1.0 - QC.ms * omega**2 / QC.ks])  # columns: modes
    amp = np.linalg.solve(shapes, np.asarray(r0))
    r_exact = np.cos(np.outer(res.t, omega)) * amp @ shapes.T
    assert np.abs(res.r - r_exact).max() < 1e-4 * np.abs(r_exact).max()
