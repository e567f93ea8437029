"""The summary of a passage (issue 10, points 2 and 10): the columns ``summarise`` writes, computed by
hand from hand-made observations; the deflection under the wheels and over the slab; stresses and every
published value from the one integration that made the summary."""

import numpy as np
import pytest

from conftest import PAPER_FOUNDATION, PAPER_PLATE, TATRA_ASSUMED
from pavedyn.coupling import CoupledSystem, Schedule
from pavedyn.errors import NumericalBlowUpError
from pavedyn.integrators import PassageStats, RawPassage, integrate_ivp, integrate_modal, integrate_rk4
from pavedyn.integrators.stability import check_rk4_step
from pavedyn.results import summarise
from pavedyn.slab import SineBasis
from pavedyn.slab.deflection import peak_deflection
from pavedyn.slab.stress import search_grid
from pavedyn.study import StudySpec, Variant, run_passage
from pavedyn.vehicles import tatra815

R0 = [-0.01, 0.003, 0.0, 0.0, 0.0]
Y_TRACK = 1.2


def _system(M: int, N: int) -> CoupledSystem:
    return CoupledSystem(
        tatra815(TATRA_ASSUMED).assemble(), SineBasis(PAPER_PLATE, PAPER_FOUNDATION, M, N), Y_TRACK
    )


def _hand_made(G: np.ndarray) -> RawPassage:
    """Two segments, [0, 1] s (axle 1 on the slab, axle 2 not) and [1, 3] s (both on), observed at
    0, 0.5, 1 and 1, 2, 3 s (the break twice: its left and right limit); statistics accumulated from
    them as the kernels accumulate every step."""
    sched = Schedule(speed=10.0, breaks=np.array([0.0, 1.0, 3.0]), on_slab=np.array([[1.0, 0.0], [1.0, 1.0]]))
    kN = 1e3
    P = kN * np.array([[10, 5], [30, 5], [20, 5], [20, 5], [50, 15], [10, 25]], dtype=float)
    w_mid = 1e-4 * np.array([0.0, 1.0, 2.0, 2.0, 3.0, -0.1])
    # Axle 2's 9e-4 m lies in the segment where it is off the slab: it must not count.
    w_wheel = 1e-4 * np.array([[0.0, 9.0], [1.0, 9.0], [1.5, 9.0], [1.5, 1.0], [2.5, 2.8], [0.5, 2.0]])
    t = np.array([0.0, 0.5, 1.0, 1.0, 2.0, 3.0])
    segment = np.array([0, 0, 0, 1, 1, 1])
    r = np.zeros((6, 1))
    ref = np.concatenate([[0.0], G, [0.0, 0.0, 0.0]])
    stats = PassageStats.from_observations(t, w_mid[:, None], P, w_wheel, r, segment, sched.on_slab, ref)
    return RawPassage(
        t=t, w=w_mid[:, None], P=P, r=r, segment=segment, schedule=sched, stats=stats, w_wheel=w_wheel
    )


def test_summary_of_hand_made_observations() -> None:
    """Every column from the observations by hand. Trapezoid weights: 0.25, 0.5, 0.25 s in the first
    segment, 0.5, 1, 0.5 s in the second, 3 s in all. Axle 1: ⟨P⟩ = 87.5/3 kN, ⟨P²⟩ = 3325/3 kN², so
    var = (9975 − 7656.25)/9 = 2318.75/9 kN²; axle 2: ⟨P⟩ = 35/3 kN, ⟨P²⟩ = 575/3 kN², var = 500/9 kN²."""
    G = np.array([20e3, 12.5e3])
    s = summarise(_hand_made(G), G, (3, 7))
    std1, std2 = np.sqrt(2318.75) / 3.0, np.sqrt(500.0) / 3.0
    want = {
        "w_max_mm": 0.3,
        "dF3_kN": 40.0,
        "dF7_kN": 20.0,
        "t_w_max_s": 2.0,
        "w_min_mm": -0.01,
        "w_wheel_max_mm": 0.28,
        "Fmax3_kN": -10.0,
        "Fmin3_kN": -50.0,
        "P_peak3_kN": 50.0,
        "P_peak3_G": 2.5,
        "stdF3_kN": std1,
        "dlc3": std1 / 20.0,
        "Fmax7_kN": -5.0,
        "Fmin7_kN": -25.0,
        "P_peak7_kN": 25.0,
        "P_peak7_G": 2.0,
        "stdF7_kN": std2,
        "dlc7": std2 / 12.5,
        "duration_s": 3.0,
        "steps": 4.0,
        "liftoff_s3": 0.0,  # hand-made observations count no lift-off (stats.liftoff is None)
        "liftoffs3": 0.0,
        "liftoff_s7": 0.0,
        "liftoffs7": 0.0,
    }
    assert list(s) == list(want)
    for key, value in want.items():
        assert s[key] == pytest.approx(value, rel=1e-12, abs=1e-15), key


def _spec(integrator: str = "rk4", dt: float = 1e-4, **kw: object) -> StudySpec:
    return StudySpec(speeds_kmh=(80.0,), integrator=integrator, dt=dt, **kw)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "integrate, dt, specialise",
    [(integrate_rk4, 1e-4, True), (integrate_rk4, 1e-4, False), (integrate_modal, 2e-4, True)],
)
def test_modal_states_every_output_dt_are_those_of_a_decimated_run(integrate, dt, specialise) -> None:  # type: ignore[no-untyped-def]
    """One integration with observations at every step and q every 1 ms holds, bit for bit, what a run
    decimated to 1 ms holds (the second integration the stresses used to come from)."""
    system = _system(3, 2)
    one = integrate(system, 80 / 3.6, R0, dt, store_q=True, q_dt_out=1e-3, specialise=specialise)
    dec = integrate(system, 80 / 3.6, R0, dt, dt_out=1e-3, store_q=True, specialise=specialise)
    sub = one.at_q()
    for attr in ("t", "w_mid", "P", "r", "segment", "q", "w_wheel"):
        np.testing.assert_array_equal(getattr(sub, attr), getattr(dec, attr), err_msg=attr)
    every = integrate(system, 80 / 3.6, R0, dt, specialise=specialise)
    for attr in ("t", "w_mid", "P", "r", "w_wheel"):
        np.testing.assert_array_equal(getattr(one, attr), getattr(every, attr), err_msg=attr)


@pytest.mark.parametrize("integrator", ["rk4", "rk4 generic", "modal", "scipy"])
def test_deflection_under_the_wheels_is_the_basis_deflection_there(integrator: str) -> None:
    """The kernels' w_wheel equals the basis's own w(x_j, y_track) from the stored q (np.sin instead of
    the kernels' rotated factors; 1e-12 of the peak), and 0 off the slab."""
    system = _system(3, 2)
    v = 80 / 3.6
    if integrator == "scipy":
        raw = integrate_ivp(system, v, R0, 1e-3, store_q=True)
    elif integrator == "modal":
        raw = integrate_modal(system, v, R0, 2e-4, dt_out=1e-3, store_q=True)
    else:
        raw = integrate_rk4(system, v, R0, 1e-4, dt_out=1e-3, store_q=True, specialise=integrator == "rk4")
    assert raw.q is not None and raw.w_wheel is not None
    np.testing.assert_array_equal(raw.q_index, np.arange(raw.t.size))
    x = raw.schedule.positions(raw.t, system.vehicle.offsets)
    on = raw.schedule.on_slab[raw.segment] != 0.0
    basis = system.basis
    q, y = raw.q.reshape(-1, 3, 2), np.full(raw.t.size, Y_TRACK)
    want = np.stack([basis.deflection(q, x[:, j], y) for j in range(x.shape[1])], axis=1)
    peak = np.abs(want).max()
    assert peak > 1e-5
    np.testing.assert_allclose(raw.w_wheel[on], want[on], rtol=0, atol=1e-12 * peak)
    np.testing.assert_array_equal(raw.w_wheel[~on], 0.0)


def test_slab_peak_is_the_brute_force_maximum_over_the_grid() -> None:
    """The pruned search (states in descending order of their bound) returns the maximum over every
    state and every grid point of the basis's pointwise deflection."""
    system = _system(5, 3)
    raw = integrate_rk4(system, 60 / 3.6, R0, 1e-4, dt_out=1e-3, store_q=True)
    peak = peak_deflection(system.basis, raw.q)
    xg, yg = search_grid(PAPER_PLATE, (5, 3))
    X, Y = np.meshgrid(xg, yg, indexing="ij")
    W = system.basis.deflection(raw.q.reshape(-1, 5, 3)[:, None, None], X, Y)  # (n_t, nx, ny)
    k = np.unravel_index(int(np.argmax(W)), W.shape)
    assert peak.w == pytest.approx(W[k], rel=1e-12)
    assert (peak.index, peak.x, peak.y) == (k[0], xg[k[1]], yg[k[2]])
    assert np.abs(W).max() <= peak.bound < 10.0 * np.abs(W).max()


def test_slab_and_wheel_columns_of_a_passage() -> None:
    """One sine term: the slab's peak is at its middle, so w_slab_max equals the mid-slab maximum over
    the output instants (every 1 ms), itself within the step-vs-1 ms sampling of w_max; the wheels never
    stand at the middle with the peak deflection, so w_wheel_max < w_max. Several terms: the slab's peak
    is at least the mid-slab one on the same instants. P_peak is the largest load, −Fmin."""
    system = _system(1, 1)
    p = run_passage(system, _spec(), Variant("a", tuple(R0)), 80.0)
    s = p.summary
    raw = integrate_rk4(system, 80 / 3.6, R0, 1e-4, dt_out=1e-3)
    assert s["w_slab_max_mm"] == pytest.approx(raw.w_mid.max() * 1e3, rel=1e-12)
    assert s["w_slab_max_mm"] <= s["w_max_mm"] < 1.01 * s["w_slab_max_mm"]
    assert 0.5 * s["w_max_mm"] < s["w_wheel_max_mm"] < s["w_max_mm"]
    for j, G in zip((3, 4, 5), system.vehicle.G, strict=True):
        assert s[f"P_peak{j}_kN"] == -s[f"Fmin{j}_kN"]
        assert s[f"P_peak{j}_G"] == pytest.approx(s[f"P_peak{j}_kN"] * 1e3 / G, rel=1e-15)
        assert s[f"P_peak{j}_G"] > 1.0  # variant a's springs start compressed: the loads oscillate
    system = _system(5, 3)
    s = run_passage(system, _spec(), Variant("a", tuple(R0)), 80.0).summary
    raw = integrate_rk4(system, 80 / 3.6, R0, 1e-4, dt_out=1e-3)
    assert s["w_slab_max_mm"] >= raw.w_mid.max() * 1e3


def test_scipy_stresses_come_from_the_scipy_solution() -> None:
    """Issue 10, point 2: on a grid of 10 ms (valid for scipy, more than twice RK4's stability limit) the
    stresses came from a second, RK4 integration at that step and read 4.7e38 MPa. From the solve_ivp
    states themselves they agree with RK4 at 0.1 ms within the sampling of the peak (10 ms against 1 ms:
    measured 0.5 %)."""
    from pavedyn.stresses import StressOptions

    system = _system(3, 2)
    assert 1e-2 > 2.0 * check_rk4_step(system, 1e-4)
    opts = StressOptions()
    ivp = run_passage(system, _spec("scipy", 1e-2, stresses=opts), Variant("a", tuple(R0)), 80.0).summary
    rk4 = run_passage(system, _spec("rk4", 1e-4, stresses=opts), Variant("a", tuple(R0)), 80.0).summary
    assert ivp["sigma_max_MPa"] == pytest.approx(rk4["sigma_max_MPa"], rel=0.02)


def test_a_diverged_but_finite_integration_is_refused() -> None:
    """RK4 at 1.2 times its stability limit (run_passage skips the study's step check): the state grows
    to 1e33 m, still finite, so a finiteness check alone publishes it; the bounds refuse it."""
    system = _system(1, 1)
    dt = 1.2 * check_rk4_step(system, 1e-4)
    raw = integrate_rk4(system, 80 / 3.6, R0, dt)
    assert raw.failed_at is None and np.all(np.isfinite(raw.w_mid)) and raw.w_mid.max() > 1.0
    with pytest.raises(NumericalBlowUpError, match="unphysical"):
        run_passage(system, _spec("rk4", dt), Variant("a", tuple(R0)), 80.0)
    # The same passage at a stable step passes the bounds.
    run_passage(system, _spec("rk4", 0.9 * dt / 1.2), Variant("a", tuple(R0)), 80.0)


@pytest.mark.parametrize("edges", ["simply_supported", "free"])
def test_deflection_grid_is_the_pointwise_deflection(edges: str) -> None:
    """The separable grid evaluation that the slab's peak uses equals the pointwise one, for a batch."""
    from pavedyn.slab.protocol import make_basis

    basis = make_basis(PAPER_PLATE, PAPER_FOUNDATION, (4, 3), edges)
    q = np.random.default_rng(1).standard_normal((5, basis.n_modes))
    xg, yg = np.linspace(0.0, PAPER_PLATE.lx, 7), np.linspace(0.0, PAPER_PLATE.ly, 6)
    X, Y = np.meshgrid(xg, yg, indexing="ij")
    want = np.stack(
        [basis.deflection(q[k] if edges == "free" else q[k].reshape(4, 3), X, Y) for k in range(5)]
    )
    np.testing.assert_allclose(basis.deflection_grid(q, xg, yg), want, rtol=1e-12, atol=1e-12)
