"""Issue 11, point 1: every deflection and force extreme from the statistics the integrators accumulate at
every step; probe deflections observed in the kernels (no stress machinery); quasi-static probe values."""

import numpy as np
import pytest

from conftest import PAPER_FOUNDATION, PAPER_PLATE, TATRA_ASSUMED
from pavedyn import study
from pavedyn.coupling import CoupledSystem
from pavedyn.integrators import integrate_ivp, integrate_modal, integrate_rk4
from pavedyn.quasistatic import quasi_static_passage, static_modal_response
from pavedyn.slab import SineBasis
from pavedyn.study import StudySpec, Variant, run_passage
from pavedyn.vehicles import tatra815

R0 = (-0.01, 0.003, 0.0, 0.0, 0.0)
PROBES = ((2.0, 1.2), (4.5, 0.6))


def _system(M: int, N: int) -> CoupledSystem:
    return CoupledSystem(
        tatra815(TATRA_ASSUMED).assemble(), SineBasis(PAPER_PLATE, PAPER_FOUNDATION, M, N), 1.2
    )


@pytest.mark.parametrize("integrator", ["rk4", "rk4 generic", "modal", "scipy"])
def test_probe_deflections_are_the_basis_deflection_of_q(integrator: str) -> None:
    """The kernels' probe deflection equals the basis's own w(x_p, y_p) of the stored q (np.sin of the
    basis against the kernels' factors: 1e-12 of the peak), and the mid-slab column is unchanged by the
    probes (bit for bit)."""
    system = _system(3, 2)
    v = 110 / 3.6
    kw = {"dt_out": 1e-3, "store_q": True}
    if integrator == "scipy":
        raw = integrate_ivp(system, v, R0, 1e-3, store_q=True, probes=PROBES)
        bare = integrate_ivp(system, v, R0, 1e-3)
    elif integrator == "modal":
        raw = integrate_modal(system, v, R0, 2e-4, probes=PROBES, **kw)  # type: ignore[arg-type]
        bare = integrate_modal(system, v, R0, 2e-4, dt_out=1e-3)
    else:
        spec = integrator == "rk4"
        raw = integrate_rk4(system, v, R0, 1e-4, probes=PROBES, specialise=spec, **kw)  # type: ignore[arg-type]
        bare = integrate_rk4(system, v, R0, 1e-4, dt_out=1e-3, specialise=spec)
    assert raw.points == ("mid", "p1", "p2") and raw.q is not None
    q = raw.q.reshape(-1, 3, 2)
    for k, (x, y) in enumerate(PROBES, start=1):
        want = system.basis.deflection(q, np.full(raw.t.size, x), np.full(raw.t.size, y))
        peak = np.abs(want).max()
        assert peak > 1e-5
        np.testing.assert_allclose(raw.w[:, k], want, rtol=0, atol=1e-12 * peak)
    np.testing.assert_array_equal(raw.w_mid, bare.w_mid)
    assert raw.stats is not None and bare.stats is not None
    np.testing.assert_array_equal(raw.stats.P_max, bare.stats.P_max)


@pytest.mark.parametrize("integrate", [integrate_rk4, integrate_modal])
def test_every_extreme_is_that_of_every_step(integrate) -> None:  # type: ignore[no-untyped-def]
    """The statistics of a run that stores an observation every 1 ms hold, bit for bit, the extremes of
    the same run storing every step (mid-slab, probes, axle loads, under the wheels while on the slab,
    vehicle coordinates), with the time of each maximum; the stored 1 ms observations fall short at
    the probes (the sampling the issue measured as up to 1 % at 110 km/h)."""
    system = _system(5, 3)
    v = 110 / 3.6
    dec = integrate(system, v, R0, 1e-4, dt_out=1e-3, probes=PROBES)
    full = integrate(system, v, R0, 1e-4, probes=PROBES)
    st = dec.stats
    assert st is not None and full.w_wheel is not None
    np.testing.assert_array_equal(st.maximum("w"), full.w.max(axis=0))
    np.testing.assert_array_equal(st.minimum("w"), full.w.min(axis=0))
    np.testing.assert_array_equal(st.time_of_maximum("w"), full.t[np.argmax(full.w, axis=0)])
    np.testing.assert_array_equal(st.maximum("P"), full.P.max(axis=0))
    np.testing.assert_array_equal(st.minimum("r"), full.r.min(axis=0))
    on = full.schedule.on_slab[full.segment] != 0.0
    np.testing.assert_array_equal(st.maximum("wheel"), np.where(on, full.w_wheel, -np.inf).max(axis=0))
    short = 1.0 - dec.w.max(axis=0)[1:] / st.maximum("w")[1:]
    assert np.all(short >= 0.0) and np.any(short > 0.0)


def test_probes_without_stresses_build_no_stress_model(monkeypatch: pytest.MonkeyPatch) -> None:
    """Probe deflections alone: w_max_mm_p<i> from the kernel's statistics, no stress model, no stored
    states; the probe at the middle gives the mid-slab column exactly."""

    def refuse(*_: object) -> None:
        raise AssertionError("the stress model was built")

    monkeypatch.setattr(study, "system_stress_model", refuse)
    system = _system(3, 2)
    spec = StudySpec(speeds_kmh=(80.0,), probes=((3.0, 1.875), *PROBES), quasi_static=True)
    p = run_passage(system, spec, Variant("a", R0), 80.0)
    s = p.summary
    assert p.states is None and "sigma_max_MPa" not in s and "sigma_max_MPa_p1" not in s
    assert s["w_max_mm_p1"] == s["w_max_mm"]
    assert s["w_qs_max_mm_p1"] == s["w_qs_max_mm"] and s["daf_w_p1"] == s["daf_w"]
    assert p.w_points.shape == (p.t.size, 4) and p.points == ("mid", "p1", "p2", "p3")


def test_quasi_static_probe_values_are_the_static_response_there() -> None:
    """The quasi-static passage's probe deflection is the basis deflection there of the static modal
    response to its own loads (the integrators' loads and x-factors; 1e-12), and daf_w_p<i> is the
    dynamic probe maximum over it."""
    system = _system(3, 2)
    v = 60 / 3.6
    qs = quasi_static_passage(system, v, 1e-4, probes=PROBES)
    x = qs.schedule.positions(qs.t, system.vehicle.offsets)
    on = qs.schedule.on_slab[qs.segment]
    q = static_modal_response(system, qs.P * on, x).reshape(-1, 3, 2)
    for k, (xp, yp) in enumerate(PROBES, start=1):
        want = system.basis.deflection(q, np.full(qs.t.size, xp), np.full(qs.t.size, yp))
        np.testing.assert_allclose(qs.w[:, k], want, rtol=0, atol=1e-12 * np.abs(want).max())
    spec = StudySpec(speeds_kmh=(60.0,), probes=PROBES, quasi_static=True)
    s = run_passage(system, spec, Variant("a", R0), 60.0).summary
    for k in (1, 2):
        assert s[f"w_qs_max_mm_p{k}"] == pytest.approx(qs.w[:, k].max() * 1e3, rel=1e-15)
        assert s[f"daf_w_p{k}"] == pytest.approx(s[f"w_max_mm_p{k}"] / s[f"w_qs_max_mm_p{k}"], rel=1e-15)
