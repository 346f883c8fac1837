"""The explorer (``sprag-atlas explore``, sprag_atlas.plot.explorer): one standalone
page, and what a reader does with it in a real headless Chromium over the DevTools
protocol (the driver of tests/test_gallery_browser.py): it loads without a console
error, the pointer over known points reads the right verdict and values, the
selectors change the map and the traced boundaries shown."""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest
import typer
import xarray as xr
from typer.testing import CliRunner

import sprag_atlas
from sprag_atlas.commands.plot import register
from sprag_atlas.errors import InputError
from sprag_atlas.plot import explorer

#: the verdicts in the words the page must show (independent of the explorer's own table)
WORDS = {"stable": "stable", "no_steady_sliding": "no steady sliding", "divergence": "unstable by divergence",
         "negative_damping": "unstable by negative damping"}


@pytest.fixture(scope="module")
def app():
    a = typer.Typer()
    register(a)
    return a


@pytest.fixture(scope="module")
def files(tmp_path_factory, app):
    """A 1-DOF atlas over eps x sigma at three beta, its traced boundaries, and its page."""
    d = tmp_path_factory.mktemp("explore")
    atlas = d / "atlas.nc"
    sprag_atlas.sweep(model="1d", eps="-3:1:41", sigma="log:0.01:3:31", beta=[-1.0, -0.5, 0.5], mu0=0.7,
                      outputs="regime,stability,growth_rate,frequency,damping_ratio,normal_force_ratio",
                      output=atlas).close()
    traced = d / "traced.nc"
    result = CliRunner().invoke(_full_app(), [
        "boundaries", "--model", "1d", "--eps=-3:1:2", "--sigma", "log:0.01:3:2", "--beta=-1,0.5", "--x", "eps",
        "--y", "sigma", "--resolution", "0.0625", "-o", str(traced)])
    assert result.exit_code == 0, result.output
    page = d / "atlas.html"
    result = CliRunner().invoke(app, ["explore", str(atlas), "--boundaries", str(traced), "-o", str(page)])
    assert result.exit_code == 0, (result.output, result.exception)
    assert result.output.strip() == str(page)
    return atlas, traced, page


def _full_app():
    from sprag_atlas.cli import app

    return app


def test_the_page_is_standalone(files):
    _, _, page = files
    text = page.read_text(encoding="utf-8")
    # Bokeh inlined: no tag of the page loads anything, so it works offline
    from html.parser import HTMLParser

    class Tags(HTMLParser):
        loads: list = []
        scripts = 0

        def handle_starttag(self, tag, attrs):
            Tags.scripts += tag == "script"
            Tags.loads += [(tag, v) for k, v in attrs if k in ("src", "href")]

    Tags().feed(text)
    assert Tags.loads == [] and Tags.scripts >= 2 and "Bokeh" in text
    doc = explorer.page_json(text)
    names = {r.get("attributes", {}).get("name") for r in _models(doc)}
    assert {"map", "cells", "cube", "readout", "variable", "select_beta", "boundaries"} <= names


def _models(obj):
    if isinstance(obj, dict):
        if obj.get("type") == "object":
            yield obj
        for v in obj.values():
            yield from _models(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _models(v)


def test_bad_input_is_one_field(files, app, tmp_path):
    atlas, traced, _ = files
    runner = CliRunner()
    for args, field in [
        ([str(atlas), "-o", str(tmp_path / "a.png")], "--output"),
        ([str(atlas), "--x", "gamma", "-o", str(tmp_path / "a.html")], "--x"),
        ([str(tmp_path / "missing.nc"), "-o", str(tmp_path / "a.html")], "file"),
        ([str(atlas), "--x", "sigma", "--y", "beta", "--boundaries", str(traced), "-o", str(tmp_path / "a.html")],
         "boundaries"),
    ]:
        result = runner.invoke(app, ["explore", *args])
        assert isinstance(result.exception, InputError) and result.exception.field == field, (args, result.output)
    assert not list(tmp_path.iterdir())
    # a file whose values break its schema (a regime code outside flag_values): refused, as every reader does
    with xr.open_dataset(atlas) as ds:
        bad = ds.load()
    bad["regime"].values[0, 0, 0] = 9
    bad.to_netcdf(tmp_path / "bad.nc")
    result = runner.invoke(app, ["explore", str(tmp_path / "bad.nc"), "-o", str(tmp_path / "bad.html")])
    assert isinstance(result.exception, InputError) and result.exception.field == "file", result.output
    assert not (tmp_path / "bad.html").exists()


def test_a_one_axis_file_is_one_row_and_a_big_one_is_refused(monkeypatch):
    ds = sprag_atlas.sweep(model="1d", eps="-3:1:21", sigma=0.3, beta=-1.0, outputs="regime,growth_rate")
    assert "Bokeh" in explorer.explorer_page(ds)
    monkeypatch.setattr(explorer, "MAX_VALUES", 10)
    with pytest.raises(InputError) as info:
        explorer.explorer_page(ds)
    assert info.value.field == "file" and "coarser grid" in info.value.message


# ---------------------------------------------------------------- in Chromium
browser_test = pytest.mark.skipif(not Path(__import__("test_gallery_browser").CHROMIUM).is_file(),
                                  reason="no Chromium (Debian: apt-get install chromium; .ci/run installs it)")


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    from test_gallery_browser import Browser

    b = Browser(tmp_path_factory.mktemp("chromium-explorer"))
    # a window tall enough for the whole page: the pointer reaches every cell of the map
    b.send("Emulation.setDeviceMetricsOverride", width=1200, height=1600, deviceScaleFactor=1, mobile=False)
    yield b
    b.close()


def _eval(b, expr: str):
    result = b.send("Runtime.evaluate", expression=expr, returnByValue=True)
    assert "exceptionDetails" not in result, result
    return result["result"].get("value")


MODEL = "Bokeh.documents[0].get_model_by_name({!r})"
#: where data coordinates (x, y) are on the page, in CSS pixels
WHERE = """(() => {
  const plot = Bokeh.documents[0].get_model_by_name('map');
  let view = null;
  const walk = (v) => { if (v.model === plot) { view = v; } for (const c of (v.child_views || [])) { walk(c); } };
  for (const root of Bokeh.index) { walk(root); }
  const box = view.canvas_view.el.getBoundingClientRect();
  return [box.left + view.frame.x_scale.compute(%r), box.top + view.frame.y_scale.compute(%r)];
})()"""


def _point_at(b, x: float, y: float) -> str:
    """Move the pointer over data point (x, y); the readout's text, tags removed."""
    px, py = _eval(b, WHERE % (x, y))
    b.send("Input.dispatchMouseEvent", type="mouseMoved", x=px, y=py)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        text = _eval(b, MODEL.format("readout") + ".text")
        if f"eps = {x:.6g}" in text:
            return " ".join(re.sub(r"<[^>]+>", " ", text).split()) + " "
        time.sleep(0.05)
    raise AssertionError(f"no readout at ({x}, {y}): {text!r}")


def _select(b, name: str, value: str) -> None:
    _eval(b, MODEL.format(name) + f".value = {value!r}")


def _interior(ds: xr.Dataset, beta: float, verdict: str) -> tuple[float, float]:
    """A grid point of ``verdict`` at ``beta`` whose four neighbours have it too."""
    from sprag_atlas.models.verdict import STABILITY_NAMES

    st = ds.stability.sel(beta=beta).transpose("eps", "sigma").values
    code = STABILITY_NAMES.index(verdict)
    same = (st[1:-1, 1:-1] == code) & (st[:-2, 1:-1] == code) & (st[2:, 1:-1] == code) \
        & (st[1:-1, :-2] == code) & (st[1:-1, 2:] == code)
    i, j = np.argwhere(same)[len(np.argwhere(same)) // 2] + 1
    return float(ds.eps.values[i]), float(ds.sigma.values[j])


@browser_test
def test_the_page_in_chromium(files, browser):
    atlas, _, page = files
    report = browser.open(page.as_uri())
    assert report["errors"] == []
    assert _eval(browser, "typeof Bokeh") == "object"
    with xr.open_dataset(atlas) as ds:
        ds = ds.load()
    # the pointer over known points: the verdict in words and the values of the point
    for beta, verdicts in ((-1.0, ("negative_damping", "divergence", "no_steady_sliding")), (0.5, ("stable",))):
        _select(browser, "select_beta", f"{beta:g}")
        for verdict in verdicts:
            eps, sigma = _interior(ds, beta, verdict)
            text = _point_at(browser, eps, sigma)
            assert f"stability verdict: {WORDS[verdict]} " in text, (verdict, text)
            p = sprag_atlas.point("1d", eps=eps, sigma=sigma, beta=beta, mu0=0.7)
            if p["growth_rate"] is not None and np.isfinite(p["growth_rate"]):
                assert f"growth rate max Re λ: {p['growth_rate']:.6g} " in text, (p, text)
                assert f"damping ratio −Re λ/|λ| of the leading root: {p['damping_ratio']:.6g} " in text, (p, text)
            else:  # no steady sliding: no value
                assert "growth rate max Re λ: no value " in text, text
    assert _console(browser) == []


@browser_test
def test_a_selector_changes_the_map_and_the_curves(files, browser):
    _, _, page = files
    browser.open(page.as_uri())
    colours = lambda: _eval(browser, MODEL.format("cells") + ".data.color.join(',')")
    curves = lambda: _eval(browser, MODEL.format("boundaries") + ".data.ys.map(c => Array.from(c).join(',')).join(';')")
    at_first = colours(), curves(), _eval(browser, MODEL.format("heading") + ".text")
    _select(browser, "select_beta", "0.5")
    at_half = colours(), curves(), _eval(browser, MODEL.format("heading") + ".text")
    assert at_first[0] != at_half[0]  # the map changed
    assert at_first[1] and at_half[1] and at_first[1] != at_half[1]  # the curves of beta = -1, then 0.5
    assert at_first[2].endswith("beta = -1") and at_half[2].endswith("beta = 0.5")
    _select(browser, "select_beta", "-0.5")  # not traced there: no curve
    assert curves() == ""
    _select(browser, "variable", "growth_rate")
    assert colours() != at_half[0] and "linear-gradient" in _eval(browser, MODEL.format("legend") + ".text")
    assert _console(browser) == []


def _console(b):
    from test_gallery_browser import console_errors

    return console_errors(b.events)
