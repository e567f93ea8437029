"""The fast RK4 kernel against the straightforward loop, its statistics and decimated output."""

from dataclasses import replace

import numpy as np
import pytest

from conftest import PAPER_FOUNDATION, PAPER_PLATE, TATRA_ASSUMED
from pavedyn.coupling import CoupledSystem
from pavedyn.integrators import PassageStats, integrate_ivp, integrate_rk4, kernels
from pavedyn.integrators.arrays import slab_arrays, vehicle_arrays
from pavedyn.slab import SineBasis
from pavedyn.vehicles import tatra815

# The goldens below were printed with a = 3.3 m, the assumed preset's 3.295 m rounded (commits
# 97a5df6 and 4ef9759): the preset with that one value kept.
PARAMS = replace(TATRA_ASSUMED, a=3.3)
R0 = [-0.01, 0.003, 0.0, 0.0, 0.0]


def _system(M: int, N: int) -> CoupledSystem:
    return CoupledSystem(tatra815(PARAMS).assemble(), SineBasis(PAPER_PLATE, PAPER_FOUNDATION, M, N), 1.875)


@pytest.mark.parametrize("M, N", [(1, 1), (3, 2)])
def test_fast_kernel_equals_plain_loop(M: int, N: int) -> None:
    system = _system(M, N)
    v = 130 / 3.6
    raw = integrate_rk4(system, v, R0, 1e-4)
    sched = system.schedule(v)
    t, w, P, r = kernels.passage_rk4_plain(
        system.initial_state(R0), sched.breaks, np.ascontiguousarray(sched.on_slab), sched.steps(1e-4),
        v, vehicle_arrays(system), slab_arrays(system), *system.point_factors(), False,
    )  # fmt: skip
    w = w[:, 0]
    # Same grid and equations; the fast kernel rotates the x-factors instead of evaluating sin/cos
    # (re-synchronised every 256 steps): differences are round-off, ≤ 1e-12 of each quantity's scale.
    np.testing.assert_array_equal(raw.t, t)
    np.testing.assert_allclose(raw.P, P, rtol=0, atol=1e-12 * np.abs(P).max())
    np.testing.assert_allclose(raw.w_mid, w, rtol=0, atol=1e-12 * np.abs(w).max())
    np.testing.assert_allclose(raw.r, r, rtol=0, atol=1e-12 * np.abs(r).max())


def test_fast_kernel_matches_golden_of_previous_commit() -> None:
    # Summary values printed by the straightforward kernel of commit 97a5df6 (before this work),
    # 1×1 modes, variant a, 60 km/h, dt = 1e-4 s; agreement to round-off (1e-11 relative).
    raw = integrate_rk4(_system(1, 1), 60 / 3.6, R0, 1e-4, dt_out=1e-3)
    assert raw.stats is not None
    assert raw.stats.w_mid_max == pytest.approx(7.30174742027518e-05, rel=1e-11)
    np.testing.assert_allclose(
        raw.stats.P_max - raw.stats.P_min, [6877.24280753, 3180.47474014, 3180.34847717], rtol=1e-10
    )


def test_kernel_statistics_equal_those_of_the_full_observations() -> None:
    system = _system(2, 2)
    full = integrate_rk4(system, 80 / 3.6, R0, 1e-4)
    dec = integrate_rk4(system, 80 / 3.6, R0, 1e-4, dt_out=1e-3)
    assert full.w_wheel is not None
    ref = PassageStats.from_observations(
        full.t, full.w, full.P, full.w_wheel, full.r, full.segment, full.schedule.on_slab, full.stats.ref
    )
    for st in (full.stats, dec.stats):
        assert st is not None
        assert st.w_mid_max == ref.w_mid_max and st.w_mid_min == ref.w_mid_min
        np.testing.assert_array_equal(st.P_max, ref.P_max)
        np.testing.assert_array_equal(st.P_min, ref.P_min)
        # Same trapezoid sums accumulated in another order: round-off.
        np.testing.assert_allclose(st.P_mean, ref.P_mean, rtol=1e-12)
        np.testing.assert_allclose(st.P_std, ref.P_std, rtol=1e-9)
        assert st.w_mid_std == pytest.approx(ref.w_mid_std, rel=1e-9)
    # Decimated: every 10th step and both ends of every segment, values identical to the full run.
    assert dec.t.size < full.t.size / 5
    idx = np.searchsorted(full.t, dec.t)
    np.testing.assert_allclose(full.t[idx], dec.t, rtol=0, atol=1e-15)
    ends = np.flatnonzero(np.diff(dec.segment)) + 1
    np.testing.assert_array_equal(dec.t[ends], dec.t[ends - 1])


def test_ivp_path_still_agrees_and_has_stats() -> None:
    system = _system(1, 1)
    a = integrate_rk4(system, 100 / 3.6, R0, 1e-4, dt_out=5e-4)
    b = integrate_ivp(system, 100 / 3.6, R0, 1e-4)
    assert a.stats is not None and b.stats is not None
    # RK4 at 1e-4 s and RK45 at rtol 1e-8 agree far inside the 0.1 % on every summary value.
    assert a.stats.w_mid_max == pytest.approx(b.stats.w_mid_max, rel=1e-6)
    np.testing.assert_allclose(a.stats.P_max - a.stats.P_min, b.stats.P_max - b.stats.P_min, rtol=1e-6)


# Summary values (w_max, w_mean, w_std [m], ΔF3, ΔF4, ΔF5 [N]) printed by the kernel of commit 4ef9759,
# before the no-refcount pieces and the dense B (issue 5).
_GOLDEN_4EF9759 = {
    (1, 1, "a", 5.0): [
        7.26007110116011e-05,
        3.616135720632968e-05,
        2.1092229579131917e-05,
        6888.755964739601,
        3164.0277891549194,
        3164.0277891549194,
    ],
    (1, 1, "b", 60.0): [
        7.414200507178667e-05,
        3.6390839647596096e-05,
        2.1537293215285193e-05,
        6899.409011126354,
        3146.7034852454744,
        3146.322905444358,
    ],
    (1, 1, "a", 130.0): [
        7.493741304004541e-05,
        3.6682478909945296e-05,
        2.0744803253245223e-05,
        6823.821704968563,
        3023.0090924397227,
        3053.9552145254784,
    ],
    (3, 2, "b", 90.0): [
        8.668636049033979e-05,
        3.214859983516416e-05,
        2.643336978011366e-05,
        6915.838710041895,
        3185.725204763461,
        3192.589880571446,
    ],
}


@pytest.mark.parametrize("key", list(_GOLDEN_4EF9759))
def test_fast_kernel_summary_unchanged_since_4ef9759(key: tuple[int, int, str, float]) -> None:
    # The rewrites kept the arithmetic and its order: the 104 passages of the paper study (1×1 and
    # 3×2) came out bit-identical; asserted to 1e-12 relative, the bound issue 5 sets.
    M, N, variant, kmh = key
    r0 = R0 if variant == "a" else [0.01, -0.003, 0.0, 0.0, 0.0]
    st = integrate_rk4(_system(M, N), kmh / 3.6, r0, 1e-4, dt_out=1e-3).stats
    assert st is not None
    got = [st.w_mid_max, st.w_mid_mean, st.w_mid_std, *(st.P_max - st.P_min)]
    np.testing.assert_allclose(got, _GOLDEN_4EF9759[key], rtol=1e-12, atol=0)


def test_store_q_gives_the_modal_coordinates_of_every_observation() -> None:
    # q at each observation reproduces the stored mid-slab deflection through the mode shapes
    # (w = Σ X_m(lx/2)·Y_n(ly/2)·q_mn, the kernels' own sum: round-off), for RK4 and the modal
    # integrator; without store_q, q is None and nothing else changes.
    from pavedyn.integrators import integrate_modal

    system = _system(3, 2)
    Xmid, Ymid = system.mid_factors
    weights = np.outer(Xmid, Ymid).ravel()
    for integrate in (integrate_rk4, integrate_modal):
        plain = integrate(system, 90 / 3.6, R0, 1e-4, dt_out=1e-3)
        raw = integrate(system, 90 / 3.6, R0, 1e-4, dt_out=1e-3, store_q=True)
        assert plain.q is None and raw.q is not None
        assert raw.q.shape == (raw.t.size, 6)
        np.testing.assert_array_equal(raw.w_mid, plain.w_mid)
        np.testing.assert_allclose(raw.q @ weights, raw.w_mid, rtol=0, atol=1e-13 * np.abs(raw.w_mid).max())
