"""A passage's Python work around the kernel (issue 11, point 2; issue 15's throughput): the histories
resampled in one pass are numpy.interp's numbers, the state check judges every row of the kernels'
statistics by the same rule, and a system keeps its schedules per speed."""

import numpy as np
import pytest

from conftest import PAPER_FOUNDATION, PAPER_PLATE, TATRA
from pavedyn import coupling
from pavedyn.coupling import CoupledSystem
from pavedyn.errors import NumericalBlowUpError
from pavedyn.integrators import integrate_rk4
from pavedyn.integrators.kernels import STAT_MAX, STAT_MIN, STAT_T_MAX, STAT_T_MIN
from pavedyn.results import on_times, resample
from pavedyn.slab import SineBasis
from pavedyn.slab.deflection import peak_deflection
from pavedyn.study import COORDINATE_BOUND, LOAD_BOUND, Variant, _check_states
from pavedyn.vehicles import tatra815

R0 = (-0.01, 0.003, 0.0, 0.0, 0.0)
SPEED = 60 / 3.6


@pytest.fixture(scope="module")
def system() -> CoupledSystem:
    return CoupledSystem(tatra815(TATRA).assemble(), SineBasis(PAPER_PLATE, PAPER_FOUNDATION, 1, 1), 1.2)


@pytest.fixture(scope="module")
def raw(system: CoupledSystem):  # type: ignore[no-untyped-def]
    return integrate_rk4(system, SPEED, R0, 1e-4, dt_out=1e-3, store_q=True)


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def _by_interp(t: np.ndarray, tp: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(t, tp, y[:, j]) for j in range(y.shape[1])], axis=1)


def test_resample_is_numpy_interp_of_every_column_bit_for_bit(raw) -> None:  # type: ignore[no-untyped-def]
    """Each history of a passage (segment ends stored twice) against numpy.interp of its column."""
    h = resample(raw, 1e-3)
    assert h["t"][0] == 0.0 and h["t"][-1] <= raw.t[-1] and np.unique(raw.t).size < raw.t.size
    for name, y in (("w", raw.w), ("P", raw.P), ("r", raw.r), ("w_wheel", raw.w_wheel)):
        want = _by_interp(h["t"], raw.t, y)
        assert h[name].shape == want.shape
        assert np.array_equal(_bits(h[name]), _bits(want)), name


def test_on_times_is_numpy_interp_outside_at_repeated_times_and_on_non_finite_values() -> None:
    """Times before the first and after the last stored one, times stored twice (numpy.interp takes the
    right limit), and non-finite or huge values: the same doubles (and NaN where it gives NaN)."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        n = int(rng.integers(2, 30))
        tp = np.sort(rng.uniform(0.0, 1.0, n))
        tp[1::4] = tp[0::4][: tp[1::4].size]  # pairs of equal times
        tp = np.sort(tp)
        t = np.sort(np.concatenate([rng.uniform(-0.2, 1.2, 20), tp[:5]]))
        y = rng.normal(size=(n, 4)) * 1e3
        y[rng.random(y.shape) < 0.1] = rng.choice([np.nan, np.inf, -np.inf, 1.7e308, -0.0], 1)
        got, want = on_times(t, tp, y), _by_interp(t, tp, y)
        assert np.array_equal(np.isnan(got), np.isnan(want))
        fin = ~np.isnan(want)
        assert np.array_equal(_bits(got)[fin], _bits(want)[fin])


def _stats_with(raw, which: str, column: int, value: float, when: float):  # type: ignore[no-untyped-def]
    """``raw`` with the extreme ``column`` (STAT_MAX or STAT_MIN) of the first row of ``which`` set to
    ``value`` at time ``when`` [s]."""
    from dataclasses import replace

    st = raw.stats
    stat = st.stat.copy()
    row = st.rows(which).start
    stat[row, column], stat[row, {STAT_MAX: STAT_T_MAX, STAT_MIN: STAT_T_MIN}[column]] = value, when
    return replace(raw, stats=replace(st, stat=stat))


def test_check_states_refuses_each_kind_beyond_its_bound_and_names_the_earliest_time(system, raw) -> None:  # type: ignore[no-untyped-def]
    """The rule of study._check_states on the kernels' statistics: |deflection| at an observation point
    or under a wheel ≤ h, |wheel load| ≤ LOAD_BOUND vehicle weights, |coordinate| ≤ COORDINATE_BOUND;
    a value at its bound passes, one just beyond it (max or min) is refused at its time, a 1.7e308 N
    load too, a NaN extreme too; of two, the earlier time is named."""
    peak = peak_deflection(system.basis, raw.q)
    v = Variant("a", R0)
    _check_states(system, raw, peak, v, 60.0)  # the passage itself passes
    h, load = system.basis.plate.h, LOAD_BOUND * float(np.sum(system.vehicle.G))
    for which, bound in (("w", h), ("wheel", h), ("P", load), ("r", COORDINATE_BOUND)):
        for column, sign in ((STAT_MAX, 1.0), (STAT_MIN, -1.0)):
            _check_states(system, _stats_with(raw, which, column, sign * bound, 0.1), peak, v, 60.0)
            beyond = _stats_with(raw, which, column, sign * np.nextafter(bound, np.inf), 0.123)
            with pytest.raises(NumericalBlowUpError, match=r"t = 0\.123 s") as err:
                _check_states(system, beyond, peak, v, 60.0)
            assert err.value.time == 0.123
    huge = _stats_with(raw, "P", STAT_MAX, 1.7e308, 0.2)
    with pytest.raises(NumericalBlowUpError, match=r"t = 0\.2 s"):
        _check_states(system, huge, peak, v, 60.0)
    with pytest.raises(NumericalBlowUpError, match=r"t = 0\.3 s"):
        _check_states(system, _stats_with(raw, "r", STAT_MIN, np.nan, 0.3), peak, v, 60.0)
    both = _stats_with(_stats_with(raw, "w", STAT_MAX, 2 * h, 0.4), "r", STAT_MAX, 2.0, 0.35)
    with pytest.raises(NumericalBlowUpError, match=r"t = 0\.35 s"):
        _check_states(system, both, peak, v, 60.0)
    # A row never observed (NaN time: a wheel never on the slab) is not judged.
    _check_states(system, _stats_with(raw, "wheel", STAT_MAX, -np.inf, np.nan), peak, v, 60.0)


def test_a_system_keeps_its_schedule_per_speed(system) -> None:  # type: ignore[no-untyped-def]
    """The same schedule object at the same speed, equal to one made afresh; at most SCHEDULES_KEPT
    speeds kept, the least recently asked for dropped first."""
    from dataclasses import replace

    fresh = replace(system)  # a copy starts without the system's kept schedules
    a = fresh.schedule(SPEED)
    assert fresh.schedule(SPEED) is a and fresh.schedule(2 * SPEED) is not a
    made = coupling.schedule(
        fresh.vehicle.offsets, fresh.path_length, SPEED, fresh.x0,
        approach=fresh.approach, exit=fresh.exit, loaded=fresh.loaded, marks=fresh.joint_marks,
    )  # fmt: skip
    assert np.array_equal(a.breaks, made.breaks) and np.array_equal(a.on_slab, made.on_slab)
    for k in range(coupling.SCHEDULES_KEPT + 5):
        fresh.schedule(SPEED + 0.01 * (k + 1))
        if k == 0:
            assert fresh.schedule(SPEED) is a  # asked for again: kept the longest
    assert len(fresh.__dict__["schedules"]) == coupling.SCHEDULES_KEPT
    assert fresh.schedule(SPEED) is not a  # dropped, made again


def test_a_passage_without_histories_has_the_same_summary_and_no_samples(system) -> None:  # type: ignore[no-untyped-def]
    """run_passage(histories=False), a sweep's passage without --histories: the summary of the passage
    with histories, value for value and in the same order, and histories of no sample."""
    from pavedyn.study import StudySpec, run_passage

    spec = StudySpec(speeds_kmh=(60.0,), probes=((1.5, 1.2),))
    full = run_passage(system, spec, Variant("a", R0), 60.0)
    bare = run_passage(system, spec, Variant("a", R0), 60.0, histories=False)
    assert list(bare.summary) == list(full.summary)
    assert all(
        np.array_equal(_bits(np.float64(bare.summary[k])), _bits(np.float64(v)))
        for k, v in full.summary.items()
    )
    assert full.t.size > 100 and bare.t.size == 0
    assert bare.F.shape == (0, 3) and bare.r.shape == (0, 5) and bare.w_points.shape == (0, 2)
    assert bare.w_wheel.shape == (0, 3) and bare.w_mid.shape == (0,) and bare.x_front.shape == (0,)


def test_one_mode_peak_deflection_is_the_brute_force_one_and_its_bound_matmuls(system, raw) -> None:  # type: ignore[no-untyped-def]
    """With the paper's one mode the bound Σ|q_k|·max|φ_k| is one product: the same doubles as the
    matrix product it replaces, and the peak that of every state evaluated on the grid."""
    from pavedyn.slab.deflection import _on_grid, _shape_maxima, slab_grid

    basis = system.basis
    peak = peak_deflection(basis, raw.q)
    c = _shape_maxima(basis, None)
    assert c.size == 1
    assert np.array_equal(_bits(peak.bound), _bits((np.abs(raw.q) @ c).max()))
    xg, yg = slab_grid(basis)
    every = _on_grid(basis, raw.q, xg, yg)
    assert peak.w == every.max() and peak.index == int(np.argmax(every.max(axis=1)))
