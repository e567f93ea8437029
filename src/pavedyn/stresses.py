"""Deflections and bending stresses of a passage at probe points and the largest over the slab.

The dynamic model loads the slab with point forces, whose moments are logarithmically infinite under the
force, so stresses are taken from the modal state with its static near field replaced (a static
correction, as in the mode-acceleration method): at every stored instant

    q_σ = q − q_static(point loads P_j) + q_static(patch loads P_j),

i.e. the response to the point loads minus their static response plus the static response to the same
loads spread over tyre contact patches. The dynamic part q − q_static is smooth; the static part under
a patch converges with the modes (``pavedyn convergence`` shows how fast). Deflections at the probes
are taken from q itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pavedyn.slab.loads import Load
from pavedyn.slab.protocol import ModalBasis
from pavedyn.slab.stress import peak_stress, stress_at

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StressOptions:
    """What :func:`passage_stresses` evaluates.

    Attributes:
        probes: points (x, y) [m] on the slab.
        tyre_pressure: contact pressure [Pa] that sets each patch's area P/p (square patches).
        patch: sides (a along x, b along y) [m] of a given contact rectangle, used instead of the
            pressure-derived square when not None.
    """

    probes: tuple[tuple[float, float], ...] = ()
    tyre_pressure: float = 0.8e6
    patch: tuple[float, float] | None = None


def axle_loads(
    P: FloatArray,
    x: FloatArray,
    paths: Sequence[float],
    lx: float,
    pressure: float | None = None,
    patch: tuple[float, float] | None = None,
) -> list[Load]:
    """Loads of the axles on the slab, each split over its paths: point loads, or patches of the given
    sides ``patch`` (a, b) [m], or square patches of area P/``pressure``."""
    out = []
    share = 1.0 / len(paths)
    for Pj, xj in zip(P, x, strict=True):
        if not (0.0 <= xj <= lx) or Pj <= 0.0:
            continue
        for y in paths:
            if patch is not None:
                out.append(Load(float(Pj * share), float(xj), float(y), patch[0], patch[1]))
            elif pressure is None:
                out.append(Load(float(Pj * share), float(xj), float(y)))
            else:
                out.append(Load.from_pressure(float(Pj * share), float(xj), float(y), pressure))
    return out


def stress_state(
    basis: ModalBasis,
    q: FloatArray,
    P: FloatArray,
    x: FloatArray,
    paths: Sequence[float],
    pressure: float,
    patch: tuple[float, float] | None = None,
) -> tuple[FloatArray, list[Load]]:
    """The statically corrected modal state q_σ of one instant (see the module's docstring), and the
    patch loads it carries."""
    lx = basis.plate.lx
    points = axle_loads(P, x, paths, lx)
    patches = axle_loads(P, x, paths, lx, pressure, patch)
    qs = np.reshape(q, np.shape(basis.omega2)).astype(float)
    if points:
        qs = qs - basis.static_response(points) + basis.static_response(patches)
    return qs, patches


def passage_stresses(
    basis: ModalBasis,
    q: FloatArray,
    P: FloatArray,
    x: FloatArray,
    paths: Sequence[float],
    options: StressOptions,
) -> dict[str, float]:
    """Summary values of stresses and probe deflections over the stored instants of a passage.

    Args:
        basis: the slab's modal basis.
        q: modal coordinates at the stored instants, shape (n_t, n_modes).
        P: axle loads, downwards positive [N], shape (n_t, n_axles).
        x: axle positions [m], shape (n_t, n_axles).
        paths: wheel paths y [m] between which each axle's load is split.
        options: probes and tyre pressure.

    Returns ``sigma_max_MPa`` (largest bottom-fibre principal stress over the slab and the passage),
    ``x_sigma_max_m``, ``y_sigma_max_m`` (where it is), and per probe i (from 1)
    ``w_max_mm_p<i>`` and ``sigma_max_MPa_p<i>``.
    """
    n_t = q.shape[0]
    out: dict[str, float] = {}
    probe_w = np.full((n_t, len(options.probes)), -np.inf)
    probe_s = np.full((n_t, len(options.probes)), -np.inf)
    under = np.full(n_t, -np.inf)
    states: list[tuple[FloatArray, list[Load]]] = []
    for i in range(n_t):
        qs, patches = stress_state(basis, q[i], P[i], x[i], paths, options.tyre_pressure, options.patch)
        states.append((qs, patches))
        for k, (xp, yp) in enumerate(options.probes):
            probe_w[i, k] = float(basis.deflection(np.reshape(q[i], np.shape(basis.omega2)), xp, yp))
            probe_s[i, k] = float(stress_at(basis, qs, xp, yp).sigma_1)
        if patches:
            xs = np.array([ld.x for ld in patches])
            ys = np.array([ld.y for ld in patches])
            under[i] = float(np.max(stress_at(basis, qs, xs, ys).sigma_1))
    # The bottom-fibre peak lies under a wheel: find the instant by the stress under the wheels, then
    # search the whole slab at that instant.
    i_max = int(np.argmax(under)) if np.isfinite(under).any() else 0
    qs, patches = states[i_max]
    peak = peak_stress(basis, qs, loads=patches)
    out["sigma_max_MPa"] = peak.bottom * 1e-6
    out["x_sigma_max_m"] = peak.x_bottom
    out["y_sigma_max_m"] = peak.y_bottom
    for k in range(len(options.probes)):
        out[f"w_max_mm_p{k + 1}"] = float(probe_w[:, k].max() * 1e3)
        out[f"sigma_max_MPa_p{k + 1}"] = float(probe_s[:, k].max() * 1e-6)
    return out
