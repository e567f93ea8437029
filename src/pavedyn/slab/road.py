"""A road of jointed slabs: N free-edge slabs in a row along x, coupled by their joints.

Road coordinates: x from the leading edge of the first slab; slab i covers [x_i, x_i + lx_i], with the
joint opening ``gap`` between neighbours, x_{i+1} = x_i + lx_i + gap_i; y across, 0 ≤ y ≤ ly, the same
width for every slab. Each slab has its own plate (lx, h, E, ν, ρ), foundation (K, Gp) and free-edge
Rayleigh–Ritz basis (:class:`~pavedyn.slab.free_edge.FreeEdgeBasis`, M × N functions); the joints
(:mod:`pavedyn.slab.joints`) tie the leave face of slab i to the approach face of slab i + 1.

Assembly (docs/road.md). In the coordinates of every slab's own modes, stacked, p = [p_1; …; p_N], the
road's mass and stiffness are

    M = diag(m_ik),   K = diag(m_ik·ω_ik²) + Σ_joints Σ_points c·a·aᵀ,

a = [φ_i(lx_i, y) ; −φ_{i+1}(0, y)] the relative deflection of the faces per coordinate, c the joint's
springs at the points y (:meth:`~pavedyn.slab.joints.Joint.springs`). The slabs' modes span exactly
their Ritz spaces, so this is the Ritz system of the whole road in those functions; its eigenvectors V
(M-orthogonal, ω² ascending) are the road's modes, p = V·q. With k = 0 every road mode is one slab's
mode. Every slab has modal mass μ_i·lx_i·ly per mode; the road's modes are normalised to
Vᵀ·M·V = m_road·I, m_road = Σ μ_i·lx_i·ly (a uniform heave of a road of equal slabs is φ = 1).

Damping: the plate's 2·ω_b per mode needs one ω_b for all slabs (it is then 2·ω_b·M in any basis), and
the damping ratio ζ (2·ζ·ω_k per road mode) one ζ for all (docs/road.md, "A damping ratio over a road");
joint damping is a non-proportional term, Vᵀ·C·V in road modal coordinates
(:attr:`RoadBasis.joint_damping`), of which the integrators keep the diagonal
(:attr:`RoadBasis.joint_modal_damping`, the classical decoupling approximation; docs/road.md).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pavedyn.slab.joints import Joint
from pavedyn.slab.loads import Load, as_loads
from pavedyn.slab.plate import Foundation, Plate, radius_of_relative_stiffness

if TYPE_CHECKING:
    from pavedyn.slab.free_edge import FreeEdgeBasis  # scipy: imported when a basis is built

FloatArray = NDArray[np.float64]

MAX_ROAD_MODES = 4000
"""Most Σ M_i·N_i of a road: its eigenproblem is dense (4000² doubles are 128 MB; about 30 s)."""

EDGE_ROUNDING = 1e-12
"""How far outside a slab's interval, relative to the road's length, a point is still on its face: far
above the rounding of a sum of lengths and gaps (an ulp, 2.2e-16, per term), far below any physical
length (1e-10 m on a 100 m road)."""

JOINT_QUADRATURE = 48
"""Gauss–Legendre points across a joint for the distributed interlock and damping (the face functions
are products of N ≤ about 20 functions along y, exact to degree 95)."""


JOINT_DAMPING_LIMIT = 0.01
"""Largest dimensionless joint damping c/(ℓ·√(K·μ)) the integrators take on a joint at least K·ℓ stiff,
in proportion less on a softer one (:meth:`Road.joint_damping_limits`): they keep only the diagonal of
the joints' damping in the road's modes, which errs in proportion to it, and the more the softer the
joint (on an untied one, k = 0, the two slabs' equal modes pair up and any damping couples them): at
the limit by 0.05–3.5 % on the transfer function from a wheel at the face to the faces' relative
deflection, k/(K·ℓ) = 0.01–10 and dowels (docs/road.md, "Joint damping")."""


def joint_damping_scale(slab: RoadSlab) -> float:
    """ℓ·√(K·μ) [N·s/m per m] of a slab, ℓ = (D/K)^¼, μ = ρ·h: K·ℓ (the scale of a joint's k) over
    ω₀ = √(K/μ) (the slab's bounce on its foundation), the scale of a joint's damping."""
    p, f = slab.plate, slab.foundation
    return radius_of_relative_stiffness(p, f) * float(np.sqrt(f.K * p.mu))


def slab_intervals(lengths: Iterable[float], gaps: Iterable[float]) -> tuple[tuple[float, float], ...]:
    """The intervals [x_i, x_i + lx_i] [m] of slabs of lengths lx_i [m] in a row from x = 0, with the
    gaps [m] between neighbours: x_{i+1} = x_i + lx_i + gap_i."""
    out, x = [], 0.0
    for lx, gap in zip(lengths, [*gaps, 0.0], strict=False):
        out.append((x, x + float(lx)))
        x += float(lx) + float(gap)
    return tuple(out)


@dataclass(frozen=True)
class RoadSlab:
    """One slab of a road: its plate (lx its length, ly the road's width), foundation and basis size."""

    plate: Plate
    foundation: Foundation
    modes: tuple[int, int]


@dataclass(frozen=True)
class Road:
    """The road of a case: a pure description (no matrices).

    Attributes:
        slabs: the slabs in order along x.
        joints: one per pair of neighbours (len(slabs) − 1).
        gaps: the joint openings [m], one per joint (also the joint width z of the dowels).
        approach: rigid ground before the first slab [m] (the vehicle starts at x = −approach).
        exit: rigid ground after the last slab [m].
    """

    slabs: tuple[RoadSlab, ...]
    joints: tuple[Joint, ...]
    gaps: tuple[float, ...]
    approach: float = 0.0
    exit: float = 0.0

    def __post_init__(self) -> None:
        n = len(self.slabs)
        if n < 1:
            raise ValueError("Road: at least one slab")
        if len(self.joints) != n - 1 or len(self.gaps) != n - 1:
            raise ValueError(
                f"Road: {n} slabs need {n - 1} joints and gaps, got {len(self.joints)} and {len(self.gaps)}"
            )
        widths = {s.plate.ly for s in self.slabs}
        if len(widths) > 1:
            raise ValueError(
                f"Road: slabs of different widths ly = {sorted(widths)} m; a joint ties two faces of the "
                "same width (lanes of different widths are not modelled)"
            )
        omega_b = {s.plate.omega_b for s in self.slabs}
        if len(omega_b) > 1:
            raise ValueError(
                f"Road: slabs with different omega_b = {sorted(omega_b)} rad/s; the integrators damp every "
                "mode with one 2·ω_b, which only one ω_b for all slabs keeps exact"
            )
        zeta = {s.plate.zeta for s in self.slabs}
        if len(zeta) > 1:
            raise ValueError(
                f"Road: slabs with different zeta = {sorted(zeta)}; a mode of the road spans its slabs, so "
                "it is damped at one ratio of critical, the same for all slabs (docs/road.md)"
            )
        for name, values in (("gaps", self.gaps), ("approach", (self.approach,)), ("exit", (self.exit,))):
            if not all(v >= 0.0 for v in values):
                raise ValueError(f"Road.{name} must be non-negative, got {values!r}")

    def joint_damping_limits(self) -> tuple[float, ...]:
        """The largest damping [N·s/m per m] each joint may have: :data:`JOINT_DAMPING_LIMIT` times
        the smaller :func:`joint_damping_scale` of its two slabs, times min(1, k_j/(K·ℓ)) with k_j the
        joint's stiffness per metre (interlock and dowels) and K·ℓ the smaller of its slabs' (0 on an
        untied joint: no damping)."""
        scales = [joint_damping_scale(slab) for slab in self.slabs]
        kls = [s.foundation.K * radius_of_relative_stiffness(s.plate, s.foundation) for s in self.slabs]
        out = []
        for j, joint in enumerate(self.joints):
            _, c = joint.springs(self.width, self.gaps[j], JOINT_QUADRATURE)
            tie = float(np.sum(c)) / self.width / min(kls[j], kls[j + 1])
            out.append(JOINT_DAMPING_LIMIT * min(scales[j], scales[j + 1]) * min(1.0, tie))
        return tuple(out)

    @property
    def width(self) -> float:
        """ly [m], the same for every slab."""
        return self.slabs[0].plate.ly

    @property
    def starts(self) -> tuple[float, ...]:
        """x_i of each slab's leading edge [m]."""
        return tuple(lo for lo, _ in self.intervals)

    @property
    def intervals(self) -> tuple[tuple[float, float], ...]:
        """The loaded intervals (x_start, x_end) [m], one per slab; between them the gaps."""
        return slab_intervals([s.plate.lx for s in self.slabs], self.gaps)

    @property
    def length(self) -> float:
        """x of the last slab's trailing edge [m]."""
        return self.intervals[-1][1]

    @property
    def faults(self) -> tuple[float, ...]:
        """The faulting fault_m of each joint [m] (the surface's step; no dynamics in the slabs)."""
        return tuple(j.fault_m for j in self.joints)

    def slab_at(self, x: ArrayLike) -> NDArray[np.int64]:
        """Index of the slab each x [m] lies on, −1 in a gap or off the road (a face shared by two
        slabs, gap 0, belongs to the first). A point within rounding of a slab's face (EDGE_ROUNDING
        of the road's length) is on that slab: the faces are sums of lengths and gaps, and the same
        sum taken in another order can land an ulp outside."""
        xa = np.asarray(x, dtype=float)
        out = np.full(xa.shape, -1, dtype=np.int64)
        tol = EDGE_ROUNDING * max(1.0, self.length)
        for i, (lo, hi) in reversed(list(enumerate(self.intervals))):
            out[(xa >= lo - tol) & (xa <= hi + tol)] = i
        return out


@dataclass(frozen=True)
class RoadBasis:
    """The modes of a road of jointed free-edge slabs (module docstring), with the interface of a
    tabulated modal basis (:class:`~pavedyn.slab.protocol.ModalBasis`) over road coordinates.

    Attributes:
        road: the road.
        max_modes: keep at most this many road modes (the lowest); None: all Σ M_i·N_i.
    """

    road: Road
    max_modes: int | None = None

    def __post_init__(self) -> None:
        total = sum(s.modes[0] * s.modes[1] for s in self.road.slabs)
        if total > MAX_ROAD_MODES:
            raise ValueError(
                f"RoadBasis: {total} slab modes in all, more than {MAX_ROAD_MODES} (a dense eigenproblem)"
            )
        if self.max_modes is not None and not (isinstance(self.max_modes, int) and self.max_modes >= 1):
            raise ValueError(f"RoadBasis.max_modes must be an integer ≥ 1 or None, got {self.max_modes!r}")

    # -- the slabs and the assembly ---------------------------------------------------------------

    @cached_property
    def slab_bases(self) -> tuple[FreeEdgeBasis, ...]:
        """Each slab's free-edge basis (equal slabs share one)."""
        from pavedyn.slab.free_edge import FreeEdgeBasis

        cache: dict[RoadSlab, FreeEdgeBasis] = {}
        for s in self.road.slabs:
            if s not in cache:
                cache[s] = FreeEdgeBasis(s.plate, s.foundation, s.modes[0], s.modes[1], "free")
        return tuple(cache[s] for s in self.road.slabs)

    @cached_property
    def offsets(self) -> tuple[int, ...]:
        """Where each slab's coordinates start in the stacked vector p, plus the total at the end."""
        out = [0]
        for b in self.slab_bases:
            out.append(out[-1] + b.n_modes)
        return tuple(out)

    def _face(self, i: int, side: str, y: FloatArray) -> FloatArray:
        """φ of slab i's modes on its leave (x = lx) or approach (x = 0) face at y, shape (n_i, len y)."""
        b = self.slab_bases[i]
        x = b.plate.lx if side == "leave" else 0.0
        return b.shapes_at(np.full(y.shape, x), y)

    def _joint_points(self, constants: str) -> list[tuple[slice, FloatArray, FloatArray]]:
        """Per joint with any nonzero constant: the rows of its two slabs in the stacked coordinates, a
        (their n_i + n_{i+1} coordinates, n_points) the relative deflection of the faces at each point,
        and c (n_points,) the joint's springs (``"springs"`` [N/m]) or dashpots (``"dashpots"``
        [N·s/m]) there: the joint's energy (or dissipation) is ½·Σ_p c_p·(a_pᵀ·p)²."""
        out = []
        width = self.road.width
        for j, joint in enumerate(self.road.joints):
            if constants == "springs":
                y, c = joint.springs(width, self.road.gaps[j], JOINT_QUADRATURE)
            else:
                y, c = joint.dashpots(width, JOINT_QUADRATURE)
            if not np.any(c):
                continue
            a = np.concatenate([self._face(j, "leave", y), -self._face(j + 1, "approach", y)])
            out.append((slice(self.offsets[j], self.offsets[j + 2]), a, c))
        return out

    def _joint_matrix(self, constants: str) -> FloatArray:
        """Σ over joints of c·a·aᵀ in the stacked slab coordinates (:meth:`_joint_points`)."""
        n = self.offsets[-1]
        out = np.zeros((n, n))
        for sl, a, c in self._joint_points(constants):
            out[sl, sl] += (a * c) @ a.T
        return out

    @cached_property
    def slab_masses(self) -> FloatArray:
        """Modal masses m_ik [kg] of the stacked slab coordinates, shape (Σ n_i,)."""
        return np.concatenate([b.modal_mass for b in self.slab_bases])

    @cached_property
    def stiffness_matrix(self) -> FloatArray:
        """The road's stiffness K [N/m] in the stacked slab coordinates (module docstring)."""
        diag = np.concatenate([b.modal_mass * b.omega2 for b in self.slab_bases])
        return np.diag(diag) + self._joint_matrix("springs")

    @property
    def road_mass(self) -> float:
        """m_road = Σ μ_i·lx_i·ly [kg], every road mode's modal mass."""
        return float(sum(s.plate.mu * s.plate.lx * s.plate.ly for s in self.road.slabs))

    @cached_property
    def _solution(self) -> tuple[FloatArray, FloatArray]:
        import scipy.linalg

        m = self.slab_masses
        # Mass-normalised coordinates r = √m·p turn K·p = ω²·M·p into a standard symmetric problem.
        s = 1.0 / np.sqrt(m)
        Kt = self.stiffness_matrix * s[:, None] * s[None, :]
        w2, U = scipy.linalg.eigh(0.5 * (Kt + Kt.T))
        n = w2.size if self.max_modes is None else min(int(self.max_modes), w2.size)
        V = (U[:, :n] * s[:, None]) * np.sqrt(self.road_mass)
        big = np.argmax(np.abs(V), axis=0)
        sign = np.sign(V[big, np.arange(n)])
        sign[sign == 0.0] = 1.0
        return w2[:n], V * sign[None, :]

    @property
    def vectors(self) -> FloatArray:
        """V (Σ n_i, n_modes): the stacked slab coordinates of each road mode."""
        return self._solution[1]

    def slab_coordinates(self, q: ArrayLike, i: int) -> FloatArray:
        """Slab i's own modal coordinates (…, n_i) of the road's modal coordinates q (…, n_modes)."""
        qa = self._check_q(q)
        V = self.vectors[self.offsets[i] : self.offsets[i + 1]]
        return np.asarray(qa @ V.T, dtype=float)

    @cached_property
    def joint_damping(self) -> FloatArray:
        """Vᵀ·C·V [N·s/m] of the joints' dashpots in road modal coordinates, (n_modes, n_modes): not
        diagonal in general (the integrators keep its diagonal, :attr:`joint_modal_damping`)."""
        C = self._joint_matrix("dashpots")
        return np.asarray(self.vectors.T @ C @ self.vectors, dtype=float)

    @property
    def has_joint_damping(self) -> bool:
        """Whether any joint has a dashpot (``Joint.damping`` > 0)."""
        return any(j.damping > 0.0 for j in self.road.joints)

    @cached_property
    def joint_modal_damping(self) -> FloatArray:
        """The joints' dashpots as each road mode's own damping, (Vᵀ·C·V)_kk/m_road [1/s], (n_modes,):
        the diagonal of :attr:`joint_damping`, the classical decoupling approximation (the off-diagonal
        terms dropped), which the integrators add to every mode's 2·ω_b (docs/road.md, "Joint damping":
        where it holds). Zeros without dashpots. Taken point by point, Σ_p c_p·(a_pᵀ·V)², not from the full
        product. Raises ValueError for a joint damped beyond :meth:`Road.joint_damping_limits`."""
        limits = self.road.joint_damping_limits()
        for j, (joint, most) in enumerate(zip(self.road.joints, limits, strict=True)):
            if joint.damping > most:
                raise ValueError(
                    f"joint {j + 1}: damping = {joint.damping:g} N·s/m per m is more than the integrators "
                    f"take, {most:.3g} ({JOINT_DAMPING_LIMIT:g}·ℓ·√(K·μ)·min(1, k/(K·ℓ))): they keep the "
                    "diagonal of the joints' damping in the road's modes, which beyond that errs by more "
                    'than a few per cent on the joint\'s motion (docs/road.md, "Joint damping")'
                )
        out = np.zeros(self.n_modes)
        for sl, a, c in self._joint_points("dashpots"):
            b = a.T @ self.vectors[sl]
            out += c @ (b * b)
        return out / self.road_mass

    # -- the ModalBasis interface -------------------------------------------------------------------

    @property
    def plate(self) -> Plate:
        """The road's extent as a plate: lx the road's length, ly its width, the first slab's material
        and damping ω_b, ζ (each slab's own plate is ``road.slabs[i].plate``; moments use it)."""
        p = self.road.slabs[0].plate
        return Plate(self.road.length, p.ly, p.h, p.E, p.nu, p.rho, p.omega_b, p.zeta)

    @property
    def foundation(self) -> Foundation:
        """The first slab's foundation (each slab's own is ``road.slabs[i].foundation``)."""
        return self.road.slabs[0].foundation

    @property
    def n_modes(self) -> int:
        return int(self._solution[0].size)

    @property
    def M(self) -> int:
        return self.n_modes

    @property
    def N(self) -> int:
        return 1

    @property
    def omega2(self) -> FloatArray:
        """Squared circular frequencies of the road's modes [rad²/s²], ascending, (n_modes,)."""
        return self._solution[0]

    @property
    def modal_mass(self) -> FloatArray:
        """Modal masses m_road [kg], (n_modes,)."""
        return np.full(self.n_modes, self.road_mass)

    def _check_q(self, q: ArrayLike) -> FloatArray:
        qa = np.asarray(q, dtype=float)
        if qa.ndim == 0 or qa.shape[-1] != self.n_modes:
            raise ValueError(f"q must have shape (..., {self.n_modes}), got {qa.shape}")
        return qa

    def _local(self, i: int, x: FloatArray) -> FloatArray:
        return x - self.road.starts[i]

    def shapes_at(self, x: ArrayLike, y: ArrayLike) -> FloatArray:
        """φ_k at road points (x, y) [m] (broadcast), shape (n_modes, *shape); 0 in gaps and off the road."""
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        xf, yf = xb.ravel(), yb.ravel()
        out = np.zeros((self.n_modes, xf.size))
        on = self.road.slab_at(xf)
        for i, b in enumerate(self.slab_bases):
            m = on == i
            if m.any():
                V = self.vectors[self.offsets[i] : self.offsets[i + 1]]
                out[:, m] = V.T @ b.shapes_at(self._local(i, xf[m]), yf[m])
        return out.reshape(self.n_modes, *xb.shape)

    def path_table(self, y: float, x_grid: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """φ_k(x, y) and ∂φ_k/∂x [1/m] along the wheel path y over road x, each (n_modes, n_x)."""
        xg = np.asarray(x_grid, dtype=float)
        phi = np.zeros((self.n_modes, xg.size))
        dphi = np.zeros_like(phi)
        on = self.road.slab_at(xg)
        for i, b in enumerate(self.slab_bases):
            m = on == i
            if m.any():
                V = self.vectors[self.offsets[i] : self.offsets[i + 1]]
                p, d = b.path_table(y, self._local(i, xg[m]))
                phi[:, m] = V.T @ p
                dphi[:, m] = V.T @ d
        return phi, dphi

    def deflection(self, q: ArrayLike, x: ArrayLike, y: ArrayLike) -> FloatArray:
        """w = Σ q_k·φ_k(x, y) [m] at road points; q (…, n_modes), x and y broadcast."""
        qa = self._check_q(q)
        phi = self.shapes_at(x, y)
        return np.asarray(np.tensordot(qa, phi, axes=(-1, 0)), dtype=float)

    def _per_slab(self, q: ArrayLike, x: ArrayLike, y: ArrayLike, paired: bool) -> tuple[FloatArray, ...]:
        """(Mx, My, Mxy) [N·m/m] at road points, each slab's with its own D and ν; 0 in gaps."""
        qa = self._check_q(q)
        xb, yb = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        on = self.road.slab_at(xb)
        shape = xb.shape if paired else (*qa.shape[:-1], *xb.shape)
        out = [np.zeros(shape) for _ in range(3)]
        for i, b in enumerate(self.slab_bases):
            m = on == i
            if not m.any():
                continue
            if paired:
                qi = self.slab_coordinates(qa[m], i)
                parts = b.moments_paired(qi, self._local(i, xb[m]), yb[m])
            else:
                parts = b.moments(self.slab_coordinates(qa, i), self._local(i, xb[m]), yb[m])
            for o, v in zip(out, parts, strict=True):
                o[..., m] = v
        return tuple(out)

    def moments(self, q: ArrayLike, x: ArrayLike, y: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Bending and twisting moments (Mx, My, Mxy) [N·m/m] at road points (positive sags)."""
        Mx, My, Mxy = self._per_slab(q, x, y, paired=False)
        return Mx, My, Mxy

    def moments_paired(
        self, q: ArrayLike, x: ArrayLike, y: ArrayLike
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(Mx, My, Mxy) [N·m/m] of the state q[k] (n, n_modes) at its own point (x[k], y[k]), each (n,)."""
        Mx, My, Mxy = self._per_slab(q, x, y, paired=True)
        return Mx, My, Mxy

    def deflection_grid(self, q: ArrayLike, x: ArrayLike, y: ArrayLike) -> FloatArray:
        """w [m] on the grid x (nx,) × y (ny,), shape (…, nx, ny)."""
        xg, yg = np.meshgrid(np.asarray(x, dtype=float), np.asarray(y, dtype=float), indexing="ij")
        return self.deflection(q, xg, yg)

    def moments_grid(
        self, q: ArrayLike, x: ArrayLike, y: ArrayLike
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(Mx, My, Mxy) [N·m/m] on the grid x (nx,) × y (ny,), each (…, nx, ny)."""
        xg, yg = np.meshgrid(np.asarray(x, dtype=float), np.asarray(y, dtype=float), indexing="ij")
        return self.moments(q, xg, yg)

    def interval_tables(
        self, y: float, spacing: float
    ) -> tuple[tuple[FloatArray, FloatArray, FloatArray], ...]:
        """Per slab, the grid x [m] over [x_i, x_i + lx_i] (nodes on both faces, at most ``spacing`` [m]
        apart) and φ_k, ∂φ_k/∂x [1/m] on it along the wheel path y, each (n_modes, n_x): tables to
        interpolate within one slab. One table over the whole road (:meth:`path_table` on one grid)
        would interpolate across the faces, where φ jumps to 0 in the gap: a passage through today's
        one-table kernels smears each entry over one cell (measured: a moving force entering a second
        slab with k = 0 deflects it 2.4 % off the isolated slab with 3001 points over 10 m, 0.65 % with
        12001)."""
        if not spacing > 0.0:
            raise ValueError(f"interval_tables: spacing must be positive, got {spacing!r}")
        out = []
        for i, b in enumerate(self.slab_bases):
            lx = b.plate.lx
            local = np.linspace(0.0, lx, int(np.ceil(lx / spacing * (1.0 - 1e-12))) + 1)
            V = self.vectors[self.offsets[i] : self.offsets[i + 1]]
            p, d = b.path_table(y, local)
            out.append((local + self.road.starts[i], V.T @ p, V.T @ d))
        return tuple(out)

    def face_deflections(self, q: ArrayLike, joint: int, y: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """(w on the approach slab's leave face, w on the next slab's approach face) [m] of joint
        ``joint`` (0 for the first) at y [m], for modal coordinates q (…, n_modes): the two deflections
        of a joint's load transfer efficiency."""
        qa = self._check_q(q)
        ya = np.asarray(y, dtype=float)
        shape = (*qa.shape[:-1], *ya.shape)
        Va = self.vectors[self.offsets[joint] : self.offsets[joint + 1]]
        Vl = self.vectors[self.offsets[joint + 1] : self.offsets[joint + 2]]
        wa = np.tensordot(qa @ Va.T, self._face(joint, "leave", ya.ravel()), axes=(-1, 0))
        wl = np.tensordot(qa @ Vl.T, self._face(joint + 1, "approach", ya.ravel()), axes=(-1, 0))
        return wa.reshape(shape), wl.reshape(shape)

    def joint_shear(self, q: ArrayLike, joint: int, y: ArrayLike) -> FloatArray:
        """Shear force per metre of joint [N/m] the aggregate interlock passes at y [m] from the
        approach slab to the next, k·Δ(y), Δ = w(approach slab's face) − w(next slab's face)."""
        wa, wl = self.face_deflections(q, joint, y)
        return np.asarray(self.road.joints[joint].k * (wa - wl), dtype=float)

    def dowel_forces(self, q: ArrayLike, joint: int) -> FloatArray:
        """Shear force [N] each dowel of joint ``joint`` passes to the next slab, k_d·Δ(y_d), shape
        (…, n_dowels); empty without dowels."""
        j = self.road.joints[joint]
        if j.dowels is None:
            return np.zeros((*np.shape(q)[:-1], 0))
        yd = j.dowels.positions(self.road.width)
        wa, wl = self.face_deflections(q, joint, yd)
        return np.asarray(j.dowels.stiffness(self.road.gaps[joint]) * (wa - wl), dtype=float)

    def modal_force(self, loads: Load | Iterable[Load]) -> FloatArray:
        """Generalised forces f_k = ∫∫ p·φ_k dA [N] of loads in road coordinates, (n_modes,); a patch
        over a joint loads each slab with its own part (none falls into the gap)."""
        out = np.zeros(self.n_modes)
        items = as_loads(loads)
        # A point force on a face shared by two slabs (gap 0) loads the first one only; one within
        # rounding of its slab's face (Road.slab_at) is on the face.
        home = self.road.slab_at([ld.x for ld in items])
        for i, b in enumerate(self.slab_bases):
            x0, lx = self.road.starts[i], self.road.slabs[i].plate.lx
            local = [
                Load(ld.P, min(max(ld.x - x0, 0.0), lx), ld.y)
                if ld.is_point
                else Load(ld.P, ld.x - x0, ld.y, ld.a, ld.b)
                for ld, at in zip(items, home, strict=True)
                if not ld.is_point or at == i
            ]
            V = self.vectors[self.offsets[i] : self.offsets[i + 1]]
            out += V.T @ b.modal_force(local)
        return out

    def static_response(self, loads: Load | Iterable[Load]) -> FloatArray:
        """Static modal coordinates q_k = f_k/(m_k·ω_k²) [m] under the loads, (n_modes,)."""
        return self.modal_force(loads) / (self.modal_mass * self.omega2)


def static_lte(basis: RoadBasis, joint: int, y: float, load: Load | None = None) -> float:
    """Static load transfer efficiency of joint ``joint`` (0 for the first): w(leave face)/w(approach
    face), both on the wheel path y [m], under a wheel at the approach face (the falling-weight
    definition, FHWA-RD-02-088, eq. 1, for a moving wheel). ``load`` defaults to a point force of 50 kN
    at (x_end of the approach slab, y); the ratio does not depend on its size."""
    ld = Load(5e4, basis.road.intervals[joint][1], y) if load is None else load
    wa, wl = basis.face_deflections(basis.static_response(ld), joint, y)
    return float(wl / wa)


def lte_curve(
    slab: RoadSlab, k_over_kl: ArrayLike, y: float, gap: float = 0.01, load: Load | None = None
) -> FloatArray:
    """Static LTE (:func:`static_lte`) of the joint between two copies of ``slab`` with aggregate
    interlock k = (k/(K·ℓ))·K·ℓ [N/m per m], ℓ = (D/K)^¼, for each dimensionless k/(K·ℓ) given; the
    curve to set beside Crovetti's fit (:func:`pavedyn.slab.westergaard.crovetti_lte`)."""
    p, f = slab.plate, slab.foundation
    kl = f.K * radius_of_relative_stiffness(p, f)
    out = []
    for r in np.atleast_1d(np.asarray(k_over_kl, dtype=float)):
        basis = RoadBasis(Road((slab, slab), (Joint(float(r) * kl),), (gap,)))
        out.append(static_lte(basis, 0, y, load))
    return np.asarray(out)
