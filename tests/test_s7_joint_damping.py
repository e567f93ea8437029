"""Joint damping in the integrators (docs/road.md, "Joints"): every integrator adds the diagonal of the
joints' damping in the road's modes, (Vᵀ·C·V)_kk/m, to each mode's 2·ω_b (the classical decoupling
approximation), checked against an independent solution with the full, non-diagonal Vᵀ·C·V.

The independent solution is written here: the road's modal equations
m·q̈ + (2ω_b·m·I + Vᵀ·C·V)·q̇ + m·ω²·q = φ(x(t))·P(t) and a quarter car on them (the tyre on the
deflection under the wheel w = φ·q and its rate φ·q̇ + v·∂ₓφ·q, docs/model.md#coupling), integrated by
scipy's DOP853 segment by segment (the wheel on each slab, on the rigid gap), with the basis's own
shapes at the wheel at every evaluation (no tables). A dashpot on the relative velocity of two
faces is a non-proportional damping; its modal matrix's off-diagonal terms are what the diagonal
drops (Warburton & Soni, "Errors in response calculations for non-classically damped structures",
Earthquake Eng. Struct. Dyn. 5 (1977) 365–376).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from click.testing import CliRunner
from scipy.integrate import solve_ivp

from pavedyn import integrators
from pavedyn.cli import main
from pavedyn.coupling import CoupledSystem
from pavedyn.integrators.arrays import slab_arrays
from pavedyn.slab import Foundation, Plate
from pavedyn.slab.joints import Joint
from pavedyn.slab.plate import radius_of_relative_stiffness
from pavedyn.slab.road import Road, RoadBasis, RoadSlab
from pavedyn.vehicles import QuarterCarParams, quarter_car

PLATE = Plate(5.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)  # the paper's slab and ω_b
FOUNDATION = Foundation(171.8e6)
ELL = radius_of_relative_stiffness(PLATE, FOUNDATION)
SLAB = RoadSlab(PLATE, FOUNDATION, (4, 3))
QP = QuarterCarParams(4000.0, 500.0, 3e5, 1e4, 1.6e6, 1e3)
QUARTER = quarter_car(QP).assemble()
Y = 1.0
SPEED = 40.0  # m/s
H = 1e-4  # s, the comparison's sampling


def _road(c: float) -> RoadBasis:
    """Two of the paper's slabs, [4, 3] functions each, interlock k/(Kℓ) = 1 and a dashpot c."""
    return RoadBasis(Road((SLAB, SLAB), (Joint(FOUNDATION.K * ELL, damping=c),), (0.01,)))


LIGHT, HEAVY = 1e3, 1e5  # N·s/m per m: c/(ℓ√(Kμ)) = 0.0044 and 0.44
AT_LIMIT = _road(0.0).road.joint_damping_limits()[0]  # 0.01·ℓ√(Kμ) = 2.3e3 at k/(Kℓ) = 1


def _clear(b: RoadBasis, t: np.ndarray) -> np.ndarray:
    """Which instants t [s] lie clear of a load switch (the tyre force jumps there: its left and right
    limits differ)."""
    switches = np.array([x for iv in b.road.intervals for x in iv]) / SPEED
    return np.asarray(np.min(np.abs(t[:, None] - switches[None, :]), axis=1) > 2.0 * H)


def _grid(b: RoadBasis) -> np.ndarray:
    """Instants every H [s] over the passage (the wheel from x = 0 to the road's end)."""
    return np.arange(0.0, b.road.length / SPEED, H)


Solution = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@cache
def _reference(c: float, matrix: str) -> Solution:
    """The independent solution with the joints' damping ``"full"`` (Vᵀ·C·V), its ``"diagonal"`` or
    ``"none"``: a function of the instants t [s] (at a load switch, its left limit) giving (Δ, Δ̇, P):
    the faces' relative deflection [m] and velocity [m/s] on the wheel path and the tyre force [N]."""
    b = _road(c)
    n, m, om2 = b.n_modes, b.road_mass, b.omega2
    C = {"full": b.joint_damping, "diagonal": np.diag(np.diag(b.joint_damping)), "none": np.zeros((n, n))}
    Cm = C[matrix] / m
    G = float(QUARTER.G[0])

    def rhs(t: float, y: np.ndarray, on: bool) -> np.ndarray:
        q, qd = y[:n], y[n : 2 * n]
        us, uw, vs, vw = y[2 * n :]  # body and wheel, downwards from rest
        qdd = -2.0 * PLATE.omega_b * qd - om2 * q - Cm @ qd
        w = wd = 0.0
        if on:
            phi, dphi = (a[:, 0] for a in b.path_table(Y, np.array([SPEED * t])))
            w, wd = float(phi @ q), float(phi @ qd + SPEED * (dphi @ q))
        fs = QP.ks * (us - uw) + QP.cs * (vs - vw)
        ft = QP.kt * (uw - w) + QP.ct * (vw - wd)
        if on:
            qdd = qdd + phi * (G + ft) / m
        return np.concatenate([qd, qdd, [vs, vw, -fs / QP.ms, (fs - ft) / QP.mu_s]])

    end = b.road.length / SPEED
    edges = np.array([0.0, *(x / SPEED for iv in b.road.intervals for x in iv), end])
    edges = np.unique(edges[(edges >= 0.0) & (edges <= end)])
    y = np.zeros(2 * n + 4)
    pieces = []
    for t0, t1 in pairwise(edges):
        on = bool(b.road.slab_at(0.5 * SPEED * (t0 + t1)) >= 0)
        sol = solve_ivp(
            rhs, (t0, t1), y, method="DOP853", rtol=1e-10, atol=1e-14, args=(on,), dense_output=True
        )
        assert sol.success, sol.message
        pieces.append((on, sol.sol))
        y = sol.y[:, -1]

    def at(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k = np.clip(np.searchsorted(edges, t, side="left") - 1, 0, len(pieces) - 1)
        ys = np.empty((t.size, 2 * n + 4))
        on = np.zeros(t.size, dtype=bool)
        for i, (is_on, sol) in enumerate(pieces):
            ys[k == i] = sol(t[k == i]).T
            on[k == i] = is_on
        wa, wl = b.face_deflections(ys[:, :n], 0, Y)
        va, vl = b.face_deflections(ys[:, n : 2 * n], 0, Y)
        phi, dphi = b.path_table(Y, SPEED * t)
        w = np.where(on, np.einsum("kt,tk->t", phi, ys[:, :n]), 0.0)
        wd = np.einsum("kt,tk->t", phi, ys[:, n : 2 * n]) + SPEED * np.einsum("kt,tk->t", dphi, ys[:, :n])
        wd = np.where(on, wd, 0.0)
        P = G + QP.kt * (ys[:, 2 * n + 1] - w) + QP.ct * (ys[:, 2 * n + 3] - wd)
        return wa - wl, va - vl, P

    return at


def _rel(a: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(a - ref)) / np.max(np.abs(ref)))


def test_the_diagonal_is_each_modes_share_of_the_joint_dashpots() -> None:
    """joint_modal_damping is diag(Vᵀ·C·V)/m (taken point by point), zeros without dashpots, and the
    kernels' damping is 2·ω_b plus it; with no dashpot exactly 2·ω_b, bit for bit (the case's numbers as
    before the wiring)."""
    b = _road(LIGHT)
    d = b.joint_modal_damping
    np.testing.assert_allclose(d, np.diag(b.joint_damping) / b.road_mass, rtol=1e-12, atol=1e-12 * d.max())
    assert d.min() >= 0.0 and d.max() > 0.0
    damp = slab_arrays(CoupledSystem(QUARTER, b, Y)).damp
    np.testing.assert_array_equal(damp[:, 0], 2.0 * PLATE.omega_b + d)
    undamped = slab_arrays(CoupledSystem(QUARTER, _road(0.0), Y)).damp
    assert np.array_equal(undamped, np.full_like(undamped, 2.0 * PLATE.omega_b))


@pytest.mark.parametrize("integrator", ["modal", "rk4", "scipy"])
def test_every_integrator_takes_the_diagonal_the_same_way(integrator: str) -> None:
    """Each integrator with a joint dashpot (c = 1e3 N·s/m per m) meets the independent solution with
    the diagonal damping: the faces' relative deflection and the tyre force within 1e-6 (measured
    2.5e-10 and 2.7e-11 modal, 2.3e-10 and 2.5e-11 RK4 at 2 µs, 9e-14 and 8e-13 scipy); the same
    solution without the joint damping differs by 17 %: the dashpot is in the integrators."""
    b = _road(LIGHT)
    system = CoupledSystem(QUARTER, b, Y)
    kept = {"dt_out": H, "store_q": True}
    if integrator == "modal":
        raw = integrators.integrate_modal(system, SPEED, None, 1e-5, **kept)
    elif integrator == "rk4":
        raw = integrators.integrate_rk4(system, SPEED, None, 2e-6, **kept)
    else:
        raw = integrators.integrate_ivp(
            system, SPEED, None, 1e-5, method="DOP853", rtol=1e-10, atol=1e-14, max_step=np.inf, **kept
        )
    assert raw.q is not None and raw.q_index is not None
    t = raw.t[raw.q_index]
    first = np.concatenate([[True], np.diff(t) > 0.0])  # a segment end is stored twice: its left limit
    t, q, P = t[first], raw.q[first], raw.P[raw.q_index][first][:, 0]
    wa, wl = b.face_deflections(q, 0, Y)
    d_ref, _, P_ref = _reference(LIGHT, "diagonal")(t)
    assert _rel(wa - wl, d_ref) < 1e-6
    assert np.max(np.abs(P - P_ref)[_clear(b, t)]) < 1e-6 * np.ptp(P_ref)
    assert _rel(_reference(LIGHT, "none")(t)[0], d_ref) > 0.1


@pytest.mark.parametrize(("c", "tol"), [(LIGHT, 5e-3), (AT_LIMIT, 1e-2)])
def test_within_the_limit_the_diagonal_meets_the_full_damping(c: float, tol: float) -> None:
    """The diagonal against the full Vᵀ·C·V: the faces' relative deflection Δ and velocity Δ̇ (each
    relative to its largest value) within ``tol``, the tyre force within tol/4 of its range, while the
    joint damping itself changes Δ by 17 % and 33 %. Measured on this road (40 m/s, [4, 3]) at
    c/(ℓ√(Kμ)) = 0.0044 and 0.01 (the limit at k/(Kℓ) = 1): Δ 0.17 % and 0.36 %, Δ̇ 0.23 % and 0.45 %,
    P 0.04 % and 0.09 %; with [6, 4] or [8, 5] functions at 20 m/s and c/(ℓ√(Kμ)) = 0.02 2.0–2.5 %
    (docs/road.md)."""
    t = _grid(_road(c))
    d, v, P = _reference(c, "diagonal")(t)
    d_full, v_full, P_full = _reference(c, "full")(t)
    assert _rel(d, d_full) < tol
    assert _rel(v, v_full) < tol
    assert np.max(np.abs(P - P_full)[_clear(_road(c), t)]) < tol / 4.0 * np.ptp(P_full)
    assert _rel(_reference(c, "none")(t)[0], d_full) > 5.0 * tol


def test_beyond_the_limit_the_diagonal_errs_and_is_refused(tmp_path: Path) -> None:
    """c/(ℓ√(Kμ)) = 0.44: the diagonal errs by 19 % on Δ (the dashpot changes it by 120 %); such a joint is
    refused by the basis (ValueError naming the joint) and by a case file (exit 2 naming the key and
    its value, nothing written)."""
    t = _grid(_road(HEAVY))
    assert _rel(_reference(HEAVY, "diagonal")(t)[0], _reference(HEAVY, "full")(t)[0]) > 0.1
    with pytest.raises(ValueError, match=r"joint 1: damping = 100000 .* more than the integrators take"):
        _ = _road(HEAVY).joint_modal_damping
    case = {
        "vehicle": {"preset": "tatra815-identified"},
        "slab": {"preset": "paper", "edges": "free", "modes": [4, 3], "contact": "patch", "lx": 5.0},
        "foundation": {"preset": "paper"},
        "road": {"slabs": 2, "gap_m": 0.01, "joints": {"k": 1e8, "damping": HEAVY}},
        "study": {"preset": "paper", "integrator": "modal", "speeds_kmh": [60.0]},
    }
    path = tmp_path / "damped.toml"
    path.write_text(tomli_w.dumps(case))
    out = tmp_path / "out"
    for args in (["validate", str(path)], ["run", str(path), "--out", str(out), "-q", "--no-figures"]):
        res = CliRunner().invoke(main, args)
        assert res.exit_code == 2, res.output
        assert "road.joints.damping = 100000" in res.output
    assert not out.exists()
    case["road"]["joints"]["damping"] = 0.5 * AT_LIMIT  # k/(Kℓ) = 0.81 here: within its limit
    path.write_text(tomli_w.dumps(case))
    assert CliRunner().invoke(main, ["validate", str(path)]).exit_code == 0
