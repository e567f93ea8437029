"""The slab's damping ratio ``[slab] zeta`` (docs/model.md#slab): every mode k damped by
c_k = 2·ω_b + 2·ζ·ω_k, for every integrator (through the kernels' ``damp``) and the stability check.

Verification against the damped linear oscillator q̈ + 2ζω·q̇ + ω²·q = g(t) (any vibration text, e.g.
A. K. Chopra, *Dynamics of Structures*, ch. 2 "free vibration" and ch. 3 "response to harmonic
excitations"; Frýba, *Vibration of Solids and Structures under Moving Loads*, ch. 1, mode by mode):

- free vibration decays as e^{−ζω·t} and oscillates at the damped frequency ω_d = ω·√(1 − ζ²);
- at resonance (forcing at Ω = ω) the steady amplitude is the static one times 1/(2ζ).

The mode of a simply supported slab under a moving force is exactly that oscillator, forced by
g = (4F/(μ·lx·ly))·sin(mπvt/lx)·sin(nπy/ly) while the force is on the slab (docs/model.md#verification);
its closed form is :func:`conftest.sine_forced_oscillator` and :func:`conftest.free_oscillator` with
β = ζω, written from the plate's data, not from the basis under test.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from click.testing import CliRunner

import test_s7_joint_walking_pace as walk
from conftest import free_oscillator, sine_forced_oscillator
from pavedyn.cli import main
from pavedyn.coupling import CoupledSystem
from pavedyn.integrators import integrate_ivp, integrate_modal, integrate_rk4
from pavedyn.integrators.arrays import slab_arrays
from pavedyn.integrators.stability import slab_eigenvalues
from pavedyn.slab import Foundation, FreeEdgeBasis, Plate, SineBasis
from pavedyn.slab.joints import Joint
from pavedyn.slab.plate import modal_damping, radius_of_relative_stiffness
from pavedyn.slab.road import Road, RoadBasis, RoadSlab, static_lte
from pavedyn.vehicles import moving_force

ZETA = 0.05
PLATE = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.0, ZETA)  # the paper's slab, ω_b = 0: ζ alone
FOUNDATION = Foundation(171.8e6)
FORCE_N = 1.0e5
Y = 1.875
SPEED = 20.0  # m/s
EXIT = 4.0  # m of rigid road after the slab: 0.2 s of free vibration, 19 periods of the 1×1 mode


def _omega(plate: Plate, m: int, n: int) -> float:
    """ω_mn [rad/s] of the simply supported plate on its Winkler foundation, written out
    (docs/model.md#slab): ω² = (D·((mπ/lx)² + (nπ/ly)²)² + K)/μ."""
    D = plate.E * plate.h**3 / (12.0 * (1.0 - plate.nu**2))
    lam = (m * np.pi / plate.lx) ** 2 + (n * np.pi / plate.ly) ** 2
    return float(np.sqrt((D * lam**2 + FOUNDATION.K) / (plate.rho * plate.h)))


def _closed_form(plate: Plate, m: int, t: np.ndarray, speed: float) -> np.ndarray:
    """q_m1(t) [m] of the force FORCE_N crossing the slab on Y at ``speed`` from x = 0 at t = 0 and
    leaving it at lx/v, the mode damped by 2ζω (ω_b = 0)."""
    omega = _omega(plate, m, 1)
    beta = plate.zeta * omega
    Omega = m * np.pi * speed / plate.lx
    amplitude = 4.0 * FORCE_N * np.sin(np.pi * Y / plate.ly) / (plate.rho * plate.h * plate.lx * plate.ly)
    t_exit = plate.lx / speed
    on = t <= t_exit
    out = np.empty(t.size)
    out[on] = sine_forced_oscillator(t[on], omega, beta, amplitude, Omega)[0]
    qe, qde = sine_forced_oscillator(np.array([t_exit]), omega, beta, amplitude, Omega)
    out[~on] = free_oscillator(t[~on] - t_exit, omega, beta, qe[0], qde[0])[0]
    return out


def _passage(system: CoupledSystem, speed: float, integrator: str, dt: float) -> Any:
    if integrator == "rk4":
        return integrate_rk4(system, speed, None, dt, store_q=True)
    if integrator == "modal":
        return integrate_modal(system, speed, None, dt, store_q=True)
    return integrate_ivp(system, speed, None, dt, store_q=True, rtol=1e-10, atol=1e-16, max_step=dt)


def _decay_and_frequency(t: np.ndarray, q: np.ndarray) -> tuple[float, float]:
    """(σ, ω_d) [1/s, rad/s] of samples q(t_k) of e^{−σt}·(A·cos ω_d t + B·sin ω_d t) on a uniform grid:
    such samples obey q_{k+1} = 2r·cos θ·q_k − r²·q_{k−1} exactly, r = e^{−σΔ}, θ = ω_dΔ (Prony's
    method, F. B. Hildebrand, *Introduction to Numerical Analysis*, §9.4), solved by least squares."""
    step = np.diff(t)
    assert np.ptp(step) < 1e-9 * step.mean()  # a uniform grid
    A = np.column_stack([q[1:-1], q[:-2]])
    (c1, c2), *_ = np.linalg.lstsq(A, q[2:], rcond=None)
    r = np.sqrt(-c2)
    return float(-np.log(r) / step.mean()), float(np.arccos(c1 / (2.0 * r)) / step.mean())


@pytest.mark.parametrize(("integrator", "dt"), [("rk4", 2e-5), ("modal", 1e-4), ("ivp", 1e-4)])
def test_free_vibration_decays_at_the_damping_ratio(integrator: str, dt: float) -> None:
    """The 1×1 mode after the force has left the slab: its samples fitted (Prony) give the decay rate
    σ = ζ·ω and the damped frequency ω_d = ω·√(1 − ζ²) of the closed form, within 1e-7 relative
    (measured: 8e-10 rk4 at dt = 2e-5 s, 3e-13 modal, 1e-10 scipy); the whole history (forced, then
    free) matches the closed form within 1e-6 of its peak (measured ≤ 2e-11).
    Control: the paper's damping alone (ζ = 0, ω_b = 0.1 rad/s) decays at σ = ω_b, 300 times slower."""
    system = CoupledSystem(
        moving_force([FORCE_N], [0.0]).assemble(), SineBasis(PLATE, FOUNDATION, 1, 1), Y, exit=EXIT
    )
    res = _passage(system, SPEED, integrator, dt)
    t = res.t[res.q_index]
    q = res.q[:, 0]
    exact = _closed_form(PLATE, 1, t, SPEED)
    np.testing.assert_allclose(q, exact, rtol=0, atol=1e-6 * np.abs(exact).max())
    free = t > PLATE.lx / SPEED + 1e-9
    tf, keep = np.unique(t[free], return_index=True)
    sigma, wd = _decay_and_frequency(tf, q[free][keep])
    omega = _omega(PLATE, 1, 1)
    assert sigma == pytest.approx(ZETA * omega, rel=1e-7)
    assert wd == pytest.approx(omega * np.sqrt(1.0 - ZETA**2), rel=1e-7)
    paper = CoupledSystem(
        moving_force([FORCE_N], [0.0]).assemble(),
        SineBasis(replace(PLATE, omega_b=0.1, zeta=0.0), FOUNDATION, 1, 1),
        Y,
        exit=EXIT,
    )
    res0 = _passage(paper, SPEED, integrator, dt)
    t0 = res0.t[res0.q_index]
    free0 = t0 > PLATE.lx / SPEED + 1e-9
    tf0, keep0 = np.unique(t0[free0], return_index=True)
    sigma0, _ = _decay_and_frequency(tf0, res0.q[:, 0][free0][keep0])
    assert sigma0 == pytest.approx(0.1, rel=1e-3)


# A long slab whose 20th mode along x is forced through ten cycles at its own frequency: v = ω·lx/(mπ).
RES_PLATE = Plate(60.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.0, 0.1)
RES_M = 20


@pytest.mark.parametrize(("integrator", "dt"), [("rk4", 2e-5), ("modal", 1e-4), ("ivp", 1e-4)])
def test_resonant_amplification_is_one_over_two_zeta(integrator: str, dt: float) -> None:
    """Mode (20, 1) of a 60 m slab forced at Ω = ω for ten cycles (ζ = 0.1): the amplitude over the
    last cycle is the static q_st = g₀/ω² times 1/(2ζ) = 5, to the transient that started equal and
    opposite to the steady response and is down to e^{−2π·ζ·9} = 0.35 % at the start of the last
    cycle (0.4 % asserted; measured 4.9914, −0.17 %, every integrator); the history matches the closed
    form within 1e-6 of its peak (measured ≤ 3e-8). At ζ = 0.05 the amplification would be 10."""
    omega = _omega(RES_PLATE, RES_M, 1)
    speed = omega * RES_PLATE.lx / (RES_M * np.pi)
    basis = SineBasis(RES_PLATE, FOUNDATION, RES_M, 1)
    system = CoupledSystem(moving_force([FORCE_N], [0.0]).assemble(), basis, Y)
    res = _passage(system, speed, integrator, dt)
    t = res.t[res.q_index]
    q = res.q.reshape(t.size, RES_M, 1)[:, RES_M - 1, 0]
    exact = _closed_form(RES_PLATE, RES_M, t, speed)
    np.testing.assert_allclose(q, exact, rtol=0, atol=1e-6 * np.abs(exact).max())
    g0 = (
        4.0
        * FORCE_N
        * np.sin(np.pi * Y / RES_PLATE.ly)
        / (RES_PLATE.rho * RES_PLATE.h * RES_PLATE.lx * RES_PLATE.ly)
    )
    period = 2.0 * np.pi / omega
    last = t >= t[-1] - period
    amplification = np.abs(q[last]).max() / (g0 / omega**2)
    assert amplification == pytest.approx(1.0 / (2.0 * RES_PLATE.zeta), rel=0.004)


def test_every_basis_gets_its_modes_damping() -> None:
    """The kernels' ``damp`` is 2·ω_b + 2·ζ·ω_k for the sine basis, the free slab (its rigid-body-like
    modes ride on the foundation: ω_k > 0) and a road's modes (plus the joints' dashpots), and the
    stability check's slab eigenvalues have the real part −(ω_b + ζ·ω_k) without tyres."""
    plate = replace(PLATE, omega_b=0.1, zeta=0.02)
    force = moving_force([FORCE_N], [0.0]).assemble()
    sine = SineBasis(plate, FOUNDATION, 3, 2)
    free = FreeEdgeBasis(plate, FOUNDATION, 4, 3)
    ell = radius_of_relative_stiffness(plate, FOUNDATION)
    slab = RoadSlab(plate, FOUNDATION, (4, 3))
    road = RoadBasis(Road((slab, slab), (Joint(FOUNDATION.K * ell, damping=1e3),), (0.01,)))
    for basis, joints in ((sine, 0.0), (free, 0.0), (road, road.joint_modal_damping)):
        system = CoupledSystem(force, basis, Y)
        om = np.sqrt(np.ravel(basis.omega2))
        assert om.min() > 0.0
        expected = 2.0 * 0.1 + 2.0 * 0.02 * om + joints
        np.testing.assert_allclose(np.ravel(slab_arrays(system).damp), expected, rtol=1e-14)
        lam = slab_eigenvalues(system)
        np.testing.assert_allclose(np.sort(-lam.real), np.sort(np.tile(0.5 * expected, 2)), rtol=1e-12)


def test_zeta_zero_is_bit_for_bit_the_paper_damping() -> None:
    """ζ = 0 gives the kernels exactly the arrays they had before ζ existed: 2·ω_b in every mode (plus
    the joints' diagonal over a road), compared with ==, not a tolerance. (The paper, paper-free and road
    cases' summary.csv were compared byte for byte before and after the change: identical.)"""
    plate = Plate(5.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
    assert plate.zeta == 0.0
    omega2 = np.array([1.0, 4.0e5, 9.0e7])
    assert np.array_equal(modal_damping(omega2, 0.1), np.full(3, 2.0 * 0.1))
    force = moving_force([FORCE_N], [0.0]).assemble()
    ell = radius_of_relative_stiffness(plate, FOUNDATION)
    slab = RoadSlab(plate, FOUNDATION, (4, 3))
    road = RoadBasis(Road((slab, slab), (Joint(FOUNDATION.K * ell, damping=1e3),), (0.01,)))
    sine = slab_arrays(CoupledSystem(force, SineBasis(plate, FOUNDATION, 3, 2), Y)).damp
    assert np.array_equal(sine, np.full((3, 2), 2.0 * 0.1))
    free = slab_arrays(CoupledSystem(force, FreeEdgeBasis(plate, FOUNDATION, 4, 3), Y)).damp
    assert np.array_equal(free, np.full((12, 1), 2.0 * 0.1))
    on_road = slab_arrays(CoupledSystem(force, road, Y)).damp
    assert np.array_equal(on_road, np.full((road.n_modes, 1), 2.0 * 0.1) + road.joint_modal_damping[:, None])


def test_plate_refuses_a_ratio_outside_zero_one() -> None:
    for bad in (-0.01, 1.0, float("nan")):
        with pytest.raises(ValueError, match=r"Plate\.zeta"):
            replace(PLATE, zeta=bad)


def _case(tmp_path: Path, slab: dict[str, Any], road: dict[str, Any] | None = None) -> Path:
    data: dict[str, Any] = {
        "vehicle": {"model": "moving_force", "forces_N": [4.4e4], "offsets_m": [0.0]},
        "slab": {
            "lx": 5.0,
            "ly": 3.75,
            "h": 0.24,
            "E": 37.5e9,
            "nu": 0.2,
            "rho": 2500.0,
            "omega_b": 0.1,
            "modes": [2, 2],
            "y_track": 1.0,
            **slab,
        },
        "foundation": {"K": 171.8e6},
        "study": {"speeds_kmh": [40.0], "dt": 5e-4},
    }
    if road is not None:
        data["road"] = road
    path = tmp_path / "case.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def _listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.mark.parametrize(("value", "shown"), [(-0.05, "-0.05"), (1.0, "1.0"), (1.5, "1.5")])
@pytest.mark.parametrize("command", ["validate", "run"])
def test_bad_zeta_exits_2_naming_the_key(tmp_path: Path, command: str, value: float, shown: str) -> None:
    path = _case(tmp_path, {"zeta": value})
    before = _listing(tmp_path)
    args = [command, str(path)] + (
        ["--out", str(tmp_path / "out"), "--no-figures", "-q"] if command == "run" else []
    )
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 2, r.output
    assert "slab.zeta" in r.stderr and shown in r.stderr, r.stderr
    assert "Traceback" not in r.output
    assert _listing(tmp_path) == before


def test_zeta_above_the_plausible_range_earns_a_note(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["validate", str(_case(tmp_path, {"zeta": 0.3}))])
    assert r.exit_code == 0, r.output
    assert "slab.zeta" in r.output + r.stderr
    quiet = CliRunner().invoke(main, ["validate", str(_case(tmp_path, {"zeta": 0.02}))])
    assert quiet.exit_code == 0 and "slab.zeta" not in quiet.output + quiet.stderr


def test_a_road_takes_one_zeta(tmp_path: Path) -> None:
    """A [[road.slabs]] table may repeat [slab]'s zeta, not change it (docs/road.md: a mode of the road
    spans its slabs, so it has one damping ratio)."""
    slab = {"edges": "free", "zeta": 0.02}
    ok = _case(tmp_path, slab, {"slabs": [{}, {"zeta": 0.02}], "joints": {"k": 1e8}})
    assert CliRunner().invoke(main, ["validate", str(ok)]).exit_code == 0
    bad = _case(tmp_path, slab, {"slabs": [{}, {"zeta": 0.05}], "joints": {"k": 1e8}})
    r = CliRunner().invoke(main, ["validate", str(bad)])
    assert r.exit_code == 2, r.output
    assert "road.slabs[1].zeta = 0.05" in r.stderr and "slab.zeta = 0.02" in r.stderr, r.stderr
    none_given = _case(tmp_path, {"edges": "free"}, {"slabs": [{}, {"zeta": 0.05}], "joints": {"k": 1e8}})
    r = CliRunner().invoke(main, ["validate", str(none_given)])
    assert r.exit_code == 2 and "road.slabs[1].zeta = 0.05" in r.stderr, r.stderr
    with pytest.raises(ValueError, match="zeta"):
        p = Plate(5.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
        Road(
            (RoadSlab(p, FOUNDATION, (2, 2)), RoadSlab(replace(p, zeta=0.02), FOUNDATION, (2, 2))),
            (Joint(1e8),),
            (0.01,),
        )


@pytest.mark.parametrize("speed_kmh", [1.0, 2.5, 5.0])
def test_a_damping_ratio_gives_a_walking_pace_point_force_the_quasi_static_lte(speed_kmh: float) -> None:
    """The point force stepping onto a free edge at walking pace (tests/test_s7_joint_walking_pace.py):
    at the paper's damping its entry ringing survives to the joint and the LTE is off the static one by
    −0.6 %, +24 %, −6 % at 1, 2.5, 5 km/h; with ζ = 0.02 the ringing has decayed by e^{−ζ·ω·lx/v} ≤
    e^{−38} when the wheel reaches the joint, and lte_j1 is the closed form of the damped oscillator's
    quasi-static response alone, q = g/ω² − c·ġ/ω⁴ with c = 2ω_b + 2ζω (Chopra, ch. 3; its O(v²) terms
    dropped), to 2e-7 (measured 1.4e-9 to 3.5e-8; with c = 2ω_b alone it would be 3e-6 to 1.6e-5
    off); that is the static LTE less a lag proportional to v (measured
    −6.8e-6, −1.7e-5, −3.4e-5 relative)."""
    basis = walk._two_slabs(0.1)
    basis = RoadBasis(
        replace(
            basis.road, slabs=tuple(replace(s, plate=replace(s.plate, zeta=0.02)) for s in basis.road.slabs)
        )
    )
    got = walk._lte(basis, walk.FORCE, speed_kmh)
    v = speed_kmh * walk.KMH
    om2, m = basis.omega2, basis.modal_mass
    c = 2.0 * 0.1 + 2.0 * 0.02 * np.sqrt(om2)
    phi, dphi = basis.path_table(walk.Y, np.array([walk.LX]))
    g, gdot = walk.FORCE_N * phi[:, 0] / m, walk.FORCE_N * v * dphi[:, 0] / m
    wa, wl = basis.face_deflections(g / om2 - c * gdot / om2**2, 0, walk.Y)
    assert got == pytest.approx(float(wl / wa), abs=2e-7)
    assert abs(got / static_lte(basis, 0, walk.Y) - 1.0) < 1e-4
