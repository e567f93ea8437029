"""Static loads on the slab: point forces and uniform pressure over a rectangular contact patch.

A point force gives logarithmically singular bending moments under it, so a modal series of the moments
does not converge there; spreading the force over the tyre's contact patch makes it converge.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Load:
    """A downward force on the slab, a point force or uniform pressure over an a×b rectangle.

    Attributes:
        P: force, downwards positive [N] (the paper's P_j = −F_j).
        x: centre of the load along the direction of travel [m].
        y: centre of the load across the slab [m].
        a: patch length along x [m]; 0 with ``b = 0`` for a point force.
        b: patch width along y [m]; 0 with ``a = 0`` for a point force.

    A patch that overhangs an edge of the slab loads the slab only with the pressure P/(a·b) over the
    part that lies on it (the rest is carried by the ground beside it).
    """

    P: float
    x: float
    y: float
    a: float = 0.0
    b: float = 0.0

    def __post_init__(self) -> None:
        for name in ("P", "x", "y", "a", "b"):
            value = getattr(self, name)
            if not np.isfinite(value):
                raise ValueError(f"Load.{name} must be finite, got {value!r}")
        if self.a < 0.0 or self.b < 0.0:
            raise ValueError(f"Load patch sides must be non-negative, got a={self.a!r}, b={self.b!r}")
        if (self.a == 0.0) != (self.b == 0.0):
            raise ValueError(
                f"Load patch needs both sides positive (a patch) or both zero (a point force), "
                f"got a={self.a!r}, b={self.b!r}"
            )

    @property
    def is_point(self) -> bool:
        return self.a == 0.0

    @property
    def pressure(self) -> float:
        """Contact pressure P/(a·b) [Pa]; infinite for a point force."""
        return float("inf") if self.is_point else self.P / (self.a * self.b)

    @classmethod
    def from_pressure(cls, P: float, x: float, y: float, pressure: float, aspect: float = 1.0) -> Load:
        """The patch of a tyre with wheel load ``P`` [N] and inflation (contact) pressure [Pa].

        The contact area is P/pressure; ``aspect`` = a/b is its length along x over its width
        (1.0, a square, unless given; the PCA's equivalent rectangle of a dual tyre is about 1.45).
        """
        a, b = contact_patch(P, pressure, aspect)
        return cls(P, x, y, a, b)


def contact_patch(P: float, pressure: float, aspect: float = 1.0) -> tuple[float, float]:
    """Sides (a along x, b along y) [m] of the rectangle of area P/pressure with a/b = ``aspect``."""
    if not P > 0.0:
        raise ValueError(f"contact_patch: wheel load P must be positive, got {P!r}")
    if not pressure > 0.0:
        raise ValueError(f"contact_patch: pressure must be positive, got {pressure!r}")
    if not aspect > 0.0:
        raise ValueError(f"contact_patch: aspect must be positive, got {aspect!r}")
    area = P / pressure
    b = float(np.sqrt(area / aspect))
    return aspect * b, b


def as_loads(loads: Load | Iterable[Load]) -> tuple[Load, ...]:
    """A single load or an iterable of them, as a tuple (checked)."""
    out = (loads,) if isinstance(loads, Load) else tuple(loads)
    for item in out:
        if not isinstance(item, Load):
            raise TypeError(f"expected pavedyn.slab.Load, got {type(item).__name__}")
    return out


def clipped_interval(centre: float, width: float, length: float) -> tuple[float, float]:
    """The part [lo, hi] of [centre − width/2, centre + width/2] inside [0, length] (lo ≥ hi if none)."""
    return max(0.0, centre - 0.5 * width), min(length, centre + 0.5 * width)
