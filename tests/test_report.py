"""report.html: self-contained, and rendered by a real browser (headless Chromium) with every figure;
its layout at 1280×800 (figures in the first screen, no page-wide scrolling) checked from the browser's
own layout numbers and a screenshot.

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
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import case_text
from pavedyn.cli import main

TINY = case_text(speeds_kmh=(40.0, 80.0), dt=5e-4, lx=3.0, variants=[("rest", None), ("up", [0.01, 0.0])])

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
  function box(el) {
    if (!el) return null;
    var r = el.getBoundingClientRect();
    return {top: r.top + window.scrollY, left: r.left, width: r.width, height: r.height,
            scrollWidth: el.scrollWidth, clientWidth: el.clientWidth};
  }
  var out = document.createElement("pre");
  out.id = "__probe";
  out.textContent = JSON.stringify({images: imgs, errors: window.__errors,
                                    tables: document.querySelectorAll("table").length,
                                    viewport: {width: window.innerWidth, height: window.innerHeight},
                                    page: {scrollWidth: document.documentElement.scrollWidth},
                                    first_figure: box(document.querySelector("figure img")),
                                    summary: box(document.querySelector("#summary .box")),
                                    summary_table: box(document.querySelector("#summary table"))});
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
    inside = ("data:image/png;base64,", "#")  # embedded figures, links within the page
    assert all(ref.startswith(inside) for ref in refs), refs
    assert "<link" not in text and "@import" not in text and "url(" not in text
    pngs = sorted((report.parent / "figures").glob("*.png"))
    assert text.count("<img ") == len(pngs) == 2  # every variant in one figure: speeds, one passage
    for png in pngs:  # each figure file is the one embedded, once
        assert text.count(base64.b64encode(png.read_bytes()).decode("ascii")) == 1
    assert "w_max_mm" in text and "<table" in text and "quarter_car" in text


def test_figures_come_before_the_tables(report: Path) -> None:
    text = report.read_text(encoding="utf-8")
    assert text.index("<img ") < text.index('<section id="summary">') < text.index('<section id="files">')


def test_readable_headers_and_one_number_format_per_column(report: Path) -> None:
    text = report.read_text(encoding="utf-8")
    summary = text[text.index('<section id="summary">') : text.index('<section id="files">')]
    assert "w max [mm]<code>w_max_mm</code>" in summary and "ΔF1 [kN]<code>dF1_kN</code>" in summary
    rows = re.findall(r"<tr>(.*?)</tr>", summary[summary.index("<tbody>") :])
    cells = [re.findall(r"<td[^>]*>(.*?)</td>", row) for row in rows]
    assert len(cells) == 4  # 2 variants × 2 speeds
    for column in zip(*cells, strict=True):
        decimals = {len(c.partition(".")[2]) for c in column}
        assert len(decimals) == 1, column


def test_case_section_names_presets_edges_contact_integrator_modes(report: Path) -> None:
    text = report.read_text(encoding="utf-8")
    case = text[text.index('<section id="case">') : text.index("</section>")]
    for shown in (
        "vehicle quarter-car-front-axle",
        "slab paper, with lx = 3.0",  # the case changes the preset's lx
        "foundation paper",
        "study own values",
        "simply supported",
        "point (the paper&#x27;s)",
        "rk4, dt = 0.0005 s",
        "1 × 1 = 1",
    ):
        assert shown in case, shown


def test_file_list_is_every_file_of_the_run(report: Path) -> None:
    text = report.read_text(encoding="utf-8")
    files = text[text.index('<section id="files">') : text.index('<section id="run">')]
    listed = re.findall(r"<td class='text'><code>(.*?)</code></td>", files)
    out = report.parent
    assert sorted(listed) == sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())


def _chromium() -> str | None:
    for name in (os.environ.get("PAVEDYN_CHROMIUM", ""), "chromium", "chromium-browser"):
        if name and (path := shutil.which(name)):
            return path
    return None


WIDTH, HEIGHT = 1280, 800


def _browser_args(browser: str, tmp_path: Path) -> list[str]:
    return [
        browser,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        f"--window-size={WIDTH},{HEIGHT}",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--virtual-time-budget=10000",
    ]


def _browser() -> str:
    browser = _chromium()
    if browser is None:
        reason = (
            "headless Chromium not found (install Debian's `chromium` package, or set PAVEDYN_CHROMIUM); "
            "the report's rendering is not checked"
        )
        if os.environ.get("PAVEDYN_REQUIRE_CHROMIUM") == "1":
            pytest.fail(f"PAVEDYN_REQUIRE_CHROMIUM=1 but {reason}")
        pytest.skip(reason)
    return browser


def _render(html: Path, tmp_path: Path) -> dict[str, Any]:
    browser = _browser()
    probe = tmp_path / "probe.html"
    probe.write_text(
        html.read_text(encoding="utf-8").replace("<head>", "<head>" + PROBE, 1), encoding="utf-8"
    )
    args = [*_browser_args(browser, tmp_path), "--dump-dom", probe.as_uri()]
    done = subprocess.run(args, capture_output=True, text=True, timeout=120, check=False)
    match = re.search(r'<pre id="__probe">(.*?)</pre>', done.stdout, re.S)
    assert match, f"Chromium gave no probe (exit {done.returncode}):\n{done.stderr[-2000:]}"
    result: dict[str, Any] = json.loads(match.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    return result


def test_report_renders_its_figures_in_chromium(report: Path, tmp_path: Path) -> None:
    seen = _render(report, tmp_path)
    assert seen["errors"] == []
    images = seen["images"]
    assert isinstance(images, list) and len(images) == 2
    for img in images:
        assert img["complete"] and img["width"] > 300 and img["height"] > 200, img
    assert isinstance(seen["tables"], int) and seen["tables"] >= 3


def test_layout_at_1280x800_figure_in_first_screen_no_page_scroll(report: Path, tmp_path: Path) -> None:
    """At 1280×800 the first figure starts in the upper part of the first screen, the page does not
    scroll sideways (the wide summary table scrolls inside its box), and the screenshot shows the
    figure where the layout puts it."""
    seen = _render(report, tmp_path)
    # The layout depends on the width only (no vh units); headless Chromium's innerHeight is the window
    # less its (invisible) browser frame, so the first screen is taken as HEIGHT of the page.
    assert seen["viewport"]["width"] == WIDTH
    fig = seen["first_figure"]
    assert fig is not None and fig["height"] > 200
    assert fig["top"] < 0.6 * HEIGHT, fig  # 40 % of the first screen or more is figure
    assert seen["page"]["scrollWidth"] <= WIDTH, seen["page"]
    box, table = seen["summary"], seen["summary_table"]
    assert box["left"] + box["width"] <= WIDTH
    assert box["scrollWidth"] >= table["width"] - 1  # the box holds the table, scrolling if it must

    shot = tmp_path / "report.png"
    args = [*_browser_args(_browser(), tmp_path), f"--screenshot={shot}", report.as_uri()]
    done = subprocess.run(args, capture_output=True, text=True, timeout=120, check=False)
    assert shot.is_file(), f"no screenshot (exit {done.returncode}):\n{done.stderr[-2000:]}"
    if keep := os.environ.get("PAVEDYN_REPORT_SCREENSHOT"):  # to look at it: a path to copy it to
        shutil.copy(shot, keep)
    from PIL import Image

    with Image.open(shot) as im:
        assert im.size == (WIDTH, HEIGHT)
        grey = np.asarray(im.convert("L"), dtype=float)
    top, left = int(fig["top"]), int(fig["left"])
    inside = grey[top + 20 : HEIGHT, left + 20 : left + int(fig["width"]) - 20]
    above = grey[: max(top - 60, 1)]
    # drawn lines and text: a figure region is not blank, and the page differs from the figure
    assert (inside < 200).mean() > 0.01
    assert (above < 250).mean() > 0.001


def test_the_probe_sees_a_broken_figure(report: Path, tmp_path: Path) -> None:
    """The check above would notice a figure that does not decode."""
    broken = tmp_path / "broken.html"
    text = report.read_text(encoding="utf-8")
    broken.write_text(re.sub(r"base64,[A-Za-z0-9+/=]{100}", "base64,AAAA", text, count=1), encoding="utf-8")
    seen = _render(broken, tmp_path)
    images = seen["images"]
    assert isinstance(images, list)
    assert [img["width"] for img in images].count(0) == 1
