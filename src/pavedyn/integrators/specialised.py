"""Passage kernels specialised to one vehicle's structure, generated as source and cached on disk.

The generic kernels (:func:`pavedyn.integrators.kernels.passage_rk4`,
:func:`pavedyn.integrators.modal.passage_modal`) read every size at run time and multiply the dense
B matrix of the vehicle: their right-hand sides are chains of short loops whose trip counts the
compiler does not know, and most of whose products are by exact zeros. For a given vehicle
*structure* (dofs, members, axles, which entries of B are non-zero, which members carry friction,
the friction law) and slab basis size M×N, this module writes the same pieces as straight-line
code: one statement per non-zero term, sizes as literals, the vehicle's parameters read into
locals. The parameter *values* stay run-time data, so a calibration that changes stiffnesses,
dampings or geometry reuses one compiled kernel.

A generated module holds the pieces of the time step (for RK4 ``rhs_x``, ``rk4_stages``; for the
modal integrator ``member_forces``, ``vehicle_rates``; for both ``advance_x_factors`` and
``copy_x_factors``), with the signatures and the arithmetic, term by term in the same order, of
their generic counterparts, and then a copy of the generic loop's own source, so each loop exists
once in the code base and is compiled against the specialised pieces. The file is named by a hash
of its text (which records a hash of ``arrays.py``, ``kernels.py`` and ``modal.py``); numba's
on-disk cache (``cache=True``) keeps the machine code beside it, so a structure compiles once per
machine (about 4–5 s). The directory is ``$PAVEDYN_CACHE_DIR``, else ``$XDG_CACHE_HOME/pavedyn`` or
``~/.cache/pavedyn``, else a per-user temporary directory; it may be deleted at any time.

Skipping the zero products leaves every other floating-point operation of the generic kernels in
place and in order (adding an exact ``0·y`` to a finite sum does not change it), so both give the
same numbers, bit for bit; the tests compare them.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any, Literal

import numba
import numpy as np

from pavedyn.integrators import arrays, kernels, modal
from pavedyn.integrators.arrays import VehicleArrays, fv_layout

_INDENT = "    "


@dataclass(frozen=True)
class Structure:
    """What a specialised kernel is compiled for; the values of the parameters are not part of it.

    Attributes:
        n, nm, na: vehicle dofs, members, axles.
        B_nonzero: for each member, the dofs its elongation depends on (non-zero entries of B).
        member_axle: the axle whose road displacement enters each member (−1: none).
        tyre_of_axle: the member that carries each axle's load (−1: none).
        friction: whether each member has a friction force.
        friction_tanh: the friction law (tanh, else clipped linear).
        M, N: slab basis size (N = 1 for a tabulated basis).
    """

    n: int
    nm: int
    na: int
    B_nonzero: tuple[tuple[int, ...], ...]
    member_axle: tuple[int, ...]
    tyre_of_axle: tuple[int, ...]
    friction: tuple[bool, ...]
    friction_tanh: bool
    M: int
    N: int

    @classmethod
    def of(cls, veh: VehicleArrays, M: int, N: int, friction_tanh: bool) -> Structure:
        """The structure of a packed vehicle (:class:`pavedyn.integrators.arrays.VehicleArrays`)."""
        B = veh.B
        return cls(
            n=veh.n,
            nm=veh.nm,
            na=veh.na,
            B_nonzero=tuple(tuple(int(c) for c in np.flatnonzero(B[i])) for i in range(veh.nm)),
            member_axle=tuple(int(a) for a in veh.member_axle),
            tyre_of_axle=tuple(int(a) for a in veh.tyre_of_axle),
            friction=tuple(bool(f != 0.0) for f in veh.friction),
            friction_tanh=bool(friction_tanh),
            M=int(M),
            N=int(N),
        )


def _parameter_lines(
    st: Structure, *, masses: bool = True, members: bool = True, loads: bool = True
) -> list[str]:
    """Locals holding the vehicle's parameters, read once per call."""
    lay = fv_layout(st.n, st.nm, st.na)
    out = [f"c_minv{c} = fv[{lay.minv + c}]" for c in range(st.n)] if masses else []
    for i in range(st.nm):
        if members:
            out += [f"c_k{i} = fv[{lay.k + i}]", f"c_b{i} = fv[{lay.damp + i}]"]
            if st.friction[i]:
                out += [f"c_fr{i} = fv[{lay.friction + i}]", f"c_dc{i} = fv[{lay.dc + i}]"]
        out += [f"c_B{i}_{c} = fv[{lay.B + i * st.n + c}]" for c in st.B_nonzero[i]]
    if loads:
        out += [f"c_G{j} = fv[{lay.G + j}]" for j in range(st.na)]
    return out


def _state_lines(st: Structure, y: str) -> list[str]:
    return [f"r{c} = {y}[{c}]" for c in range(st.n)] + [f"rd{c} = {y}[{st.n + c}]" for c in range(st.n)]


def _road_axles(st: Structure) -> list[int]:
    """The axles whose road displacement enters a member."""
    return sorted({a for a in st.member_axle if a >= 0})


def _road_lines(st: Structure, y: str, X: str, dX: str, axles: list[int] | None = None) -> list[str]:
    """Road under each axle that a member sees (or under ``axles``) (docs/model.md#coupling): u = −w,
    u̇ = −(∂w/∂t + v·∂w/∂x), from the modal state in ``y`` (as :func:`kernels.rhs_x` and
    :func:`kernels.road_under_axles`)."""
    M, N = st.M, st.N
    oq, oqd = 2 * st.n, 2 * st.n + M * N
    out = []
    for j in _road_axles(st) if axles is None else axles:
        out += [
            f"u{j} = 0.0",
            f"ud{j} = 0.0",
            f"if e{j} != 0.0:",
            "    w = 0.0",
            "    wd = 0.0",
            f"    for m in range({M}):",
            "        a = 0.0",
            "        ad = 0.0",
            f"        for nn in range({N}):",
            f"            a += {y}[{oq} + m * {N} + nn] * Yc[{j}, nn]",
            f"            ad += {y}[{oqd} + m * {N} + nn] * Yc[{j}, nn]",
            f"        w += {X}[{j}, m] * a",
            f"        wd += {X}[{j}, m] * ad + v * {dX}[{j}, m] * a",
            f"    u{j} = -w",
            f"    ud{j} = -wd",
        ]
    return out


def _member_lines(st: Structure, P: str) -> list[str]:
    """Member forces s<i> from ``r<c>``, ``rd<c>``, ``u<j>``, ``ud<j>``: d = B·r − u,
    s = k·d + b·ḋ (+ friction), and the axle loads P<j> = G − s_tyre, also written into ``P`` (as
    :func:`kernels.member_forces`)."""
    out = []
    for i in range(st.nm):
        d = " + ".join(f"c_B{i}_{c} * r{c}" for c in st.B_nonzero[i]) or "0.0"
        dd = " + ".join(f"c_B{i}_{c} * rd{c}" for c in st.B_nonzero[i]) or "0.0"
        out += [f"d = 0.0 + {d}", f"dd = 0.0 + {dd}"]
        ja = st.member_axle[i]
        if ja >= 0:
            out += [f"d -= u{ja}", f"dd -= ud{ja}"]
        out.append(f"s{i} = c_k{i} * d + c_b{i} * dd")
        if st.friction[i]:
            law = "np.tanh(z)" if st.friction_tanh else "min(1.0, max(-1.0, z))"
            out += [f"z = dd / c_dc{i}", f"s{i} += c_fr{i} * {law}"]
    for j in range(st.na):
        it = st.tyre_of_axle[j]
        out.append(f"P{j} = c_G{j} - s{it}" if it >= 0 else f"P{j} = c_G{j}")
        out.append(f"{P}[{j}] = P{j}")
    return out


def _rates_lines(st: Structure, dy: str) -> list[str]:
    """Vehicle rates from ``rd<c>`` and ``s<i>``: ṙ, r̈ = M⁻¹·(−Bᵀ·s) (as
    :func:`kernels.vehicle_rates`)."""
    out = []
    for c in range(st.n):
        terms = "".join(f" - c_B{i}_{c} * s{i}" for i in range(st.nm) if c in st.B_nonzero[i])
        out += [f"{dy}[{c}] = rd{c}", f"{dy}[{st.n + c}] = (0.0{terms}) * c_minv{c}"]
    return out


def _slab_lines(st: Structure, y: str, X: str, dy: str) -> list[str]:
    """Slab modes (docs/model.md#slab): q̈ = Σ_j ε_j·P_j·X_m(x_j)·Y_n(y_j)/m_mn − 2ω_b·q̇ − ω²·q."""
    M, N = st.M, st.N
    oq, oqd = 2 * st.n, 2 * st.n + M * N
    out = [
        f"for m in range({M}):",
        f"    for nn in range({N}):",
        f"        idx = m * {N} + nn",
        f"        {dy}[{oq} + idx] = {y}[{oqd} + idx]",
        f"        {dy}[{oqd} + idx] = -damp[m, nn] * {y}[{oqd} + idx] - omega2[m, nn] * {y}[{oq} + idx]",
    ]
    for j in range(st.na):
        out += [
            f"if e{j} != 0.0:",
            f"    for m in range({M}):",
            f"        a = P{j} * {X}[{j}, m]",
            f"        for nn in range({N}):",
            f"            {dy}[{oqd} + m * {N} + nn] += a * Yc[{j}, nn] * inv_mass[m, nn]",
        ]
    return out


def _rhs_lines(st: Structure, y: str, X: str, dX: str, dy: str, P: str) -> list[str]:
    """The coupled right-hand side (docs/model.md: vehicle, slab, coupling) as straight-line code: reads the
    state ``y`` and the x-factors ``X``, ``dX``; writes ẏ into ``dy`` and the axle loads into ``P``. The same
    terms in the same order as :func:`pavedyn.integrators.kernels.rhs_x`."""
    return [
        *_state_lines(st, y),
        *_road_lines(st, y, X, dX),
        *_member_lines(st, P),
        *_rates_lines(st, dy),
        *_slab_lines(st, y, X, dy),
    ]


def _eps_lines(st: Structure) -> list[str]:
    return [f"e{j} = eps[{j}]" for j in range(st.na)]


def _member_forces_body(st: Structure) -> list[str]:
    """:func:`kernels.member_forces` for ``st``."""
    return [
        *_parameter_lines(st, masses=False),
        *_state_lines(st, "y"),
        *(line for j in _road_axles(st) for line in (f"u{j} = u[{j}]", f"ud{j} = ud[{j}]")),
        *_member_lines(st, "P"),
        *(f"s[{i}] = s{i}" for i in range(st.nm)),
    ]


def _vehicle_rates_body(st: Structure) -> list[str]:
    """:func:`kernels.vehicle_rates` for ``st``."""
    return [
        *_parameter_lines(st, members=False, loads=False),
        *(f"rd{c} = y[{st.n + c}]" for c in range(st.n)),
        *(f"s{i} = s[{i}]" for i in range(st.nm)),
        *_rates_lines(st, "dy"),
    ]


_RHS_ARGS = "y, X, dX, eps, v, fv, iv, Yc, omega2, inv_mass, damp, friction_tanh, dy, P, A, Ad, u, ud, s"
_STAGES_ARGS = (
    "y, yt, k1, k2, k3, k4, h, Xh, dXh, X1, dX1, eps, v, fv, iv, Yc, omega2, inv_mass, damp, "
    "friction_tanh, Pt, A, Ad, u, ud, s"
)


def _function(name: str, args: str, body: list[str]) -> list[str]:
    """A no-reference-count compiled function (``kernels.jit_borrow``); a vehicle without dofs has
    nothing to compute in some of them."""
    return ["", "", "@jit_borrow", f"def {name}({args}):", *(_INDENT + line for line in body or ["return"])]


def _stages_body(st: Structure) -> list[str]:
    """Stages 2–4 and the update of a classical RK4 step (as :func:`kernels.rk4_stages`, the
    same expressions). One copy of the right-hand side serves the three stages (a loop over them):
    three copies ran no faster and took three times as long to compile."""
    ny = 2 * st.n + 2 * st.M * st.N
    body = _parameter_lines(st) + _eps_lines(st)
    body += [
        "for stage in range(3):",
        "    step = h if stage == 2 else 0.5 * h",
        "    k_in = k1 if stage == 0 else (k2 if stage == 1 else k3)",
        "    k_out = k2 if stage == 0 else (k3 if stage == 1 else k4)",
        "    Xs = X1 if stage == 2 else Xh",
        "    dXs = dX1 if stage == 2 else dXh",
        f"    for l in range({ny}):",
        "        yt[l] = y[l] + step * k_in[l]",
        *(_INDENT + line for line in _rhs_lines(st, "yt", "Xs", "dXs", "k_out", "Pt")),
    ]
    body += [f"for l in range({ny}):", "    y[l] += h / 6.0 * (k1[l] + 2.0 * k2[l] + 2.0 * k3[l] + k4[l])"]
    return body


def _chebyshev_lines(st: Structure, s1: str, c1: str, X: str, dX: str) -> list[str]:
    """X[j, m] = sin((m+1)θ), dX[j, m] = (m+1)·kx₀·cos((m+1)θ) from (s1, c1) = (sin θ, cos θ), as
    :func:`kernels.chebyshev_row`."""
    return [
        "sp, cp = 0.0, 1.0",
        f"sm, cm = {s1}, {c1}",
        f"two_c = 2.0 * {c1}",
        f"for m in range({st.M}):",
        f"    {X}[j, m] = sm",
        f"    {dX}[j, m] = (m + 1) * k1 * cm",
        "    sn = two_c * sm - sp",
        "    cn = two_c * cm - cp",
        "    sp, cp = sm, cm",
        "    sm, cm = sn, cn",
    ]


def _advance_body(st: Structure) -> list[str]:
    """:func:`kernels.advance_x_factors` with the sizes as literals."""
    rotation = []
    for frm, to, X, dX in (("sc0", "sch", "Xh", "dXh"), ("sch", "sc1", "X1", "dX1")):
        rotation += [
            f"s0 = {frm}[j, 0]",
            f"c0 = {frm}[j, 1]",
            "s1 = s0 * cd + c0 * sd",
            "c1 = c0 * cd - s0 * sd",
            f"{to}[j, 0] = s1",
            f"{to}[j, 1] = c1",
            *_chebyshev_lines(st, "s1", "c1", X, dX),
        ]
    return [
        "if phi_tab.shape[1] > 0:",
        "    x_factors_table(t_end - 0.5 * h, v, kx[0], offsets, phi_tab, dphi_tab, Xh, dXh)",
        "    x_factors_table(t_end, v, kx[0], offsets, phi_tab, dphi_tab, X1, dX1)",
        "    return",
        "k1 = kx[0]",
        f"for j in range({st.na}):",
        *(_INDENT + line for line in rotation),
    ]


def _copy_body(st: Structure) -> list[str]:
    """:func:`kernels.copy_x_factors` with the sizes as literals."""
    return [
        f"for j in range({st.na}):",
        "    sc_to[j, 0] = sc[j, 0]",
        "    sc_to[j, 1] = sc[j, 1]",
        f"    for m in range({st.M}):",
        "        X_to[j, m] = X[j, m]",
        "        dX_to[j, m] = dX[j, m]",
    ]


_ADVANCE_ARGS = "t_end, h, v, kx, offsets, phi_tab, dphi_tab, sc0, cd, sd, Xh, dXh, sch, X1, dX1, sc1"
_COPY_ARGS = "X, dX, sc, X_to, dX_to, sc_to"
_MEMBER_ARGS = "y, u, ud, fv, iv, friction_tanh, s, P"
_RATES_ARGS = "y, s, fv, iv, dy"

Kind = Literal["rk4", "modal"]


def _pieces(st: Structure, kind: Kind) -> dict[str, tuple[str, list[str]]]:
    """The functions of a passage loop written for ``st``: name -> (arguments, body)."""
    x_factors = {
        "advance_x_factors": (_ADVANCE_ARGS, _advance_body(st)),
        "copy_x_factors": (_COPY_ARGS, _copy_body(st)),
    }
    if kind == "modal":
        return {
            "member_forces": (_MEMBER_ARGS, _member_forces_body(st)),
            "vehicle_rates": (_RATES_ARGS, _vehicle_rates_body(st)),
            **x_factors,
        }
    rhs = _parameter_lines(st) + _eps_lines(st) + _rhs_lines(st, "y", "X", "dX", "dy", "P")
    # The loop observes the road under every axle at the grid points (kernels.store_observation),
    # as the generic rhs_x leaves it in ``u``; the stages need it only where a member sees it.
    rhs += _road_lines(st, "y", "X", "dX", [j for j in range(st.na) if j not in _road_axles(st)])
    rhs += [f"u[{j}] = u{j}" for j in range(st.na)]
    return {"rhs_x": (_RHS_ARGS, rhs), "rk4_stages": (_STAGES_ARGS, _stages_body(st)), **x_factors}


def _loop(kind: Kind) -> tuple[Any, ModuleType]:
    """The generic passage loop of ``kind`` and the module whose names it uses."""
    return (kernels.passage_rk4, kernels) if kind == "rk4" else (modal.passage_modal, modal)


def source(st: Structure, kind: Kind = "rk4") -> str:
    """The text of the specialised module for ``st``: the pieces of :func:`_pieces`, then the source
    of the generic loop (``kernels.passage_rk4`` or ``modal.passage_modal``), whose other names are
    imported from its own module."""
    loop, home = _loop(kind)
    pieces = _pieces(st, kind)
    shared = sorted(
        name for name in loop.py_func.__code__.co_names if name not in pieces and hasattr(home, name)
    )
    sources = b"".join(Path(m.__file__ or "").read_bytes() for m in (arrays, kernels, modal))
    lines = [
        f'"""{kind} passage kernel generated by pavedyn.integrators.specialised for {st!r}."""',
        f"# arrays.py + kernels.py + modal.py {hashlib.sha256(sources).hexdigest()[:16]}, "
        f"numba {numba.__version__}",
        "import numpy as np",
        "from numba import njit",
        "from pavedyn.integrators.kernels import _jit, jit_borrow, x_factors_table",
        f"from {home.__name__} import " + ", ".join(shared),
    ]
    for name, (args, body) in pieces.items():
        lines += _function(name, args, body)
    lines += ["", "", inspect.getsource(loop.py_func).rstrip(), ""]
    return "\n".join(lines)


def cache_dir() -> Path:
    """Where generated kernels and their compiled code are kept (module docstring)."""
    env = os.environ.get("PAVEDYN_CACHE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "pavedyn"


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError:
        return False
    return True


@cache
def passage_kernel(st: Structure, kind: Kind = "rk4") -> Callable[..., Any]:
    """The compiled passage loop of ``kind`` specialised to ``st``: ``"rk4"`` has the arguments and
    results of :func:`pavedyn.integrators.kernels.passage_rk4`, ``"modal"`` those of
    :func:`pavedyn.integrators.modal.passage_modal`. Generated and imported once per process."""
    text = source(st, kind)
    digest = hashlib.sha256(text.encode()).hexdigest()[:20]
    folder = cache_dir() / "kernels"
    if not _writable(folder):
        folder = Path(tempfile.gettempdir()) / f"pavedyn-{os.getuid() if hasattr(os, 'getuid') else 'user'}"
        folder.mkdir(parents=True, exist_ok=True)
    stem = f"{kind}_{digest}"
    path = folder / f"{stem}.py"
    if not path.exists():
        # Written once, atomically: numba's cache is keyed by the file's time stamp.
        tmp = folder / f".{stem}.{os.getpid()}.tmp"
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    name = f"pavedyn_{stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    kernel: Callable[..., Any] = getattr(module, _loop(kind)[0].__name__)
    return kernel
