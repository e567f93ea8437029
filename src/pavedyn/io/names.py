"""Names that become parts of file names (variant names in ``figures/speed_<name>.png``).

One rule, checked where a case is validated and again before anything is written, so that a name which
cannot be a file-name stem is refused as an input error before any passage is computed.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}")
NAME_RULE = (
    "1 to 64 ASCII letters, digits, '_', '-', '+' or '.', starting with a letter or a digit "
    "(the name is part of the figures' file names)"
)


def name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a file-name stem, or None if it can."""
    if NAME_PATTERN.fullmatch(name) is None:
        return f"not a valid name: use {NAME_RULE}"
    return None


def clashing_names(names: Sequence[str]) -> list[tuple[int, str, str]]:
    """(index, name, earlier name) of each name equal to an earlier one apart from case: on a
    case-insensitive file system (macOS, Windows) their files would overwrite each other."""
    seen: dict[str, str] = {}
    out = []
    for i, name in enumerate(names):
        key = name.casefold()
        if key in seen and seen[key] != name:
            out.append((i, name, seen[key]))
        seen.setdefault(key, name)
    return out
