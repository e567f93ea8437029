"""One-dimensional Ritz function families on 0 ≤ s ≤ L, the factors of the tensor-product plate bases.

Each family gives n mutually orthogonal functions X_i with ∫₀ᴸ X_i² ds = L, their first and second
derivatives, and their integrals over sub-intervals. Each is symmetric or antisymmetric about s = L/2
(``parity`` 0 or 1), which lets the plate eigenproblem split into four parity classes.

- :class:`FreeFreeBeamFunctions`: the rigid-body functions 1 and √3·(2s/L − 1), then the free–free beam
  eigenfunctions cos βs + cosh βs − σ·(sin βs + sinh βs), cos βL·cosh βL = 1 (Blevins, *Formulas for
  Natural Frequency and Mode Shape*, 1979, table 8-1), written in a form that stays exact for high
  orders, and optionally a few *edge functions*. Every beam function has X″ = X‴ = 0 at both ends, so a
  tensor product of them forces w_yy = 0 along the edges y = 0, ly, where the free plate has
  w_yy = −ν·w_xx instead: the energy still converges, but the edge moments do not (My stays near
  ν·Mx on a free edge, and Mx there comes out too large by up to 1/(1 − ν²)). The edge functions are
  the Legendre polynomials P2…P5 of 2s/L − 1 made orthogonal to all the other functions; they carry the
  missing end curvature and shear.
- :class:`SineFunctions`: √2·sin(iπs/L), the simply supported family of the paper's basis.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

FloatArray = NDArray[np.float64]


def free_free_roots(n: int) -> FloatArray:
    """The first ``n`` positive roots z_k of cos z·cosh z = 1 (4.7300, 7.8532, 10.9956, …)."""
    out = np.empty(n)
    for k in range(1, n + 1):
        guess = (k + 0.5) * np.pi
        # cos z − 1/cosh z changes sign within ±0.4 of (k + ½)π and never overflows.
        out[k - 1] = brentq(lambda z: np.cos(z) - 1.0 / np.cosh(z), guess - 0.4, guess + 0.4, xtol=1e-15)
    return out


@dataclass(frozen=True)
class FreeFreeBeamFunctions:
    """Rigid-body, free–free beam and (optionally) edge functions on [0, L], orthogonal, ∫X_i² = L.

    Attributes:
        length: L [m].
        n: number of functions in all (1: heave only; 2: heave and rotation; then bending functions).
        n_edge: how many of the n are edge functions (0 … 4, from P2, P3, P4, P5 in turn); they come
            last, after the 2 rigid-body and the n − 2 − n_edge bending functions.
    """

    length: float
    n: int
    n_edge: int = 0

    def __post_init__(self) -> None:
        if not self.length > 0.0:
            raise ValueError(f"FreeFreeBeamFunctions.length must be positive, got {self.length!r}")
        if int(self.n) != self.n or self.n < 1:
            raise ValueError(f"FreeFreeBeamFunctions.n must be an integer ≥ 1, got {self.n!r}")
        top = max(0, min(4, self.n - 2))
        if int(self.n_edge) != self.n_edge or not 0 <= self.n_edge <= top:
            raise ValueError(
                f"FreeFreeBeamFunctions.n_edge must be an integer in 0 … {top} for n = {self.n}, "
                f"got {self.n_edge!r}"
            )

    @property
    def n_beam(self) -> int:
        """Number of bending (beam) functions."""
        return max(self.n - 2 - self.n_edge, 0)

    @property
    def parity(self) -> NDArray[np.int64]:
        """0 for functions symmetric about L/2, 1 for antisymmetric ones, shape (n,)."""
        core = np.arange(self.n - self.n_edge) % 2
        return np.concatenate([core, np.arange(2, 2 + self.n_edge) % 2]).astype(np.int64)

    @cached_property
    def _elastic(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """β_k [1/m], σ_k, and the coefficients A_k, B_k of the two end layers, per bending function.

        With ξ = β·s: cosh ξ − σ·sinh ξ = A·e^(ξ−βL) + B·e^(−ξ), A = (1 − σ)·e^(βL)/2, B = (1 + σ)/2.
        A is formed from cos βL − sin βL − e^(−βL) directly, because 1 − σ itself is lost to round-off
        for βL beyond about 20.
        """
        z = free_free_roots(self.n_beam)
        e = np.exp(-z)
        A = (np.cos(z) - np.sin(z) - e) / (1.0 - e * e - 2.0 * np.sin(z) * e)
        sigma = 1.0 - 2.0 * A * e
        B = 0.5 * (1.0 + sigma)
        beta = z / self.length
        # ∫₀ᴸ X² = L holds for this form (X(0) = 2) without rescaling; the tests check it.
        return beta, sigma, A, B

    @property
    def beta(self) -> FloatArray:
        """Wave numbers β_k = z_k/L of the bending functions [1/m], shape (n_beam,)."""
        return self._elastic[0]

    @cached_property
    def _edge(self) -> tuple[FloatArray, FloatArray]:
        """Edge functions as Σ_d A[e, d]·P_d(2s/L − 1) + Σ_i Bc[e, i]·X_i(s), X_i the other functions.

        Gram–Schmidt of P2…P5 against the rigid-body and bending functions and each other, in the
        Gauss–Legendre inner product of :func:`gram_matrices`, done twice: the residuals are small (the
        beam functions nearly span the polynomials), so one pass leaves visible round-off.
        """
        m = self.n - self.n_edge
        t, wq = np.polynomial.legendre.leggauss(4 * self.n + 80)
        s = 0.5 * self.length * (t + 1.0)
        wq = 0.5 * self.length * wq
        core = self._core(s, 0)
        A = np.zeros((self.n_edge, 6))
        Bc = np.zeros((self.n_edge, m))
        vals = np.zeros((self.n_edge, s.size))
        for e in range(self.n_edge):
            A[e, 2 + e] = 1.0
            v = np.polynomial.legendre.legval(t, A[e])
            for _ in range(2):
                c = (core * wq) @ v / self.length
                Bc[e] -= c
                v = v - c @ core
                for f in range(e):
                    d = float(np.sum(vals[f] * v * wq)) / self.length
                    A[e] -= d * A[f]
                    Bc[e] -= d * Bc[f]
                    v = v - d * vals[f]
            norm = np.sqrt(float(np.sum(v * v * wq)) / self.length)
            A[e] /= norm
            Bc[e] /= norm
            vals[e] = v / norm
        return A, Bc

    def evaluate(self, s: ArrayLike, order: int = 0) -> FloatArray:
        """d^order X_i/ds^order at ``s`` [m^-order], shape (n, *s.shape), for order 0, 1 or 2."""
        if order not in (0, 1, 2):
            raise ValueError(f"derivative order must be 0, 1 or 2, got {order!r}")
        s = np.asarray(s, dtype=float)
        core = self._core(s, order)
        if self.n_edge == 0:
            return core
        A, Bc = self._edge
        t = 2.0 * s / self.length - 1.0
        leg = np.polynomial.legendre
        poly = np.stack([leg.legval(t, leg.legder(a, order)) if order else leg.legval(t, a) for a in A])
        edge = (2.0 / self.length) ** order * poly + np.tensordot(Bc, core, axes=1)
        return np.concatenate([core, edge])

    def _core(self, s: FloatArray, order: int) -> FloatArray:
        """The rigid-body and bending functions (all but the edge functions) and their derivatives."""
        L = self.length
        out = np.zeros((self.n - self.n_edge, *s.shape))
        if order == 0:
            out[0] = 1.0
        if self.n > 1:
            if order == 0:
                out[1] = np.sqrt(3.0) * (2.0 * s / L - 1.0)
            elif order == 1:
                out[1] = 2.0 * np.sqrt(3.0) / L
        if self.n_beam > 0:
            beta, sigma, A, B = self._elastic
            shape = (-1, *([1] * s.ndim))
            xi = np.multiply.outer(beta, s)
            bL = (beta * L).reshape(shape)
            sg = sigma.reshape(shape)
            Ae = A.reshape(shape) * np.exp(xi - bL)
            Be = B.reshape(shape) * np.exp(-xi)
            c, sn = np.cos(xi), np.sin(xi)
            bk = beta.reshape(shape)
            if order == 0:
                out[2:] = c - sg * sn + Ae + Be
            elif order == 1:
                out[2:] = bk * (-sn - sg * c + Ae - Be)
            else:
                out[2:] = bk**2 * (-c + sg * sn + Ae + Be)
        return out

    def antiderivative(self, s: ArrayLike) -> FloatArray:
        """∫₀^s X_i [m] up to a constant per function, shape (n, *s.shape)."""
        s = np.asarray(s, dtype=float)
        core = self._core_antiderivative(s)
        if self.n_edge == 0:
            return core
        A, Bc = self._edge
        t = 2.0 * s / self.length - 1.0
        leg = np.polynomial.legendre
        poly = np.stack([leg.legval(t, leg.legint(a)) for a in A])
        edge = 0.5 * self.length * poly + np.tensordot(Bc, core, axes=1)
        return np.concatenate([core, edge])

    def _core_antiderivative(self, s: FloatArray) -> FloatArray:
        L = self.length
        out = np.zeros((self.n - self.n_edge, *s.shape))
        out[0] = s
        if self.n > 1:
            out[1] = np.sqrt(3.0) * (s * s / L - s)
        if self.n_beam > 0:
            beta, sigma, A, B = self._elastic
            shape = (-1, *([1] * s.ndim))
            xi = np.multiply.outer(beta, s)
            bL = (beta * L).reshape(shape)
            Ae = A.reshape(shape) * np.exp(xi - bL)
            Be = B.reshape(shape) * np.exp(-xi)
            out[2:] = (np.sin(xi) + sigma.reshape(shape) * np.cos(xi) + Ae - Be) / beta.reshape(shape)
        return out

    def integral(self, lo: float, hi: float) -> FloatArray:
        """∫_lo^hi X_i ds [m], shape (n,); zero if hi ≤ lo."""
        if hi <= lo:
            return np.zeros(self.n)
        F = self.antiderivative(np.array([lo, hi]))
        return F[:, 1] - F[:, 0]


@dataclass(frozen=True)
class SineFunctions:
    """√2·sin(iπs/L), i = 1 … n, on [0, L], ∫X_i² = L: the simply supported family.

    Attributes:
        length: L [m].
        n: number of functions.
    """

    length: float
    n: int

    def __post_init__(self) -> None:
        if not self.length > 0.0:
            raise ValueError(f"SineFunctions.length must be positive, got {self.length!r}")
        if int(self.n) != self.n or self.n < 1:
            raise ValueError(f"SineFunctions.n must be an integer ≥ 1, got {self.n!r}")

    @property
    def parity(self) -> NDArray[np.int64]:
        """0 for functions symmetric about L/2 (odd i), 1 for antisymmetric ones, shape (n,)."""
        return (np.arange(self.n) % 2).astype(np.int64)

    @property
    def k(self) -> FloatArray:
        """Wave numbers iπ/L [1/m], shape (n,)."""
        return np.arange(1, self.n + 1, dtype=float) * (np.pi / self.length)

    def evaluate(self, s: ArrayLike, order: int = 0) -> FloatArray:
        """d^order X_i/ds^order at ``s``, shape (n, *s.shape), for order 0, 1 or 2."""
        s = np.asarray(s, dtype=float)
        k = self.k.reshape(-1, *([1] * s.ndim))
        ks = np.multiply.outer(self.k, s)
        r2 = np.sqrt(2.0)
        if order == 0:
            return r2 * np.sin(ks)
        if order == 1:
            return r2 * k * np.cos(ks)
        if order == 2:
            return -r2 * k**2 * np.sin(ks)
        raise ValueError(f"derivative order must be 0, 1 or 2, got {order!r}")

    def integral(self, lo: float, hi: float) -> FloatArray:
        """∫_lo^hi X_i ds [m], shape (n,); zero if hi ≤ lo."""
        if hi <= lo:
            return np.zeros(self.n)
        k = self.k
        return np.sqrt(2.0) * (np.cos(k * lo) - np.cos(k * hi)) / k


FunctionFamily = FreeFreeBeamFunctions | SineFunctions


def gram_matrices(
    family: FunctionFamily, n_quad: int | None = None
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The 1D integrals the plate energy needs, by Gauss–Legendre quadrature on [0, L]:

    I_ik = ∫X_i·X_k, G_ik = ∫X_i'·X_k', C_ik = ∫X_i''·X_k, B_ik = ∫X_i''·X_k''  (each shape (n, n)).

    ``n_quad`` defaults to 4n + 40 points: the products oscillate with phase up to about 2(n + ½)π over
    [0, L], which needs a little more than one node per radian, and the nodes crowd the end layers.
    """
    nq = 4 * family.n + 40 if n_quad is None else n_quad
    t, wq = np.polynomial.legendre.leggauss(nq)
    L = family.length
    s = 0.5 * L * (t + 1.0)
    wq = 0.5 * L * wq
    X0 = family.evaluate(s, 0)
    X1 = family.evaluate(s, 1)
    X2 = family.evaluate(s, 2)
    I = (X0 * wq) @ X0.T  # noqa: E741
    G = (X1 * wq) @ X1.T
    C = (X2 * wq) @ X0.T
    B = (X2 * wq) @ X2.T
    return I, G, C, B
