"""The layers of docs/architecture.md, checked on the source: every import of a pavedyn module (also those
inside functions and under TYPE_CHECKING) points to the same layer or one below it, so no module needs one
above it and no import circle crosses layers."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "pavedyn"

# Lowest first. A module's layer is that of its longest matching prefix.
# fmt: off
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    ("base", ("pavedyn._lazy", "pavedyn._version", "pavedyn.errors", "pavedyn.text", "pavedyn.parameters",
              "pavedyn.bundled")),
    ("models", ("pavedyn.slab", "pavedyn.vehicles", "pavedyn.profiles.profile", "pavedyn.profiles.read",
                "pavedyn.profiles.iso8608", "pavedyn.profiles.roughness", "pavedyn.profiles")),
    ("coupling", ("pavedyn.coupling",)),
    ("integrators", ("pavedyn.integrators",)),
    ("passage", ("pavedyn.quasistatic", "pavedyn.stresses", "pavedyn.fields", "pavedyn.road_outputs",
                 "pavedyn.window_outputs")),
    ("study", ("pavedyn.study", "pavedyn.results", "pavedyn.compare")),
    ("case and outputs", ("pavedyn.io", "pavedyn.plotting", "pavedyn.report", "pavedyn.profiles.plot")),
    ("studies of cases", ("pavedyn.convergence", "pavedyn.calibration", "pavedyn.sweep")),
    ("interfaces", ("pavedyn.cli", "pavedyn.__main__", "pavedyn.profiles.command",
                    "pavedyn.calibration.command", "pavedyn.sweep.command", "pavedyn")),
]
# fmt: on


def layer_of(module: str) -> int:
    best, rank = -1, -1
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best:
                best, rank = len(p), i
    assert rank >= 0, f"{module} is in no layer: add it to LAYERS and docs/architecture.md"
    return rank


def module_name(path: Path) -> str:
    parts = path.relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _module_of(name: str) -> str:
    """``pavedyn.plotting`` for ``from pavedyn import plotting``; the package itself for a name in it."""
    path = SRC.parent / name.replace(".", "/")
    return name if path.is_dir() or path.with_suffix(".py").exists() else name.rsplit(".", 1)[0]


def imports(path: Path) -> list[tuple[int, str]]:
    """Every pavedyn module ``path`` imports, with the line (pavedyn uses no relative imports)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names if a.name.startswith("pavedyn")]
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path}:{node.lineno}: a relative import"
            if (node.module or "").startswith("pavedyn"):
                found += [(node.lineno, _module_of(f"{node.module}.{a.name}")) for a in node.names]
    return found


SOURCES = sorted(SRC.rglob("*.py"))


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(SRC)))
def test_imports_point_down_the_layers(path: Path) -> None:
    me = module_name(path)
    mine = layer_of(me)
    against = [
        f"line {line}: {me} ({LAYERS[mine][0]}) imports {target} ({LAYERS[layer_of(target)][0]})"
        for line, target in imports(path)
        if layer_of(target) > mine
    ]
    assert not against, "\n".join(against)
