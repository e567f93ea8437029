"""Declarations of physical parameters: each parameter once, with its unit, bounds, description and
plausible range, next to the class that takes it (e.g. :class:`pavedyn.vehicles.Tatra815Params`).

The case schema (:mod:`pavedyn.io.schema`) derives its sections from these declarations, and the error
messages, docs/case-files.md's tables and ``pavedyn init`` read them from there. No numpy, no pydantic:
a declaration is data.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Plausible:
    """The values a physical quantity takes in practice, declared next to its key (as an ``Annotated``
    entry, which pydantic keeps in the field's metadata and does not validate): a value outside
    [low, high] earns a ``note:`` from ``validate`` and ``run`` (exit code unchanged; a unit typed
    wrongly, MPa for Pa or mm for m, lands 10³–10⁶ away). The bounds are an order of magnitude or so
    beyond typical values, so a real but unusual case is not flagged; docs/case-files.md lists them."""

    low: float
    high: float
    unit: str
    source: str


@dataclass(frozen=True)
class Param:
    """One parameter: what it is (``doc``, with the paper's symbol), its ``unit`` (SI), the bounds a
    value must keep (``gt``/``ge``/``lt``; always finite), optionally its plausible range
    (``plausible = (low, high, source)``, in ``unit``) and a remark after the unit (``after``)."""

    doc: str
    unit: str
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    plausible: tuple[float, float, str] | None = None
    after: str = ""

    @property
    def description(self) -> str:
        """The description the schema, its error messages and the docs show: ``doc [unit]after``."""
        return f"{self.doc} [{self.unit}]{self.after}"

    @property
    def plausible_range(self) -> Plausible | None:
        if self.plausible is None:
            return None
        low, high, source = self.plausible
        return Plausible(low, high, self.unit, source)


def param(
    doc: str,
    unit: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    plausible: tuple[float, float, str] | None = None,
    after: str = "",
) -> Any:
    """A dataclass field (required, as before) that carries its :class:`Param` declaration."""
    return dataclasses.field(metadata={"param": Param(doc, unit, gt, ge, lt, plausible, after)})


def declared(cls: type) -> dict[str, Param]:
    """The declarations of a dataclass's fields, in field order (every field must have one)."""
    return {f.name: f.metadata["param"] for f in dataclasses.fields(cls)}
