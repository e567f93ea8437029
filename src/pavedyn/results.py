"""Results of passages and studies: summary values, decimated time histories, tables.

Conventions at this edge (docs/model.md#outputs-and-signs): deflection downwards positive, in mm; contact
forces F_j with the paper's sign (compression negative), in kN; wheel loads P_j = −F_j, downwards positive.
Every summary column is documented once, in ``docs/case-files.md`` ("Columns of summary.csv").

With stresses or ``[output] modal_states`` a passage keeps its stored states (:class:`PassageStates`),
from which :meth:`StudyResult.field` gives the deflection or bottom-fibre stress over the slab at an
instant and :meth:`StudyResult.peak_stress_map` the largest bottom-fibre stress at every point.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import accumulate, pairwise
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr

    from pavedyn.coupling import Schedule
    from pavedyn.fields import PassageStates, RoadGrid
    from pavedyn.integrators.passage import RawPassage
    from pavedyn.road_outputs import RoadPassage
    from pavedyn.slab.protocol import ModalBasis
    from pavedyn.stresses import RoadStressModel, StressModel


def summarise(raw: RawPassage, G: NDArray[np.float64], axle_ids: Sequence[int]) -> dict[str, float]:
    """Summary values of one passage from its statistics (:class:`~pavedyn.integrators.PassageStats`,
    extremes and averages over every integration step, whatever was stored); names, units and
    definitions in ``docs/case-files.md``. The probes' ``w_max_mm_p<i>`` are added by the study, beside
    their stresses."""
    st = raw.stats
    if st is None:
        raise ValueError("summarise needs the passage's statistics (a passage that did not fail)")
    # Python floats (the same doubles) for the per-axle arithmetic: numpy's scalars cost more than it.
    P_max, P_min = st.maximum("P").tolist(), st.minimum("P").tolist()
    std = st.std("P").tolist()
    wheel = st.maximum("wheel")
    loads = [float(g) for g in G]
    air, count = st.airborne_s.tolist(), st.liftoffs.tolist()
    from pavedyn.integrators import kernels as k  # loaded with the passage that made ``raw``

    mid = st.stat[0]  # the first observation point: mid-slab
    out: dict[str, float] = {"w_max_mm": float(mid[k.STAT_MAX] * 1e3)}
    for j, axle in enumerate(axle_ids):
        out[f"dF{axle}_kN"] = ((-P_min[j]) - (-P_max[j])) * 1e-3
    out["t_w_max_s"] = float(mid[k.STAT_T_MAX])
    out["w_min_mm"] = float(mid[k.STAT_MIN] * 1e3)
    out["w_wheel_max_mm"] = float(wheel.max() * 1e3) if np.isfinite(wheel).any() else float("nan")
    for j, axle in enumerate(axle_ids):
        peak, g = P_max[j], loads[j]
        out[f"Fmax{axle}_kN"] = (-P_min[j]) * 1e-3
        out[f"Fmin{axle}_kN"] = (-P_max[j]) * 1e-3
        out[f"P_peak{axle}_kN"] = peak * 1e-3
        out[f"P_peak{axle}_G"] = peak / g if g != 0 else float("nan")
        out[f"stdF{axle}_kN"] = std[j] * 1e-3
        out[f"dlc{axle}"] = std[j] / g if g != 0 else float("nan")
    out["duration_s"] = float(st.duration)
    out["steps"] = float(st.steps)
    for j, axle in enumerate(axle_ids):
        out[f"liftoff_s{axle}"] = float(air[j])
        out[f"liftoffs{axle}"] = float(count[j])
    return out


SEED_STATISTICS = ("mean", "std", "p95")
"""The statistics across seeds of :func:`seed_statistics`, as the suffixes of its columns."""


def seed_statistics(summary: pd.DataFrame, axle_ids: Sequence[int]) -> pd.DataFrame:
    """Per (variant, speed), across the seeds of a study over seeds: the mean, the sample standard
    deviation (n − 1 in the denominator; NaN for one seed) and the 95th percentile (numpy's default,
    linear interpolation between order statistics, ``numpy.percentile(…, 95)``) of ``w_max_mm``, each
    axle's ``dF<j>_kN`` and its dynamic load coefficient ``dlc<j>``; columns ``variant, speed_kmh,
    n_seeds`` then ``<column>_mean``, ``<column>_std``, ``<column>_p95`` for each. ``summary`` is
    :meth:`StudyResult.summary` (a ``seed`` column, one row per seed)."""
    import pandas as pd

    columns = ["w_max_mm", *(f"dF{a}_kN" for a in axle_ids), *(f"dlc{a}" for a in axle_ids)]
    rows = []
    for (variant, speed), group in summary.groupby(["variant", "speed_kmh"], sort=False):
        row: dict[str, Any] = {"variant": variant, "speed_kmh": speed, "n_seeds": len(group)}
        for c in columns:
            values = group[c].to_numpy(dtype=float)
            row[f"{c}_mean"] = float(np.mean(values))
            row[f"{c}_std"] = float(np.std(values, ddof=1)) if values.size > 1 else float("nan")
            row[f"{c}_p95"] = float(np.percentile(values, 95))
        rows.append(row)
    return pd.DataFrame(rows)


def n_output_samples(duration: float, output_dt: float) -> int:
    """Points of the output grid k·``output_dt`` [s] within a passage of ``duration`` [s], both ends in."""
    return int(np.floor(duration / output_dt + 1e-9)) + 1


def resample(raw: RawPassage, output_dt: float) -> dict[str, NDArray[np.float64]]:
    """Time histories on the output grid t_k = k·``output_dt`` [s], 0 ≤ t_k ≤ the passage's end, by
    linear interpolation between the stored observations (every ``output_dt`` and the segment ends):
    ``t``, ``w`` (the observation points), ``P``, ``r`` and ``w_wheel``. Extremes are never taken from
    these (they come from every step, :func:`summarise`)."""
    n = n_output_samples(float(raw.t[-1]), output_dt)
    t = np.arange(n, dtype=np.float64) * output_dt
    wheel = raw.w_wheel if raw.w_wheel is not None else np.zeros_like(raw.P)
    parts = (raw.w, raw.P, raw.r, wheel)
    # Every column into one array (k, n), split after into views (n, k) of it.
    every = _columns_on_times(t, raw.t, [y[:, j] for y in parts for j in range(y.shape[1])])
    ends = list(accumulate((y.shape[1] for y in parts), initial=0))
    w, P, r, w_wheel = (every[a:b].T for a, b in pairwise(ends))
    return {"t": t, "w": w, "P": P, "r": r, "w_wheel": w_wheel}


def on_times(t: NDArray[np.float64], tp: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Observations y (n_p,) or (n_p, k) at times tp, linearly interpolated to the times t."""
    if y.ndim == 1:
        return np.interp(t, tp, y)
    return _columns_on_times(t, tp, [y[:, j] for j in range(y.shape[1])]).T


def _columns_on_times(
    t: NDArray[np.float64], tp: NDArray[np.float64], columns: Sequence[NDArray[np.float64]]
) -> NDArray[np.float64]:
    """Each of ``columns`` (n_p,), observed at times tp, interpolated to the times t by ``numpy.interp``,
    as the rows of one array (k, n_t): each written whole, where writing into a column of (n_t, k) is
    strided. Measured on ``paper``'s passages (2026-12-15): 10 % faster than into columns; one search of
    t in tp shared by every column then vectorised, or the columns copied contiguous first, were slower
    (15–25 %)."""
    out = np.empty((len(columns), t.size))
    for k, column in enumerate(columns):
        out[k] = np.interp(t, tp, column)
    return out


def on_slab_intervals(schedule: Schedule) -> NDArray[np.float64]:
    """When each axle's load acts on the slab, from the passage's schedule: (entry, exit) [s] per axle,
    shape (n_axles, 2), NaN for an axle that never gets on (with a contact patch: from the patch's front
    edge reaching the slab to its rear edge leaving it)."""
    on = schedule.on_slab > 0.0
    out = np.full((on.shape[1], 2), np.nan)
    for j in range(on.shape[1]):
        segments = np.flatnonzero(on[:, j])
        if segments.size:
            out[j] = schedule.breaks[segments[0]], schedule.breaks[segments[-1] + 1]
    return out


@dataclass(frozen=True)
class PassageResult:
    """One passage: summary values and its time history on the output grid (:func:`resample`).

    Attributes:
        variant: name of the vehicle's initial state.
        speed_kmh: speed [km/h].
        summary: summary values (see the module's docstring for names and units).
        t: output times [s], k·output_dt.
        x_front: position of the first axle [m].
        w_mid: mid-slab deflection [m], downwards positive.
        F: contact forces [N], compression negative, shape (n_t, n_axles).
        r: vehicle coordinates, shape (n_t, n_dof).
        states: the stored modal states of the passage, with loads, positions and probe histories
            (:class:`~pavedyn.fields.PassageStates`), kept with stresses or ``modal_states``; else None.
            They take n_s × n_modes × 8 bytes (twice that with stresses), n_s ≈ duration/output_dt.
        on_slab_s: (entry, exit) instants [s] of each axle, shape (n_axles, 2) (:func:`on_slab_intervals`).
        w_points: deflection [m] at each observation point, shape (n_t, n_points): the middle of the
            slab (``w_mid``), then each probe; ``points`` names them (``"mid"``, ``"p1"``, …).
        w_wheel: deflection [m] under each wheel (contact point), 0 off the slab, shape (n_t, n_axles).
        road: over a road of slabs, the static LTE of each joint and the space–time map
            (:class:`~pavedyn.road_outputs.RoadPassage`); None on one slab.
        seed: in a study over seeds (``[study] seeds``), the seed of the profile's realisation the
            passage rode; else None.
    """

    variant: str
    speed_kmh: float
    summary: dict[str, float]
    t: NDArray[np.float64]
    x_front: NDArray[np.float64]
    w_mid: NDArray[np.float64]
    F: NDArray[np.float64]
    r: NDArray[np.float64]
    states: PassageStates | None = field(default=None, repr=False)
    on_slab_s: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 2)))
    w_points: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 1)), repr=False)
    points: tuple[str, ...] = ("mid",)
    w_wheel: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 0)), repr=False)
    road: RoadPassage | None = field(default=None, repr=False)
    seed: int | None = None

    @classmethod
    def from_raw(
        cls,
        raw: RawPassage,
        *,
        variant: str,
        speed_kmh: float,
        G: NDArray[np.float64],
        axle_ids: Sequence[int],
        output_dt: float,
        histories: bool = True,
    ) -> PassageResult:
        """The passage's summary (:func:`summarise`) and, with ``histories``, its time histories on the
        output grid (:func:`resample`); without, every history is empty (no sample): what a sweep
        without time histories keeps, which saves resampling them (about a tenth of the kernel's time)."""
        if histories:
            h = resample(raw, output_dt)
        else:
            n_axles, n_dof = raw.P.shape[1], raw.r.shape[1]
            h = {"t": np.empty(0), "w": np.empty((0, raw.w.shape[1])), "P": np.empty((0, n_axles))}
            h |= {"r": np.empty((0, n_dof)), "w_wheel": np.empty((0, n_axles))}
        t = h["t"]
        return cls(
            variant=variant,
            speed_kmh=float(speed_kmh),
            summary=summarise(raw, G, axle_ids),
            t=t,
            x_front=raw.schedule.x0 + t * raw.schedule.speed,
            w_mid=h["w"][:, 0],
            F=-h["P"],
            r=h["r"],
            on_slab_s=on_slab_intervals(raw.schedule),
            w_points=h["w"],
            points=raw.points,
            w_wheel=h["w_wheel"],
        )


@dataclass(frozen=True)
class StudyResult:
    """Passages over speeds × variants, with labels.

    Attributes:
        passages: ordered by variant (in the case's order), then speed.
        axle_ids: ids of the vehicle's axles.
        dof_names: names of the vehicle's coordinates.
        G: static axle loads [N].
        attrs: metadata (case name, integrator, time step, …) carried into exported data.
        basis: the slab's modal basis (the fields' modal sums, the modes' labels); None if unknown.
        stress_model: the stress model of the passages (:func:`pavedyn.stresses.stress_model`; over a
            road of slabs :func:`pavedyn.stresses.road_stress_model`), None without stresses.
        modal_states: the modal states q go into :meth:`to_xarray` (``[output] modal_states``).
        w_static_max_mm: the largest mid-slab deflection of the quasi-static passage [mm] (inertia
            ignored; the same at every speed): the figures' static reference; None if unknown.
        probes: the probe points (x, y) [m] observed in every passage (``PassageResult.w_points``).
    """

    passages: tuple[PassageResult, ...]
    axle_ids: tuple[int, ...]
    dof_names: tuple[str, ...]
    G: tuple[float, ...]
    attrs: dict[str, Any] = field(default_factory=dict)
    basis: ModalBasis | None = field(default=None, repr=False)
    stress_model: StressModel | RoadStressModel | None = field(default=None, repr=False)
    modal_states: bool = False
    w_static_max_mm: float | None = None
    probes: tuple[tuple[float, float], ...] = ()

    @property
    def variants(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(p.variant for p in self.passages))

    @property
    def speeds_kmh(self) -> tuple[float, ...]:
        return tuple(dict.fromkeys(p.speed_kmh for p in self.passages))

    @property
    def seeds(self) -> tuple[int, ...]:
        """The seeds of a study over seeds (``[study] seeds``), in order; () for any other study."""
        return tuple(dict.fromkeys(p.seed for p in self.passages if p.seed is not None))

    def passage(self, variant: str, speed_kmh: float, seed: int | None = None) -> PassageResult:
        """The passage of ``variant`` at ``speed_kmh``; in a study over seeds, on ``seed`` (default: the
        first seed)."""
        seed = seed if seed is not None or not self.seeds else self.seeds[0]
        for p in self.passages:
            if p.variant == variant and np.isclose(p.speed_kmh, speed_kmh) and p.seed == seed:
                return p
        on = "" if seed is None else f" on seed {seed}"
        raise KeyError(f"no passage for variant {variant!r} at {speed_kmh!r} km/h{on}")

    def summary(self) -> pd.DataFrame:
        """One row per (variant, speed), ordered by variant then speed; in a study over seeds one row per
        (variant, speed, seed), with the column ``seed`` after ``speed_kmh``."""
        import pandas as pd

        seeded = bool(self.seeds)
        rows: list[dict[str, Any]] = []
        for p in self.passages:
            keys: dict[str, Any] = {"variant": p.variant, "speed_kmh": p.speed_kmh}
            rows.append(keys | ({"seed": p.seed} if seeded else {}) | p.summary)
        return pd.DataFrame(rows)

    def summary_stats(self) -> pd.DataFrame:
        """Statistics across seeds of a study over seeds (:func:`seed_statistics` of :meth:`summary`)."""
        return seed_statistics(self.summary(), self.axle_ids)

    def to_xarray(self) -> xr.Dataset:
        """Time histories as one dataset over (variant, speed_kmh, time): the output grid k·output_dt
        shared by every passage, each padded with NaN after its end. Units are attributes. The
        observation points are named variables: ``w_mid`` (the middle of the slab), ``w_wheel`` (under
        each wheel, over ``axle``) and, with probes, ``w_probe`` (over ``probe``).

        With probes: ``w_probe`` [m], the deflection at each probe (observed in the kernels as
        ``w_mid`` is), and with stresses ``sigma_probe`` [Pa], the largest principal bottom-fibre
        stress σ1 there (tension positive), over (…, time, probe), with coordinates ``probe_x``,
        ``probe_y`` [m]. With ``modal_states``: ``q`` [m] over (…, time, mode), with coordinates
        ``omega`` [rad/s] and, for the sine basis, ``mode_m``, ``mode_n`` (the sine terms' half-waves
        along x and y, from 1). Every history comes from the observations stored every output_dt and
        at the segment ends, linearly interpolated to the output grid.
        """
        import xarray as xr

        if self.seeds:  # one dataset per seed, stacked over a dimension "seed" after speed_kmh
            from dataclasses import replace

            import pandas as pd

            parts = [
                replace(
                    self, passages=tuple(replace(p, seed=None) for p in self.passages if p.seed == s)
                ).to_xarray()
                for s in self.seeds
            ]
            shared = ("G", "x_front")  # the same on every seed
            per_seed = [str(v) for v in parts[0].data_vars if v not in shared]
            stacked = xr.concat(parts, dim=pd.Index(list(self.seeds), name="seed"), data_vars=per_seed)
            order = ("variant", "speed_kmh", "seed")
            return stacked.transpose(*order, ...)
        variants, speeds = self.variants, self.speeds_kmh
        longest = max(self.passages, key=lambda p: p.t.size)
        n = longest.t.size
        shape = (len(variants), len(speeds), n)
        x = np.full(shape, np.nan)
        w = np.full(shape, np.nan)
        F = np.full((*shape, len(self.axle_ids)), np.nan)
        wheel = np.full_like(F, np.nan)
        r = np.full((*shape, len(self.dof_names)), np.nan)
        for p in self.passages:
            i, k, m = variants.index(p.variant), speeds.index(p.speed_kmh), p.t.size
            x[i, k, :m], w[i, k, :m] = p.x_front, p.w_mid
            F[i, k, :m], r[i, k, :m] = p.F, p.r
            if p.w_wheel.shape == (m, F.shape[-1]):
                wheel[i, k, :m] = p.w_wheel
        dims = ("variant", "speed_kmh", "time")
        ds = xr.Dataset(
            {
                "x_front": (dims, x, {"units": "m", "long_name": "position of the first axle"}),
                "w_mid": (
                    dims,
                    w,
                    {"units": "m", "long_name": "deflection at the middle of the slab, downwards positive"},
                ),
                "F": (
                    (*dims, "axle"),
                    F,
                    {"units": "N", "long_name": "contact force, compression negative"},
                ),
                "w_wheel": (
                    (*dims, "axle"),
                    wheel,
                    {
                        "units": "m",
                        "long_name": "deflection under each wheel (contact point), downwards positive, "
                        "0 off the slab",
                    },
                ),
                "r": ((*dims, "dof"), r, {"long_name": "vehicle coordinates (m or rad), upwards positive"}),
                "G": (("axle",), np.asarray(self.G), {"units": "N", "long_name": "static axle load"}),
            },
            coords={
                "variant": list(variants),
                "speed_kmh": ("speed_kmh", np.asarray(speeds), {"units": "km/h", "long_name": "speed"}),
                "time": (
                    "time",
                    longest.t,
                    {"units": "s", "long_name": "time since the first axle entered the slab"},
                ),
                "axle": list(self.axle_ids),
                "dof": list(self.dof_names),
            },
            attrs={k: (str(v) if not isinstance(v, int | float | str) else v) for k, v in self.attrs.items()},
        )
        self._add_state_histories(ds, shape)
        if self.w_static_max_mm is not None:
            ds.attrs["w_static_max_mm"] = self.w_static_max_mm  # the quasi-static reference of w_max
        return ds

    def _add_state_histories(self, ds: xr.Dataset, shape: tuple[int, int, int]) -> None:
        """``sigma_probe``, ``w_probe`` and ``q`` of :meth:`to_xarray`, where the passages have them."""
        variants, speeds = self.variants, self.speeds_kmh
        dims = ("variant", "speed_kmh", "time")
        kept = [p for p in self.passages if p.states is not None]
        probes = self.probes
        if probes:
            w = np.full((*shape, len(probes)), np.nan)
            for p in self.passages:
                i, k, m = variants.index(p.variant), speeds.index(p.speed_kmh), p.t.size
                w[i, k, :m] = p.w_points[:, 1:]
            ds["w_probe"] = (
                (*dims, "probe"),
                w,
                {"units": "m", "long_name": "deflection at the probe, downwards positive"},
            )
            pts = np.asarray(probes, dtype=float)
            ds.coords["probe"] = np.arange(1, len(probes) + 1)
            ds.coords["probe_x"] = ("probe", pts[:, 0], {"units": "m"})
            ds.coords["probe_y"] = ("probe", pts[:, 1], {"units": "m"})
        if probes and kept and all(p.states.sigma_probe is not None for p in kept):  # type: ignore[union-attr]
            sigma = np.full((*shape, len(probes)), np.nan)
            for p in kept:
                st = p.states
                assert st is not None and st.sigma_probe is not None
                i, k, m = variants.index(p.variant), speeds.index(p.speed_kmh), p.t.size
                sigma[i, k, :m] = on_times(p.t, st.t, st.sigma_probe)
            ds["sigma_probe"] = (
                (*dims, "probe"),
                sigma,
                {
                    "units": "Pa",
                    "long_name": "largest principal bottom-fibre stress at the probe, tension positive",
                },
            )
        if self.modal_states and kept:
            n_modes = kept[0].states.q.shape[1]  # type: ignore[union-attr]
            q = np.full((*shape, n_modes), np.nan)
            for p in kept:
                assert p.states is not None
                i, k, m = variants.index(p.variant), speeds.index(p.speed_kmh), p.t.size
                q[i, k, :m] = on_times(p.t, p.states.t, p.states.q)
            ds["q"] = (
                (*dims, "mode"),
                q,
                {"units": "m", "long_name": "modal coordinates of the slab (w = sum of q times mode shape)"},
            )
            ds.coords["mode"] = np.arange(n_modes)
            if self.basis is not None:
                from pavedyn.slab.basis import SineBasis

                omega = np.sqrt(np.ravel(np.asarray(self.basis.omega2)))
                ds.coords["omega"] = (
                    "mode",
                    omega,
                    {"units": "rad/s", "long_name": "undamped circular frequency"},
                )
                if isinstance(self.basis, SineBasis):
                    m_idx, n_idx = np.divmod(np.arange(n_modes), self.basis.N)
                    ds.coords["mode_m"] = ("mode", m_idx + 1, {"long_name": "half-waves along x"})
                    ds.coords["mode_n"] = ("mode", n_idx + 1, {"long_name": "half-waves along y"})

    def _states(self, variant: str, speed_kmh: float) -> PassageStates:
        states = self.passage(variant, speed_kmh).states
        if states is None or self.basis is None:
            raise ValueError(
                f"the passage of variant {variant!r} at {speed_kmh!r} km/h kept no modal states: run the "
                "case with [output] stresses = true or modal_states = true"
            )
        return states

    def field(
        self,
        variant: str,
        speed_kmh: float,
        t: float,
        quantity: str = "w",
        grid: tuple[int, int] | None = None,
    ) -> xr.DataArray:
        """The deflection or the bottom-fibre stress over the slab at one instant of a passage.

        Args:
            variant, speed_kmh: the passage.
            t: time [s] since the first axle entered the slab; the field is that of the stored state
                nearest t (not interpolated in time; ``attrs["t_s"]`` is its time). Stored states are
                ⌊output_dt/dt⌋ steps apart and at both ends of each segment.
            quantity: ``"w"``, the deflection [m] (downwards positive), the modal sum Σ q_k·φ_k; or
                ``"sigma"``, the largest principal bottom-fibre stress σ1 [Pa] (tension positive), the
                dynamic remainder in the basis plus the static stress of the tyre patches from the
                reference model, as for ``sigma_max_MPa`` (:mod:`pavedyn.stresses`; needs stresses).
            grid: (nx, ny) equally spaced points over the slab, edges included; None for 5 cm at most.
                Over a road of slabs, nx points along each slab.

        Returns a DataArray over (x, y) [m] with attributes ``units``, ``t_s`` and ``x_axles_m``, the axle
        positions [m]. Needs the passage's modal states: ``[output] stresses`` or ``modal_states``.

        Over a road of slabs (docs/road.md, "Fields and the stress map") x is the road's coordinate,
        from the first slab's leading edge: each slab's own lines (its edges included), and between two
        slabs one line at the middle of the joint's opening whose values are NaN (the gap: plotted, it
        leaves the joint blank); the coordinate ``slab`` along x numbers each line's slab from 1 (0 at a
        joint), and the attributes ``slab_starts_m``, ``slab_ends_m`` and ``joints_m`` (each joint's
        middle) give the road's layout. Each slab's values are its own model's: its own modal
        coordinates, and for σ its own stress model with the joints' terms
        (:func:`pavedyn.stresses.road_slab_terms`, the split ``sigma_max_MPa_s<s>`` is taken from).
        """
        import xarray as xr

        from pavedyn.fields import deflection_field, field_grid, road_grid, stress_field
        from pavedyn.slab.road import RoadBasis
        from pavedyn.stresses import RoadStressModel

        if quantity not in ("w", "sigma"):
            raise ValueError(f"quantity must be 'w' or 'sigma', got {quantity!r}")
        states = self._states(variant, speed_kmh)
        basis = self.basis
        assert basis is not None
        road = road_grid(basis.road, grid) if isinstance(basis, RoadBasis) else None
        xg, yg = (road.x, road.y) if road is not None else field_grid(basis.plate, grid)
        i = states.nearest(t)
        if quantity == "w":
            if isinstance(basis, RoadBasis) and road is not None:
                from pavedyn.fields import road_deflection_field

                values = road_deflection_field(basis, states.q[i], road)
            else:
                values = deflection_field(basis, states.q[i], xg, yg)
            attrs: dict[str, Any] = {"units": "m", "long_name": "deflection, downwards positive"}
        else:
            model = self.stress_model
            if model is None or states.q_static is None:
                raise ValueError(
                    "quantity 'sigma' needs the stresses: run the case with [output] stresses = true"
                )
            if isinstance(model, RoadStressModel) and road is not None:
                from pavedyn.fields import road_stress_field

                q, q_static = states.q[i], states.q_static[i]
                values = road_stress_field(model, q, q_static, states.P[i], states.x[i], road)
            else:
                assert not isinstance(model, RoadStressModel)
                q_rem = states.q[i] - states.q_static[i]
                values = stress_field(model, q_rem, states.P[i], states.x[i], xg, yg)
            attrs = {"units": "Pa", "long_name": "largest principal bottom-fibre stress, tension positive"}
        attrs |= {"t_s": float(states.t[i]), "x_axles_m": [float(v) for v in states.x[i]]}
        if road is not None:
            return _road_array(xr, values, road, attrs)
        return _field_array(xr, values, xg, yg, attrs)

    def peak_stress_map(
        self, variant: str | None = None, speed_kmh: float | None = None, grid: tuple[int, int] | None = None
    ) -> xr.DataArray:
        """The largest bottom-fibre stress σ1 [Pa] at every point of a grid over the slab over the stored
        states of one passage (every output_dt and the segment ends); by default of the passage with the
        largest ``sigma_max_MPa`` (the first of equal ones).

        ``grid``: (nx, ny) equally spaced points (None: 5 cm at most) and a line along every wheel path,
        where the stress under a wheel peaks. Its maximum is ``sigma_max_MPa`` of the passage to the
        grid's resolution (tests/test_fields.py). A DataArray over (x, y) [m] with attributes
        ``variant``, ``speed_kmh``, ``paths_m`` (wheel paths y), ``lx_m``, ``ly_m``; the coordinate-
        aligned variable ``t_peak`` [s] gives when each point has its peak.

        Over a road of slabs the lines are those of :meth:`field` over a road (nx along each slab, a NaN
        line in each joint, the coordinate ``slab``; ``lx_m`` the road's length, the attributes
        ``slab_starts_m``, ``slab_ends_m``, ``joints_m``): the map's maximum over slab s is
        ``sigma_max_MPa_s<s>`` of the passage to the grid's resolution, the whole map's their largest,
        ``sigma_max_MPa`` (tests/test_s9_road_fields.py).
        """
        import xarray as xr

        from pavedyn.fields import map_grid, peak_stress_map
        from pavedyn.stresses import RoadStressModel

        model = self.stress_model
        if model is None:
            raise ValueError("peak_stress_map needs the stresses: run the case with [output] stresses = true")
        if variant is None or speed_kmh is None:
            best = max(self.passages, key=lambda p: p.summary.get("sigma_max_MPa", -np.inf))
            variant, speed_kmh = best.variant, best.speed_kmh
        states = self._states(variant, speed_kmh)
        attrs: dict[str, Any] = {
            "units": "Pa",
            "long_name": "largest principal bottom-fibre stress over the passage, tension positive",
            "variant": variant,
            "speed_kmh": float(speed_kmh),
        }
        if isinstance(model, RoadStressModel):
            from pavedyn.fields import road_grid, road_peak_stress_map

            road = model.basis.road
            paths = model.slabs[0].paths
            lines = road_grid(road, grid, paths)
            peak, when = road_peak_stress_map(model, states, lines)
            attrs |= {"paths_m": list(paths), "lx_m": road.length, "ly_m": road.width}
            out = _road_array(xr, peak, lines, attrs)
        else:
            plate = model.basis.plate
            xg, yg = map_grid(plate, model.paths, grid)
            peak, when = peak_stress_map(model, states, xg, yg)
            attrs |= {"paths_m": list(model.paths), "lx_m": plate.lx, "ly_m": plate.ly}
            out = _field_array(xr, peak, xg, yg, attrs)
        out.coords["t_peak"] = (("x", "y"), when, {"units": "s", "long_name": "time of the peak"})
        return out


def _field_array(
    xr: Any,
    values: NDArray[np.float64],
    xg: NDArray[np.float64],
    yg: NDArray[np.float64],
    attrs: dict[str, Any],
) -> xr.DataArray:
    return xr.DataArray(
        values,
        dims=("x", "y"),
        coords={"x": ("x", xg, {"units": "m"}), "y": ("y", yg, {"units": "m"})},
        attrs=attrs,
    )


def _road_array(xr: Any, values: NDArray[np.float64], grid: RoadGrid, attrs: dict[str, Any]) -> xr.DataArray:
    """A field over a road (:class:`~pavedyn.fields.RoadGrid`): over (x, y) [m], the coordinate ``slab``
    along x (from 1, 0 at a joint's NaN line) and the road's layout in the attributes."""
    ends = [float(x0 + xl[-1]) for x0, xl in zip(grid.starts, grid.local, strict=True)]
    layout = {
        "slab_starts_m": [float(x0) for x0 in grid.starts],
        "slab_ends_m": ends,
        "joints_m": [0.5 * (lo + hi) for lo, hi in grid.gaps],
    }
    out = _field_array(xr, values, grid.x, grid.y, attrs | layout)
    out.coords["slab"] = ("x", grid.slab, {"long_name": "slab, from 1 along x; 0 in a joint"})
    return out
