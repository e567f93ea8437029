"""Stresses of a passage from its modal states, with the static near field of the point loads
replaced by that of tyre patches."""

import numpy as np

from pavedyn.slab import Foundation, Load, Plate, SineBasis
from pavedyn.slab.stress import peak_stress, stress_at
from pavedyn.stresses import StressOptions, passage_stresses

PLATE = Plate(6.0, 3.75, 0.24, 37.5e9, 0.2, 2500.0, 0.1)
BASIS = SineBasis(PLATE, Foundation(171.8e6), 25, 25)
P = 50e3
PRESSURE = 0.8e6


def test_quasi_static_states_give_the_static_patch_stress() -> None:
    """If the modal state is the static response to the point load (a quasi-static passage), the
    corrected state is exactly the static response to the patch: the largest stress over the passage
    equals the largest of peak_stress over the patch positions (to round-off, 1e-9), the probe
    deflection is the point-load Navier value, and the probe stress that of the patch."""
    xs = np.linspace(0.5, 5.5, 11)
    q = np.array([BASIS.static_response(Load(P, x, 1.875)).ravel() for x in xs])
    loads_t = np.full((xs.size, 1), P)
    probe = (3.0, 1.875)
    out = passage_stresses(BASIS, q, loads_t, xs[:, None], [1.875], StressOptions((probe,), PRESSURE))
    patches = [Load.from_pressure(P, x, 1.875, PRESSURE) for x in xs]
    want = max(peak_stress(BASIS, BASIS.static_response(ld), loads=ld).bottom for ld in patches)
    assert abs(out["sigma_max_MPa"] * 1e6 - want) <= 1e-9 * want
    navier = max(float(BASIS.static_deflection(P, x, 1.875, *probe)) for x in xs)
    assert np.isclose(out["w_max_mm_p1"], navier * 1e3, rtol=1e-9)
    s_probe = max(float(stress_at(BASIS, BASIS.static_response(ld), *probe).sigma_1) for ld in patches)
    assert np.isclose(out["sigma_max_MPa_p1"], s_probe * 1e-6, rtol=1e-9)


def test_dynamic_part_is_kept() -> None:
    """A state that adds a first-mode vibration a·φ11 to the static one changes the probe stress by the
    stress of that mode alone (the correction only replaces the static near field; the rest is linear).
    On the line x = lx/2 the state is symmetric in x, so τxy = 0 and σ1 = σx there, and the change of σ1
    is the mode's σx (1e-6 relative)."""
    x = np.array([3.0])
    q_static = BASIS.static_response(Load(P, 3.0, 1.875)).ravel()
    mode = np.zeros_like(q_static)
    mode[0] = 1e-5
    opts = StressOptions(((3.0, 0.5),), PRESSURE)
    base = passage_stresses(BASIS, q_static[None, :], np.array([[P]]), x[:, None], [1.875], opts)
    plus = passage_stresses(BASIS, (q_static + mode)[None, :], np.array([[P]]), x[:, None], [1.875], opts)
    d_probe = float(stress_at(BASIS, mode.reshape(25, 25), 3.0, 0.5).sigma_x)
    assert np.isclose(plus["sigma_max_MPa_p1"] - base["sigma_max_MPa_p1"], d_probe * 1e-6, rtol=1e-6)


def test_given_contact_patch_equals_the_pressure_square_of_the_same_sides() -> None:
    """A given rectangle with the sides of the pressure-derived square (√(P/p)) loads the slab
    identically (1e-12), and a longer patch spreads the load, lowering the peak stress under it."""
    xs = np.array([3.0])
    q = BASIS.static_response(Load(P, 3.0, 1.875)).ravel()[None, :]
    side = float(np.sqrt(P / PRESSURE))
    square = passage_stresses(BASIS, q, np.array([[P]]), xs[:, None], [1.875], StressOptions((), PRESSURE))
    given = passage_stresses(
        BASIS, q, np.array([[P]]), xs[:, None], [1.875], StressOptions((), PRESSURE, (side, side))
    )
    longer = passage_stresses(
        BASIS, q, np.array([[P]]), xs[:, None], [1.875], StressOptions((), PRESSURE, (3 * side, side))
    )
    assert np.isclose(given["sigma_max_MPa"], square["sigma_max_MPa"], rtol=1e-12)
    assert longer["sigma_max_MPa"] < square["sigma_max_MPa"]
