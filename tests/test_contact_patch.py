"""Wheels pressing on a contact patch in the dynamics (CoupledSystem.contact_patch, [slab] contact)."""

import dataclasses
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from pavedyn.cli import main
from pavedyn.coupling import CoupledSystem, patch_path_table
from pavedyn.integrators import integrate_modal, integrate_rk4
from pavedyn.io.case import CaseError, load_case
from pavedyn.quasistatic import quasi_static_passage
from pavedyn.slab import Foundation, FreeEdgeBasis, Load, Plate, SineBasis
from pavedyn.study import run_passage, system_stress_model
from pavedyn.vehicles import Axle, Dof, Member, VehicleModel, moving_force

PLATE = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
FOUNDATION = Foundation(171.8e6)


def test_patch_table_of_the_sine_basis_is_the_analytic_mean() -> None:
    """sin(kx·x)·sin(ky·y) averaged over [ξ − a, ξ] ∩ [0, lx] (zero off the slab) × [y − b/2, y + b/2]:
    x mean (cos(k·max(ξ − a, 0)) − cos(k·min(ξ, lx)))/(k·a), y mean sin(ky·y)·sin(ky·b/2)/(ky·b/2);
    the derivative (φ(ξ) − φ(ξ − a))/a. Within 1e-9 of the shape's scale (cubic Hermite antiderivative
    on the 2 mm grid, 8 Gauss points across)."""
    basis = SineBasis(PLATE, FOUNDATION, 3, 2)
    a, b, y = 0.3, 0.25, 1.1
    xi = np.linspace(0.0, PLATE.lx + a, 1001)
    mean, slope = patch_path_table(basis, y, xi, (a, b))
    k = basis.kx[:, None]
    lo, hi = np.clip(xi - a, 0.0, PLATE.lx), np.clip(xi, 0.0, PLATE.lx)
    x_mean = (np.cos(k * lo) - np.cos(k * hi)) / (k * a)
    x_slope = (np.sin(k * hi) * (xi <= PLATE.lx) - np.sin(k * lo) * (xi - a >= 0.0)) / a
    ky = basis.ky
    y_mean = np.sin(ky * y) * np.sin(0.5 * ky * b) / (0.5 * ky * b)
    expect = (x_mean[:, None, :] * y_mean[None, :, None]).reshape(basis.n_modes, xi.size)
    expect_slope = (x_slope[:, None, :] * y_mean[None, :, None]).reshape(basis.n_modes, xi.size)
    np.testing.assert_allclose(mean, expect, rtol=0, atol=1e-9)
    np.testing.assert_allclose(slope, expect_slope, rtol=0, atol=1e-9 * np.abs(expect_slope).max())


def _two_quarter_cars(ct: float = 1e3) -> VehicleModel:
    """Two quarter cars 2 m apart as one vehicle (axles 1 and 2), tyre damping ``ct`` [N·s/m]."""
    dofs, members = [], []
    for j in (1, 2):
        dofs += [Dof(f"zs{j}", 4000.0), Dof(f"zu{j}", 500.0)]
        members += [
            Member(f"suspension {j}", {f"zs{j}": 1.0, f"zu{j}": -1.0}, 3e5, 1e4),
            Member(f"tyre {j}", {f"zu{j}": 1.0}, 1.6e6, ct, axle=j),
        ]
    return VehicleModel("two", tuple(dofs), tuple(members), (Axle(1, 0.0), Axle(2, 2.0)))


@pytest.mark.parametrize("edges", ["simply_supported", "free"])
def test_a_small_patch_tends_to_point_contact(edges: str) -> None:
    """20 m/s: with a 5 mm patch the load rolls on within 0.25 ms, and the mid-slab deflection is the
    point-contact one within 0.3 %; a 0.25 m patch (12.5 ms) changes it by more on the free slab. On
    the simply supported slab (nothing steps on) the axle loads agree within 0.5 % of their dynamic
    range too. On the free slab they do not: the point load appearing at once at the edge rings the
    high modes under the wheel, which a patch rolling on over 0.25 ms no longer excites."""
    veh = _two_quarter_cars().assemble()
    basis = (FreeEdgeBasis if edges == "free" else SineBasis)(PLATE, FOUNDATION, 8, 6)
    point = CoupledSystem(veh, basis, 1.875)
    small = dataclasses.replace(point, contact_patch=(0.005, 0.005))
    large = dataclasses.replace(point, contact_patch=(0.25, 0.25))
    runs = [integrate_modal(s, 20.0, None, 1e-4) for s in (point, small, large)]
    w = [r.w_mid.max() for r in runs]
    assert abs(w[1] / w[0] - 1.0) < 3e-3
    if edges == "free":
        assert abs(w[2] / w[0] - 1.0) > 1e-2
    else:
        # Compared at equal positions: the patch's centre trails its front edge by a/2.
        t = runs[0].t
        P_point = runs[0].P
        P_small = np.stack([np.interp(t + 0.0025 / 20.0, runs[1].t, runs[1].P[:, j]) for j in (0, 1)], 1)
        assert np.abs(P_small - P_point).max() < 5e-3 * np.ptp(P_point, axis=0).min()


def test_slow_force_on_a_patch_follows_the_static_deflection_of_the_patch_load() -> None:
    """A force on a 0.3 m × 0.2 m patch crossing the free-edge slab at 0.5 m/s, slab damping raised
    (ω_b = 60 rad/s): the middle deflects as the static solution of the basis under the same patch load
    where it is (positions x0 + v·t, x0 = −a/2), within 1 % of the peak after the first 0.5 s."""
    plate = dataclasses.replace(PLATE, omega_b=60.0)
    basis = FreeEdgeBasis(plate, FOUNDATION, 10, 8)
    system = CoupledSystem(moving_force([80e3], [0.0]).assemble(), basis, 1.875, contact_patch=(0.3, 0.2))
    raw = integrate_modal(system, 0.5, None, 1e-3)
    keep = raw.t > 0.5
    x = raw.schedule.positions(raw.t[keep], [0.0])[:, 0]
    assert raw.schedule.x0 == -0.15 and np.isclose(raw.t[-1], (6.0 + 0.3) / 0.5)
    static = np.array(
        [
            float(basis.deflection(basis.static_response(Load(80e3, xc, 1.875, 0.3, 0.2)), 3.0, 1.875))
            for xc in x
        ]
    )
    assert np.abs(raw.w_mid[keep] - static).max() < 1e-2 * static.max()
    qs = quasi_static_passage(system, 0.5, 1e-3)
    sel = qs.t > 0.5
    np.testing.assert_allclose(qs.w_mid[sel], static[: sel.sum()], rtol=2e-3, atol=1e-3 * static.max())


def test_the_load_rolls_onto_the_free_edge_instead_of_stepping_on() -> None:
    """The second axle enters a slab the first has deflected. With point contact the road under it
    drops by w(0, t) at once and its tyre spring force jumps (16.6 N, test_free_edge_passage). With a
    patch of length a the mean deflection under it grows from zero as it rolls on: the spring force is
    continuous and only the damper force jumps, by c_t·v·w(0, t)/a (the road's speed at once)."""
    veh = _two_quarter_cars().assemble()
    t_entry = 2.0 / 20.0  # the patch's front edge reaches x = 0
    a, c_t, v = 0.2, 1e3, 20.0
    jumps, edge = [], 0.0
    for patch in (None, (a, a)):
        basis = FreeEdgeBasis(PLATE, FOUNDATION, 8, 6)
        system = CoupledSystem(veh, basis, 1.875, contact_patch=patch)
        raw = integrate_rk4(system, v, None, 2e-5, dt_out=2e-5, store_q=True)
        assert raw.q is not None
        i = int(np.flatnonzero(np.isclose(raw.t, t_entry))[0])
        assert np.isclose(raw.t[i + 1], t_entry)  # both limits at the break
        jumps.append(abs(raw.P[i + 1, 1] - raw.P[i, 1]))
        ys = 1.875 + 0.5 * a * np.polynomial.legendre.leggauss(8)[0]
        weights = 0.5 * np.polynomial.legendre.leggauss(8)[1]
        q = raw.q[i].reshape(np.shape(basis.omega2))
        edge = float(sum(wg * basis.deflection(q, 0.0, yg) for yg, wg in zip(ys, weights, strict=True)))
    point, patch_jump = jumps
    assert point > 10.0
    assert patch_jump == pytest.approx(c_t * v * abs(edge) / a, rel=1e-3)


def test_case_contact_patch_from_pressure_or_given_and_its_errors() -> None:
    case = load_case("paper").with_values({"slab.contact": "patch"})
    system = case.system()
    G = float(system.vehicle.G.max())
    side = np.sqrt(G / case.model.output.tyre_pressure)
    assert system.contact_patch == pytest.approx((side, side))
    given = case.with_values({"output.contact_patch": [0.3, 0.2]}).system()
    assert given.contact_patch == (0.3, 0.2)
    assert load_case("paper").system().contact_patch is None
    with pytest.raises(CaseError, match=r"slab\.y_track = 0\.05"):
        case.with_values({"slab.y_track": 0.05})


def test_free_edge_passage_stress_converges_with_the_dynamic_basis_under_patch_contact() -> None:
    """The paper's case on the free slab, variant b, 100 km/h, tyres on their 0.24 m contact squares
    (0.8 MPa): the passage's peak bottom-fibre stress for 16×10 and 24×14 dynamic functions agrees
    within 0.5 % (measured 2.189 and 2.190 MPa; 2.192 MPa at 32×20 and 48×30). With point contact the
    same peaks scatter by ±4 % without a trend (3.56, 3.36, 3.31 MPa at 16×10, 24×14, 32×20): the load
    stepping on at once rings every mode."""
    peaks = []
    for modes in ([16, 10], [24, 14]):
        case = load_case("paper").with_values(
            {
                "slab.edges": "free",
                "slab.modes": modes,
                "slab.contact": "patch",
                "study.integrator": "modal",
                "output.stresses": True,
            }
        )
        system, spec = case.system(), case.study()
        variant = next(v for v in spec.variants if v.name == "b")
        assert spec.stresses is not None
        model = system_stress_model(system, spec.stresses)
        peaks.append(run_passage(system, spec, variant, 100.0, model).summary["sigma_max_MPa"])
    assert peaks[1] == pytest.approx(peaks[0], rel=5e-3)
    # Against the converged value: 2.192 MPa with 32×20 and 48×30 functions (the same passage, measured
    # for the README's convergence paragraph; a converged run, not a closed form). 16×10 came within
    # 0.14 %; 3e-3 is the band the README states for 16×10 (0.2 %) with room for round-off.
    assert peaks[0] == pytest.approx(2.192, rel=3e-3)


def test_bundled_free_edge_case_is_the_readme_row() -> None:
    """`paper-free` (README, free-edge table): free edges 16×10, patch contact, modal, stresses."""
    case = load_case("paper-free")
    system, spec = case.system(), case.study()
    assert isinstance(system.basis, FreeEdgeBasis) and (system.basis.M, system.basis.N) == (16, 10)
    assert system.contact_patch is not None and spec.integrator == "modal"
    assert spec.stresses is not None and spec.quasi_static


def test_validate_advises_patch_contact_for_free_edge_stresses(tmp_path: Path) -> None:
    point = tmp_path / "free-point.toml"
    text = (files("pavedyn") / "data" / "cases" / "paper-free.toml").read_text(encoding="utf-8")
    point.write_text(text.replace('contact = "patch"', 'contact = "point"'), encoding="utf-8")
    r = CliRunner().invoke(main, ["validate", str(point)])
    assert r.exit_code == 0 and 'note: slab.contact = "point"' in r.stderr, r.output
    r = CliRunner().invoke(main, ["validate", "paper-free"])
    assert r.exit_code == 0 and "note:" not in r.stderr
