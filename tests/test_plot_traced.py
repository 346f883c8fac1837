"""plot --boundaries (sprag_atlas.plot.traced): traced curves over each map panel, by facet."""

from __future__ import annotations

import numpy as np
import xarray as xr
from typer.testing import CliRunner

from sprag_atlas.cli import app
from sprag_atlas.plot.maps import plot_dataset
from sprag_atlas.plot.traced import boundary_overlay


def test_each_panel_gets_the_curves_of_its_facet(tmp_path):
    run = CliRunner()
    atlas, traced = tmp_path / "a.nc", tmp_path / "b.nc"
    common = ["--model", "1d", "--eps=-4:2:41", "--sigma", "log:0.005:3:31", "--beta=-1,-2"]
    assert run.invoke(app, ["sweep", *common, "--vars", "regime", "-o", str(atlas), "--no-progress"]).exit_code == 0
    res = run.invoke(app, ["boundaries", *common, "--x", "eps", "--y", "sigma", "--resolution", "0.05",
                           "--level", "growth_rate=0.3", "-o", str(traced)])
    assert res.exit_code == 0, res.output
    with xr.open_dataset(traced) as b:
        per_beta = {float(v): int(np.sum(b.beta.values == v)) for v in (-1.0, -2.0)}
    with xr.open_dataset(atlas) as ds:
        fig = plot_dataset(ds, facet="beta", overlays=False, overlay=boundary_overlay(traced))
    panels = [ax for ax in fig.axes if ax.get_visible() and ax.get_title()]
    drawn = [sum(1 for line in ax.lines if line.get_linestyle() != "None") for ax in panels]
    assert drawn == [per_beta[-1.0], per_beta[-2.0]] and min(drawn) >= 2
    png = tmp_path / "p.png"
    res = run.invoke(app, ["plot", str(atlas), "--boundaries", str(traced), "-o", str(png)])
    assert res.exit_code == 0 and png.stat().st_size > 0


def test_a_file_that_is_not_a_boundaries_file(tmp_path):
    run = CliRunner()
    atlas = tmp_path / "a.nc"
    args = ["sweep", "--model", "1d", "--eps=-4:2:11", "--sigma", "log:0.005:3:11", "-o", str(atlas), "--no-progress"]
    assert run.invoke(app, args).exit_code == 0
    res = run.invoke(app, ["plot", str(atlas), "--boundaries", str(atlas), "-o", str(tmp_path / "p.png")])
    assert res.exit_code == 2 and res.output.startswith("error: boundaries: ")
    assert not (tmp_path / "p.png").exists()


def test_curves_traced_elsewhere_are_refused_not_drawn_over_the_wrong_map(tmp_path):
    # before: the traced file's fixed values were not compared with the map's, so curves
    # traced at mu0 = 0.7 were drawn over a map at mu0 = 0.5; and a file of another
    # slice or model drew nothing, silently
    run = CliRunner()
    traced = tmp_path / "b.nc"
    common = ["--model", "1d", "--eps=-4:2:21", "--sigma", "log:0.005:3:21", "--beta=-1", "--mu0", "0.7"]
    assert run.invoke(app, ["boundaries", *common, "--x", "eps", "--y", "sigma", "--resolution", "0.1",
                            "-o", str(traced)]).exit_code == 0
    atlases = {
        "same": common,
        "mu0": [*common[:-1], "0.5"],
        "slice": ["--model", "1d", "--eps=-4:2:21", "--beta=-1:1:11", "--sigma", "0.3"],
        "model": [*common, "--model", "2d"],
    }
    for name, args in atlases.items():
        atlas, png = tmp_path / f"{name}.nc", tmp_path / f"{name}.png"
        assert run.invoke(app, ["sweep", *args, "--vars", "regime", "-o", str(atlas), "--no-progress"]).exit_code == 0
        res = run.invoke(app, ["plot", str(atlas), "--boundaries", str(traced), "-o", str(png)])
        if name == "same":
            assert res.exit_code == 0 and png.exists()
            continue
        assert res.exit_code == 2 and res.output.startswith("error: boundaries: "), (name, res.output)
        assert {"mu0": "no curve", "slice": "eps x sigma slice", "model": "1d model"}[name] in res.output
        assert not png.exists()
