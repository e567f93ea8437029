"""Bounded nonlinear least squares from several seeded starts, and the identifiability of the optimum.

The residuals are extremes over a grid of speeds: continuous in the parameters but kinked wherever the
speed of an extreme jumps from one grid point to another, and slightly rough where a peak falls between
time steps. So the Jacobian is taken by forward differences with a deliberately large step (a few per cent
of each parameter's transformed range, :attr:`FitOptions.diff_step`), its columns evaluated in parallel
through an executor, and the trust-region reflective method of :func:`scipy.optimize.least_squares`
(``method="trf"``), which handles the bounds, takes it from there. Starts: the case's own values, then a
Latin hypercube over the bounds.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares
from scipy.stats import qmc

from pavedyn.calibration.problem import Evaluation, Problem
from pavedyn.errors import InputError

BUDGET_STATUS = -10
"""Status of a stage that ``[fit] max_studies`` stopped (scipy's own are -1 to 4)."""

Progress = Callable[[dict[str, Any]], None]
"""Called with an event dict: ``{"event": "start" | "eval" | "done", "start": i, ...}``."""


def _evaluate(problem: Problem, z: NDArray[np.float64]) -> Evaluation:
    return problem.evaluate(z)


class BudgetExhausted(Exception):
    """The fit has used the studies ``[fit] max_studies`` leaves it (stops the running stage)."""


class Evaluator:
    """Every model evaluation of one calibration (one study per trial point), counted, and cached by
    point: an evaluation depends on z alone, so the starts, the polish and the final Jacobian share
    the cache, and a point is never run twice.

    Attributes:
        studies: model evaluations run so far (residuals at a point, or one column of a Jacobian).
        limit: most studies :meth:`many` may run in all (None: no bound); a call that would go beyond
            raises :class:`BudgetExhausted` and runs nothing.
    """

    def __init__(self, problem: Problem, executor: Executor | None = None, limit: int | None = None):
        self.problem = problem
        self.executor = executor
        self.limit = limit
        self.cache: dict[bytes, Evaluation] = {}
        self.studies = 0

    def allows(self, studies: int) -> bool:
        """Whether ``studies`` more fit within the limit."""
        return self.limit is None or self.studies + studies <= self.limit

    def many(self, zs: list[NDArray[np.float64]]) -> list[Evaluation]:
        """Evaluations at the points zs (in parallel through the executor where there are several)."""
        todo = {z.tobytes(): z for z in zs if z.tobytes() not in self.cache}
        points = list(todo.values())
        if self.limit is not None and self.studies + len(points) > self.limit:
            raise BudgetExhausted
        if self.executor is None or len(points) < 2:
            done = [self.problem.evaluate(z) for z in points]
        else:
            done = list(self.executor.map(_evaluate, [self.problem] * len(points), points))
        self.studies += len(points)
        for key, ev in zip(todo, done, strict=True):
            self.cache[key] = ev
        return [self.cache[z.tobytes()] for z in zs]


class _Objective:
    """Residuals and forward-difference Jacobian of one stage (a start or the polish)."""

    def __init__(
        self, problem: Problem, evaluator: Evaluator, stage: str, index: int, progress: Progress | None
    ):
        self.problem = problem
        self.evaluator = evaluator
        self.stage = stage
        self.index = index
        self.progress = progress
        self.nfev = 0
        self.studies_before = evaluator.studies
        self.best: Evaluation | None = None

    @property
    def studies(self) -> int:
        """Model evaluations this stage ran (points already evaluated by an earlier stage not counted)."""
        return self.evaluator.studies - self.studies_before

    def fun(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        ev = self.evaluator.many([np.array(z, dtype=float)])[0]
        self.nfev += 1
        cost = 0.5 * float(ev.residuals @ ev.residuals)
        if self.best is None or cost < 0.5 * float(self.best.residuals @ self.best.residuals):
            self.best = ev
        if self.progress:
            rel = self.problem.value_residuals(ev)
            self.progress(
                {
                    "event": "eval",
                    "stage": self.stage,
                    "start": self.index,
                    "nfev": self.nfev,
                    "studies": self.evaluator.studies,
                    "cost": cost,
                    "max_rel": float(np.nanmax(np.abs(rel))) if np.isfinite(rel).any() else np.inf,
                    "failed": ev.failed,
                }
            )
        return ev.residuals

    def jac(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        return jacobian(self.problem, np.asarray(z, dtype=float), self.evaluator.many)


def jacobian(
    problem: Problem,
    z: NDArray[np.float64],
    evaluate_many: Callable[[list[NDArray[np.float64]]], list[Evaluation]] | None = None,
) -> NDArray[np.float64]:
    """Forward-difference Jacobian ∂residuals/∂z, step ``diff_step`` of the unit range (backward where a
    forward step would leave the box), columns evaluated together through ``evaluate_many``."""
    h = problem.options.diff_step
    many = evaluate_many or (lambda zs: [problem.evaluate(x) for x in zs])
    steps = np.where(z + h <= 1.0, h, -h)
    points = [np.array(z, dtype=float)]
    for i in range(z.size):
        p = np.array(z, dtype=float)
        p[i] += steps[i]
        points.append(p)
    evs = many(points)
    f0 = evs[0].residuals
    return np.column_stack([(ev.residuals - f0) / s for ev, s in zip(evs[1:], steps, strict=True)])


@dataclass(frozen=True)
class StartResult:
    """One stage of the fit: a start, or the polish of the best start.

    Attributes:
        index: number of the start (0: the parameters' initial values); for the polish, the start it
            continues.
        z0, z: initial and final unit coordinates.
        values: final parameter values (SI).
        cost: ½·Σ residual².
        max_rel: largest relative residual of a target's value.
        reached: whether max_rel is within the tolerance.
        nfev: residual evaluations, as :func:`scipy.optimize.least_squares` counts them (at most the
            stage's ``max_nfev``; Jacobian columns not counted).
        studies: model evaluations this stage ran: residual evaluations and Jacobian columns, less the
            points an earlier stage had evaluated already.
        status, message: those of :func:`scipy.optimize.least_squares`.
        evaluation: the targets at the final point.
        polish: whether this is the polish (not an independent start).
    """

    index: int
    z0: NDArray[np.float64]
    z: NDArray[np.float64]
    values: NDArray[np.float64]
    cost: float
    max_rel: float
    reached: bool
    nfev: int
    studies: int
    status: int
    message: str
    evaluation: Evaluation
    polish: bool = False

    @property
    def label(self) -> str:
        return f"polish of start {self.index}" if self.polish else f"start {self.index}"


@dataclass(frozen=True)
class Identifiability:
    """What the targets can tell apart, from the SVD of the Jacobian J = U·S·Vᵀ at the optimum (in unit
    coordinates, residual units).

    With every residual uncertain by σ, moving the parameters by δz along the right singular vector v_k
    changes the residuals by s_k·|δz| in norm; the approximate standard deviation of z_i is
    σ·sqrt(Σ_k (V_ik / s_k)²).

    Attributes:
        names: parameter names.
        singular_values: s_k, largest first.
        vectors: right singular vectors, column k belongs to s_k, rows are parameters.
        sensitivity: norm of each Jacobian column, |∂r/∂z_i|.
        std_z: approximate standard deviation of each z_i (inf where a singular value is 0).
        std_rel: the same as a relative standard deviation of the parameter (log parameters: exp(std of
            ln p) - 1; linear ones: std / value).
        sigma: the σ used.
        pinned: z_i pinned within ``pin_z`` of its unit range.
        weak: indices k of directions that a move of ``weak_z`` of the unit box changes by less than σ.
    """

    names: tuple[str, ...]
    singular_values: NDArray[np.float64]
    vectors: NDArray[np.float64]
    sensitivity: NDArray[np.float64]
    std_z: NDArray[np.float64]
    std_rel: NDArray[np.float64]
    sigma: float
    pinned: NDArray[np.bool_]
    weak: tuple[int, ...]
    pin_z: float
    weak_z: float

    def combination(self, k: int, threshold: float = 0.2) -> str:
        """Direction k as a readable combination of unit coordinates, e.g. ``+0.71·z(k1) -0.70·z(b1)``."""
        v = self.vectors[:, k]
        v = v * np.sign(v[np.argmax(np.abs(v))])
        order = np.argsort(-np.abs(v))
        terms = [f"{v[i]:+.2f}·z({self.names[i]})" for i in order if abs(v[i]) >= threshold]
        return " ".join(terms)


def identifiability(
    problem: Problem,
    J: NDArray[np.float64],
    values: NDArray[np.float64],
    *,
    sigma: float | None = None,
    pin_z: float = 0.1,
    weak_z: float = 0.25,
) -> Identifiability:
    """Identifiability summary of the Jacobian J (residuals × unit coordinates) at parameter values."""
    sig = float(sigma if sigma is not None else (problem.options.sigma or problem.options.tolerance))
    _, s, Vt = np.linalg.svd(J, full_matrices=True)
    n = J.shape[1]
    s_full = np.zeros(n)
    s_full[: s.size] = s
    V = Vt.T
    with np.errstate(divide="ignore"):
        inv = np.where(s_full > 0.0, 1.0 / np.where(s_full > 0, s_full, 1.0), np.inf)
    std_z = sig * np.sqrt(np.sum((V * inv[None, :]) ** 2, axis=1))
    std_z = np.where(np.isnan(std_z), np.inf, std_z)
    span = problem.space.span()
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        std_rel = np.where(problem.space.log, np.expm1(std_z * span), std_z * span / np.abs(values))
    weak = tuple(int(k) for k in range(n) if s_full[k] * weak_z < sig)
    return Identifiability(
        names=problem.space.names,
        singular_values=s_full,
        vectors=V,
        sensitivity=np.linalg.norm(J, axis=0),
        std_z=std_z,
        std_rel=std_rel,
        sigma=sig,
        pinned=std_z <= pin_z,
        weak=weak,
        pin_z=pin_z,
        weak_z=weak_z,
    )


@dataclass(frozen=True)
class Spread:
    """Where the independent starts that reached the tolerance ended, for one parameter.

    Attributes:
        n: number of such starts.
        min, max: the smallest and largest value among them (SI); None when n = 0.
        width_fraction: (z_max - z_min), the spread as a fraction of the bounds' width in the fitted
            coordinate (of ln p for a log parameter); None when n < 2.
    """

    n: int
    min: float | None
    max: float | None
    width_fraction: float | None

    def describe(self, digits: int = 5) -> str:
        """In words: no start, one start (no spread), or min … max and the fraction of the bounds."""
        if self.n == 0 or self.min is None or self.max is None:
            return "no start reached the tolerance"
        if self.n == 1 or self.width_fraction is None:
            return "one start: no spread"
        return (
            f"{self.min:.{digits}g} … {self.max:.{digits}g} ({self.n} starts; "
            f"{100 * self.width_fraction:.3g} % of the bounds' width)"
        )


@dataclass(frozen=True)
class CalibrationResult:
    """The outcome of :func:`calibrate`.

    Attributes:
        problem: what was fitted.
        starts: the independent starts that ran, in order (``[fit] starts`` of them, fewer where
            ``[fit] max_studies`` stopped the calibration).
        best: index of the start with the lowest cost.
        polish: the polish of the best start, None without one (``polish_nfev = 0``).
        jacobian: the Jacobian at the identified point.
        identifiability: its summary.
        jacobian_studies: model evaluations the final Jacobian ran (points not evaluated before).
    """

    problem: Problem
    starts: tuple[StartResult, ...]
    best: int
    polish: StartResult | None
    jacobian: NDArray[np.float64]
    identifiability: Identifiability
    jacobian_studies: int

    @property
    def identified(self) -> StartResult:
        """The identified point: the polish where there is one (it continues the best start and keeps
        the best point it saw, so it is never worse), else the best start."""
        return self.polish if self.polish is not None else self.starts[self.best]

    @property
    def stages(self) -> tuple[StartResult, ...]:
        """The starts, then the polish if there is one."""
        return self.starts if self.polish is None else (*self.starts, self.polish)

    @property
    def stopped_by_budget(self) -> bool:
        """Whether ``[fit] max_studies`` stopped a stage or left a start or the polish unrun."""
        opts = self.problem.options
        return (
            any(s.status == BUDGET_STATUS for s in self.stages)
            or len(self.starts) < opts.starts
            or (opts.polish_nfev > 0 and self.polish is None)
        )

    @property
    def studies(self) -> int:
        """Every model evaluation of the calibration: starts, polish and final Jacobian."""
        return sum(s.studies for s in self.stages) + self.jacobian_studies

    def spread(self) -> dict[str, Spread]:
        """Per parameter, over the independent starts that reached the tolerance (the polish continues
        one of them and is not counted)."""
        reached = [s for s in self.starts if s.reached]
        out: dict[str, Spread] = {}
        for i, name in enumerate(self.problem.space.names):
            if not reached:
                out[name] = Spread(0, None, None, None)
                continue
            values = [float(s.values[i]) for s in reached]
            z = [float(s.z[i]) for s in reached]
            width = max(z) - min(z) if len(reached) > 1 else None
            out[name] = Spread(len(reached), min(values), max(values), width)
        return out


def start_points(problem: Problem) -> list[NDArray[np.float64]]:
    """``[fit] starts`` points: start 0 from the parameters' ``initial`` values or else the case's
    (clipped into the bounds), the others a seeded Latin hypercube."""
    opts = problem.options
    case_values = problem.space.values_in_case(problem.resolved)
    initial = [
        s.initial if s.initial is not None else v
        for s, v in zip(problem.space.specs, case_values, strict=True)
    ]
    z0 = problem.space.to_unit(np.array(initial))
    points = [z0]
    if opts.starts > 1:
        lhs = qmc.LatinHypercube(d=problem.space.size, seed=opts.seed).random(opts.starts - 1)
        points.extend(np.asarray(p, dtype=float) for p in lhs)
    return points


def fit_start(
    problem: Problem,
    z0: NDArray[np.float64],
    index: int = 0,
    *,
    executor: Executor | None = None,
    progress: Progress | None = None,
    evaluator: Evaluator | None = None,
    polish: bool = False,
) -> StartResult | None:
    """One bounded least-squares fit from unit coordinates z0, at most ``problem.options.max_nfev``
    residual evaluations; evaluations through ``evaluator`` (a new one on ``executor`` if None).

    Where the evaluator's budget runs out, the fit stops at its best point (status
    :data:`BUDGET_STATUS`); None if it ran out before the first evaluation."""
    evaluator = evaluator or Evaluator(problem, executor)
    stage = "polish" if polish else "start"
    obj = _Objective(problem, evaluator, stage, index, progress)
    if progress:
        progress({"event": "start", "stage": stage, "start": index, "z0": z0})
    try:
        sol = least_squares(
            obj.fun,
            np.clip(z0, 0.0, 1.0),
            jac=obj.jac,
            bounds=(0.0, 1.0),
            method="trf",
            x_scale=1.0,
            ftol=1e-10,
            xtol=1e-8,
            gtol=1e-10,
            max_nfev=problem.options.max_nfev,
        )
        status, message = int(sol.status), str(sol.message)
        # least_squares returns its last accepted point, which fun has evaluated; the best point seen
        # is never worse.
        ev = evaluator.many([np.asarray(sol.x, dtype=float)])[0]
    except BudgetExhausted:
        if obj.best is None:
            return None
        status = BUDGET_STATUS
        message = (
            f"stopped at its best point: the calibration's {problem.options.max_studies} studies are used up"
        )
        ev = obj.best
    if obj.best is not None and obj.best.residuals @ obj.best.residuals < ev.residuals @ ev.residuals:
        ev = obj.best
    rel = problem.value_residuals(ev)
    max_rel = float(np.nanmax(np.abs(rel))) if np.isfinite(rel).any() else np.inf
    result = StartResult(
        index=index,
        z0=np.asarray(z0, dtype=float),
        z=ev.z,
        values=problem.space.to_values(ev.z),
        cost=0.5 * float(ev.residuals @ ev.residuals),
        max_rel=max_rel,
        reached=bool(max_rel <= problem.options.tolerance),
        nfev=obj.nfev,
        studies=obj.studies,
        status=status,
        message=message,
        evaluation=ev,
        polish=polish,
    )
    if progress:
        progress({"event": "done", "stage": stage, "start": index, "cost": result.cost, "max_rel": max_rel})
    return result


def calibrate(
    problem: Problem,
    *,
    executor: Executor | None = None,
    progress: Progress | None = None,
) -> CalibrationResult:
    """Fit from each of the ``[fit] starts`` starts, polish the best one (``polish_nfev`` > 0), and
    take the Jacobian and identifiability at the identified point."""
    opts = problem.options
    n = problem.space.size
    limit = None
    if opts.max_studies is not None:
        if opts.max_studies < n + 1:
            raise InputError(
                f"max_studies = {opts.max_studies} (--max-studies or [fit] max_studies): too few for {n} "
                f"parameters; the fit needs at least 1 study and the final Jacobian {n}, so {n + 1}"
            )
        limit = opts.max_studies - n  # the final Jacobian's columns (its base point is the fit's)
    evaluator = Evaluator(problem, executor, limit)
    runs = []
    # A later start begins only if the budget left allows its first point and a Jacobian there (a
    # start that cannot take one step is no fit); the polish, whose first point is known, a Jacobian.
    for i, z0 in enumerate(start_points(problem)):
        if i > 0 and not evaluator.allows(n + 1):
            break
        run = fit_start(problem, z0, i, evaluator=evaluator, progress=progress)
        if run is None:
            break
        runs.append(run)
    starts = tuple(runs)
    best = int(np.argmin([s.cost for s in starts]))
    polish = None
    if opts.polish_nfev > 0 and evaluator.allows(n):
        polish_opts = opts.model_copy(
            update={"diff_step": opts.polish_diff_step, "max_nfev": opts.polish_nfev}
        )
        polish = fit_start(
            replace(problem, options=polish_opts),
            starts[best].z,
            best,
            evaluator=evaluator,
            progress=progress,
            polish=True,
        )
    point = polish if polish is not None else starts[best]
    evaluator.limit = None
    before = evaluator.studies
    J = jacobian(problem, point.z, evaluator.many)
    ident = identifiability(problem, J, point.values)
    return CalibrationResult(problem, starts, best, polish, J, ident, evaluator.studies - before)
