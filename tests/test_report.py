"""report.html: self-contained, and rendered by a real browser (headless Chromium) with every figure.

The browser check needs Debian's `chromium` package (a browser download at test time is not possible
here). Without it the test skips, saying why — unless PAVEDYN_REQUIRE_CHROMIUM=1 (set by .ci/run), which
turns the skip into a failure.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from click.testing import CliRunner

from pavedyn.cli import main

TINY = """
[vehicle]
preset = "quarter-car-front-axle"

[slab]
preset = "paper"
lx = 3.0

[foundation]
preset = "paper"

[study]
speeds_kmh = [40.0, 80.0]
dt = 5e-4
variants = [{ name = "rest" }, { name = "up", r0 = [0.01, 0.0] }]
"""

# Injected into a copy of the report: records every image's decoded size and every script error into
# the DOM, which --dump-dom then prints (no DevTools protocol needed).
PROBE = """<script>
window.__errors = [];
window.addEventListener("error", function (e) {
  window.__errors.push(String(e.message || (e.target && e.target.tagName) || e.type));
}, true);
window.addEventListener("load", function () {
  var imgs = Array.prototype.slice.call(document.images).map(function (i) {
    return {complete: i.complete, width: i.naturalWidth, height: i.naturalHeight};
  });
  var out = document.createElement("pre");
  out.id = "__probe";
  out.textContent = JSON.stringify({images: imgs, errors: window.__errors,
                                    tables: document.querySelectorAll("table").length});
  document.body.appendChild(out);
});
</script>"""


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("report")
    (folder / "case.toml").write_text(TINY, encoding="utf-8")
    r = CliRunner().invoke(main, ["run", str(folder / "case.toml"), "--out", str(folder / "out"), "-q"])
    assert r.exit_code == 0, r.output
    return folder / "out" / "report.html"


def test_report_is_self_contained(report: Path) -> None:
    text = report.read_text(encoding="utf-8")
    refs = re.findall(r'(?:src|href)\s*=\s*"([^"]*)"', text)
    assert refs, "the report embeds its figures"
    assert all(ref.startswith("data:image/png;base64,") for ref in refs), refs
    assert "<link" not in text and "@import" not in text and "url(" not in text
    pngs = sorted((report.parent / "figures").glob("*.png"))
    assert text.count("<img ") == len(pngs) == 4
    for png in pngs:  # each figure file is the one embedded
        assert base64.b64encode(png.read_bytes()).decode("ascii") in text
    assert "w_max_mm" in text and "<table" in text and "quarter_car" in text


def _chromium() -> str | None:
    for name in (os.environ.get("PAVEDYN_CHROMIUM", ""), "chromium", "chromium-browser"):
        if name and (path := shutil.which(name)):
            return path
    return None


def _render(html: Path, tmp_path: Path) -> dict[str, object]:
    browser = _chromium()
    if browser is None:
        reason = (
            "headless Chromium not found (install Debian's `chromium` package, or set PAVEDYN_CHROMIUM); "
            "the report's rendering is not checked"
        )
        if os.environ.get("PAVEDYN_REQUIRE_CHROMIUM") == "1":
            pytest.fail(f"PAVEDYN_REQUIRE_CHROMIUM=1 but {reason}")
        pytest.skip(reason)
    probe = tmp_path / "probe.html"
    probe.write_text(
        html.read_text(encoding="utf-8").replace("<head>", "<head>" + PROBE, 1), encoding="utf-8"
    )
    args = [
        browser,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--virtual-time-budget=10000",
        "--dump-dom",
        probe.as_uri(),
    ]
    done = subprocess.run(args, capture_output=True, text=True, timeout=120, check=False)
    match = re.search(r'<pre id="__probe">(.*?)</pre>', done.stdout, re.S)
    assert match, f"Chromium gave no probe (exit {done.returncode}):\n{done.stderr[-2000:]}"
    result: dict[str, object] = json.loads(match.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    return result


def test_report_renders_its_figures_in_chromium(report: Path, tmp_path: Path) -> None:
    seen = _render(report, tmp_path)
    assert seen["errors"] == []
    images = seen["images"]
    assert isinstance(images, list) and len(images) == 4
    for img in images:
        assert img["complete"] and img["width"] > 300 and img["height"] > 200, img
    assert isinstance(seen["tables"], int) and seen["tables"] >= 3


def test_the_probe_sees_a_broken_figure(report: Path, tmp_path: Path) -> None:
    """The check above would notice a figure that does not decode."""
    broken = tmp_path / "broken.html"
    text = report.read_text(encoding="utf-8")
    broken.write_text(re.sub(r"base64,[A-Za-z0-9+/=]{100}", "base64,AAAA", text, count=1), encoding="utf-8")
    seen = _render(broken, tmp_path)
    images = seen["images"]
    assert isinstance(images, list)
    assert [img["width"] for img in images].count(0) == 1
