"""Results of passages and studies: summary values, decimated time histories, tables.

Conventions at this edge (MODEL.md §4): deflection downwards positive, in mm; contact forces F_j with the
paper's sign (compression negative), in kN; ``dF<j>_kN`` = max F_j − min F_j over the whole passage;
``stdF<j>_kN`` = time-weighted standard deviation of F_j over the passage; ``dlc<j>`` = std(F_j)/G_j.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from pavedyn.coupling import Schedule
from pavedyn.integrators.passage import RawPassage

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr
    from matplotlib.axes import Axes


def time_weights(t: NDArray[np.float64], segment: NDArray[np.int64]) -> NDArray[np.float64]:
    """Trapezoid weights [s] of observations taken segment by segment (a break appears twice)."""
    w = np.zeros(t.size)
    same = segment[1:] == segment[:-1]
    h = np.where(same, np.diff(t), 0.0)
    w[:-1] += 0.5 * h
    w[1:] += 0.5 * h
    return w


def summarise(raw: RawPassage, G: NDArray[np.float64], axle_ids: Sequence[int]) -> dict[str, float]:
    """Summary values of one passage, extremes taken over every observation (every integration step)."""
    F = -raw.P
    wts = time_weights(raw.t, raw.segment)
    total = wts.sum()
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow shows as inf, refused by the study
        mean = (wts[:, None] * F).sum(axis=0) / total
        std = np.sqrt(np.maximum((wts[:, None] * (F - mean) ** 2).sum(axis=0) / total, 0.0))
    i_max = int(np.argmax(raw.w_mid))
    out: dict[str, float] = {"w_max_mm": float(raw.w_mid[i_max] * 1e3)}
    for j, axle in enumerate(axle_ids):
        out[f"dF{axle}_kN"] = float((F[:, j].max() - F[:, j].min()) * 1e-3)
    out["t_w_max_s"] = float(raw.t[i_max])
    out["w_min_mm"] = float(raw.w_mid.min() * 1e3)
    for j, axle in enumerate(axle_ids):
        out[f"Fmax{axle}_kN"] = float(F[:, j].max() * 1e-3)
        out[f"Fmin{axle}_kN"] = float(F[:, j].min() * 1e-3)
        out[f"stdF{axle}_kN"] = float(std[j] * 1e-3)
        out[f"dlc{axle}"] = float(std[j] / G[j]) if G[j] != 0 else float("nan")
    out["duration_s"] = float(raw.t[-1])
    out["steps"] = float(raw.t.size - raw.schedule.breaks.size + 1)
    return out


def resample(
    raw: RawPassage, output_dt: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Time histories on the output grid t_k = k·``output_dt`` [s], 0 ≤ t_k ≤ the passage's end,
    by linear interpolation between integration steps: (t, w_mid, P, r). Extremes are never taken
    from these (they come from every step, :func:`summarise`)."""
    n = int(np.floor(raw.t[-1] / output_dt + 1e-9)) + 1
    t = np.arange(n, dtype=np.float64) * output_dt

    def on_grid(y: NDArray[np.float64]) -> NDArray[np.float64]:
        if y.ndim == 1:
            return np.interp(t, raw.t, y)
        out = np.empty((n, y.shape[1]))
        for j in range(y.shape[1]):
            out[:, j] = np.interp(t, raw.t, y[:, j])
        return out

    return t, on_grid(raw.w_mid), on_grid(raw.P), on_grid(raw.r)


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
        on_slab_s: (entry, exit) instants [s] of each axle, shape (n_axles, 2) (:func:`on_slab_intervals`).
    """

    variant: str
    speed_kmh: float
    summary: dict[str, float]
    t: NDArray[np.float64]
    x_front: NDArray[np.float64]
    w_mid: NDArray[np.float64]
    F: NDArray[np.float64]
    r: NDArray[np.float64]
    on_slab_s: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 2)))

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
    ) -> PassageResult:
        t, w_mid, P, r = resample(raw, output_dt)
        return cls(
            variant=variant,
            speed_kmh=float(speed_kmh),
            summary=summarise(raw, G, axle_ids),
            t=t,
            x_front=raw.schedule.x0 + t * raw.schedule.speed,
            w_mid=w_mid,
            F=-P,
            r=r,
            on_slab_s=on_slab_intervals(raw.schedule),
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
    """

    passages: tuple[PassageResult, ...]
    axle_ids: tuple[int, ...]
    dof_names: tuple[str, ...]
    G: tuple[float, ...]
    attrs: dict[str, Any] = field(default_factory=dict)

    @property
    def variants(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(p.variant for p in self.passages))

    @property
    def speeds_kmh(self) -> tuple[float, ...]:
        return tuple(dict.fromkeys(p.speed_kmh for p in self.passages))

    def passage(self, variant: str, speed_kmh: float) -> PassageResult:
        for p in self.passages:
            if p.variant == variant and np.isclose(p.speed_kmh, speed_kmh):
                return p
        raise KeyError(f"no passage for variant {variant!r} at {speed_kmh!r} km/h")

    def summary(self) -> pd.DataFrame:
        """One row per (variant, speed), ordered by variant then speed."""
        import pandas as pd

        rows = [{"variant": p.variant, "speed_kmh": p.speed_kmh, **p.summary} for p in self.passages]
        return pd.DataFrame(rows)

    def to_xarray(self) -> xr.Dataset:
        """Time histories as one dataset over (variant, speed_kmh, time): the output grid k·output_dt
        shared by every passage, each padded with NaN after its end. Units are attributes."""
        import xarray as xr

        variants, speeds = self.variants, self.speeds_kmh
        longest = max(self.passages, key=lambda p: p.t.size)
        n = longest.t.size
        shape = (len(variants), len(speeds), n)
        x = np.full(shape, np.nan)
        w = np.full(shape, np.nan)
        F = np.full((*shape, len(self.axle_ids)), np.nan)
        r = np.full((*shape, len(self.dof_names)), np.nan)
        for p in self.passages:
            i, k, m = variants.index(p.variant), speeds.index(p.speed_kmh), p.t.size
            x[i, k, :m], w[i, k, :m] = p.x_front, p.w_mid
            F[i, k, :m], r[i, k, :m] = p.F, p.r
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
        return ds

    def plot_summary(self, column: str = "w_max_mm", ax: Axes | None = None) -> Axes:
        """A summary column against speed, one line per variant (delegates to :mod:`pavedyn.plotting`)."""
        from pavedyn import plotting

        return plotting.summary_vs_speed(self.summary(), column, ax=ax)

    def plot_passage(
        self, variant: str, speed_kmh: float, quantity: str = "w_mid", ax: Axes | None = None
    ) -> Axes:
        """Time course of ``w_mid`` or ``F<axle>`` for one passage (delegates to :mod:`pavedyn.plotting`)."""
        from pavedyn import plotting

        return plotting.time_course(self.passage(variant, speed_kmh), self.axle_ids, quantity, ax=ax)
