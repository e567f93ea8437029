"""The case's ``[road]``: its checks across keys (on the raw values, as :mod:`pavedyn.io.case` does) and
the road it builds (:func:`build_road`: the description :class:`~pavedyn.slab.road.Road` and its
basis :class:`~pavedyn.slab.road.RoadBasis`), docs/road.md.

Without ``[road]`` a case is one slab, exactly as before; with it, ``[slab]`` is the template of every
slab (``slabs = N``: N copies) and ``[[road.slabs]]`` tables override its keys slab by slab.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from pavedyn.io.schema import (
    DowelSection,
    JointSection,
    Plausible,
    RoadSection,
    RoadSlabSection,
    plausible_range,
)
from pavedyn.slab.road import JOINT_DAMPING_LIMIT, MAX_ROAD_MODES, slab_intervals

if TYPE_CHECKING:
    from pavedyn.coupling import CoupledSystem
    from pavedyn.io.schema import CaseModel
    from pavedyn.profiles.surface import RoadSurface
    from pavedyn.slab.road import Road, RoadBasis

_PLATE_KEYS = ("lx", "ly", "h", "E", "nu", "rho", "omega_b", "zeta")
MAX_FAULT_M = 0.1
"""Above this a fault earns a note: it is a kerb, not a fault."""


def _num(v: Any) -> float | None:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        return None
    return float(v)


def _dict(v: Any) -> dict[str, Any]:
    return v if isinstance(v, dict) else {}


def _slab_tables(data: dict[str, Any]) -> list[dict[str, Any]] | None:
    """The raw values of each slab of the road ([slab] overridden by [[road.slabs]]); None unreadable."""
    road, slab, foundation = _dict(data.get("road")), _dict(data.get("slab")), _dict(data.get("foundation"))
    base: dict[str, Any] = {**slab, **{k: foundation[k] for k in ("K", "Gp") if k in foundation}}
    slabs = road.get("slabs")
    if isinstance(slabs, int) and not isinstance(slabs, bool) and 1 <= slabs <= 200:
        return [dict(base) for _ in range(slabs)]
    if isinstance(slabs, list) and slabs:
        return [{**base, **_dict(s)} for s in slabs]
    return None


def road_problems(data: dict[str, Any]) -> list[str]:
    """The problems of ``[road]`` that involve more than one key (each naming its key and value)."""
    if "road" not in data or not isinstance(data["road"], dict):
        return []
    problems: list[str] = []
    road, slab = data["road"], _dict(data.get("slab"))
    edges = slab.get("edges", "simply_supported")
    if edges != "free":
        problems.append(
            f'slab.edges = {edges!r}: a road\'s slabs must be free-edged (edges = "free"): a simply '
            "supported edge is pinned to the ground, so no load could pass across a joint and every "
            "slab would be the isolated one"
        )
    tables = _slab_tables(data)
    if tables is None:
        return problems
    listed = isinstance(road.get("slabs"), list)
    for key in ("ly", "omega_b", "zeta"):
        ref = _num(slab.get(key, 0.0 if key == "zeta" else None))
        for i, t in enumerate(tables):
            v = _num(t.get(key))
            if listed and ref is not None and v is not None and v != ref:
                why = (
                    "slabs of different widths are not supported: a joint ties two faces of the same "
                    "width, and the wheel paths run across one width"
                    if key == "ly"
                    else "the integrators damp every mode of the road with one 2·ω_b"
                    if key == "omega_b"
                    else "a mode of the road spans its slabs, so it has one damping ratio: one ζ for "
                    "the whole road (docs/road.md)"
                )
                problems.append(f"road.slabs[{i}].{key} = {v:g}: differs from slab.{key} = {ref:g}; {why}")
    n = len(tables)
    sizes = [t.get("modes") for t in tables]
    if all(isinstance(m, list) and len(m) == 2 and all(isinstance(v, int) for v in m) for m in sizes):
        total = sum(m[0] * m[1] for m in sizes)  # type: ignore[index]
        if total > MAX_ROAD_MODES:
            problems.append(
                f"road.slabs = {road.get('slabs')!r}: {total} modes in all (slab.modes per slab), more than "
                f"{MAX_ROAD_MODES}: the road's eigenproblem is dense; use fewer slabs or modes"
            )
    joints = road.get("joints")
    entries: list[tuple[str, dict[str, Any]]] = []
    if isinstance(joints, list):
        if len(joints) != n - 1:
            problems.append(
                f"road.joints: {len(joints)} [[road.joints]] tables for {n} slabs; give one per joint "
                f"({n - 1}), or one [road.joints] table for all"
            )
        entries = [(f"road.joints[{i}]", _dict(j)) for i, j in enumerate(joints)]
    elif isinstance(joints, dict):
        entries = [("road.joints", joints)]
    ly = _num(slab.get("ly"))
    for path, joint in entries:
        dowels = _dict(joint.get("dowels"))
        spacing, edge = _num(dowels.get("spacing_m")), _num(dowels.get("edge_distance_m"))
        if ly is not None and spacing is not None and spacing > ly:
            problems.append(
                f"{path}.dowels.spacing_m = {spacing:g}: the dowels are wider apart than the slab is wide "
                f"(ly = {ly:g} m)"
            )
        elif ly is not None and edge is not None and 2.0 * edge > ly:
            problems.append(
                f"{path}.dowels.edge_distance_m = {edge:g}: leaves no room for a dowel on a slab "
                f"ly = {ly:g} m wide"
            )
    # Probes in road coordinates.
    lengths = [_num(t.get("lx")) for t in tables]
    gap = _num(road.get("gap_m", 0.01))
    probes = _dict(data.get("output")).get("probes")
    if (
        isinstance(probes, list)
        and ly is not None
        and gap is not None
        and all(v is not None for v in lengths)
    ):
        intervals = slab_intervals([v for v in lengths if v is not None], [gap] * (n - 1))
        for i, p in enumerate(probes):
            if not (isinstance(p, list) and len(p) == 2):
                continue
            px, py = _num(p[0]), _num(p[1])
            if px is None or py is None:
                continue
            on = any(lo <= px <= hi for lo, hi in intervals)
            if not (on and 0.0 <= py <= ly):
                where = (
                    "in a joint's gap"
                    if 0.0 <= px <= intervals[-1][1] and 0.0 <= py <= ly
                    else "off the road"
                )
                problems.append(
                    f"output.probes[{i}] = {p!r}: the point lies {where}; the slabs cover x in "
                    + ", ".join(f"[{lo:g}, {hi:g}]" for lo, hi in intervals)
                    + f" m (road coordinates), 0 ≤ y ≤ ly = {ly:g} m"
                )
    return problems


def road_plausible_items(data: dict[str, Any]) -> list[tuple[str, float, Plausible]]:
    """Every readable value of ``[road]`` with a plausible range: (key path, value, range)."""
    road = data.get("road")
    if not isinstance(road, dict):
        return []
    out: list[tuple[str, float, Plausible]] = []

    def add(prefix: str, table: dict[str, Any], cls: type) -> None:
        for key in cls.model_fields:  # type: ignore[attr-defined]
            p = plausible_range(cls, key)
            v = _num(table.get(key))
            if p is not None and v is not None:
                out.append((f"{prefix}.{key}", v, p))

    add("road", road, RoadSection)
    joints = road.get("joints")
    entries = (
        [(f"road.joints[{i}]", _dict(j)) for i, j in enumerate(joints)] if isinstance(joints, list) else []
    )
    if isinstance(joints, dict):
        entries = [("road.joints", joints)]
    for path, joint in entries:
        add(path, joint, JointSection)
        add(f"{path}.dowels", _dict(joint.get("dowels")), DowelSection)
    slabs = road.get("slabs")
    if isinstance(slabs, list):
        for i, s in enumerate(slabs):
            add(f"road.slabs[{i}]", _dict(s), RoadSlabSection)
    return out


def build_road(model: CaseModel) -> tuple[Road, RoadBasis] | None:
    """The road of a validated case and its basis; None without ``[road]`` (one slab, as before).

    Raises ValueError for what the checks across keys (:func:`road_problems`) did not catch."""
    r = model.road
    if r is None:
        return None
    from pavedyn.slab import Foundation, Plate
    from pavedyn.slab.joints import Dowels, Joint
    from pavedyn.slab.road import Road, RoadBasis, RoadSlab

    s, f = model.slab, model.foundation
    if s.edges != "free":
        raise ValueError(f"slab.edges = {s.edges!r}: a road's slabs must be free-edged")
    base: dict[str, Any] = {k: getattr(s, k) for k in (*_PLATE_KEYS, "modes")} | {"K": f.K, "Gp": f.Gp}
    if isinstance(r.slabs, int):
        values = [dict(base) for _ in range(r.slabs)]
    else:
        values = [base | {k: v for k, v in t.model_dump().items() if v is not None} for t in r.slabs]
    slabs = tuple(
        RoadSlab(
            Plate(*(float(v[k]) for k in _PLATE_KEYS)),
            Foundation(float(v["K"]), float(v["Gp"])),
            (int(v["modes"][0]), int(v["modes"][1])),
        )
        for v in values
    )
    n = len(slabs)
    specs = r.joints if isinstance(r.joints, list) else [r.joints] * (n - 1)

    def joint(j: Any) -> Joint:
        d = j.dowels
        dowels = None
        if d is not None:
            dowels = Dowels(d.diameter_m, d.spacing_m, d.E, d.support_modulus, d.nu, d.edge_distance_m)
        return Joint(j.k, dowels, j.damping, j.fault_m)

    road = Road(slabs, tuple(joint(j) for j in specs), (float(r.gap_m),) * (n - 1), r.approach_m, r.exit_m)
    for i, (j, most) in enumerate(zip(road.joints, road.joint_damping_limits(), strict=True)):
        if j.damping > most:  # the integrators keep the modal diagonal of the joints' damping
            key = f"road.joints[{i}].damping" if isinstance(r.joints, list) else "road.joints.damping"
            raise ValueError(
                f"{key} = {j.damping:g}: more than the integrators take on these slabs, {most:.3g} N·s/m "
                f"per m ({JOINT_DAMPING_LIMIT:g}·ℓ·√(K·μ)·min(1, k/(K·ℓ))); they keep the diagonal of the "
                "joints' damping in the road's modes, which errs beyond that (docs/road.md, "
                '"Joint damping")'
            )
    return road, RoadBasis(road)


def resolve_profile_path(data: dict[str, Any], source: str) -> dict[str, Any]:
    """``data`` with a relative ``[road] profile`` file made absolute against the folder of the case file
    ``source`` (when it is one), so that the resolved case and the worker processes find it wherever
    they run."""
    from pathlib import Path

    road = data.get("road")
    if not isinstance(road, dict) or "profile" not in road:
        return data
    folder = Path(source).parent if source.endswith(".toml") else Path.cwd()
    value = road["profile"]
    if isinstance(value, str) and not Path(value).expanduser().is_absolute():
        value = str(folder / value)
    elif isinstance(value, dict) and isinstance(value.get("file"), str):
        if not Path(value["file"]).expanduser().is_absolute():
            value = {**value, "file": str(folder / value["file"])}
    return {**data, "road": {**road, "profile": value}}


def road_surface(model: CaseModel, system: CoupledSystem) -> RoadSurface | None:
    """The surface the wheels of ``system`` meet on the case's road: its ``profile`` (covering the
    passage, :func:`pavedyn.integrators.arrays.surface_extent`, plus half the enveloping length at each
    end: an ISO 8608 profile is generated over exactly that) and the faulting step of each joint, a
    straight fall across its gap (over :data:`~pavedyn.profiles.surface.FAULT_RAMP_M` for a closed one);
    None without ``[road]`` or with a flat one. Raises :class:`~pavedyn.errors.InputError` naming the key
    (an unreadable or too short profile)."""
    r = model.road
    if r is None:
        return None
    from pavedyn.integrators.arrays import surface_extent
    from pavedyn.profiles.read import from_case_value
    from pavedyn.profiles.surface import FAULT_RAMP_M, Fault, RoadSurface

    built = build_road(model)
    faults: list[Fault] = []
    if built is not None:
        road = built[0]
        ends = road.intervals
        for i, step in enumerate(road.faults):
            a, b = ends[i][1], ends[i + 1][0]
            if b - a < FAULT_RAMP_M:
                a, b = 0.5 * (a + b) - 0.5 * FAULT_RAMP_M, 0.5 * (a + b) + 0.5 * FAULT_RAMP_M
            if step != 0.0:
                faults.append(Fault(a, b, float(step)))
    surface = RoadSurface(None, tuple(faults), float(r.enveloping_m))
    if r.profile is not None:
        needed = surface.needed(*surface_extent(system))
        profile = from_case_value(r.profile, ".", "road.profile", needed)
        surface = RoadSurface(profile, tuple(faults), float(r.enveloping_m))
    return None if surface.is_flat else surface


def surface_notes(system: CoupledSystem) -> list[str]:
    """The ``note:`` lines of the profile a built system rides (elevations above 0.5 m: millimetres
    typed as metres?)."""
    surface = system.surface
    return [] if surface is None or surface.profile is None else surface.profile.notes()


WINDOW_CONVERGED_ZETA = {1: 0.05, 2: 0.02}
"""The least ``[slab] zeta`` at which the active window of ``[road] window = m`` slabs meets the whole
road within 1 % on the bundled road (tyre forces, deflections per slab, LTEs; docs/road.md, "Active
window": measured for m = 1 and 2, the value for 2 taken for wider windows)."""


def window_notes(model: CaseModel) -> list[str]:
    """The ``note:`` lines of ``[road] window``: the window is not converged below the damping of
    :data:`WINDOW_CONVERGED_ZETA`, and the ``scipy`` integrator ignores it."""
    road = model.road
    if road is None or road.window is None:
        return []
    m = int(road.window)
    if model.study.integrator == "scipy":
        return [f'road.window = {m} is not used by study.integrator = "scipy" (rk4 and modal only)']
    least = WINDOW_CONVERGED_ZETA[min(m, max(WINDOW_CONVERGED_ZETA))]
    zeta = float(model.slab.zeta)
    if zeta >= least:
        return []
    return [
        f"road.window = {m} with slab.zeta = {zeta:g}: the active window is not converged at this damping; "
        f"below slab.zeta = {least:g} it moves tyre forces, deflections or LTEs by 1 % or more against "
        'the whole road (docs/road.md, "Active window")'
    ]
