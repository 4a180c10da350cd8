"""The interactive HTML report in a real browser: Debian's Chromium, headless.

The page of a synthetic run-up (with a flexible box housing and recorded modes) is opened from disk with
the network off. A probe script put in front of the page's own scripts (the page itself is unchanged)
records every JavaScript error, ``console.error`` and unhandled rejection, and after the load writes, for
every plotly plot, its place on the page, its traces and the number of data points plotly computed. The
checks fail on a page that throws, a plotly that is not inlined (the page would then have no ``Plotly``),
a plot that renders without data, a 3-D surface without a WebGL canvas, and a screenshot whose first plot
area is blank.

Chromium: ``apt-get install -y chromium`` (a system package, which the README's test command cannot
install). Without a browser the test is skipped and says why.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from mbs_gearbox.record import RecordedModes
from mbs_gearbox.report import write_report
from mbs_gearbox.report.example import ExampleRun, write_example_run

_PROBE = """<script>
window.__errors = [];
window.addEventListener('error', function (e) { window.__errors.push('error: ' + e.message); });
window.addEventListener('unhandledrejection', function (e) { window.__errors.push('rejection: ' + e.reason); });
(function () {
  var ce = console.error;
  console.error = function () {
    window.__errors.push('console.error: ' + Array.prototype.join.call(arguments, ' '));
    ce.apply(console, arguments);
  };
})();
window.addEventListener('load', function () {
  setTimeout(function () {
    var plots = Array.prototype.map.call(document.querySelectorAll('.js-plotly-plot'), function (d) {
      var r = d.getBoundingClientRect();
      var points = (d.calcdata || []).reduce(function (n, c) { return n + c.length; }, 0);
      var types = (d._fullData || []).map(function (t) { return t.type; });
      return {id: d.id, x: r.left + window.scrollX, y: r.top + window.scrollY, w: r.width, h: r.height,
              traces: (d.data || []).length, types: types, points: points,
              svg: d.querySelectorAll('.main-svg').length, canvas: d.querySelectorAll('canvas').length,
              title: (d.layout && d.layout.title && d.layout.title.text) || ''};
    });
    var pre = document.createElement('pre');
    pre.id = '__probe';
    pre.textContent = JSON.stringify({errors: window.__errors, plotly: typeof Plotly, plots: plots});
    document.body.appendChild(pre);
  }, 500);
});
</script>"""

_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",  # software WebGL for the 3-D surface
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--hide-scrollbars",
    "--virtual-time-budget=30000",
]


def _browser() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("no Chromium found (Debian: apt-get install -y chromium): the HTML report is not opened")


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    d = tmp_path_factory.mktemp("html")
    modes = RecordedModes(
        (1500.0, 2250.0, 3000.0),
        3000.0,
        ((450.0, 820.0, 1310.0),) * 3,
        (("torsional", "lateral", "housing panel"),) * 3,
        (("", "forward", ""),) * 3,
        ((0.02, 0.03, 0.02),) * 3,
    )
    spec = ExampleRun(
        kind="runup",
        duration=1.0,
        resonance_rpm=2300.0,
        surface="box",
        surface_n=4,
        face_mode_shapes="random",
        modes=modes,
    )
    path = write_example_run(d / "ru.mcap", spec)
    res = write_report(path, d / "out", html=True)
    html = d / "out" / "report.html"
    assert html in res.files
    probed = d / "probed.html"
    probed.write_text(html.read_text(encoding="utf-8").replace("<head>", "<head>" + _PROBE, 1), encoding="utf-8")
    return html, probed


def _run(browser: str, tmp_path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [browser, *_FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1280,3000", *args],
        capture_output=True,
        text=True,
        timeout=240,
    )


def test_page_is_self_contained(page):
    """One file: plotly inlined (no script fetched from anywhere), the data in the page."""
    html, _ = page
    text = html.read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]+src=", text), "the page loads a script from outside"
    assert "Plotly.newPlot" in text and len(text) > 3_000_000  # plotly.js itself is ~4.6 MB


def test_page_loads_without_errors_and_plots_render_data(page, tmp_path):
    browser = _browser()
    _, probed = page
    r = _run(browser, tmp_path, "--dump-dom", probed.as_uri())
    m = re.search(r'<pre id="__probe">(.*?)</pre>', r.stdout, re.S)
    assert m, f"the probe did not report (page did not load?): {r.stderr[-2000:]}"
    probe = json.loads(
        m.group(1).replace("&quot;", '"').replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">")
    )
    assert probe["errors"] == [], probe["errors"]
    assert probe["plotly"] == "object"
    plots = probe["plots"]
    titles = [p["title"] for p in plots]
    # waterfalls, order cuts (per bearing), Campbell, ERP cuts, the 3-D surface, time histories
    for what in ("waterfall", "order cuts", "Campbell", "Equivalent radiated power", "ERP density", "mesh force"):
        assert any(what in t for t in titles), (what, titles)
    for p in plots:
        assert p["svg"] >= 1 and p["traces"] >= 1 and p["points"] > 0, p
        assert p["w"] > 300 and p["h"] > 200, p
    surface = next(p for p in plots if "ERP density" in p["title"])
    assert "mesh3d" in surface["types"] and surface["canvas"] >= 1, surface
    campbell = next(p for p in plots if "Campbell" in p["title"])
    # 6 mesh-harmonic order lines of the synthetic gearbox below 3000 Hz at 1500 rpm and the 3 recorded modes
    assert campbell["traces"] >= 3 + 3, campbell


def test_screenshot_has_non_blank_plot_areas(page, tmp_path):
    """The first two plots (a waterfall and the order cuts of bearing B1) are drawn: coloured pixels (traces,
    colour maps) and many distinct colours inside their boxes. Axes, tick labels and the page's tables are grey
    or black and have none (the summary tables above ink ~5 % of their area, none of it coloured), so an empty
    plot frame fails; the page margin right of the plots is blank."""
    from PIL import Image

    browser = _browser()
    _, probed = page
    r = _run(browser, tmp_path, "--dump-dom", probed.as_uri())
    m = re.search(r'<pre id="__probe">(.*?)</pre>', r.stdout, re.S)
    plots = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))["plots"]
    shot = tmp_path / "shot.png"
    height = int(plots[1]["y"] + plots[1]["h"] + 50)
    r = subprocess.run(
        [
            browser,
            *_FLAGS,
            f"--user-data-dir={tmp_path / 'profile2'}",
            f"--window-size=1280,{height}",
            f"--screenshot={shot}",
            probed.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert shot.is_file(), r.stderr[-2000:]
    img = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    for p in plots[:2]:
        box = img[int(p["y"]) : int(p["y"] + p["h"]), int(p["x"]) : int(p["x"] + p["w"])]
        assert box.size, p
        coloured = (np.ptp(box, axis=2) > 40).mean()  # seven line traces: ~4 %, a colour map: ~50 %
        colours = len(np.unique(box.reshape(-1, 3) // 16, axis=0))
        assert coloured > 0.01 and colours > 20, (p["title"], coloured, colours)
    # the page margin right of the plots is white: the measure tells drawn from blank
    margin = img[: height - 10, 1265:1280]
    assert np.any(margin < 235, axis=2).mean() < 0.01
