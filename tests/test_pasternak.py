"""The Pasternak foundation ([foundation] Gp): closed forms of the infinite plate, both bases, the case key.

Source of the closed form: the Hankel transform of D·∇⁴w − Gp·∇²w + K·w = P·δ (Kerr, "Elastic and
viscoelastic foundation models", J. Appl. Mech. 31 (1964) 491–498), w(0) = P/(2π)∫ξdξ/(Dξ⁴ + Gpξ² + K),
integrated in closed form in :func:`pavedyn.slab.westergaard.pasternak_interior_deflection` and checked
here against the integral by quadrature; with Gp = 0, Westergaard's (1926) P/(8Kℓ²).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from pavedyn.io.case import CaseError, load_case
from pavedyn.slab import Foundation, FreeEdgeBasis, Plate, SineBasis
from pavedyn.slab.loads import Load
from pavedyn.slab.plate import radius_of_relative_stiffness
from pavedyn.slab.static import StaticSlab
from pavedyn.slab.westergaard import interior_deflection, pasternak_interior_deflection

E, H, NU, RHO, K = 37.5e9, 0.24, 0.2, 2500.0, 171.8e6  # the paper's slab and foundation
_SECTION = Plate(1.0, 1.0, H, E, NU, RHO)  # for D and ℓ, which do not depend on the plan size
D = _SECTION.D
ELL = radius_of_relative_stiffness(_SECTION, Foundation(K))
P = 1e5
SHEAR = [0.0, 0.5, 1.5]  # Gp/√(K·D), below the closed form's limit 2


@pytest.mark.parametrize("g", SHEAR)
def test_closed_form_is_the_hankel_integral(g: float) -> None:
    Gp = g * np.sqrt(K * D)
    integral, _ = quad(lambda xi: xi / (D * xi**4 + Gp * xi**2 + K), 0.0, np.inf, epsabs=0.0, epsrel=1e-12)
    assert pasternak_interior_deflection(P, K, D, Gp) == pytest.approx(P / (2.0 * np.pi) * integral, rel=1e-9)


def test_without_shear_layer_it_is_westergaard() -> None:
    assert pasternak_interior_deflection(P, K, D, 0.0) == pytest.approx(
        interior_deflection(P, K, ELL), rel=1e-14
    )


def test_closed_form_refuses_a_shear_layer_beyond_its_range() -> None:
    with pytest.raises(ValueError, match="Gp"):
        pasternak_interior_deflection(P, K, D, 2.0 * np.sqrt(K * D))


@pytest.mark.parametrize("g", SHEAR)
def test_free_slab_15_ell_wide_meets_the_infinite_plate(g: float) -> None:
    """A point load at the middle of a free square slab 15ℓ wide: within 1 % of the infinite plate
    (60 × 60 Ritz functions of the static model; measured −0.39 %, −0.46 %, −0.57 % for g = 0, 0.5, 1.5,
    converging from below: −0.21 %, −0.25 %, −0.31 % with 80 × 80)."""
    L = 15.0 * ELL
    Gp = g * np.sqrt(K * D)
    slab = StaticSlab(Plate(L, L, H, E, NU, RHO), Foundation(K, Gp), 60, 60, "free")
    w = slab.deflection(slab.static_response(Load(P, L / 2, L / 2)), L / 2, L / 2)
    assert float(w) == pytest.approx(pasternak_interior_deflection(P, K, D, Gp), rel=0.01)


@pytest.mark.parametrize("g", SHEAR)
def test_sine_basis_of_a_large_slab_meets_the_infinite_plate(g: float) -> None:
    """The Navier series of a simply supported slab 15ℓ wide (240 × 240 terms) at its middle: the edges
    are 7.5ℓ away, so the infinite plate's closed form holds (measured within 0.03 %)."""
    L = 15.0 * ELL
    Gp = g * np.sqrt(K * D)
    basis = SineBasis(Plate(L, L, H, E, NU, RHO), Foundation(K, Gp), 240, 240)
    w = basis.static_deflection(P, L / 2, L / 2, L / 2, L / 2)
    assert float(w) == pytest.approx(pasternak_interior_deflection(P, K, D, Gp), rel=1e-3)


def test_sine_terms_through_the_ritz_quadrature_equal_the_closed_form() -> None:
    """The free-edge machinery with sine functions (Gp·∫∫∇φ_i·∇φ_j by quadrature) gives the sine basis's
    ω² = (D·λ² + Gp·λ + K)/μ, the eigenvalues of the plate on a Pasternak foundation with simply
    supported edges: −∇²(sin·sin) = λ·sin·sin."""
    plate = Plate(6.0, 3.75, H, E, NU, RHO)
    f = Foundation(K, 0.7 * np.sqrt(K * D))
    ritz = FreeEdgeBasis(plate, f, 6, 5, "simply_supported")
    sine = SineBasis(plate, f, 6, 5)
    np.testing.assert_allclose(ritz.omega2, np.sort(np.ravel(sine.omega2)), rtol=1e-10)


def test_modal_basis_and_static_model_agree_with_a_shear_layer() -> None:
    """The free-edge modal basis and the static model of the same functions give the same static
    deflection (one through eigenvectors, one through a Cholesky solve)."""
    plate = Plate(6.0, 3.75, H, E, NU, RHO)
    f = Foundation(K, 0.8 * np.sqrt(K * D))
    load = Load(P, 1.3, 0.9)
    basis = FreeEdgeBasis(plate, f, 12, 10)
    static = StaticSlab(plate, f, 12, 10, "free")
    x, y = np.array([1.3, 0.2, 5.9]), np.array([0.9, 3.0, 1.8])
    w_modal = basis.deflection(basis.static_response(load), x, y)
    w_static = static.deflection(static.static_response(load), x, y)
    np.testing.assert_allclose(w_modal, w_static, rtol=1e-9)
    # The shear layer spreads the load: a stiffer response under it than on Winkler alone.
    winkler = FreeEdgeBasis(plate, Foundation(K), 12, 10)
    assert w_modal[0] < 0.9 * float(winkler.deflection(winkler.static_response(load), 1.3, 0.9))


def test_zero_shear_layer_is_the_winkler_foundation_bit_for_bit() -> None:
    plate = Plate(6.0, 3.75, H, E, NU, RHO)
    a, b = FreeEdgeBasis(plate, Foundation(K), 8, 6), FreeEdgeBasis(plate, Foundation(K, 0.0), 8, 6)
    assert np.array_equal(a.omega2, b.omega2)
    assert np.array_equal(
        SineBasis(plate, Foundation(K), 3, 2).omega2, SineBasis(plate, Foundation(K, 0.0), 3, 2).omega2
    )


def test_case_key_gp_reaches_the_basis() -> None:
    case = load_case("paper").with_values({"foundation.Gp": 2.0e7})
    basis = case.system().basis
    assert basis.foundation.Gp == 2.0e7
    assert load_case("paper").system().basis.foundation.Gp == 0.0


def test_negative_gp_is_refused_naming_the_key() -> None:
    with pytest.raises(CaseError, match=r"foundation\.Gp") as info:
        load_case("paper").with_values({"foundation.Gp": -1.0})
    assert "-1" in str(info.value)
    with pytest.raises(ValueError, match=r"Foundation\.Gp"):
        Foundation(K, -1.0)


def test_run_with_a_negative_gp_exits_2_and_writes_nothing(tmp_path: Path) -> None:
    from click.testing import CliRunner

    from pavedyn.cli import main

    text = (
        '[vehicle]\npreset = "paper"\n[slab]\npreset = "paper"\n[foundation]\npreset = "paper"\nGp = -5.0\n'
    )
    text += '[study]\npreset = "paper"\n'
    case = tmp_path / "neg.toml"
    case.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["run", str(case), "--out", str(out)])
    assert r.exit_code == 2, r.output
    assert "foundation.Gp" in r.stderr and "-5" in r.stderr
    assert not out.exists()
