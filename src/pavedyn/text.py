"""Wording shared by every message of the package."""

from __future__ import annotations

_IRREGULAR = {"axis": "axes"}


def plural(n: int, singular: str, plural_form: str | None = None) -> str:
    """``n`` and the noun in the number it takes: ``plural(1, "entry")`` is "1 entry", ``plural(2,
    "entry")`` "2 entries", ``plural(3, "slab mode")`` "3 slab modes" (the last word is inflected)."""
    if n == 1:
        return f"{n} {singular}"
    if plural_form is None:
        head, _, last = singular.rpartition(" ")
        if last in _IRREGULAR:
            word = _IRREGULAR[last]
        elif last.endswith(("s", "x", "sh", "ch")):
            word = last + "es"
        elif last.endswith("y") and last[-2:-1] not in "aeiou":
            word = last[:-1] + "ies"
        else:
            word = last + "s"
        plural_form = f"{head} {word}" if head else word
    return f"{n} {plural_form}"
