"""plot/labelled.py: a plain file's variable drawn as xarray's DataArray would be.

``sprag-atlas plot`` reads an atlas that needs no CF decoding through netCDF4 alone
(store/plain.py) and draws its variables as :class:`LabelledArray` s (no xarray,
pandas or dask imported: 2.0 -> 1.1 s of CPU for the 1-DOF example file).  Here (1)
every operation the maps use gives what xarray gives, on random cubes (hypothesis), and
(2) the ``plot`` command writes the same bytes through either reader, on every kind of
atlas it reads plain, over the maps, facets, lines, strips and mapped axes it draws.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from sprag_atlas import cli
from sprag_atlas.plot import maps
from sprag_atlas.plot.labelled import LabelledArray, from_plain
from sprag_atlas.store import plain


def _same_array(a, b, what) -> None:
    """``a`` (a LabelledArray) is ``b`` (xarray's): dims, dtype, values, attributes, coordinates in order."""
    assert a.dims == b.dims and a.shape == b.shape and a.sizes == dict(b.sizes), what
    assert a.dtype == b.dtype, (what, a.dtype, b.dtype)
    assert np.array_equal(a.values, b.values, equal_nan=a.dtype.kind == "f"), what
    assert list(a.attrs) == list(b.attrs) and all(np.array_equal(a.attrs[k], b.attrs[k]) for k in a.attrs), what
    assert list(a.coords) == list(b.coords), (what, list(a.coords), list(b.coords))
    for n in a.coords:
        c, d = a[n], b[n]
        assert c.dims == d.dims and c.dtype == d.dtype, (what, n)
        assert np.array_equal(c.values, d.values, equal_nan=c.dtype.kind == "f"), (what, n)
        assert set(c.attrs) == set(d.attrs), (what, n, c.attrs, d.attrs)


AXES = {"eps": np.linspace(-3.0, 1.0, 7), "sigma": np.geomspace(0.01, 10.0, 5), "beta": np.array([-1.0, -0.5])}


@st.composite
def cubes(draw):
    """A small atlas-like Dataset: 1-3 swept axes, a scalar mu0, the theta companion along eps."""
    names = draw(st.lists(st.sampled_from(sorted(AXES)), min_size=1, max_size=3, unique=True))
    sizes = {n: draw(st.integers(1, AXES[n].size)) for n in names}
    coords = {n: (n, AXES[n][:sizes[n]], {"units": "1", "long_name": n}) for n in names}
    coords["mu0"] = ((), 0.7, {"units": "1"})
    if "eps" in names:
        coords["theta"] = (("eps",), np.degrees(np.arctan((1.0 - AXES["eps"][:sizes["eps"]]) / 0.7)),
                           {"units": "degree"})
    shape = tuple(sizes[n] for n in names)
    flag = draw(st.booleans())
    dtype = np.int8 if flag else draw(st.sampled_from([np.float32, np.float64]))
    values = draw(st.lists(st.integers(-3, 5), min_size=int(np.prod(shape)), max_size=int(np.prod(shape))))
    data = np.asarray(values, dtype=dtype).reshape(shape)
    if not flag:
        data = np.where(data == -3, np.nan, data).astype(dtype)
    attrs = {"flag_values": np.arange(6, dtype=np.int8), "flag_meanings": "a b c d e f"} if flag else {"units": "1"}
    return xr.Dataset({"v": (tuple(names), data, attrs)}, coords=coords, attrs={"model": "1d"})


def _ops(draw_int, a, b):
    """The maps' operations, applied alike to ``a`` and ``b``; yields each pair of results."""
    yield "read", a, b
    a, b = a.squeeze(drop=False), b.squeeze(drop=False)
    yield "squeeze", a, b
    if "theta" in a.coords and a["theta"].ndim == 1:
        a, b = a.swap_dims({"eps": "theta"}), b.swap_dims({"eps": "theta"})
        yield "swap_dims", a, b
        order = np.argsort(a["theta"].values, kind="stable")[::-1][: max(1, draw_int(a.sizes["theta"]))]
        a, b = a.isel({"theta": order}), b.isel({"theta": order})
        yield "isel array", a, b
        centres = np.insert(a["theta"].values, 1, 1234.5)
        a, b = a.reindex({"theta": centres}), b.reindex({"theta": centres})
        yield "reindex", a, b
        a, b = a.drop_isel({"theta": [1]}), b.drop_isel({"theta": [1]})
        yield "drop_isel", a, b
    if a.dtype.kind == "f":
        yield "where", a.where(a > 0), b.where(b > 0)
    if a.ndim >= 2:
        dims = a.dims[::-1]
        yield "transpose", a.transpose(*dims), b.transpose(*dims)
    if a.ndim:
        dim = a.dims[-1]
        i = draw_int(a.sizes[dim])
        yield "isel int", a.isel({dim: i}), b.isel({dim: i})


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(ds=cubes(), data=st.data())
def test_every_operation_of_the_maps_gives_what_xarray_gives(tmp_path, ds, data):
    path = tmp_path / "cube.nc"
    ds.to_netcdf(path)
    view = plain.open_plain(path)
    assert view is not None
    with view, xr.open_dataset(path, engine="netcdf4") as xds:
        # a selection first, as select() does (read lazily: only that slice)
        a, b = from_plain(view, "v"), xds["v"]
        dim = data.draw(st.sampled_from(a.dims))
        if data.draw(st.booleans()):
            i = data.draw(st.integers(0, a.sizes[dim] - 1))
            a, b = a.isel({dim: i}), b.isel({dim: i})
        draw_int = lambda n: data.draw(st.integers(0, max(0, n - 1)))  # noqa: E731
        for what, x, y in _ops(draw_int, a, b):
            _same_array(x, y, what)
        assert maps.data_array(view, "v").dims == xds["v"].dims
        assert view.encoding["source"] == xds.encoding["source"]  # (a refusal names the file by it)


def test_a_selection_reads_only_its_slice(tmp_path):
    # plot --sel of a large atlas must not read the whole variable: the slab keeps the
    # integers until the values are asked for, and then reads that slice of the file
    from sprag_atlas.plot.labelled import _Slab

    data = np.arange(4 * 3 * 2, dtype=np.float64).reshape(4, 3, 2)
    xr.Dataset({"v": (("eps", "sigma", "beta"), data)},
               coords={n: AXES[n][:k] for n, k in (("eps", 4), ("sigma", 3), ("beta", 2))}).to_netcdf(tmp_path / "c.nc")
    with plain.open_plain(tmp_path / "c.nc") as view:
        a = from_plain(view, "v").isel({"beta": 1}).isel({"eps": 2})
        assert isinstance(a._data, _Slab) and a._data.index == (2, slice(None), 1) and a.shape == (3,)
        assert np.array_equal(a.values, data[2, :, 1]) and a.dims == ("sigma",)
        assert float(a["beta"]) == AXES["beta"][1] and a["eps"].ndim == 0


def test_a_scalar_converts_and_a_coordinate_shares_its_attributes():
    a = LabelledArray(np.array([1.0, 2.0]), ("eps",), {"eps": LabelledArray(np.array([0.0, 1.0]), ("eps",)),
                                                       "mu0": LabelledArray(np.array(0.7), ())})
    assert float(a["mu0"]) == 0.7 and float(a.isel({"eps": 1})) == 2.0
    a["eps"].attrs["cell_edges"] = 1
    assert a.coords["eps"].attrs == {"cell_edges": 1}
    with pytest.raises(ValueError):
        a.isel({"sigma": 0})
    with pytest.raises(ValueError):
        LabelledArray(np.zeros(3), ("eps", "sigma"))


# ---------------------------------------------------------------- the command, both ways
#: name -> the sweep that writes it (small grids: the module takes seconds once compiled)
FILES = {
    "1d.nc": ["sweep", "--model", "1d", "--eps=-3:1:41", "--sigma", "log:0.01:10:31", "--beta=-0.5,-1,-1.5"],
    "1d_theta.nc": ["sweep", "--model", "1d", "--theta", "20:160:29", "--sigma", "log:0.1:3:9", "--beta=-0.2",
                    "--vars", "regime,stability,growth_rate,frequency,damping_ratio", "--dtype", "float32"],
    "2d.nc": ["sweep", "--model", "2d", "--mu0", "0.5", "--gamma", "2", "--sigma", "log:0.01:2:21",
              "--theta", "10:170:33", "--beta=-0.2"],
    "static.nc": ["sweep", "--model", "static", "--theta", "10:80:15", "--mu0", "0.3:1.2:10"],
    "nonlinear.nc": ["sweep", "--eps=-1:1.5:5", "--beta=-2:1:4", "--vars", "response,cycle_period,stick_fraction"],
}
#: the plot commands drawn through either reader (file, arguments)
PLOTS = [
    ("1d.nc", ["--facet", "beta"]), ("1d.nc", ["--sel", "beta=-1"]), ("1d.nc", ["--x", "theta", "--sel", "beta=-1"]),
    ("1d.nc", ["--var", "normal_force_ratio", "--sel", "beta=-1"]), ("1d.nc", ["--var", "growth_rate"]),
    ("1d.nc", ["--var", "frequency", "--sel", "beta=-1", "--sel", "sigma=0.3"]),
    ("1d.nc", ["--sel", "beta=-1", "--sel", "sigma=0.3"]), ("1d.nc", ["--var", "ill_conditioned", "--sel", "beta=-1"]),
    ("1d_theta.nc", ["--x", "eps"]), ("1d_theta.nc", ["--var", "damping_ratio"]), ("1d_theta.nc", ["--var", "stability"]),
    ("2d.nc", []), ("2d.nc", ["--var", "stability"]), ("2d.nc", ["--var", "growth_rate", "--x", "eps"]),
    ("static.nc", []), ("static.nc", ["--x", "eps", "--sel", "mu0=0.7"]),
    ("nonlinear.nc", ["--var", "response"]), ("nonlinear.nc", ["--var", "cycle_period"]),
]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("labelled")
    runner = CliRunner()
    for name, args in FILES.items():
        res = runner.invoke(cli.app, [*args, "-o", str(folder / name), "--no-progress"])
        assert res.exit_code == 0, (name, res.output)
    return folder


#: refusals, which must read the same through either reader
REFUSED = [("static.nc", ["--x", "eps", "--y", "mu0"]), ("1d.nc", ["--sel", "beta=5"]), ("1d.nc", ["--var", "nope"]),
           ("1d.nc", ["--facet", "sigma"]), ("2d.nc", ["--var", "eig_real"])]


def _plot(files, name, args, out, code=0):
    res = CliRunner().invoke(cli.app, ["plot", str(files / name), *args, "-o", str(out)])
    assert res.exit_code == code, (name, args, res.output)
    image = out.read_bytes() if code == 0 else out.exists()
    return image, res.output.replace(str(out), "OUT")  # (the notes on --sel, and the image's name)


@pytest.mark.timeout(600)
def test_the_plot_command_draws_the_same_bytes_through_either_reader(files, tmp_path, monkeypatch):
    opened = []
    real = plain.open_plain
    monkeypatch.setattr(plain, "open_plain", lambda p: opened.append(p) or real(p))
    for i, (name, args) in enumerate(PLOTS + REFUSED):
        code = 2 if i >= len(PLOTS) else 0
        through_plain = _plot(files, name, args, tmp_path / f"plain{i}.png", code)
        assert opened and plain.open_plain(files / name) is not None, name  # the file is read plain
        opened.clear()
        with monkeypatch.context() as m:
            m.setattr(plain, "open_plain", lambda p: None)  # every file through xarray
            through_xarray = _plot(files, name, args, tmp_path / f"xarray{i}.png", code)
        assert through_plain == through_xarray, (name, args)


@pytest.mark.timeout(300)
def test_plot_of_an_atlas_imports_no_xarray_pandas_or_dask(files, tmp_path):
    # plot read every atlas with xarray, which imports pandas and, at its first Variable,
    # dask.array with scipy.sparse and scipy.fft (2.0 s of CPU for the 1-DOF example, now 1.1)
    import subprocess
    import sys

    heavy = {"xarray", "pandas", "dask", "distributed", "pydantic", "numba", "scipy"}
    code = ("import json, sys\nfrom sprag_atlas.cli import app\n"
            f"rc = app(['plot', {str(files / '1d.nc')!r}, '--facet', 'beta', '--var', 'normal_force_ratio', "
            f"'-o', {str(tmp_path / 'p.png')!r}], standalone_mode=False)\n"
            "assert rc == 0, rc\n"
            f"print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & {heavy!r})))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[]"
    assert (tmp_path / "p.png").stat().st_size > 0
