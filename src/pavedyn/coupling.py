"""The vehicle–slab system of one passage (MODEL.md §3–4).

A wheel on the slab loads it and rides on its deflected surface; a wheel off it rolls on rigid, flat
ground. At t = 0 the first axle is at x = 0 (entering the slab); the passage ends when the last axle
leaves, x_last = lx. Loads switch on and off as axles enter and leave, so a passage is cut into
segments at those instants, and every integrator lands a step on each of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pavedyn.slab.basis import SineBasis
from pavedyn.slab.protocol import ModalBasis
from pavedyn.vehicles.model import AssembledVehicle


@dataclass(frozen=True)
class Schedule:
    """Segments of a passage between the instants at which axles enter or leave the slab.

    Attributes:
        speed: vehicle speed v [m/s].
        breaks: segment ends [s], from 0 to the passage's duration, shape (n_seg + 1,).
        on_slab: 1.0 where axle j is on the slab during segment s, shape (n_seg, n_axles).
    """

    speed: float
    breaks: NDArray[np.float64]
    on_slab: NDArray[np.float64]

    @property
    def duration(self) -> float:
        return float(self.breaks[-1])

    def steps(self, dt: float) -> NDArray[np.int64]:
        """Number of equal steps of each segment so that none exceeds ``dt`` [s]."""
        lengths = np.diff(self.breaks)
        return np.maximum(1, np.ceil(lengths / dt * (1.0 - 1e-12))).astype(np.int64)


def schedule(offsets: ArrayLike, lx: float, speed: float) -> Schedule:
    """The segments of a passage at ``speed`` [m/s] of axles at ``offsets`` [m] over a slab ``lx`` [m]."""
    if not speed > 0.0:
        raise ValueError(f"speed must be positive, got {speed!r}")
    off = np.asarray(offsets, dtype=float)
    duration = (lx + off.max()) / speed
    events = np.concatenate([[0.0, duration], off / speed, (off + lx) / speed])
    events = events[(events >= 0.0) & (events <= duration)]
    breaks = np.unique(events)
    # Merge instants closer than round-off so that no segment is empty.
    keep = np.concatenate([[True], np.diff(breaks) > 1e-12 * duration])
    breaks = breaks[keep]
    breaks[-1] = duration
    mid = 0.5 * (breaks[:-1] + breaks[1:])
    x = speed * mid[:, None] - off[None, :]
    on = ((x > 0.0) & (x < lx)).astype(float)
    return Schedule(float(speed), breaks, on)


PATH_TABLE_POINTS = 3001
"""Points of the mode-shape tables along the wheel path of a non-sine basis (2 mm on a 6 m slab: the
cubic Hermite error of a mode of wavelength λ is of order (2π·h/λ)⁴/384, below 1e-8 for λ ≥ 0.3 m)."""


@dataclass(frozen=True)
class CoupledSystem:
    """A vehicle on a slab, with the arrays the kernels take.

    Attributes:
        vehicle: the assembled vehicle.
        basis: the slab's modal basis: the sine basis (evaluated analytically in the kernels) or any
            other (e.g. the free-edge basis), which the kernels take as tables of its mode shapes along
            the wheel path, interpolated by cubic Hermite polynomials.
        y_track: wheel path y [m] of every axle; or several paths, between which each axle's load is
            split equally (e.g. the two wheels of an axle). The axle then rides on the mean deflection
            of its paths, the counterpart of the split load, so the coupling stays symmetric.
    """

    vehicle: AssembledVehicle
    basis: ModalBasis
    y_track: float | tuple[float, ...]

    def __post_init__(self) -> None:
        ly = self.basis.plate.ly
        for y in self.paths:
            if not 0.0 <= y <= ly:
                raise ValueError(f"y_track = {y!r} m lies outside the slab (0 ≤ y ≤ {ly})")

    @property
    def paths(self) -> tuple[float, ...]:
        """The wheel paths y [m]."""
        return self.y_track if isinstance(self.y_track, tuple) else (float(self.y_track),)

    @property
    def friction_law(self) -> str:
        """The vehicle's friction law, ``"clip"`` or ``"tanh"`` (MODEL.md §1)."""
        return self.vehicle.model.friction_law

    @property
    def n_dof(self) -> int:
        return self.vehicle.n_dof

    @property
    def n_modes(self) -> int:
        return int(self.basis.n_modes)

    @property
    def mid_point(self) -> tuple[float, float]:
        p = self.basis.plate
        return 0.5 * p.lx, 0.5 * p.ly

    @cached_property
    def vehicle_arrays(self) -> tuple[Any, ...]:
        v = self.vehicle
        minv = np.where(v.mass > 0.0, 1.0 / np.where(v.mass > 0.0, v.mass, 1.0), 0.0)
        fdc = np.where(v.friction_velocity > 0.0, v.friction_velocity, 1.0)
        return (
            np.ascontiguousarray(minv),
            np.ascontiguousarray(v.B.reshape(v.B.shape[0], v.n_dof)),
            v.k.copy(),
            v.b.copy(),
            v.friction.copy(),
            fdc,
            v.member_axle.copy(),
            v.tyre_of_axle.copy(),
            v.G.copy(),
            v.offsets.copy(),
        )

    @cached_property
    def slab_arrays(self) -> tuple[Any, ...]:
        b = self.basis
        n_axles = self.vehicle.offsets.size
        if isinstance(b, SineBasis):
            y_path = b.y_factors(np.asarray(self.paths)).mean(axis=1)
            Yc = np.repeat(y_path[None, :], n_axles, axis=0)
            return (
                b.kx.copy(),
                np.ascontiguousarray(Yc),
                np.ascontiguousarray(b.omega2),
                np.ascontiguousarray(1.0 / b.modal_mass),
                np.full((b.M, b.N), 2.0 * b.plate.omega_b),
                np.zeros((0, 0)),
                np.zeros((0, 0)),
            )
        from pavedyn.integrators.kernels import tabulated_slab_arrays  # integrators import this module

        lx = b.plate.lx
        x_grid = np.linspace(0.0, lx, PATH_TABLE_POINTS)
        tables = [b.path_table(y, x_grid) for y in self.paths]
        phi = np.mean([t[0] for t in tables], axis=0)
        dphi = np.mean([t[1] for t in tables], axis=0)
        return tabulated_slab_arrays(
            phi,
            dphi,
            np.ravel(b.omega2),
            np.ravel(b.modal_mass),
            b.plate.omega_b,
            n_axles,
            lx=lx,
        )

    @cached_property
    def mid_factors(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        x, y = self.mid_point
        if isinstance(self.basis, SineBasis):
            return (
                np.ascontiguousarray(self.basis.x_factors(x)),
                np.ascontiguousarray(self.basis.y_factors(y)),
            )
        return np.ascontiguousarray(np.ravel(self.basis.shapes_at(x, y))), np.ones(1)

    def initial_state(self, r0: ArrayLike | None) -> NDArray[np.float64]:
        """State at t = 0: the vehicle displaced by ``r0``, all velocities zero, the slab at rest."""
        y = np.zeros(2 * self.n_dof + 2 * self.n_modes)
        if r0 is not None:
            r = np.asarray(r0, dtype=float)
            if r.shape != (self.n_dof,):
                raise ValueError(
                    f"initial state r0 has {r.size} entries, the vehicle "
                    f"{self.vehicle.model.name!r} has {self.n_dof} dofs"
                )
            y[: self.n_dof] = r
        return y

    def schedule(self, speed: float) -> Schedule:
        return schedule(self.vehicle.offsets, self.basis.plate.lx, speed)
