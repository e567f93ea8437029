"""The documentation stands on its own: every relative link of the README and docs/ resolves (file and
heading), nothing points at the specification outside the repository, the paper's citation is where a
user looks for it, and docs/model.md lists the paper's reported extremes as the bundled data holds them."""

from __future__ import annotations

import re
import tomllib
from importlib import resources
from pathlib import Path

import pytest
from click.testing import CliRunner

from pavedyn.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# The specification the model was first written from lives outside the repository; a clone has neither.
OUTSIDE = re.compile(r"MODEL\.md|\.\./shared|/work/shared")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def _prose_lines(path: Path) -> list[str]:
    """The lines of a Markdown file outside fenced code blocks."""
    lines, fenced = [], False
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            lines.append(line)
    return lines


def github_slug(heading: str) -> str:
    """The anchor GitHub gives a heading: its rendered text (link targets and code marks dropped) in
    lower case, every character but letters, digits, '_', '-' and spaces removed, spaces as '-'."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading.strip())
    return re.sub(r"[^\w\- ]", "", text.lower()).replace(" ", "-")


def anchors(path: Path) -> set[str]:
    """Anchors of the headings of a Markdown file, with GitHub's -1, -2 … for repeated ones."""
    seen: dict[str, int] = {}
    out = set()
    for line in _prose_lines(path):
        m = re.match(r"#{1,6}\s+(.*)", line)
        if not m:
            continue
        slug = github_slug(m.group(1))
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        out.add(slug if n == 0 else f"{slug}-{n}")
    return out


def test_slug_rules_match_github_on_known_headings() -> None:
    """Anchors GitHub renders for headings of these docs (read off the rendered pages' links)."""
    assert github_slug("The paper's reported extremes") == "the-papers-reported-extremes"
    assert github_slug("`[slab]` — Kirchhoff plate") == "slab--kirchhoff-plate"
    assert github_slug("Passages on the free slab: results") == "passages-on-the-free-slab-results"
    assert github_slug("Closed forms (`pavedyn.slab.westergaard`) and how") == (
        "closed-forms-pavedynslabwestergaard-and-how"
    )


def _links() -> list[tuple[Path, str]]:
    found = []
    for path in DOCS:
        for line in _prose_lines(path):
            for target in LINK.findall(re.sub(r"`[^`]*`(?!\])", "", line)):
                if not re.match(r"[a-z]+:", target):
                    found.append((path, target))
    return found


def test_the_docs_have_relative_links_to_check() -> None:
    """Guards the test below against a pattern that finds nothing."""
    targets = {t for _, t in _links()}
    assert "docs/model.md" in targets
    assert any("#" in t for t in targets)


@pytest.mark.parametrize(("path", "target"), _links(), ids=lambda v: v.name if isinstance(v, Path) else v)
def test_relative_link_resolves(path: Path, target: str) -> None:
    file_part, _, anchor = target.partition("#")
    dest = (path.parent / file_part).resolve() if file_part else path
    assert dest.exists(), f"{path.relative_to(ROOT)}: link {target!r} names a missing file"
    assert dest.is_relative_to(ROOT), f"{path.relative_to(ROOT)}: link {target!r} leaves the repository"
    if anchor:
        assert dest.suffix == ".md", f"{path.relative_to(ROOT)}: anchor {target!r} into a non-Markdown file"
        assert anchor in anchors(dest), (
            f"{path.relative_to(ROOT)}: link {target!r}: no heading with that anchor in {dest.name}"
        )


def _mentions_outside(paths: list[Path]) -> list[str]:
    hits = []
    for p in paths:
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            if OUTSIDE.search(line):
                hits.append(f"{p.relative_to(ROOT)}:{i}: {line.strip()}")
    return hits


def test_docs_and_data_refer_to_nothing_outside_the_repository() -> None:
    data = sorted((ROOT / "src" / "pavedyn" / "data").rglob("*.toml"))
    assert data, "no bundled data files found"
    hits = _mentions_outside(DOCS + data)
    assert not hits, "references outside the repository:\n" + "\n".join(hits)


CODE = sorted(
    p
    for folder in ("src/pavedyn", "tests", "benchmarks")
    for p in (ROOT / folder).rglob("*.py")
    if p.name != "test_docs_model.py"
)


def test_code_refers_to_nothing_outside_the_repository() -> None:
    hits = _mentions_outside(CODE)
    assert not hits, "references outside the repository:\n" + "\n".join(hits)


def test_code_references_into_the_docs_resolve() -> None:
    """Docstrings, messages and comments cite the model as docs/model.md#anchor: each anchor exists."""
    cited = set()
    for p in CODE:
        cited |= set(re.findall(r"docs/([\w-]+\.md)#([\w-]+)", p.read_text(encoding="utf-8")))
    assert ("model.md", "vehicle") in cited  # the pattern finds what is there
    missing = [f"docs/{f}#{a}" for f, a in sorted(cited) if a not in anchors(ROOT / "docs" / f)]
    assert not missing, f"no such heading: {missing}"


def _citation() -> str:
    text = resources.files("pavedyn.data").joinpath("paper_reported.toml").read_text(encoding="utf-8")
    return str(tomllib.loads(text)["citation"])


def test_citation_names_the_paper() -> None:
    """Authors and title as the paper's own first page gives them."""
    paper = _citation()
    title = "Modelling of moving load effect on concrete pavements"
    for part in ("Daniela Kuchárová", "Gabriela Lajčáková", title):
        assert part in paper


def test_readme_gives_the_citation() -> None:
    readme = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    assert _citation() in readme


def test_presets_command_gives_the_citation() -> None:
    r = CliRunner().invoke(main, ["presets"])
    assert r.exit_code == 0
    assert _citation() in r.stdout


def test_model_doc_lists_the_reported_extremes_as_bundled() -> None:
    """Each of the 16 values of data/paper_reported.toml, with its speed, in the table of docs/model.md."""
    text = (ROOT / "docs" / "model.md").read_text(encoding="utf-8")
    section = text.split("## The paper's reported extremes", 1)[1].split("\n## ", 1)[0]
    lines = section.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    rows = []  # the first table only: the paper's values (pavedyn's follow in another)
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        rows.append(line)
    reported = tomllib.loads(
        resources.files("pavedyn.data").joinpath("paper_reported.toml").read_text(encoding="utf-8")
    )["reported"]
    assert len(reported) == 16
    symbol = {"w_max_mm": "w_max", "dF3_kN": "ΔF3", "dF4_kN": "ΔF4", "dF5_kN": "ΔF5"}
    for r in reported:
        quantity = f"{r['stat']} {symbol[r['column']]}"
        match = [
            row
            for row in rows
            if row.startswith(f"| {r['variant']} |") and quantity in row and f"{r['value']:g}" in row
        ]
        assert match, f"{r['variant']} {quantity} = {r['value']} not in docs/model.md"
        cells = [c.strip() for c in match[0].strip("|").split("|")]
        values = [v.strip() for v in cells[2].replace("mm", "").replace("kN", "").split("/")]
        speeds = [s.strip() for s in cells[3].split("/")]
        assert speeds[values.index(f"{r['value']:g}")] == f"{r['speed_kmh']:g}", (r, match[0])
