"""The NetCDF store: schema, CF metadata, atomic writes, compression, dtype, reading back."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from conftest import listing
from sprag_atlas.errors import InputError
from sprag_atlas.models.regimes import FLAG_MEANINGS, FLAG_VALUES
from sprag_atlas.scenes import build_scene, scene_from_toml
from sprag_atlas.store import (
    AtlasWriter,
    MemoryStore,
    check_compression,
    check_target,
    open_atlas,
    variables_for,
)


def fake_results(scene, index, rng):
    """Synthetic block results in the layout evaluate_grid returns (store tests only)."""
    shape = tuple(s.stop - s.start for s in index)
    regime = rng.integers(0, 6, size=shape).astype(np.int8)
    nan = regime == 0
    out = {"regime": regime}
    for name in ("growth_rate", "frequency", "normal_force_ratio"):
        v = rng.standard_normal(shape)
        v[nan] = np.nan
        out[name] = v
    for name in ("eig_real", "eig_imag"):
        v = rng.standard_normal(shape + (2,))
        v[nan] = np.nan
        out[name] = v
    out["ill_conditioned"] = (rng.random(shape) < 0.1).astype(np.int8)
    return out


def blocks(shape, block):
    for i in range(0, shape[0], block[0]):
        for j in range(0, shape[1], block[1]):
            yield (slice(i, min(i + block[0], shape[0])), slice(j, min(j + block[1], shape[1])))


SCENE = dict(
    model="1d", eps="-3:1:9", sigma="log:0.01:10:7", beta=-1.0,
    outputs="regime,growth_rate,frequency,eigenvalues,normal_force_ratio", title="store test",
)


def write_atlas(path, scene, block=(4, 3), seed=0, **kw):
    rng = np.random.default_rng(seed)
    expected = MemoryStore(scene, history="h")
    with AtlasWriter(path, scene, chunk_shape=block, history="h", **kw) as w:
        for ix in blocks(scene.shape, block):
            res = fake_results(scene, ix, rng)
            w.write(ix, res)
            expected.write(ix, res)
    return expected


def test_schema(tmp_path):
    scene = build_scene(**SCENE)
    path = tmp_path / "a.nc"
    expected = write_atlas(path, scene)
    ds = xr.open_dataset(path)
    # dimensions in the scene's order, a root dimension for the eigenvalues
    assert list(ds.regime.dims) == ["eps", "sigma"]
    assert list(ds.eig_real.dims) == ["eps", "sigma", "root"] and ds.sizes["root"] == 2
    for name in ("eps", "sigma", "beta", "mu0"):
        assert ds[name].attrs["units"] == "1" and ds[name].attrs["long_name"]
    # fixed parameters as 0-d coordinates
    assert "beta" in ds.coords and ds.beta.ndim == 0 and float(ds.beta) == -1.0
    assert "mu0" in ds.coords and float(ds.mu0) == 0.7
    # regime int8 with flags and no _FillValue
    assert ds.regime.dtype == np.int8
    assert ds.regime.attrs["flag_meanings"] == FLAG_MEANINGS
    assert ds.regime.attrs["flag_meanings"].split() == [
        "no_steady_sliding", "source", "sink", "spiral_in", "spiral_out", "marginal",
    ]
    np.testing.assert_array_equal(ds.regime.attrs["flag_values"], FLAG_VALUES)
    assert "_FillValue" not in ds.regime.encoding and "_FillValue" not in ds.regime.attrs
    assert ds.growth_rate.dtype == np.float64
    assert set(ds.data_vars) == set(variables_for(scene.outputs))
    # global attributes
    for key in ("Conventions", "title", "source", "history", "scene", "model", "method"):
        assert ds.attrs[key]
    assert ds.attrs["Conventions"] == "CF-1.10"
    assert ds.attrs["source"].startswith("sprag-atlas ")
    assert ds.attrs["title"] == "store test" and ds.attrs["model"] == "1d"
    again = scene_from_toml(ds.attrs["scene"])
    assert again.dims == scene.dims and np.array_equal(again.axes["sigma"], scene.axes["sigma"])
    # the values, NaN where there is no steady sliding
    for name, arr in expected.arrays.items():
        np.testing.assert_array_equal(ds[name].values, arr)
    assert np.isnan(ds.growth_rate.values[ds.regime.values == 0]).all()
    ds.close()


def test_memory_store_has_the_file_schema(tmp_path):
    scene = build_scene(**SCENE)
    path = tmp_path / "a.nc"
    expected = write_atlas(path, scene)
    with xr.open_dataset(path) as ds:
        xr.testing.assert_identical(expected.dataset(), ds.load())


def test_an_in_memory_atlas_larger_than_the_memory_available_is_refused_before_allocation(monkeypatch):
    # before: the store's np.empty succeeded (memory is overcommitted) and the OOM
    # killer ended the process in the middle of the sweep
    import tracemalloc

    import sprag_atlas
    from sprag_atlas import store as S

    free = S.available_memory()
    assert free is None or free > 0
    points = 4 * (free or 2**34) // 34 + 1  # regime, both roots, ill-conditioning: 34 bytes a point
    side = int(points**0.5) + 1
    tracemalloc.start()
    with pytest.raises(InputError) as err:
        sprag_atlas.sweep(model="1d", eps=f"-3:1:{side}", sigma=f"0.1:1:{side}", beta=-1.0,
                          outputs="regime,eigenvalues", max_points=None)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert err.value.field == "output" and "give an output file" in err.value.message
    assert peak < 100 * 2**20  # the axes, not the arrays
    # and at the edge: one byte more than the system has
    scene = build_scene(model="1d", eps="-3:1:100", sigma=0.5, beta=-1.0, outputs="regime")
    monkeypatch.setattr(S, "available_memory", lambda: 99)
    with pytest.raises(InputError, match="100 B in memory, more than the 99 B available"):
        MemoryStore(scene)
    monkeypatch.setattr(S, "available_memory", lambda: 100)
    assert MemoryStore(scene).arrays["regime"].nbytes == 100
    monkeypatch.setattr(S, "available_memory", lambda: None)  # not known: no check
    assert MemoryStore(scene).arrays["regime"].nbytes == 100


def test_available_memory_is_a_containers_limit_less_its_working_set(tmp_path, monkeypatch):
    from sprag_atlas import store as S

    (tmp_path / "meminfo").write_text("MemTotal:       8000000 kB\nMemAvailable:   4000000 kB\n")
    (tmp_path / "memory.max").write_text("1000000000\n")
    (tmp_path / "memory.current").write_text("600000000\n")
    (tmp_path / "memory.stat").write_text("anon 500000000\ninactive_file 100000000\nactive_file 0\n")
    (tmp_path / "none.max").write_text("max\n")
    monkeypatch.setattr(S, "_MEMINFO", str(tmp_path / "meminfo"))
    files = tuple(str(tmp_path / f) for f in ("memory.max", "memory.current", "memory.stat"))
    unlimited = (str(tmp_path / "none.max"), *files[1:], "inactive_file")
    monkeypatch.setattr(S, "_CGROUP_MEMORY", (unlimited, (*files, "inactive_file")))
    assert S.available_memory() == 10**9 - (600_000_000 - 100_000_000)
    (tmp_path / "memory.max").write_text("5000000000\n")  # above the system's, but nearly used up
    (tmp_path / "memory.current").write_text("4900000000\n")
    assert S.available_memory() == 5_000_000_000 - (4_900_000_000 - 100_000_000)
    monkeypatch.setattr(S, "_CGROUP_MEMORY", (unlimited, (str(tmp_path / "missing"), *files[1:], "inactive_file")))
    assert S.available_memory() == 4_000_000 * 1024  # no limit ("max", or no such file): the system's
    monkeypatch.setattr(S, "_MEMINFO", str(tmp_path / "missing"))
    assert S.available_memory() is None  # not known: no check


def test_open_simulation_refuses_what_is_not_a_simulation_file_with_one_line(tmp_path):
    # before: an atlas came back as if it were a time series, and a missing path, a
    # folder or a non-NetCDF file raised whatever xarray raised
    import sprag_atlas

    atlas = tmp_path / "a.nc"
    write_atlas(atlas, build_scene(**SCENE))
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"not NetCDF")
    for path, words in ((atlas, "is not a simulation file"), (tmp_path / "none.nc", "no such file"),
                        (tmp_path, "is a directory, not a simulation file"), (junk, "as NetCDF")):
        with pytest.raises(InputError) as err:
            sprag_atlas.open_simulation(path)
        assert err.value.field == "file" and words in err.value.message, (path, err.value.message)


def test_netcdf_level_metadata(tmp_path):
    import netCDF4

    scene = build_scene(**SCENE)
    path = tmp_path / "a.nc"
    write_atlas(path, scene, block=(4, 7))
    with netCDF4.Dataset(path) as nc:
        reg = nc["regime"]
        assert "_FillValue" not in reg.ncattrs()
        assert reg.dtype == np.int8
        assert reg.chunking() == [4, 7]
        assert nc["eig_real"].chunking() == [4, 7, 2]
        assert reg.filters()["zlib"] and reg.filters()["shuffle"]  # the default
        assert np.isnan(nc["growth_rate"].getncattr("_FillValue"))
        assert nc["growth_rate"].getncattr("coordinates") == "mu0 beta theta"  # theta: the eps axis's companion


@pytest.mark.parametrize("compression", ["none", "zlib", "zstd"])
def test_compression_reads_back(tmp_path, compression):
    scene = build_scene(**SCENE)
    path = tmp_path / f"{compression}.nc"
    expected = write_atlas(path, scene, compression=compression)
    with xr.open_dataset(path) as ds:
        for name, arr in expected.arrays.items():
            np.testing.assert_array_equal(ds[name].values, arr)
        filters = ds.regime.encoding
        assert filters["zlib"] == (compression == "zlib")
        assert filters["zstd"] == (compression == "zstd")


def test_float32(tmp_path):
    scene = build_scene(**SCENE)
    path = tmp_path / "f32.nc"
    expected = write_atlas(path, scene, dtype="float32")
    with xr.open_dataset(path) as ds:
        assert ds.growth_rate.dtype == np.float32 and ds.eig_imag.dtype == np.float32
        assert ds.regime.dtype == np.int8
        np.testing.assert_array_equal(
            ds.growth_rate.values, expected.arrays["growth_rate"].astype(np.float32)
        )


def test_failure_mid_write_leaves_nothing(tmp_path):
    scene = build_scene(**SCENE)
    path = tmp_path / "a.nc"
    rng = np.random.default_rng(1)
    with pytest.raises(RuntimeError, match="boom"):
        with AtlasWriter(path, scene, chunk_shape=(4, 3)) as w:
            for n, ix in enumerate(blocks(scene.shape, (4, 3))):
                if n == 2:
                    assert len(listing(tmp_path)) == 1  # the temporary file, hidden
                    raise RuntimeError("boom")
                w.write(ix, fake_results(scene, ix, rng))
    assert listing(tmp_path) == []  # no target, no temporary file


def test_failure_keeps_an_existing_target(tmp_path):
    scene = build_scene(**SCENE)
    path = tmp_path / "a.nc"
    path.write_bytes(b"old contents")
    with pytest.raises(RuntimeError):
        with AtlasWriter(path, scene, chunk_shape=(4, 3), overwrite=True):
            raise RuntimeError("boom")
    assert path.read_bytes() == b"old contents"
    assert listing(tmp_path) == ["a.nc"]


def test_refuses_to_overwrite(tmp_path):
    scene = build_scene(**SCENE)
    path = tmp_path / "a.nc"
    path.write_bytes(b"old contents")
    with pytest.raises(InputError) as info:
        AtlasWriter(path, scene, chunk_shape=(4, 3))
    assert info.value.field == "output" and "--overwrite" in info.value.message
    assert path.read_bytes() == b"old contents" and listing(tmp_path) == ["a.nc"]
    write_atlas(path, scene, overwrite=True)
    with xr.open_dataset(path) as ds:
        assert ds.regime.shape == scene.shape


def test_file_is_world_readable_like_any_new_file(tmp_path):
    import os

    scene = build_scene(**SCENE)
    path = tmp_path / "a.nc"
    write_atlas(path, scene)
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask


def test_check_target(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        check_target(tmp_path / "missing" / "a.nc", overwrite=False)
    with pytest.raises(InputError, match="is a directory"):
        check_target(tmp_path, overwrite=True)
    assert check_target(tmp_path / "new.nc", overwrite=False) == tmp_path / "new.nc"


@pytest.mark.parametrize(
    "args,field",
    [(("lzma",), "compression"), (("zlib", 12), "complevel")],
)
def test_check_compression(args, field):
    with pytest.raises(InputError) as info:
        check_compression(*args)
    assert info.value.field == field


def test_zstd_missing_is_a_clear_error(monkeypatch):
    import netCDF4

    monkeypatch.setattr(netCDF4, "__has_zstandard_support__", 0)
    with pytest.raises(InputError, match="no zstd support"):
        check_compression("zstd")


def test_bad_dtype(tmp_path):
    scene = build_scene(**SCENE)
    with pytest.raises(InputError) as info:
        AtlasWriter(tmp_path / "a.nc", scene, chunk_shape=(4, 3), dtype="float16")
    assert info.value.field == "dtype"
    assert listing(tmp_path) == []


def test_static_and_regime_only_variables():
    assert variables_for(("regime",)) == ("regime",)
    assert variables_for(("regime", "normal_force_ratio")) == ("regime", "normal_force_ratio")
    assert variables_for(("growth_rate",)) == ("growth_rate", "ill_conditioned")


def test_open_atlas_errors(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        open_atlas(tmp_path / "none.nc")
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    with pytest.raises(InputError) as info:
        open_atlas(bad)
    assert info.value.field == "file"
