"""Shared data, case texts and closed forms of the tests (the physics tests, tests/test_physics_*.py, first).

The slab is the paper's (section 4, docs/model.md#parameters-given-and-not-given). The Tatra 815 springs,
dampers and lengths are not in the paper; those of ``TATRA`` are test data of a plausible size (b/s = 0.2553
as the paper's G fixes it), not the project's assumed or identified parameters; ``TATRA_ASSUMED`` is the
project's assumed set, read from the bundled preset.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from pavedyn.coupling import CoupledSystem
from pavedyn.integrators import kernels
from pavedyn.integrators.arrays import slab_arrays, vehicle_arrays
from pavedyn.io.presets import presets
from pavedyn.slab import Foundation, Plate, SineBasis
from pavedyn.vehicles import Tatra815Params

QUARTER_CAR = 'preset = "quarter-car-front-axle"'
"""The [vehicle] table of the front quarter car preset."""


def case_text(
    vehicle: str = QUARTER_CAR,
    *,
    speeds_kmh: Sequence[float] = (60.0, 90.0),
    dt: float = 2e-4,
    variants: Sequence[tuple[str, Sequence[float] | None]] = (),
    lx: float | None = None,
    extra: str = "",
) -> str:
    """The TOML text of a small case on the paper's slab (its length ``lx`` [m] if given) and
    foundation: ``vehicle`` the body of its [vehicle] table, the speeds [km/h] and step dt [s] of its
    study, ``variants`` (name, r0 or None for the vehicle at rest) if any; ``extra`` appended (tables
    of its own, such as [output]). The defaults are the sweep tests' base case: a quarter car's
    passages in a fraction of a second each."""
    slab = f"\nlx = {lx!r}" if lx is not None else ""
    study = f"speeds_kmh = [{', '.join(repr(float(v)) for v in speeds_kmh)}]\ndt = {dt!r}"
    if variants:
        entries = [
            f'{{ name = "{name}"' + ("" if r0 is None else f", r0 = {list(r0)!r}") + " }"
            for name, r0 in variants
        ]
        study += f"\nvariants = [{', '.join(entries)}]"
    return (
        f'[vehicle]\n{vehicle}\n[slab]\npreset = "paper"{slab}\n[foundation]\npreset = "paper"\n'
        f"[study]\n{study}\n{extra}"
    )


def write_sweep(folder: Path, body: str, base: str) -> Path:
    """The case text ``base`` as folder/qc.toml and a sweep over it, folder/sweep.toml: its ``base``
    line, then ``body``. Returns the sweep file's path."""
    (folder / "qc.toml").write_text(base, encoding="utf-8")
    path = folder / "sweep.toml"
    path.write_text('base = "qc.toml"\n' + body, encoding="utf-8")
    return path


QUARTER_CAR_CASE = case_text(speeds_kmh=(40.0, 80.0), dt=5e-4, lx=3.0)
"""A case that runs in a second: the front quarter car on a 3 m paper slab at two speeds."""

PAPER_PLATE = Plate(lx=6.0, ly=3.75, h=0.24, E=37.5e9, nu=0.20, rho=2500.0, omega_b=0.1)
PAPER_FOUNDATION = Foundation(K=171.8e6)

# s = 3.7 m split with b/s = 0.2553 (docs/model.md#vehicle); c = 0.725 m is half the 1.45 m tandem spacing.
_S = 3.7
TATRA = Tatra815Params(
    m1=11475.0,
    m2=455.0,
    m3=1070.0,
    Iy1=31149.0,
    Iy3=466.0,
    k1=4.0e5,
    k2=1.2e6,
    k3=1.8e6,
    k4=1.8e6,
    k5=1.8e6,
    b1=1.5e4,
    b2=3.0e4,
    b3=2.0e3,
    b4=2.0e3,
    b5=2.0e3,
    f2=2.0e3,
    dc=0.01,
    a=(1.0 - 0.2553) * _S,
    b=0.2553 * _S,
    c=0.725,
)

TATRA_LINEAR_UNDAMPED = replace(TATRA, f2=0.0, b1=0.0, b2=0.0, b3=0.0, b4=0.0, b5=0.0)
TATRA_LINEAR_DAMPED = replace(TATRA, f2=0.0)


def vehicle_preset(name: str) -> dict[str, object]:
    """A copy of the values of the bundled vehicle preset ``name`` (data/presets.toml), ``model`` left
    out."""
    return {k: copy.deepcopy(v) for k, v in presets()[("vehicle", name)].values.items() if k != "model"}


TATRA_ASSUMED = Tatra815Params(**vehicle_preset("tatra815-assumed"))  # type: ignore[arg-type]
"""The project's assumed Tatra 815 (preset ``tatra815-assumed``), for the tests of the core and the
integrators on the paper's case."""


@pytest.fixture(scope="session")
def paper_plate() -> Plate:
    return PAPER_PLATE


def rk4_observed_at(
    system: CoupledSystem,
    speed: float,
    r0: NDArray[np.float64] | None,
    dt: float,
    x_weights: NDArray[np.float64],
    y_weights: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], int]:
    """The RK4 kernel of :func:`pavedyn.integrators.integrate_rk4`, called directly, observing
    Σ q_mn·x_weights[m]·y_weights[n] instead of the mid-slab deflection (the kernel takes the weights as
    arguments): X_m(x), Y_n(y) of any point, or 0/1 masks that pick modes. Also bypasses any step check.

    Returns (t, observation, status) with status -1 when every state stayed finite.
    """
    from pavedyn.integrators.passage import _stat_reference

    sched = system.schedule(speed)
    t, w, _, _, _, _, _, status = kernels.passage_rk4(
        system.initial_state(r0),
        sched.breaks,
        np.ascontiguousarray(sched.on_slab),
        sched.steps(dt),
        float(speed),
        vehicle_arrays(system),
        slab_arrays(system),
        np.ascontiguousarray(np.reshape(x_weights, (1, -1)), dtype=float),
        np.ascontiguousarray(np.reshape(y_weights, (1, -1)), dtype=float),
        system.friction_law == "tanh",
        1,
        _stat_reference(system),
    )
    end = t.size if status < 0 else status + 1
    return t[:end], w[:end, 0], int(status)


def sine_forced_oscillator(
    t: NDArray[np.float64], omega: float, beta: float, amplitude: float, Omega: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """q and q̇ of q̈ + 2β·q̇ + ω²·q = A·sin(Ω·t), q(0) = q̇(0) = 0, underdamped (β < ω).

    Particular solution A·Im(e^{iΩt} / (ω² − Ω² + 2iβΩ)) plus the homogeneous solution
    e^{−βt}·(C1·cos ω_d t + C2·sin ω_d t), ω_d = √(ω² − β²), that cancels its initial values
    (Frýba, Vibration of Solids and Structures under Moving Loads, ch. 1, mode by mode).
    """
    H = 1.0 / (omega**2 - Omega**2 + 2j * beta * Omega)
    e = np.exp(1j * Omega * t)
    qp = amplitude * np.imag(H * e)
    qpd = amplitude * np.imag(1j * Omega * H * e)
    q0 = amplitude * np.imag(H)
    qd0 = amplitude * np.imag(1j * Omega * H)
    q_h, qd_h = free_oscillator(t, omega, beta, -q0, -qd0)
    return qp + q_h, qpd + qd_h


def free_oscillator(
    t: NDArray[np.float64], omega: float, beta: float, q0: float, qd0: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """q and q̇ of q̈ + 2β·q̇ + ω²·q = 0 from q(0) = q0, q̇(0) = qd0, underdamped (β < ω)."""
    wd = np.sqrt(omega**2 - beta**2)
    c1 = q0
    c2 = (qd0 + beta * q0) / wd
    env = np.exp(-beta * t)
    cos, sin = np.cos(wd * t), np.sin(wd * t)
    q = env * (c1 * cos + c2 * sin)
    qd = env * ((-beta * c1 + wd * c2) * cos + (-beta * c2 - wd * c1) * sin)
    return q, qd


def moving_force_modal_history(
    basis: SineBasis, force: float, speed: float, y_track: float, t: NDArray[np.float64]
) -> NDArray[np.float64]:
    """q_mn(t), shape (t.size, M, N), of a constant force P crossing the slab at ``speed`` on
    ``y_track`` from x = 0 at t = 0, then leaving it (free vibration for t > lx/v).

    Each mode: q̈ + 2ω_b·q̇ + ω_mn²·q = (4P/(μ·lx·ly))·sin(mπvt/lx)·sin(nπy/ly) while the force is on the
    slab (docs/model.md#verification), closed form by :func:`sine_forced_oscillator` and
    :func:`free_oscillator`.
    """
    # Written out from the plate's data (docs/model.md#slab), not taken from the basis under test.
    p = basis.plate
    K = basis.foundation.K
    mu = p.rho * p.h
    D = p.E * p.h**3 / (12.0 * (1.0 - p.nu**2))
    t_exit = p.lx / speed
    on = t <= t_exit
    out = np.zeros((t.size, basis.M, basis.N))
    for m in range(basis.M):
        Omega = (m + 1) * np.pi * speed / p.lx
        for n in range(basis.N):
            lam = ((m + 1) * np.pi / p.lx) ** 2 + ((n + 1) * np.pi / p.ly) ** 2
            omega = np.sqrt((D * lam**2 + K) / mu)
            A = 4.0 * force * np.sin((n + 1) * np.pi * y_track / p.ly) / (mu * p.lx * p.ly)
            q, _ = sine_forced_oscillator(t[on], omega, p.omega_b, A, Omega)
            out[on, m, n] = q
            qe, qde = sine_forced_oscillator(np.array([t_exit]), omega, p.omega_b, A, Omega)
            qf, _ = free_oscillator(t[~on] - t_exit, omega, p.omega_b, qe[0], qde[0])
            out[~on, m, n] = qf
    return out
