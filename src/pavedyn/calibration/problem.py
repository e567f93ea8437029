"""The identification problem: fitted parameters in unit coordinates, a case with them applied, and the
residual of every target from one study.

Each parameter is fitted in a coordinate z ∈ [0, 1] spanning its bounds, logarithmically
(z = ln(p/lo)/ln(hi/lo)) or linearly (z = (p - lo)/(hi - lo)), so that every direction of the problem has
the same scale whatever the parameter's unit. A trial point sets its case values in the resolved case
(presets applied), which is validated again through :func:`pavedyn.io.case.parse_case` like a case file.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import tomli_w
from numpy.typing import NDArray

from pavedyn.calibration.targets import FitOptions, ParameterSpec, TargetsFile, TargetSpec
from pavedyn.errors import ComputationError, InputError, NumericalBlowUpError
from pavedyn.integrators.stability import rk4_step_limit, slab_eigenvalues, vehicle_eigenvalues
from pavedyn.io.case import Case, parse_case, section_keys
from pavedyn.results import StudyResult
from pavedyn.study import run_study

FAILED_RESIDUAL = 10.0
"""Residual given to every target of a trial point whose passages diverged (a barrier, far above any
residual of a sensible point)."""


def _split_key(key: str) -> tuple[str, str, int | None]:
    """``"section.key"`` or ``"section.key[i]"`` (an entry of a list value) → (section, key, i)."""
    section, name = key.split(".")
    index = None
    if name.endswith("]") and "[" in name:
        name, _, rest = name.partition("[")
        index = int(rest[:-1])
    return section, name, index


def set_case_value(resolved: dict[str, Any], key: str, value: float) -> None:
    """Set ``"section.key"`` (or the entry ``"section.key[i]"`` of a list) in a resolved case dict, in
    place; the section must exist."""
    section, name, index = _split_key(key)
    if section not in resolved or not isinstance(resolved[section], dict):
        raise InputError(f"parameter key {key!r}: the case has no section [{section}]")
    if index is None:
        resolved[section][name] = float(value)
        return
    current = resolved[section].get(name)
    if not isinstance(current, list) or not -len(current) <= index < len(current):
        raise InputError(f"parameter key {key!r}: {section}.{name} = {current!r} has no entry {index}")
    current[index] = float(value)


def get_case_value(resolved: dict[str, Any], key: str) -> float | None:
    """The value of ``"section.key"`` (or ``"section.key[i]"``) in a resolved case, None if absent."""
    section, name, index = _split_key(key)
    value = resolved.get(section, {}).get(name)
    if index is not None:
        value = value[index] if isinstance(value, list) and -len(value) <= index < len(value) else None
    return None if value is None else float(value)


@dataclass(frozen=True)
class ParameterSpace:
    """The fitted parameters and their unit-box coordinates."""

    specs: tuple[ParameterSpec, ...]
    lower: NDArray[np.float64] = field(init=False, repr=False)
    upper: NDArray[np.float64] = field(init=False, repr=False)
    log: NDArray[np.bool_] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "lower", np.array([p.lower for p in self.specs], dtype=float))
        object.__setattr__(self, "upper", np.array([p.upper for p in self.specs], dtype=float))
        object.__setattr__(self, "log", np.array([p.scale == "log" for p in self.specs], dtype=bool))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.specs)

    @property
    def size(self) -> int:
        return len(self.specs)

    def to_values(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Parameter values (SI) of unit coordinates z."""
        z = np.clip(np.asarray(z, dtype=float), 0.0, 1.0)
        lin = self.lower + z * (self.upper - self.lower)
        lo = np.where(self.log, self.lower, 1.0)
        hi = np.where(self.log, self.upper, 2.0)
        return np.where(self.log, lo * (hi / lo) ** z, lin)

    def to_unit(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """Unit coordinates of parameter values (SI), clipped into the box."""
        v = np.asarray(values, dtype=float)
        lo = np.where(self.log, self.lower, 1.0)
        hi = np.where(self.log, self.upper, 2.0)
        zlog = np.log(np.maximum(v, 1e-300) / lo) / np.log(hi / lo)
        zlin = (v - self.lower) / (self.upper - self.lower)
        return np.clip(np.where(self.log, zlog, zlin), 0.0, 1.0)

    def span(self) -> NDArray[np.float64]:
        """Length of each transformed range: ln(hi/lo) for log parameters, hi - lo for linear ones."""
        lo = np.where(self.log, self.lower, 1.0)
        hi = np.where(self.log, self.upper, 2.0)
        return np.where(self.log, np.log(hi / lo), self.upper - self.lower)

    def values_in_case(self, resolved: dict[str, Any]) -> NDArray[np.float64]:
        """The parameters' values in a resolved case (from each one's first key and its factor); the
        middle of the box (in unit coordinates) where the case has no value."""
        out = []
        for p, mid in zip(self.specs, self.to_values(np.full(self.size, 0.5)), strict=True):
            key, factor = next(iter(p.keys().items()))
            v = get_case_value(resolved, key)
            out.append(mid if v is None or factor == 0.0 else v / factor)
        return np.array(out)

    def case_values(self, values: NDArray[np.float64]) -> dict[str, float]:
        """The case values ("section.key" → SI value) that parameter values set."""
        out: dict[str, float] = {}
        for p, v in zip(self.specs, values, strict=True):
            for key, factor in p.keys().items():
                out[key] = float(factor * v)
        return out


@dataclass(frozen=True)
class Evaluation:
    """The targets' outcome at one trial point.

    Attributes:
        z: unit coordinates.
        values: what the model gives for each target (column's unit).
        speeds: speed [km/h] at which each extreme occurs (the hard arg-max; the speed for ``"at"``).
        soft_speeds: the soft arg-max speeds used in the fit [km/h].
        residuals: residual vector: one per target, then one per target with a speed weight.
        failed: message when the study could not be run (then residuals are the barrier value).
    """

    z: NDArray[np.float64]
    values: NDArray[np.float64]
    speeds: NDArray[np.float64]
    soft_speeds: NDArray[np.float64]
    residuals: NDArray[np.float64]
    failed: str | None = None


@dataclass(frozen=True)
class Problem:
    """A case, the parameters to fit and the targets: everything one residual evaluation needs.

    Picklable, so that trial points can be evaluated in worker processes.
    """

    name: str
    resolved: dict[str, Any]
    space: ParameterSpace
    targets: tuple[TargetSpec, ...]
    options: FitOptions
    targets_source: str = "<targets>"

    @classmethod
    def build(cls, case: Case, targets: TargetsFile, source: str = "<targets>") -> Problem:
        """The problem of fitting ``targets`` (read from ``source``, named in errors) to ``case``."""
        problem = cls(
            case.name,
            copy.deepcopy(case.resolved),
            ParameterSpace(tuple(targets.parameter)),
            tuple(targets.target),
            targets.fit,
            source,
        )
        problem.check()
        return problem

    def missing_keys(self) -> dict[str, dict[str, list[str]]]:
        """Per section of the case, the keys that the parameters set but that the section does not
        accept (for the vehicle: keys its model does not have), each with the parameters that set it."""
        missing: dict[str, dict[str, list[str]]] = {}
        for p in self.space.specs:
            for key in p.keys():
                section, name, _ = _split_key(key)
                valid = section_keys(section, self.resolved) if section in self.resolved else None
                if valid is None or name not in valid:
                    missing.setdefault(section, {}).setdefault(name, []).append(p.name)
        return missing

    def check(self) -> None:
        """Every parameter key and every target must exist in the case and its study.

        Keys the case does not have make one error, naming the targets file, the keys and (for the
        vehicle) its model; no value is shown, since the values the fit would try there are not the
        user's."""
        missing = self.missing_keys()
        if missing:
            parts = []
            for section, keys in missing.items():
                setters = list(dict.fromkeys(n for names in keys.values() for n in names))
                valid = section_keys(section, self.resolved) if section in self.resolved else None
                if valid is None:
                    what = f"the case has no section [{section}]"
                elif section == "vehicle":
                    model = self.resolved["vehicle"].get("model")
                    has = ", ".join(k for k in valid if k not in ("model", "preset"))
                    what = f"its vehicle (model {model!r}) has no {', '.join(keys)} (it has {has})"
                else:
                    has = ", ".join(k for k in valid if k != "preset")
                    what = f"its [{section}] has no {', '.join(keys)} (it has {has})"
                parts.append(f"{what}; the targets' parameters {', '.join(setters)} set them")
            raise InputError(
                f"targets file {self.targets_source} does not fit case {self.name}: "
                + "; ".join(parts)
                + ". Use a case that has these keys, or a targets file written for this case."
            )
        problems: list[str] = []
        try:
            case = self.case_at(self.space.values_in_case(self.resolved))
        except InputError as err:
            raise InputError(f"the case with the parameters applied is not valid: {err}") from None
        spec = case.study()
        names = [v.name for v in spec.variants]
        for t in self.targets:
            if t.variant not in names:
                problems.append(
                    f"target {t.label!r}: no variant {t.variant!r} in the case ({', '.join(names)})"
                )
            if t.stat == "at" and not np.any(np.isclose(spec.speeds_kmh, t.speed_kmh or 0.0)):
                problems.append(f"target {t.label!r}: {t.speed_kmh:g} km/h is not a speed of the study")
        if problems:
            raise InputError(
                f"targets file {self.targets_source} does not fit case {self.name}:\n"
                + "\n".join(f"  - {p}" for p in problems)
            )

    @property
    def n_residuals(self) -> int:
        return len(self.targets) + sum(1 for t in self.targets if t.speed_weight > 0.0)

    def case_at(self, values: NDArray[np.float64], dt: float | None = None) -> Case:
        """The case with parameter values (SI) applied, validated; ``dt`` [s] replaces the study's step."""
        resolved = copy.deepcopy(self.resolved)
        for key, v in self.space.case_values(values).items():
            set_case_value(resolved, key, v)
        if dt is not None:
            resolved["study"]["dt"] = float(dt)
        return parse_case(tomli_w.dumps(resolved), source=self.name)

    def run(self, values: NDArray[np.float64], dt: float | None = None) -> StudyResult:
        """The study at parameter values (SI). The step is ``dt``, else the fit's, else the case's;
        reduced to half the RK4 stability limit where a trial point needs it."""
        case = self.case_at(values, dt if dt is not None else self.options.dt)
        system, spec = case.system(), case.study()
        if spec.integrator == "rk4":
            limit = rk4_step_limit(np.concatenate([vehicle_eigenvalues(system), slab_eigenvalues(system)]))
            if spec.dt > limit:
                import dataclasses

                spec = dataclasses.replace(spec, dt=0.5 * limit)
        return run_study(system, spec, static_reference=False)  # only the summary is fitted

    def evaluate(self, z: NDArray[np.float64]) -> Evaluation:
        """Residuals at unit coordinates z (never raises for a diverging trial point)."""
        z = np.asarray(z, dtype=float)
        n = len(self.targets)
        try:
            result = self.run(self.space.to_values(z))
        except (NumericalBlowUpError, ComputationError, InputError) as err:
            nan = np.full(n, np.nan)
            return Evaluation(z, nan, nan, nan, np.full(self.n_residuals, FAILED_RESIDUAL), str(err))
        return self.score(z, result)

    def score(self, z: NDArray[np.float64], result: StudyResult) -> Evaluation:
        """Target values and residuals of a study result."""
        values, speeds, soft = target_values(result, self.targets, self.options.speed_softness)
        res = []
        for t, v in zip(self.targets, values, strict=True):
            d = (v - t.value) / (abs(t.value) if t.residual == "relative" else t.scale)
            res.append(t.weight * d)
        all_speeds = np.asarray(result.speeds_kmh)
        span = float(all_speeds.max() - all_speeds.min()) or 1.0
        for t, s in zip(self.targets, soft, strict=True):
            if t.speed_weight > 0.0:
                res.append(t.speed_weight * (s - float(t.speed_kmh or 0.0)) / span)
        return Evaluation(np.asarray(z, dtype=float), values, speeds, soft, np.array(res))

    def value_residuals(self, ev: Evaluation) -> NDArray[np.float64]:
        """Unweighted relative residual (ours - value)/|value| of each target's value."""
        ref = np.array([t.value for t in self.targets])
        with np.errstate(divide="ignore", invalid="ignore"):
            return (ev.values - ref) / np.abs(ref)


def column_over_speeds(result: StudyResult, variant: str, column: str) -> tuple[NDArray, NDArray]:
    """(speeds [km/h], values of a summary column) of one variant."""
    rows = [p for p in result.passages if p.variant == variant]
    if not rows:
        raise InputError(f"no passages of variant {variant!r}")
    if column not in rows[0].summary:
        raise InputError(f"no summary column {column!r}; columns: {', '.join(rows[0].summary)}")
    return (
        np.array([p.speed_kmh for p in rows]),
        np.array([p.summary[column] for p in rows]),
    )


def target_values(
    result: StudyResult, targets: Sequence[TargetSpec], softness: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """For each target: the model's value, the (hard) speed of the extreme, and its soft arg-max speed.

    The soft arg-max weighs every speed by exp(±(y - y_ext)/τ), τ = ``softness`` × (range of y over the
    speeds): a smooth stand-in for the arg-max, which jumps from one speed of the grid to another.
    """
    values, speeds, soft = [], [], []
    for t in targets:
        v, y = column_over_speeds(result, t.variant, t.column)
        if t.stat == "at":
            i = int(np.argmin(np.abs(v - float(t.speed_kmh or 0.0))))
            values.append(y[i])
            speeds.append(v[i])
            soft.append(v[i])
            continue
        sign = 1.0 if t.stat == "max" else -1.0
        i = int(np.argmax(sign * y))
        tau = softness * float(y.max() - y.min()) or 1e-300
        w = np.exp(sign * (y - y[i]) / tau)
        values.append(y[i])
        speeds.append(v[i])
        soft.append(float((w * v).sum() / w.sum()))
    return np.array(values), np.array(speeds), np.array(soft)
