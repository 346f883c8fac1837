"""The Python API (sprag_atlas.api): one function a kind of run, a Dataset each, the
commands' own results."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import sprag_atlas
from sprag_atlas import api
from sprag_atlas import vocabulary as V
from sprag_atlas.cli import app
from sprag_atlas.errors import InputError

PAD = dict(model="2d", m=0.5, k=1e5, k2=2e5, kc=4e5, L=1000.0, mu0=0.5)


@pytest.mark.parametrize("fn", [api.sweep, api.design, api.simulate, api.boundaries, api.critical, api.point])
def test_every_function_documents_its_parameters_with_units(fn):
    doc = fn.__doc__
    assert "Parameters\n    ----------" in doc and "Returns\n    -------" in doc
    assert "{" not in doc  # every generated section filled in
    names = V.PARAMETERS if fn in (api.sweep, api.simulate, api.point) else V.PHYSICAL
    for name in names:
        if name != "V":
            assert f"\n    {name} : " in doc, name
    if fn is api.design:
        assert "[N m-1]" in doc and "[s m-1]" in doc


def test_simulate_takes_the_scenes_tables_by_name():
    # a parameter, a [law] option and a [simulate] option, each where the vocabulary puts it
    ds = api.simulate(eps=0.9, beta=-0.1, alpha=300.0, t_end=20.0, output_step=0.5, settle=False)
    assert ds.attrs["law_alpha"] == 300.0 and ds.attrs["status"] == "completed"
    assert ds.time.size == 41
    with pytest.raises(InputError) as err:
        api.simulate(eps=0.9, alhpa=300.0)
    assert err.value.field == "alhpa"


def test_a_design_point_is_simulated_in_its_own_units():
    ds = api.simulate(**PAD, theta=120.0, C_mu=-0.01, V=2.0, t_end=10.0 * (0.5 / 2e5) ** 0.5)  # (10 tau, in s)
    assert ds.attrs["realisation_preload"] == pytest.approx(1000.0, rel=1e-12)
    assert ds.attrs["realisation_belt_speed"] == pytest.approx(2.0, rel=1e-12)
    with pytest.raises(InputError) as err:
        api.simulate(**PAD, theta=120.0, C_mu=-0.01)
    assert err.value.field == "V"


def test_the_api_is_what_the_commands_write(tmp_path):
    runner = CliRunner()
    out = tmp_path / "pad.nc"
    r = runner.invoke(app, ["design", "sweeps/design_pad.toml", "--theta", "20:160:8", "--vars", "eigenvalues",
                            "-o", str(out)])
    assert r.exit_code == 0, r.output
    mine = api.design("sweeps/design_pad.toml", theta="20:160:8", outputs="eigenvalues")
    with xr.open_dataset(out) as ds:
        for name in ds.variables:
            assert ds[name].values.tobytes() == mine[name].values.tobytes(), name


def test_boundaries_of_a_design_on_physical_axes_with_a_level_in_si_units():
    pad = {**PAD, "theta": "60:160:2", "kc": "log:1e3:1e8:2", "C_mu": 0.001}
    ds = api.boundaries(**pad, x="theta", y="kc", level=["growth_rate_per_s=0"], resolution=1 / 16, refine=2)
    assert ds.theta_node.attrs["units"] == "degree" and ds.kc_node.attrs["units"] == "N m-1"
    assert set(ds.level_variable.values) == {"", "growth_rate_per_s"}
    with pytest.raises(InputError) as err:
        api.boundaries(**pad, x="theta", y="kc", level=["growth_rate=0"])
    assert err.value.field == "level" and "growth_rate_per_s" in err.value.message


def test_point_refuses_a_name_it_does_not_know():
    with pytest.raises(InputError) as err:
        sprag_atlas.point("1d", eps=0.5, sigma=0.3, betta=-0.1)
    assert err.value.field == "betta"
    assert sprag_atlas.point("1d", eps=0.5, sigma=0.3, beta=-0.1)["regime"] == "spiral_out"
    assert np.isfinite(sprag_atlas.critical(model="1d", eps="-4:2:2", sigma=0.3, beta=-1.0,
                                            along="eps").crossing_value.values).any()
