"""Deflections and bending stresses of a passage at probe points and the largest over the slab.

The dynamic model loads the slab with point forces, whose moments are logarithmically infinite under the
force. Stresses are therefore split as in the mode-acceleration method, with a separate static solution:
at every stored instant

    σ = σ_basis(q − q_static,basis(point loads P_j)) + σ_static,ref(patch loads P_j),

the dynamic remainder q − q_static, which converges quickly with the modes, from the modal basis of the
dynamics, and the static response to the same loads spread over tyre contact patches from a static
model far richer than that basis (:class:`~pavedyn.slab.static.StaticSlab`), converged on its own. For a
quasi-static state (q = q_static) σ is the static reference stress of the patches exactly.

Both static responses are linear in the axle loads, so :func:`stress_model` tabulates, once per
system, the reference moments of each axle's unit load along its path at the points under every axle and
at the probes; a passage then combines the tables with the loads P_j(t) at all stored instants at once.
Each axle's contact patch is fixed: the given ``patch``, or the square of area G_j/p of its static load
G_j (its share on each wheel path) and the tyre pressure p; a dynamic load changes the contact
pressure, not the area. The largest stress over the slab is searched on a grid at the instant of the
largest stress under a wheel and at that of the largest where the wheel paths meet the slab's
transverse edges (a wheel rolling on or off the slab: :attr:`StressModel.edge_points`, tabulated like
the probes), with the reference response there superposed from the same unit solutions the tables
are built from (:func:`unit_solutions`), exact rather than interpolated in x.
Deflections at the probes are observed in the integrators at every step, not here.
:func:`moments_on_grid` is the one evaluation of the stress on a grid (the summary's search, the fields
and the peak-stress map of :mod:`pavedyn.fields`); :func:`probe_stresses` the one at the probes.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pavedyn.slab.basis import SineBasis
from pavedyn.slab.free_edge import Edges
from pavedyn.slab.loads import Load, contact_patch
from pavedyn.slab.protocol import ModalBasis
from pavedyn.slab.static import StaticSlab, static_size
from pavedyn.slab.stress import bottom_fibre_stress, peak_of_moments, principal, search_grid

if TYPE_CHECKING:
    from pavedyn.slab.road import RoadBasis

FloatArray = NDArray[np.float64]

TABLE_STEPS_PER_PATCH = 20
"""Load positions per side of the smallest patch in the influence tables (1.2 cm for 0.24 m patches:
linear interpolation in between errs by about (step/side)²/8 ≈ 3e-4 of the stress)."""


@dataclass(frozen=True)
class StressOptions:
    """What :func:`passage_stresses` evaluates.

    Attributes:
        probes: points (x, y) [m] on the slab.
        tyre_pressure: contact pressure [Pa] that sets each patch's area G/p (square patches), G the
            static load of the wheel.
        patch: sides (a along x, b along y) [m] of a given contact rectangle, used instead of the
            pressure-derived square when not None.
        static_functions: size (M, N) of the static reference model; None for the default of
            :func:`~pavedyn.slab.static.static_size` (4 functions per patch side).
    """

    probes: tuple[tuple[float, float], ...] = ()
    tyre_pressure: float = 0.8e6
    patch: tuple[float, float] | None = None
    static_functions: tuple[int, int] | None = None


@dataclass(frozen=True)
class StressModel:
    """What the stresses of every passage of one system need, computed once by :func:`stress_model`.

    Attributes:
        basis: the modal basis of the dynamics.
        static: the static reference model.
        paths: wheel paths y [m]; each axle's load is split equally between them.
        offsets: distance of each axle behind the first [m], shape (n_axles,).
        patches: contact patch sides (a, b) [m] of each axle on each path, shape (n_axles, 2).
        probes: probe points (x, y) [m].
        x_grid: load positions of the tables [m], equally spaced over [−m, lx + m] (m the largest
            ``margins``), shape (n_g,).
        under: reference moments (Mx, My, Mxy) [N·m/m per N] of a unit load of axle j at x_grid under
            axle l on path k, shape (n_axles, n_g, n_axles, n_paths, 3).
        at_probes: the same at the probes and then the ``edge_points``, shape
            (n_axles, n_g, n_probes + n_edge_points, 3).
        margins: how far beyond the slab's ends each axle's centre still loads it [m], shape
            (n_axles,): 0 for point contact in the dynamics, half the patch length when the dynamics
            spread the load over the patch (:attr:`pavedyn.coupling.CoupledSystem.contact_patch`).
        axle_paths: None (every axle on ``paths``), or each axle's own paths (a contact point on its
            own wheel path, :attr:`pavedyn.coupling.CoupledSystem.wheel_paths`); ``under`` then has
            one path slot per axle's paths, the others zero.
        at_points_w: the reference deflection [m per N] of a unit load of axle j at x_grid at the
            ``deflection_points`` of :func:`stress_model` (a road's joint faces), shape
            (n_axles, n_g, n_points); None without them.
        edge_points: where every wheel path meets the slab's transverse edges, (0, y) and (lx, y): a
            slab's largest stress can come there while a wheel rolls on or off it, at another instant
            than the largest under a wheel, so :func:`passage_stresses` searches that instant too.
    """

    basis: ModalBasis
    static: StaticSlab
    paths: tuple[float, ...]
    offsets: FloatArray
    patches: FloatArray
    probes: tuple[tuple[float, float], ...]
    x_grid: FloatArray
    under: FloatArray
    at_probes: FloatArray
    margins: FloatArray
    axle_paths: tuple[tuple[float, ...], ...] | None = None
    at_points_w: FloatArray | None = None
    edge_points: tuple[tuple[float, float], ...] = ()

    @property
    def points(self) -> tuple[tuple[float, float], ...]:
        """The points of ``at_probes``: the probes, then the edge points."""
        return self.probes + self.edge_points

    def paths_of(self, j: int) -> tuple[float, ...]:
        """The wheel paths y [m] between which axle j's load is split."""
        return self.paths if self.axle_paths is None else self.axle_paths[j]

    def patch_loads(self, P: ArrayLike, x: ArrayLike) -> list[Load]:
        """The patch loads of one instant: axle loads P [N] at positions x [m] (n_axles,), each split over
        the paths, for the axles on the slab with P > 0."""
        lx = self.basis.plate.lx
        out: list[Load] = []
        for j, (Pj, xj) in enumerate(zip(np.asarray(P, float), np.asarray(x, float), strict=True)):
            if -self.margins[j] <= xj <= lx + self.margins[j] and Pj > 0.0:
                a, b = self.patches[j]
                paths = self.paths_of(j)
                share = 1.0 / len(paths)
                out.extend(Load(float(Pj * share), float(xj), float(y), float(a), float(b)) for y in paths)
        return out

    def point_static_response(self, P: FloatArray, x: FloatArray) -> FloatArray:
        """q_static,basis of the point loads P (n_t, n_axles) [N] at x (n_t, n_axles) [m], split over the
        paths: modal coordinates (n_t, n_modes) in the integrators' flat layout."""
        basis = self.basis
        xc = np.clip(x, 0.0, basis.plate.lx)
        f = np.zeros((P.shape[0], basis.n_modes))
        if self.axle_paths is None:
            Pe = _effective_loads(P, x, basis.plate.lx, 0.0) / len(self.paths)
            for y in self.paths:
                for j in range(P.shape[1]):
                    f += Pe[:, j, None] * basis.shapes_at(xc[:, j], y).T
        else:
            Pa = _effective_loads(P, x, basis.plate.lx, 0.0)
            for j in range(P.shape[1]):
                paths = self.axle_paths[j]
                for y in paths:
                    f += (Pa[:, j] / len(paths))[:, None] * basis.shapes_at(xc[:, j], y).T
        return f / np.ravel(np.asarray(basis.modal_mass) * np.asarray(basis.omega2))

    def reference_coefficients(self, P: FloatArray, x: FloatArray) -> FloatArray:
        """Coefficients c (n_t, M, N) [m] of the reference model's static response to the patch loads
        of the axle loads P (n_t, n_axles) [N] at x (n_t, n_axles) [m] (:meth:`patch_loads`), by
        superposition of :func:`unit_solutions`."""
        static = self.static
        Pe = _effective_loads(P, x, self.basis.plate.lx, self.margins)
        c = np.zeros((P.shape[0], static.M * static.N))
        for j in range(P.shape[1]):
            a, b = self.patches[j]
            unit = unit_solutions(static, float(a), float(b), self.paths_of(j)).reshape(static.M, -1)
            ix = static.patch_integrals(static.fx, x[:, j], float(a))  # (M, n_t)
            c += (ix * Pe[:, j]).T @ unit
        return c.reshape(P.shape[0], static.M, static.N)

    def reference_moments(self, table: FloatArray, P: FloatArray, x: FloatArray) -> FloatArray:
        """Σ_j P_j(t)·table[j](x_j(t)): a table (n_axles, n_g, …) combined with the loads P (n_t, n_axles)
        [N] at x (n_t, n_axles) [m], linearly interpolated in x; shape (n_t, …)."""
        Pe = _effective_loads(P, x, self.basis.plate.lx, self.margins)
        h = self.x_grid[1] - self.x_grid[0]
        u = np.clip((x - self.x_grid[0]) / h, 0.0, self.x_grid.size - 1.0)
        i0 = np.minimum(np.floor(u).astype(np.int64), self.x_grid.size - 2)
        w = u - i0
        out = np.zeros((P.shape[0], *table.shape[2:]))
        tail = (slice(None),) + (None,) * (table.ndim - 2)
        for j in range(P.shape[1]):
            lo, hi = table[j, i0[:, j]], table[j, i0[:, j] + 1]
            out += (Pe[:, j] * (1.0 - w[:, j]))[tail] * lo + (Pe[:, j] * w[:, j])[tail] * hi
        return out


@lru_cache(maxsize=8)
def unit_solutions(static: StaticSlab, a: float, b: float, paths: tuple[float, ...]) -> FloatArray:
    """Reference coefficients (M, M, N) [m per N·m] of a load of 1 N per unit of ix spread over an
    a × b patch [m] on each of the ``paths`` (its share 1/n on each): the Ritz load of a load P at x is
    P·ix(x) ⊗ ȳ/(a·b·n), ix the patch's x integrals and ȳ the sum of its paths' y integrals, so the
    solutions for the M unit vectors e_i ⊗ ȳ, combined with ix(x), give every position. Cached per
    process (a few MB each)."""
    ybar = sum(static.patch_integrals(static.fy, np.array([y]), b)[:, 0] for y in paths)
    unit = np.zeros((static.M, static.M, static.N))
    unit[np.arange(static.M), np.arange(static.M)] = np.asarray(ybar) / (a * b * len(paths))
    return static.solve(unit)


def _effective_loads(P: FloatArray, x: FloatArray, lx: float, margins: ArrayLike) -> FloatArray:
    """P where the axle loads the slab (its centre within ``margins`` of it) and presses on it, else 0."""
    m = np.asarray(margins, dtype=float)
    return np.where((x >= -m) & (x <= lx + m) & (P > 0.0), P, 0.0)


def axle_patches(
    G: ArrayLike, n_paths: int | Sequence[int], pressure: float, patch: tuple[float, float] | None = None
) -> FloatArray:
    """Contact patch sides (a, b) [m] of each axle, shape (n_axles, 2): the given ``patch``, or the
    square of area (G_j/n_paths)/pressure of its static load's share on each path (``n_paths`` one
    count for every axle, or one per axle)."""
    Ga = np.asarray(G, dtype=float)
    if patch is not None:
        return np.tile(np.asarray(patch, dtype=float), (Ga.size, 1))
    counts = [n_paths] * Ga.size if isinstance(n_paths, int) else list(n_paths)
    return np.array([contact_patch(float(g) / n, pressure) for g, n in zip(Ga, counts, strict=True)])


def stress_model(
    basis: ModalBasis,
    paths: Sequence[float],
    offsets: ArrayLike,
    G: ArrayLike,
    options: StressOptions,
    *,
    spread: bool = False,
    axle_paths: Sequence[Sequence[float]] | None = None,
    deflection_points: Sequence[tuple[float, float]] = (),
) -> StressModel:
    """The static reference model and its influence tables for the passages of one system.

    Args:
        basis: the slab's modal basis (the dynamics).
        paths: wheel paths y [m] between which each axle's load is split.
        offsets: distance of each axle behind the first [m].
        G: static load of each axle [N] (sets the patches unless ``options.patch`` is given).
        options: probes, tyre pressure or patch, size of the static model.
        spread: the dynamics spread each wheel load over its patch (then a patch partly on the slab
            loads it; else only axles whose centre is on the slab do).
        axle_paths: each axle's own paths instead of ``paths`` (a path per contact point), or None.
        deflection_points: points (x, y) [m] where the reference deflection is tabulated too
            (:attr:`StressModel.at_points_w`).
    """
    plate = basis.plate
    paths_t = tuple(float(y) for y in paths)
    off = np.asarray(offsets, dtype=float)
    own = None if axle_paths is None else tuple(tuple(float(y) for y in ps) for ps in axle_paths)
    counts = len(paths_t) if own is None else [len(ps) for ps in own]
    patches = axle_patches(G, counts, options.tyre_pressure, options.patch)
    edges: Edges = "simply_supported" if isinstance(basis, SineBasis) else getattr(basis, "edges", "free")
    if options.static_functions is None:
        size = static_size(
            plate, (float(patches[:, 0].min()), float(patches[:, 1].min())), (basis.M, basis.N)
        )
    else:
        size = (int(options.static_functions[0]), int(options.static_functions[1]))
    static = StaticSlab(plate, basis.foundation, size[0], size[1], edges)
    step = float(patches.min()) / TABLE_STEPS_PER_PATCH
    margins = 0.5 * patches[:, 0] if spread else np.zeros(off.size)
    m = float(margins.max(initial=0.0))
    x_grid = np.linspace(-m, plate.lx + m, math.ceil((plate.lx + 2.0 * m) / step) + 1)

    def paths_of(j: int) -> tuple[float, ...]:
        return paths_t if own is None else own[j]

    n_ax, n_g = off.size, x_grid.size
    n_p = max(len(paths_of(j)) for j in range(n_ax)) if n_ax else len(paths_t)
    every_path = sorted({y for j in range(n_ax) for y in paths_of(j)} or set(paths_t))
    edge_points = tuple((xe, y) for y in every_path for xe in (0.0, plate.lx))
    points = tuple(options.probes) + edge_points
    under = np.zeros((n_ax, n_g, n_ax, n_p, 3))
    at_probes = np.zeros((n_ax, n_g, len(points), 3))
    pts = np.asarray(deflection_points, dtype=float).reshape(-1, 2)
    at_w = np.zeros((n_ax, n_g, pts.shape[0]))
    XY = (static.fx.evaluate(pts[:, 0]), static.fy.evaluate(pts[:, 1]))
    solved: dict[tuple[float, float, tuple[float, ...]], FloatArray] = {}
    for j in range(n_ax):
        a, b = patches[j]
        key = (a, b, paths_of(j))
        if key not in solved:  # axles with the same patch and paths share the solution (a tandem's two)
            ix = static.patch_integrals(static.fx, x_grid, a)  # (M, n_g)
            unit = unit_solutions(static, float(a), float(b), paths_of(j))
            solved[key] = np.tensordot(ix.T, unit, axes=1)
        c = solved[key]
        for l in range(n_ax):  # noqa: E741
            xe = np.clip(x_grid + off[j] - off[l], 0.0, plate.lx)
            for k, y in enumerate(paths_of(l)):
                under[j, :, l, k] = np.stack(static.moments_paired(c, xe, np.full(n_g, y)), axis=-1)
        for k, (xp, yp) in enumerate(points):
            at_probes[j, :, k] = np.stack(
                static.moments_paired(c, np.full(n_g, xp), np.full(n_g, yp)), axis=-1
            )
        if pts.shape[0]:
            at_w[j] = np.einsum("gij,ip,jp->gp", c, *XY, optimize=True)
    return StressModel(
        basis, static, paths_t, off, patches, options.probes, x_grid, under, at_probes, margins, own,
        at_w if pts.shape[0] else None, edge_points,
    )  # fmt: skip


def sigma_1(h: float, M: FloatArray) -> FloatArray:
    """Largest principal bottom-fibre stress [Pa] (tension positive) of moments (…, 3) = (Mx, My, Mxy)
    [N·m/m] of a slab of thickness h [m]."""
    return principal(*bottom_fibre_stress(M[..., 0], M[..., 1], M[..., 2], h))[0]


def remainder(
    model: StressModel, q: FloatArray, P: FloatArray, x: FloatArray, q_static: FloatArray | None
) -> FloatArray:
    """The dynamic remainder q − q_static,basis (n_t, n_modes) of the states q at the stored instants:
    ``q_static`` the static modal response to the loads as the dynamics apply them, None for the point
    loads P (n_t, n_axles) [N] at x (n_t, n_axles) [m]."""
    q = np.asarray(q, dtype=float).reshape(np.shape(q)[0], -1)
    return q - (model.point_static_response(P, x) if q_static is None else q_static)


def moments_on_grid(
    model: StressModel,
    q_rem: FloatArray,
    P: FloatArray,
    x: FloatArray,
    xg: FloatArray,
    yg: FloatArray,
    c_extra: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(Mx, My, Mxy) [N·m/m] of stored states on the grid xg (nx,) × yg (ny,) [m], each (n, nx, ny):
    the dynamic remainder q_rem (n, n_modes) in the basis plus the reference model's static response to
    the patch loads of the axle loads P (n, n_axles) [N] at x (n, n_axles) [m]
    (:meth:`StressModel.reference_coefficients`), plus ``c_extra`` (n, M, N) [m] in the reference
    model (over a road, the joints' part of the road's static response, :class:`RoadStressModel`); the
    module's decomposition, the one place it is evaluated on a grid."""
    dyn = model.basis.moments_grid(q_rem, xg, yg)
    c = model.reference_coefficients(P, x)
    ref = model.static.moments_grid(c if c_extra is None else c + c_extra, xg, yg)
    return dyn[0] + ref[0], dyn[1] + ref[1], dyn[2] + ref[2]


def point_stresses(
    model: StressModel,
    q_rem: FloatArray,
    P: FloatArray,
    x: FloatArray,
    extra: FloatArray | None = None,
    n: int | None = None,
) -> FloatArray:
    """Largest principal bottom-fibre stress σ1 [Pa] at the first ``n`` (None: every) points of
    ``model.points`` (the probes, then the edge points) and stored instant, (n_t, n): q_rem
    (n_t, n_modes) the dynamic remainder, P and x (n_t, n_axles); ``extra`` (n_t, n_points, 3)
    reference moments [N·m/m] added (a road's joints)."""
    basis = model.basis
    n_t = q_rem.shape[0]
    points = model.points[:n]
    s = np.zeros((n_t, len(points)))
    if not points:
        return s
    ref = model.reference_moments(model.at_probes[:, :, : len(points)], P, x)  # (n_t, n, 3)
    if extra is not None:
        ref = ref + extra[:, : len(points)]
    for k, (xp, yp) in enumerate(points):
        dyn = np.stack(basis.moments_paired(q_rem, np.full(n_t, xp), np.full(n_t, yp)), axis=-1)
        s[:, k] = sigma_1(basis.plate.h, dyn + ref[:, k])
    return s


def probe_stresses(
    model: StressModel, q_rem: FloatArray, P: FloatArray, x: FloatArray, extra: FloatArray | None = None
) -> FloatArray:
    """Largest principal bottom-fibre stress σ1 [Pa] at every probe and stored instant, (n_t, n_probes)
    (:func:`point_stresses`' first columns). (The probes' deflections are observed in the
    integrators, at every step: :meth:`pavedyn.coupling.CoupledSystem.point_factors`.)"""
    return point_stresses(model, q_rem, P, x, extra, len(model.probes))


def passage_stresses(
    model: StressModel,
    q: FloatArray,
    P: FloatArray,
    x: FloatArray,
    q_static: FloatArray | None = None,
    extra: _Extra | None = None,
) -> dict[str, float]:
    """Summary values of stresses over the stored instants of a passage.

    Args:
        model: the system's stress model (:func:`stress_model`).
        q: modal coordinates at the stored instants, shape (n_t, n_modes).
        P: axle loads, downwards positive [N], shape (n_t, n_axles).
        x: axle positions [m], shape (n_t, n_axles).
        q_static: the static modal response to the loads as the dynamics apply them, shape of ``q``
            (:func:`pavedyn.quasistatic.static_modal_response`); None: of point loads at x.
        extra: reference terms added to the tables' (a road's joints, :class:`RoadStressModel`): their
            moments under the axles (n_t, n_axles, n_paths, 3) [N·m/m], at the probes (n_t, n_probes,
            3), and their reference coefficients (M, N) [m] at a stored instant.

    Returns ``sigma_max_MPa`` (largest bottom-fibre principal stress over the slab and the passage),
    ``x_sigma_max_m``, ``y_sigma_max_m`` (where it is), and per probe i (from 1) ``sigma_max_MPa_p<i>``
    (the probes' deflections come from the integrators, at every step).
    """
    basis, static = model.basis, model.static
    plate = basis.plate
    q = np.asarray(q, dtype=float).reshape(np.shape(q)[0], -1)
    P, x = np.asarray(P, dtype=float), np.asarray(x, dtype=float)
    n_t = q.shape[0]
    q_rem = remainder(model, q, P, x, q_static)
    # Under every axle on every path: the instant of the largest stress under a wheel.
    ref_under = model.reference_moments(model.under, P, x)  # (n_t, n_axles, n_paths, 3)
    if extra is not None:
        ref_under = ref_under + extra.under
    under = np.full(n_t, -np.inf)
    on = _effective_loads(P, x, plate.lx, model.margins) > 0.0
    for l in range(x.shape[1]):  # noqa: E741
        xl = np.clip(x[:, l], 0.0, plate.lx)
        for k, y in enumerate(model.paths_of(l)):
            dyn = np.stack(basis.moments_paired(q_rem, xl, np.full(n_t, y)), axis=-1)
            s1 = sigma_1(plate.h, dyn + ref_under[:, l, k])
            under = np.where(on[:, l], np.maximum(under, s1), under)
    out: dict[str, float] = {}
    s = point_stresses(model, q_rem, P, x, None if extra is None else extra.probes)
    # The slab is searched at the instant of the largest stress under a wheel and at that of the
    # largest at its transverse edges on the wheel paths (a wheel rolling on or off it).
    i_under = int(np.argmax(under)) if np.isfinite(under).any() else 0
    n_pr = len(model.probes)
    i_edge = int(np.argmax(s[:, n_pr:].max(axis=1))) if s.shape[1] > n_pr else i_under
    peak = None
    for i in dict.fromkeys((i_under, i_edge)):
        xg, yg = search_grid(plate, (static.M, static.N), None, model.patch_loads(P[i], x[i]))
        at = slice(i, i + 1)
        c_extra = None if extra is None else extra.coefficients(i)[None]
        moments = tuple(m[0] for m in moments_on_grid(model, q_rem[at], P[at], x[at], xg, yg, c_extra))
        found = peak_of_moments(plate.h, xg, yg, *moments)
        if peak is None or found.bottom > peak.bottom:
            peak = found
    assert peak is not None
    out["sigma_max_MPa"] = peak.bottom * 1e-6
    out["x_sigma_max_m"] = peak.x_bottom
    out["y_sigma_max_m"] = peak.y_bottom
    for k in range(n_pr):
        out[f"sigma_max_MPa_p{k + 1}"] = float(np.max(s[:, k]) * 1e-6)
    return out


@dataclass(frozen=True)
class _Extra:
    """Reference terms of a passage beyond one slab's tables (a road's joints): their moments under
    the axles (n_t, n_axles, n_paths, 3) and at the probes and edge points (n_t, n_points, 3)
    [N·m/m], and their reference coefficients −Σ_a z_a(t)·fields_a (M, N) [m] at a stored instant."""

    under: FloatArray
    probes: FloatArray | None
    z: FloatArray
    fields: FloatArray

    def coefficients(self, i: int | slice) -> FloatArray:
        """−Σ_a z_a·fields_a at stored instant i, (M, N) [m]; at the instants of a slice, (n, M, N)."""
        return -np.tensordot(self.z[i], self.fields, axes=1)


@dataclass(frozen=True, eq=False)
class SlabJoints:
    """The joint springs at one slab's faces in the road's static reference (:class:`RoadStressModel`).

    Attributes:
        springs: the springs' indices in the road's list, (n_adj,).
        sign: +1 on the slab's leave face (x = lx), −1 on its approach face (x = 0), (n_adj,).
        fields: K_s⁻¹·g_a [m per N], the slab's reference response to a unit face force at each
            spring (g_a its face function there, times ``sign``), (n_adj, M, N).
        along: the moments [N·m/m per N] of ``fields`` along each wheel path y on the slab model's
            x_grid (clipped to the slab), y → (n_adj, n_g, 3).
        at_probes: their moments at the slab model's probes and edge points, (n_adj, n_points, 3).
    """

    springs: NDArray[np.int64]
    sign: FloatArray
    fields: FloatArray
    along: dict[float, FloatArray]
    at_probes: FloatArray


@dataclass(frozen=True)
class RoadStressModel:
    """The stress model of a road of jointed slabs (docs/road.md, "Stresses"): one :class:`StressModel`
    per slab (its own free-edge basis and static reference, in its own coordinates, x from its leading
    edge), and the joints' springs between the slabs' static references.

    The road's modes are, slab by slab, combinations of that slab's own modes (p_s = V_s·q), so the
    one-slab decomposition holds slab by slab with the road's static responses:

        σ_s = σ_basis,s(V_s·(q − q_static)) + σ_ref,s(c_s),

    q_static the road's static modal response to the loads as the dynamics apply them, c_s slab s's
    part of the static response of the road of the slabs' reference models joined by the joints'
    springs. That road's stiffness is blockdiag(K_s) + Σ_a k_a·g_a·g_aᵀ (g_a the relative face
    deflection at spring a), so by the Woodbury identity c_s = u_s − Σ_a z_a·K_s⁻¹·g_a, u_s the
    isolated slab's reference response (its tables), z = S⁻¹·d, d_a = g_aᵀ·u the isolated slabs'
    relative face deflection at spring a, S = diag(1/k_a) + Gᵀ·K₀⁻¹·G (``capacitance``). A wheel on
    one slab thereby loads its neighbours through the joint in the reference too.

    Attributes:
        basis: the road's basis.
        slabs: each slab's stress model (equal slabs with the same faces and probes share one).
        joints: each slab's :class:`SlabJoints`.
        capacitance_inv: S⁻¹ [N/m], (n_springs, n_springs).
        probes: the probes (x, y) [m] in road coordinates.
        probe_slab: the slab of each probe; ``probe_index`` its index in that slab's model.
    """

    basis: RoadBasis
    slabs: tuple[StressModel, ...]
    joints: tuple[SlabJoints, ...]
    capacitance_inv: FloatArray
    probes: tuple[tuple[float, float], ...]
    probe_slab: tuple[int, ...]
    probe_index: tuple[int, ...]


def road_stress_model(
    basis: RoadBasis,
    paths: Sequence[float],
    offsets: ArrayLike,
    G: ArrayLike,
    options: StressOptions,
    *,
    spread: bool = False,
    axle_paths: Sequence[Sequence[float]] | None = None,
) -> RoadStressModel:
    """The stress model of a road (:class:`RoadStressModel`): :func:`stress_model` of each slab's own
    basis with the probes on it (``options.probes`` in road coordinates), the joints' springs between
    the slabs' reference models; the other arguments as :func:`stress_model`'s. Raises ValueError for
    a probe in a gap or off the road."""
    from pavedyn.slab.road import JOINT_QUADRATURE

    road = basis.road
    on = road.slab_at([p[0] for p in options.probes]) if options.probes else np.zeros(0, dtype=np.int64)
    for (xp, yp), s in zip(options.probes, on, strict=True):
        if s < 0 or not 0.0 <= yp <= road.width:
            raise ValueError(f"stress probe ({xp:g}, {yp:g}) m is not on a slab of the road")
    # The joints' springs (k > 0 only), and each slab's: (index, x of its face, y, sign).
    k_all: list[float] = []
    adjacent: list[list[tuple[int, float, float, float]]] = [[] for _ in road.slabs]
    for j, joint in enumerate(road.joints):
        ys, cs = joint.springs(road.width, road.gaps[j], JOINT_QUADRATURE)
        for y, c in zip(ys, cs, strict=True):
            if c > 0.0:
                adjacent[j].append((len(k_all), road.slabs[j].plate.lx, float(y), 1.0))
                adjacent[j + 1].append((len(k_all), 0.0, float(y), -1.0))
                k_all.append(float(c))
    all_paths = {float(y) for y in paths} | {float(y) for ps in (axle_paths or ()) for y in ps}
    S = np.diag(1.0 / np.asarray(k_all)) if k_all else np.zeros((0, 0))
    models: list[StressModel] = []
    joints: list[SlabJoints] = []
    shared: dict[tuple[object, ...], tuple[StressModel, SlabJoints]] = {}
    index = [0] * len(options.probes)
    for s, slab_basis in enumerate(basis.slab_bases):
        x0 = road.starts[s]
        mine = [k for k in range(len(options.probes)) if on[k] == s]
        for n, k in enumerate(mine):
            index[k] = n
        local = tuple((options.probes[k][0] - x0, options.probes[k][1]) for k in mine)
        faces = tuple((xf, yf, sg) for _, xf, yf, sg in adjacent[s])
        key = (road.slabs[s], local, faces)
        if key not in shared:  # equal slabs with the same faces and probes share their model and tables
            model = stress_model(
                slab_basis,
                paths,
                offsets,
                G,
                StressOptions(local, options.tyre_pressure, options.patch, options.static_functions),
                spread=spread,
                axle_paths=axle_paths,
                deflection_points=[(xf, yf) for xf, yf, _ in faces],
            )
            shared[key] = (model, _slab_joints(model, faces, all_paths))
        model, sj = shared[key]
        sj = SlabJoints(np.array([a for a, *_ in adjacent[s]], dtype=np.int64), *_fields_of(sj))
        if sj.springs.size:
            g = _face_functions(model.static, faces)
            S[np.ix_(sj.springs, sj.springs)] += np.einsum("aij,bij->ab", g, sj.fields)
        models.append(model)
        joints.append(sj)
    S_inv = np.asarray(np.linalg.inv(S), dtype=float) if k_all else S
    return RoadStressModel(
        basis, tuple(models), tuple(joints), S_inv, tuple(options.probes), tuple(int(i) for i in on),
        tuple(index),
    )  # fmt: skip


def _fields_of(sj: SlabJoints) -> tuple[FloatArray, FloatArray, dict[float, FloatArray], FloatArray]:
    return sj.sign, sj.fields, sj.along, sj.at_probes


def _face_functions(static: StaticSlab, faces: Sequence[tuple[float, float, float]]) -> FloatArray:
    """sign·X_i(x_f)·Y_j(y_f) of the reference model at each face point, (n_adj, M, N)."""
    f = np.asarray(faces, dtype=float).reshape(-1, 3)
    X, Y = static.fx.evaluate(f[:, 0]), static.fy.evaluate(f[:, 1])
    return np.einsum("a,ia,ja->aij", f[:, 2], X, Y)


def _slab_joints(
    model: StressModel, faces: Sequence[tuple[float, float, float]], paths: set[float]
) -> SlabJoints:
    """The joint fields of one slab's reference model (:class:`SlabJoints`, ``springs`` left empty)."""
    static = model.static
    n = len(faces)
    fields = static.solve(_face_functions(static, faces)) if n else np.zeros((0, static.M, static.N))
    xe = np.clip(model.x_grid, 0.0, static.plate.lx)
    along = {}
    for y in sorted(paths):
        along[y] = np.stack([m[:, :, 0] for m in static.moments_grid(fields, xe, [y])], axis=-1)
    at_probes = np.zeros((n, len(model.points), 3))
    for k, (xp, yp) in enumerate(model.points):
        at_probes[:, k] = np.stack([m[:, 0, 0] for m in static.moments_grid(fields, [xp], [yp])], axis=-1)
    return SlabJoints(np.zeros(0, dtype=np.int64), np.array([f[2] for f in faces]), fields, along, at_probes)


def _along(model: StressModel, table: FloatArray, x: FloatArray) -> FloatArray:
    """``table`` (n_adj, n_g, 3) on the model's x_grid, linearly interpolated at x (n_t,) [m] clipped to
    the slab (as the under-axle tables): (n_adj, n_t, 3)."""
    xg = model.x_grid
    h = xg[1] - xg[0]
    u = np.clip((np.clip(x, 0.0, model.basis.plate.lx) - xg[0]) / h, 0.0, xg.size - 1.0)
    i0 = np.minimum(np.floor(u).astype(np.int64), xg.size - 2)
    w = (u - i0)[None, :, None]
    return (1.0 - w) * table[:, i0] + w * table[:, i0 + 1]


@dataclass(frozen=True)
class RoadSlabTerms:
    """Slab s's share of a road's stored states: what the one-slab decomposition takes on that slab
    (:class:`RoadStressModel`), from :func:`road_slab_terms`.

    Attributes:
        slab: the slab's index s (from 0).
        model: the slab's own :class:`StressModel`.
        x0: the slab's leading edge x_s in road coordinates [m].
        p_rem: the dynamic remainder in the slab's own modal coordinates, V_s·(q − q_static), (n_t, n_s).
        x: the axle positions in the slab's coordinates, x − x_s [m], (n_t, n_axles).
        extra: the joints' reference terms on the slab (moments under the axles and at its probes, and
            their reference coefficients at a stored instant).
    """

    slab: int
    model: StressModel
    x0: float
    p_rem: FloatArray
    x: FloatArray
    extra: _Extra


def road_slab_terms(
    model: RoadStressModel, q: FloatArray, P: FloatArray, x: FloatArray, q_static: FloatArray
) -> Iterator[RoadSlabTerms]:
    """Each slab's :class:`RoadSlabTerms` of stored states over a road, slab by slab (one at a time:
    the remainder's slab coordinates take n_t × n_s values each): the one place the road's states are
    split into its slabs' for stresses (:func:`road_passage_stresses`; the fields and the peak-stress
    map of :mod:`pavedyn.fields`). Arguments as :func:`road_passage_stresses`'s."""
    basis, road = model.basis, model.basis.road
    n_t = np.shape(q)[0]
    q = np.asarray(q, dtype=float).reshape(n_t, -1)
    rem = q - np.asarray(q_static, dtype=float).reshape(n_t, -1)
    P, x = np.asarray(P, dtype=float), np.asarray(x, dtype=float)
    # z = S⁻¹·d, d the isolated references' relative face deflections at the springs.
    d = np.zeros((n_t, model.capacitance_inv.shape[0]))
    for s, (sm, sj) in enumerate(zip(model.slabs, model.joints, strict=True)):
        if sj.springs.size:
            assert sm.at_points_w is not None
            d[:, sj.springs] += sj.sign * sm.reference_moments(sm.at_points_w, P, x - road.starts[s])
    z = d @ model.capacitance_inv
    for s, (sm, sj) in enumerate(zip(model.slabs, model.joints, strict=True)):
        x0 = road.starts[s]
        xl = x - x0
        V = basis.vectors[basis.offsets[s] : basis.offsets[s + 1]]
        zs = z[:, sj.springs]
        under = np.zeros((n_t, *sm.under.shape[2:]))
        for l in range(x.shape[1]):  # noqa: E741
            for k, y in enumerate(sm.paths_of(l)):
                under[:, l, k] = -np.einsum("ta,atc->tc", zs, _along(sm, sj.along[float(y)], xl[:, l]))
        probes = -np.einsum("ta,apc->tpc", zs, sj.at_probes) if sm.points else None
        yield RoadSlabTerms(s, sm, x0, rem @ V.T, xl, _Extra(under, probes, zs, sj.fields))


def road_passage_stresses(
    model: RoadStressModel, q: FloatArray, P: FloatArray, x: FloatArray, q_static: FloatArray
) -> tuple[dict[str, float], FloatArray]:
    """The stress summary of a passage over a road, and the stress at every probe and stored instant
    (n_t, n_probes) [Pa].

    Args:
        model: the road's stress model (:func:`road_stress_model`).
        q: the road's modal coordinates at the stored instants, (n_t, n_modes).
        P: axle loads, downwards positive [N], (n_t, n_axles).
        x: axle positions in road coordinates [m], (n_t, n_axles).
        q_static: the road's static modal response to the loads as the dynamics apply them, shape of q
            (:func:`pavedyn.quasistatic.static_modal_response`).

    Returns per slab s (from 1) ``sigma_max_MPa_s<s>`` (the largest bottom-fibre principal stress over
    slab s and the passage, :func:`passage_stresses` on the slab with the joints' reference terms,
    :func:`road_slab_terms`), ``x_sigma_max_m_s<s>`` (road coordinates), ``y_sigma_max_m_s<s>``; the
    road's ``sigma_max_MPa`` (the largest of the slabs'), ``x_sigma_max_m``, ``y_sigma_max_m``; per probe
    ``sigma_max_MPa_p<i>``.
    """
    n_t = np.shape(q)[0]
    P, x = np.asarray(P, dtype=float), np.asarray(x, dtype=float)
    out: dict[str, float] = {}
    sigma = np.zeros((n_t, len(model.probes)))
    best = 0
    for terms in road_slab_terms(model, q, P, x, q_static):
        s, sm, x0, xl, p_rem = terms.slab, terms.model, terms.x0, terms.x, terms.p_rem
        values = passage_stresses(sm, p_rem, P, xl, np.zeros_like(p_rem), terms.extra)
        out[f"sigma_max_MPa_s{s + 1}"] = values["sigma_max_MPa"]
        out[f"x_sigma_max_m_s{s + 1}"] = values["x_sigma_max_m"] + x0
        out[f"y_sigma_max_m_s{s + 1}"] = values["y_sigma_max_m"]
        if values["sigma_max_MPa"] > out[f"sigma_max_MPa_s{best + 1}"]:
            best = s
        mine = [k for k, on in enumerate(model.probe_slab) if on == s]
        if mine:
            at = probe_stresses(sm, p_rem, P, xl, terms.extra.probes)
            for k in mine:
                sigma[:, k] = at[:, model.probe_index[k]]
    out["sigma_max_MPa"] = out[f"sigma_max_MPa_s{best + 1}"]
    out["x_sigma_max_m"] = out[f"x_sigma_max_m_s{best + 1}"]
    out["y_sigma_max_m"] = out[f"y_sigma_max_m_s{best + 1}"]
    for k in range(len(model.probes)):
        out[f"sigma_max_MPa_p{k + 1}"] = float(np.max(sigma[:, k]) * 1e-6)
    return out, sigma
