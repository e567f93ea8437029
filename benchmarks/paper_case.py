"""The paper's case as the benchmarks use it (assumed parameters, see docs/model.md#parameters-given-and-not-given)."""

from __future__ import annotations

import platform
import subprocess

import numpy as np

from pavedyn.coupling import CoupledSystem
from pavedyn.slab import Foundation, Plate, SineBasis
from pavedyn.vehicles import Tatra815Params, tatra815

PARAMS = Tatra815Params(
    m1=11475.0, m2=455.0, m3=1070.0, Iy1=31149.0, Iy3=466.0,
    k1=200e3, k2=800e3, k3=1.5e6, k4=1.8e6, k5=1.8e6,
    b1=10e3, b2=20e3, b3=2e3, b4=2e3, b5=2e3,
    f2=2e3, dc=0.01, a=3.3, b=1.13, c=0.725,
)  # fmt: skip
PLATE = Plate(lx=6.0, ly=3.75, h=0.24, E=37.5e9, nu=0.2, rho=2500.0, omega_b=0.1)
FOUNDATION = Foundation(K=171.8e6)
Y_TRACK = 1.875
VARIANTS = {"a": np.array([-0.01, 0.003, 0.0, 0.0, 0.0]), "b": np.array([0.01, -0.003, 0.0, 0.0, 0.0])}
SPEEDS_KMH = np.arange(5.0, 131.0, 5.0)
DT = 1e-4


def system(M: int = 1, N: int = 1) -> CoupledSystem:
    return CoupledSystem(tatra815(PARAMS).assemble(), SineBasis(PLATE, FOUNDATION, M, N), Y_TRACK)


def machine() -> str:
    """One line describing the machine the figures come from."""
    try:
        model = next(
            line.split(":", 1)[1].strip()
            for line in open("/proc/cpuinfo", encoding="utf-8")
            if line.startswith("model name")
        )
    except (OSError, StopIteration):
        model = platform.processor()
    try:
        load = open("/proc/loadavg", encoding="utf-8").read().split()[0]
    except OSError:
        load = "?"
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout
    except OSError:
        rev = "?"
    import numba

    return (
        f"{model}, {platform.python_implementation()} {platform.python_version()}, numpy {np.__version__}, "
        f"numba {numba.__version__}, load average {load}, git {rev.strip()}"
    )
