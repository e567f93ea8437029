"""Modal bases of the slab.

The sine basis of MODEL.md §2 is a tensor product, φ_mn(x, y) = X_m(x)·Y_n(y) with
X_m = sin(mπx/lx) and Y_n = sin(nπy/ly): every evaluation is the outer product of an x factor and a y
factor, so the cost of a coupled step grows linearly with M×N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pavedyn.slab.plate import Foundation, Plate


@dataclass(frozen=True)
class SineBasis:
    """M×N sine modes of the simply supported plate on a Winkler foundation.

    Each generalised coordinate obeys (MODEL.md §2, the paper's eq. (6)–(12))

        q̈_mn + 2·ω_b·q̇_mn + ω_mn²·q_mn = Σ_j ε_j·P_j·φ_mn(x_j, y_j) / m_mn,

    with ω_mn² = (D·λ_mn² + K)/μ, λ_mn = (mπ/lx)² + (nπ/ly)² and modal mass m_mn = μ·lx·ly/4.
    """

    plate: Plate
    foundation: Foundation
    M: int = 1
    N: int = 1

    def __post_init__(self) -> None:
        for name in ("M", "N"):
            value = getattr(self, name)
            if int(value) != value or value < 1:
                raise ValueError(f"SineBasis.{name} must be an integer ≥ 1, got {value!r}")

    @property
    def kx(self) -> NDArray[np.float64]:
        """Wave numbers mπ/lx [1/m], shape (M,)."""
        return np.arange(1, self.M + 1, dtype=np.float64) * (np.pi / self.plate.lx)

    @property
    def ky(self) -> NDArray[np.float64]:
        """Wave numbers nπ/ly [1/m], shape (N,)."""
        return np.arange(1, self.N + 1, dtype=np.float64) * (np.pi / self.plate.ly)

    @property
    def lam(self) -> NDArray[np.float64]:
        """λ_mn = (mπ/lx)² + (nπ/ly)² [1/m²], shape (M, N)."""
        return self.kx[:, None] ** 2 + self.ky[None, :] ** 2

    @property
    def modal_stiffness(self) -> NDArray[np.float64]:
        """D·λ_mn² + K per unit modal amplitude and area [N/m³], shape (M, N)."""
        return self.plate.D * self.lam**2 + self.foundation.K

    @property
    def omega2(self) -> NDArray[np.float64]:
        """Squared undamped circular frequencies ω_mn² [rad²/s²], shape (M, N)."""
        return self.modal_stiffness / self.plate.mu

    @property
    def modal_mass(self) -> NDArray[np.float64]:
        """Modal mass μ·∫∫φ_mn² dA = μ·lx·ly/4 [kg], shape (M, N)."""
        p = self.plate
        return np.full((self.M, self.N), p.mu * p.lx * p.ly / 4.0)

    def x_factors(self, x: ArrayLike) -> NDArray[np.float64]:
        """X_m(x) = sin(mπx/lx), shape (M, *x.shape)."""
        return np.sin(np.multiply.outer(self.kx, np.asarray(x, dtype=float)))

    def y_factors(self, y: ArrayLike) -> NDArray[np.float64]:
        """Y_n(y) = sin(nπy/ly), shape (N, *y.shape)."""
        return np.sin(np.multiply.outer(self.ky, np.asarray(y, dtype=float)))

    def shapes(self, x: float, y: float) -> NDArray[np.float64]:
        """φ_mn(x, y), shape (M, N)."""
        return np.outer(self.x_factors(x), self.y_factors(y))

    def deflection(self, q: ArrayLike, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """w(x, y) = Σ q_mn·φ_mn(x, y) [m], downwards positive; q of shape (M, N) or (..., M, N)."""
        X = self.x_factors(x)
        Y = self.y_factors(y)
        return np.einsum("...mn,m...,n...->...", np.asarray(q, dtype=float), X, Y)

    def static_deflection(
        self, force: float, xi: float, eta: float, x: ArrayLike, y: ArrayLike
    ) -> NDArray[np.float64]:
        """Navier series of the plate on a Winkler foundation under a force P at (ξ, η) [m]:

        w(x, y) = (4P/(lx·ly))·Σ φ_mn(ξ, η)·φ_mn(x, y) / (D·λ_mn² + K), truncated to M×N (MODEL.md §6).
        """
        q = force * self.shapes(xi, eta) / (self.modal_mass * self.omega2)
        return self.deflection(q, x, y)
