"""The NetCDF schema of an atlas, and writing it atomically, block by block.

Schema (a contract other tools read):

* one dimension and coordinate variable per swept axis (``eps``, ``theta``, ``mu0``,
  ``sigma``, ``beta``, ``gamma``) in the scene's order, each with ``units`` and
  ``long_name``; the fixed parameters as 0-d coordinates (listed in every data
  variable's ``coordinates`` attribute, so xarray reads them as coordinates);
* on a grid swept in ``eps`` at one mu0 the auxiliary coordinate ``theta`` [degree]
  along it, on one swept in ``theta`` the auxiliary ``eps`` (-inf or +inf at theta =
  90 exactly): the other geometry axis, from
  :func:`sprag_atlas.models.geometry.companion_axis`, listed in ``coordinates`` too;
* ``regime`` and ``stability`` (the verdict, :mod:`sprag_atlas.models.verdict`) int8
  with CF ``flag_values`` / ``flag_meanings`` and no ``_FillValue``;
* ``growth_rate``, ``frequency``, ``damping_ratio``, ``normal_force_ratio`` (float64 or
  float32, NaN where there is no steady sliding, ``_FillValue`` NaN);
* with the eigenvalues: ``eig_real``, ``eig_imag`` over a trailing dimension
  ``root`` (2 for the 1-DOF model, 4 for the 2-DOF one), sorted by descending real
  part, then descending imaginary part, and ``ill_conditioned`` (int8 0/1);
* global attributes ``Conventions`` (CF-1.10), ``title``, ``source``
  (``sprag-atlas <version>``), ``history``, ``scene`` (the scene as TOML text),
  ``model`` and ``method``.

:class:`AtlasWriter` creates a temporary file beside the target, writes blocks as
they arrive, and on success publishes it (:mod:`sprag_atlas.outputs`: fsync, then an
exclusive hard link, or a rename with ``overwrite``); on any failure -- a full disk,
Ctrl-C, SIGTERM -- it removes the temporary file, so the target is never a partial
file. :func:`open_atlas` refuses what is not an atlas with one line
(:func:`check_atlas`); :func:`regime_counts` reads ``regime`` in bounded blocks.
:class:`MemoryStore` fills the same variables in memory and returns the same schema
as an :class:`xarray.Dataset`; it offers its own arrays to the kernels
(:meth:`MemoryStore.out`), so an in-memory sweep writes every byte once.

The time series of one simulation has a schema of its own, here too
(:func:`series_dataset`, :func:`write_series`, :func:`open_series`):

* dimension and coordinate ``time`` [s since the run's start, CF units
  ``s since 1970-01-01 00:00:00``: the nominal reference date stands for t = 0];
* ``displacement`` x [m], ``velocity`` dx/dt [m s-1], ``relative_velocity`` V - dx/dt
  [m s-1], ``friction_coefficient`` mu [1], ``normal_force_ratio`` N/L [1],
  ``sticking`` (int8 flag, 1 while the mass sticks to the belt), and for the 2-DOF
  model ``vertical_displacement`` y [m] and ``vertical_velocity`` dy/dt [m s-1];
* dimension ``stick_interval`` with ``stick_start`` and ``stick_end`` [s];
  dimension ``section_crossing`` with ``section_time`` [s] (upward crossings of x = x0);
* global attributes: ``Conventions``, ``title``, ``source``, ``history``; the atlas
  point (``mu0``, ``beta``, ``eps``, ``theta_deg``, ``sigma``[, ``gamma``]); the
  realisation (``realisation_*``, ``law_*``); ``method``, ``rtol``, ``atol``,
  ``perturbation``; ``status`` (completed, contact_lost or stuck:
  :data:`sprag_atlas.vocabulary.RUN_STATUSES`) and ``status_message``; ``linear_growth_rate`` and
  ``linear_frequency`` [1/tau] of the atlas at this point; and, once a limit cycle is
  found, ``period`` [s], ``amplitude`` [m] and ``stick_fraction`` [1]; for a run until
  it settles (:mod:`sprag_atlas.simulate.settle`), ``settling`` (a response flag:
  steady_sliding, stick_slip, slip_cycle, contact_lost, stuck or unsettled; files
  written before say limit_cycle, loss_of_contact or not_settled, and are read as they
  are), ``settling_message`` (in seconds for a design's run) and, when not settled,
  ``suggested_t_end`` [tau];
* ``scene``: the TOML text of the run setup, when it came from one.

Compression: ``zlib`` (level 1, with the shuffle filter) is the default: on atlas
grids it gives most of the size reduction of higher levels and of zstd at a fraction
of their write time; ``zstd`` (level 1) needs a netCDF4 build with zstd support;
``none`` writes uncompressed chunks. HDF5 chunks are the engine's blocks (see
:func:`sprag_atlas.engine.block_shape`), so each block write fills whole chunks.
"""

from __future__ import annotations

import datetime as _dt
import shlex
import sys
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .. import vocabulary as V
from ..vocabulary import files as FILES
from ..costs import format_bytes
from ..errors import InputError
from ..models.regimes import FLAG_VALUES
from ..outputs import atomic_output, check_netcdf_name, check_target, discard, new_temp, publish, write_error
from ..scenes import Scene
from .layout import flag_attrs as _flag_attrs
from .layout import layout
from .layout import method as file_method
from .layout import title as file_title

COMPRESSIONS = V.EXECUTION["compression"].choices
DEFAULT_COMPRESSION = V.EXECUTION["compression"].default
#: zlib level 1 + shuffle: see the module docstring.
DEFAULT_COMPLEVEL = V.EXECUTION["complevel"].default
DTYPES = V.FLOAT_DTYPES
DEFAULT_DTYPE = V.EXECUTION["dtype"].default

CONVENTIONS = "CF-1.10"

#: HDF5 chunk cache per variable while writing: smaller than a block, see AtlasWriter.open
WRITE_CHUNK_CACHE_BYTES = 2**20

#: units and long_name of each parameter coordinate, an atlas's or a design's (from the vocabulary).
COORDINATE_ATTRS: dict[str, dict[str, str]] = {n: p.attrs for n, p in V.ALL_PARAMETERS.items()}

#: attributes of each data variable (from the vocabulary), in file order
VARIABLE_ATTRS: dict[str, dict[str, str]] = {n: a.attrs for n, a in V.ARRAYS.items()}

#: the data variables written for a scene's outputs, in file order
variables_for = V.arrays_for


#: The ``method`` attribute: how the model was evaluated (``Model.method`` of the vocabulary).
method_for = file_method


def check_compression(compression: str, complevel: int | None = None) -> tuple[str, int]:
    if compression not in COMPRESSIONS:
        raise InputError(
            "compression", f"unknown {compression!r}; allowed: {', '.join(COMPRESSIONS)}"
        )
    if compression == "zstd":
        import netCDF4

        if not getattr(netCDF4, "__has_zstandard_support__", 0):
            raise InputError(
                "compression",
                "this netCDF4 build has no zstd support; use zlib or none",
            )
    level = DEFAULT_COMPLEVEL if complevel is None else int(complevel)
    if not 0 <= level <= 9:
        raise InputError("complevel", f"must be in 0..9, got {level}")
    return compression, level


def check_dtype(dtype: Any) -> type:
    key = np.dtype(dtype).name if not isinstance(dtype, str) else dtype
    if key not in DTYPES:
        raise InputError("dtype", f"unknown {dtype!r}; allowed: {', '.join(DTYPES)}")
    return DTYPES[key]


def history_line(command: str | None = None) -> str:
    """``"<UTC time>: <command>"``, the ``history`` attribute of a file; ``command``
    defaults to this process's ``sys.argv`` (a command of the CLI passes its own
    command line: :func:`sprag_atlas.commands.options.command_history`)."""
    now = _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()
    if command is None:
        command = shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]])
    return f"{now}: {command}"


def global_attrs(scene: Scene, history: str) -> dict[str, str]:
    from .. import __version__

    return {
        "Conventions": CONVENTIONS,
        "title": file_title(scene),
        "source": f"sprag-atlas {__version__}",
        "history": history,
        "scene": scene.to_toml(),
        "model": scene.model,
        "method": method_for(scene),
    }


def _var_dtype(name: str, dtype: type) -> type:
    return np.int8 if V.ARRAYS[name].flag else dtype


class AtlasWriter:
    """Write one atlas NetCDF file atomically.

    Use as a context manager::

        with AtlasWriter(path, scene, chunk_shape=...) as w:
            w.write(index, results)      # index: tuple of slices over scene.dims

    Leaving the block normally publishes the file (:func:`sprag_atlas.outputs.publish`:
    fsync, then ``os.link`` -- exclusive -- or, with ``overwrite``, ``os.replace``); an
    exception removes the temporary file and leaves any existing target untouched.
    """

    def __init__(
        self,
        path: str | Path,
        scene: Scene,
        *,
        chunk_shape: tuple[int, ...],
        overwrite: bool = False,
        compression: str = DEFAULT_COMPRESSION,
        complevel: int | None = None,
        dtype: Any = DEFAULT_DTYPE,
        history: str | None = None,
    ):
        self.path = check_target(path, overwrite)
        self.scene = scene
        self.overwrite = overwrite
        self.compression, self.complevel = check_compression(compression, complevel)
        self.dtype = check_dtype(dtype)
        self.chunk_shape = tuple(int(c) for c in chunk_shape)
        self.history = history if history is not None else history_line()
        self.layout = layout(scene)
        self.variables = tuple(v.name for v in self.layout.variables)
        #: (least, greatest) finite value so far of each variable that records its actual_range
        self.ranges: dict[str, list] = {v.name: [None, None] for v in self.layout.variables if v.actual_range}
        self._ds = None
        self._tmp: str | None = None

    # -- lifecycle
    def __enter__(self) -> "AtlasWriter":
        self.open()
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.abort()

    def open(self) -> None:
        import netCDF4

        tmp = new_temp(self.path)
        self._tmp = tmp
        # Blocks are whole chunks, each written once: a chunk cache would only hold
        # written data until the file is closed (netCDF's default is 64 MB per
        # variable, measured: RSS grew by one chunk per block). A cache smaller than
        # a chunk makes HDF5 write chunks straight through. The setting applies to
        # variables defined while it is in effect; restored right after.
        previous = netCDF4.get_chunk_cache()
        netCDF4.set_chunk_cache(WRITE_CHUNK_CACHE_BYTES, 11, 1.0)
        try:
            self._ds = netCDF4.Dataset(tmp, "w", format="NETCDF4", clobber=True)
            self._define()
        except (OSError, RuntimeError) as exc:
            self.abort()
            raise self._write_error(exc) from None
        except BaseException:
            self.abort()
            raise
        finally:
            netCDF4.set_chunk_cache(*previous)

    def _define(self) -> None:
        ds, scene, lay = self._ds, self.scene, self.layout
        for name, values in lay.axes.items():
            ds.createDimension(name, len(values))
            var = ds.createVariable(name, "f8", (name,), fill_value=False)
            var.setncatts(COORDINATE_ATTRS[name])
            var[:] = values
        for name, value in lay.fixed.items():
            var = ds.createVariable(name, "f8", (), fill_value=False)
            var.setncatts(COORDINATE_ATTRS[name])
            var.assignValue(value)
        for name, dims, values, attrs in lay.auxiliary:  # written once: an atlas's other geometry axis, ...
            var = ds.createVariable(name, "f8", dims, fill_value=False)
            var.setncatts(attrs)
            if dims:
                var[:] = values
            else:
                var.assignValue(values)
        if lay.has_roots:
            ds.createDimension("root", lay.n_roots)
            var = ds.createVariable("root", "i4", ("root",), fill_value=False)
            var.long_name = V.ROOT_LONG_NAME
            var[:] = np.arange(lay.n_roots, dtype=np.int32)
        for v in lay.variables:
            vtype = np.int8 if v.flag else self.dtype
            kwargs: dict[str, Any] = {}
            if v.dims:  # (a one-point design's variables have none: nothing to chunk)
                kwargs["chunksizes"] = list(self.chunk_shape) + ([lay.n_roots] if v.per_root else [])
                if self.compression != "none":
                    kwargs.update(compression=self.compression, complevel=self.complevel, shuffle=True)
            fill = False if vtype is np.int8 else vtype(np.nan)
            var = ds.createVariable(v.name, vtype, v.dims, fill_value=fill, **kwargs)
            var.set_auto_maskandscale(False)
            var.setncatts(v.attrs)
        ds.setncatts(global_attrs(scene, self.history))

    def write(self, index: tuple[slice, ...], results: Mapping[str, np.ndarray]) -> None:
        """Write one block's results (as returned by ``evaluate_grid``) at ``index``."""
        for v in self.layout.variables:
            arr = np.asarray(results[v.name])
            vtype = np.int8 if v.flag else self.dtype
            if arr.dtype != vtype:
                arr = arr.astype(vtype)
            key = tuple(index) + ((slice(None),) if v.per_root else ())
            try:
                self._ds.variables[v.name][key] = arr
            except (OSError, RuntimeError) as exc:
                raise self._write_error(exc) from None
            if v.name in self.ranges:
                self._track(v.name, arr)

    def _track(self, name: str, arr: np.ndarray) -> None:
        """Widen the recorded range of ``name`` by a block's finite values."""
        with np.errstate(invalid="ignore"):
            low, high = np.fmin.reduce(arr, axis=None), np.fmax.reduce(arr, axis=None)
        if np.isfinite(low):
            seen = self.ranges[name]
            seen[0] = low if seen[0] is None else min(seen[0], low)
            seen[1] = high if seen[1] is None else max(seen[1], high)

    def _write_error(self, exc: Exception) -> Exception:
        return write_error(exc, self.path)

    def annotate(self, attrs: Mapping[str, str]) -> None:
        """Global attributes known only once every block is written (a nonlinear sweep's outcome)."""
        try:
            self._ds.setncatts(dict(attrs))
        except (OSError, RuntimeError) as exc:
            raise self._write_error(exc) from None

    def commit(self) -> None:
        """Close the temporary file and publish it (:func:`sprag_atlas.outputs.publish`)."""
        try:
            try:
                for name, (low, high) in self.ranges.items():
                    if low is not None:  # CF: the least and greatest value, in the variable's type
                        self._ds.variables[name].actual_range = np.array([low, high], dtype=self.dtype)
                self._ds.close()
            except (OSError, RuntimeError) as exc:
                self._ds = None
                raise self._write_error(exc) from None
            self._ds = None
            publish(self._tmp, self.path, self.overwrite)
            self._tmp = None
        except BaseException:
            self.abort()
            raise

    def abort(self) -> None:
        """Drop the temporary file; the target is untouched."""
        if self._ds is not None:
            try:
                self._ds.close()
            except Exception:
                pass
            self._ds = None
        discard(self._tmp)
        self._tmp = None


_MEMINFO = "/proc/meminfo"
#: a cgroup's memory limit and usage (v2, then v1), and its statistics' name of the
#: file cache it may drop (what container tools subtract from usage: the working set)
_CGROUP_MEMORY = (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current", "/sys/fs/cgroup/memory.stat",
                   "inactive_file"),
                  ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes",
                   "/sys/fs/cgroup/memory/memory.stat", "total_inactive_file"))


def _read_numbers(path: str) -> dict[str, int]:
    with open(path) as f:
        return {k: int(v) for k, v in (line.split()[:2] for line in f if len(line.split()) >= 2)}


def available_memory() -> int | None:
    """Bytes the system can give this process without swapping, or None where that is
    not known: Linux's ``MemAvailable``, or less where the process's container (cgroup)
    has a memory limit: the limit less the container's working set."""
    try:
        free = _read_numbers(_MEMINFO)["MemAvailable:"] * 1024
    except (OSError, ValueError, KeyError):
        return None
    for limit_path, usage_path, stat_path, cache in _CGROUP_MEMORY:
        try:
            with open(limit_path) as f:
                limit = int(f.read())  # "max" (no limit) raises ValueError
            with open(usage_path) as f:
                used = int(f.read())
            used -= _read_numbers(stat_path).get(cache, 0)
        except (OSError, ValueError):
            continue
        free = min(free, max(0, limit - used))
    return free


class MemoryStore:
    """The same schema as :class:`AtlasWriter`, filled in memory; :meth:`dataset` returns it.

    Refused (``InputError("output", ...)``, nothing allocated) when its arrays would
    not fit in the memory available: they are allocated untouched and filled block by
    block, so a store too large would otherwise be ended by the system's OOM killer in
    the middle of the sweep."""

    def __init__(self, scene: Scene, *, dtype: Any = DEFAULT_DTYPE, history: str | None = None):
        self.scene = scene
        self.dtype = check_dtype(dtype)
        self.history = history if history is not None else history_line()
        self.layout = layout(scene)
        self.variables = tuple(v.name for v in self.layout.variables)
        shapes = {v.name: (scene.shape + ((self.layout.n_roots,) if v.per_root else ()),
                           np.int8 if v.flag else self.dtype) for v in self.layout.variables}
        need = scene.n_points * self.layout.bytes_per_point(self.dtype)
        free = available_memory()
        if free is not None and need > free:
            raise InputError("output", f"the atlas takes {format_bytes(need)} in memory, more than the "
                             f"{format_bytes(free)} available: give an output file (written block by block) "
                             "or sweep fewer points")
        # not filled: the blocks tile the grid and each writes every variable
        self.arrays: dict[str, np.ndarray] = {name: np.empty(shape, dtype=vtype)
                                              for name, (shape, vtype) in shapes.items()}
        self.extra_attrs: dict[str, str] = {}

    def out(self, index: tuple[slice, ...]) -> dict[str, np.ndarray] | None:
        """The store's own arrays at block ``index``, for the kernels to write into
        (numpy-style ``out=``, :func:`sprag_atlas.models.evaluate_grid_into`): a block
        computed there needs no copy.  None where the stored floats are not the
        kernels' float64."""
        if np.dtype(self.dtype) != np.float64:
            return None
        return {name: a[tuple(index)] for name, a in self.arrays.items()}

    def annotate(self, attrs: Mapping[str, str]) -> None:
        """Global attributes known only once every block is in (a nonlinear sweep's outcome)."""
        self.extra_attrs.update(attrs)

    def write(self, index: tuple[slice, ...], results: Mapping[str, np.ndarray]) -> None:
        for name in self.variables:
            dst, src = self.arrays[name][tuple(index)], results[name]
            if not np.may_share_memory(dst, src):  # else computed in place, into out()
                self.arrays[name][tuple(index)] = src  # (a one-point design's arrays are 0-d)

    def dataset(self):
        import xarray as xr

        lay = self.layout
        coords: dict[str, Any] = {}
        for name, values in lay.axes.items():
            coords[name] = xr.Variable((name,), np.array(values), COORDINATE_ATTRS[name])
        for name, value in lay.fixed.items():
            coords[name] = xr.Variable((), np.float64(value), COORDINATE_ATTRS[name])
        for name, dims, values, attrs in lay.auxiliary:
            coords[name] = xr.Variable(dims, np.asarray(values, np.float64), attrs)
        if lay.has_roots:
            coords["root"] = xr.Variable(("root",), np.arange(lay.n_roots, dtype=np.int32),
                                         {"long_name": V.ROOT_LONG_NAME})
        data = {}
        for v in lay.variables:
            attrs = {k: a for k, a in v.attrs.items() if k != "coordinates"}  # (xarray's own business)
            (coords if v.coordinate else data)[v.name] = xr.Variable(v.dims, self.arrays[v.name], attrs)
        return xr.Dataset(data, coords=coords, attrs={**global_attrs(self.scene, self.history), **self.extra_attrs})


#: the data variables an atlas may hold (any one makes a file an atlas)
ATLAS_VARIABLES = tuple(VARIABLE_ATTRS)


def _open_netcdf(path: str | Path, what: str, **options):
    """``xarray.open_dataset(path)`` of a regular file, or one line (:func:`.validate.open_netcdf`)."""
    from .validate import open_netcdf

    return open_netcdf(path, what, **options)


#: the kinds of file read as an atlas (a design is an atlas in physical units)
ATLAS_KINDS = ("atlas", "design")


def open_atlas(path: str | Path, *, check: bool = True, kinds=ATLAS_KINDS):
    """Open an atlas (or design) file with xarray (regime stays int8), or ``InputError("file", ...)``.

    Refused with one line: what :func:`_open_netcdf` refuses, and -- with ``check`` --
    a file that is not one of ``kinds`` or breaks its schema (:func:`.validate.check_file`).
    """
    ds = _open_netcdf(path, "an atlas file")
    if check:
        try:
            check_atlas(ds, Path(path), kinds)
        except BaseException:
            ds.close()
            raise
    return ds


def open_checked(path: str | Path, kinds=None, field: str = "file", *, plain: bool = False, **options):
    """``(dataset, kind)`` of any file sprag-atlas writes (or of ``kinds``), validated
    against its schema before any use (:func:`.validate.open_file`); with ``plain``, an
    atlas or design read through netCDF4 alone where it needs no CF decoding
    (:mod:`.plain`: ``info``, which reads attributes, axes and counts, not xarray's API)."""
    from .validate import ALL_KINDS, open_file

    return open_file(path, ALL_KINDS if kinds is None else kinds, field, plain=plain, **options)


def is_design(ds) -> bool:
    """A design's file (``sprag-atlas design``): its coordinates are physical parameters."""
    physical = set(V.PHYSICAL) - set(V.PARAMETERS)
    return any(name in physical for name in ds.coords)


def is_simulation(ds) -> bool:
    """A time series written by ``sprag-atlas simulate`` (a ``time`` axis and a run status)."""
    return "time" in ds.dims and "status" in ds.attrs


def traced_kind(ds) -> str | None:
    """"boundaries" or "critical" for the files of those commands
    (:mod:`.boundaries`), else None."""
    from .validate import kind_of

    kind = kind_of(ds)
    return kind if kind in ("boundaries", "critical") else None


def check_atlas(ds, path: str | Path, kinds=ATLAS_KINDS) -> str:
    """The kind of an opened atlas (or design) file once validated against its schema
    (:mod:`sprag_atlas.vocabulary.files`), or ``InputError("file", ...)``: a ``model``
    attribute among the models; atlas variables over numeric, finite, distinct axes in
    the supported ranges; flags with this version's flag_values and flag_meanings;
    attributes of the right types and lengths (:func:`.validate.check_file`)."""
    from .validate import check_file

    return check_file(ds, path, kinds)


#: the continuous nonlinear variables whose range ``info`` gives
_RANGED = ("cycle_period", "cycle_amplitude", "cycle_amplitude_y", "cycle_velocity_amplitude", "stick_fraction",
           "coexisting_period", "coexisting_amplitude", "coexisting_amplitude_y")


def response_summary(ds, path: str | Path) -> dict[str, Any]:
    """A nonlinear atlas's outcomes for ``info``: the share of each ``response``, the range
    (finite values) of the cycles' period and amplitudes with their units, and the
    sweep's closing line (the global attribute ``nonlinear_summary``, where written)."""
    codes = np.arange(len(V.RESPONSE_FLAGS))
    counts = regime_counts(ds, path, name="response", flag_values=codes)[codes]
    total = int(counts.sum())
    out: dict[str, Any] = {"responses": {name: {"count": int(c), "fraction": c / total if total else 0.0}
                                         for name, c in zip(V.RESPONSE_FLAGS, counts) if c}}
    ranges = {}
    for name in _RANGED:
        if name in ds:
            v = read_values(ds[name], path)
            v = v[np.isfinite(v)]
            if v.size:
                attrs = ds[name].attrs
                ranges[name] = {"min": float(v.min()), "max": float(v.max()), "points": int(v.size),
                                "units": str(attrs.get("dimensionless_unit", attrs.get("units", "")))}
    out["nonlinear_ranges"] = ranges
    if "nonlinear_summary" in ds.attrs:
        out["nonlinear_summary"] = str(ds.attrs["nonlinear_summary"])
    return out


def regime_counts(ds, path: str | Path, *, block_bytes: int = 2**22, name: str = "regime",
                  flag_values=FLAG_VALUES) -> np.ndarray:
    """Points of each regime code (index = code), read in bounded blocks; or of the
    codes of another label variable ``name`` (``stability``) with its ``flag_values``.

    ``InputError("file", ...)`` for codes outside ``flag_values`` or a block that
    cannot be read (a corrupt chunk).
    """
    codes = np.asarray(flag_values, dtype=np.int64)
    counts = np.zeros(int(codes.max()) + 1, dtype=np.int64)
    reg = ds[name]
    if reg.ndim == 0:  # a one-point design
        reg = reg.expand_dims("point")
    lead = reg.dims[0]
    row = int(np.prod(reg.shape[1:], dtype=np.int64)) or 1
    step = max(1, block_bytes // row)  # bounded memory whatever the file size
    for start in range(0, reg.shape[0], step):
        block = read_values(reg.isel({lead: slice(start, start + step)}), path).ravel()
        if block.size and (block.min() < 0 or block.max() >= counts.size):  # codes are 0..n-1
            bad = block[(block < 0) | (block >= counts.size)][0]
            raise InputError(
                "file",
                f"{str(path)!r}: {name!r} holds code {int(bad)}, outside its flag_values "
                f"{', '.join(map(str, codes))}",
            )
        counts += np.bincount(block.astype(np.int64), minlength=counts.size)
    return counts


def value_range(ds, name: str, path: str | Path, *, block_bytes: int = 2**24) -> tuple[float | None, float | None]:
    """The least and greatest finite value of variable ``name`` (None, None: none), read
    in bounded blocks along its leading dimension (a file of any size)."""
    var = ds[name]
    if var.ndim == 0:
        blocks = [read_values(var, path).reshape(1)]
    else:
        row = int(np.prod(var.shape[1:], dtype=np.int64)) * var.dtype.itemsize or 1
        step = max(1, block_bytes // row)
        lead = var.dims[0]
        blocks = (read_values(var.isel({lead: slice(i, i + step)}), path) for i in range(0, var.shape[0], step))
    low = high = None
    for block in blocks:
        finite = block[np.isfinite(block)]
        if finite.size:
            low = float(finite.min()) if low is None else min(low, float(finite.min()))
            high = float(finite.max()) if high is None else max(high, float(finite.max()))
    return low, high


def check_codes(values, name: str, flag_values, path: str | Path | None = None) -> None:
    """``InputError("file", ...)`` if the labels ``values`` (NaN gaps aside) hold a code
    outside ``flag_values`` (``plot`` checks the slice it draws, ``export`` each block)."""
    values = np.asarray(values)
    codes = np.unique(values[np.isfinite(values)] if values.dtype.kind == "f" else values)
    bad = np.setdiff1d(codes, flag_values)
    if bad.size:
        where = f"{str(path)!r}: " if path is not None else ""
        raise InputError("file", f"{where}{name!r} holds code {int(bad[0])}, outside its flag_values "
                                 f"{', '.join(str(int(v)) for v in np.atleast_1d(flag_values))}")


def read_values(da, path: str | Path) -> np.ndarray:
    """``da.values``, or ``InputError("file", ...)`` if the file cannot deliver them."""
    try:
        return np.asarray(da.values)
    except (RuntimeError, OSError) as exc:  # netCDF4/HDF5: a corrupt chunk, a truncated file
        raise InputError(
            "file", f"cannot read {da.name!r} from {str(path)!r}: {exc} (a corrupt or truncated file?)"
        ) from None


# ------------------------------------------------------------ one simulation's series
#: units of the ``time`` coordinate: seconds since the run's start (see :func:`series_dataset`)
TIME_UNITS = FILES.TIME_UNITS
#: The float series of a run: (units, long_name), the vocabulary's (the 2-DOF model adds the last two).
SERIES_ATTRS: dict[str, tuple[str, str]] = FILES.SERIES
#: The result's attribute holding each series (the others are named alike).
_SERIES_FIELDS = {"vertical_displacement": "vertical"}


def check_netcdf_target(path: str | Path, overwrite: bool, inputs=()) -> Path:
    """The output path of a NetCDF file, or InputError("output", ...): call before any
    computation.  The checks of every output (:func:`sprag_atlas.outputs.check_target`:
    first, so that an input given as the output is named as such), then a NetCDF
    suffix (:func:`sprag_atlas.outputs.check_netcdf_name`, which names ``export`` as the
    way to CSV)."""
    return check_netcdf_name(check_target(path, overwrite, inputs=inputs))


def _attr_values(attrs: Mapping[str, Any]) -> dict[str, Any]:
    """Attributes NetCDF can hold: None dropped, bools as 0/1, numpy scalars as Python's."""
    out = {}
    for k, v in attrs.items():
        if v is None:
            continue
        if isinstance(v, (bool, np.bool_)):
            v = int(v)
        if isinstance(v, (np.floating, np.integer)):
            v = v.item()
        out[k] = v
    return out


def _time_coordinate(values):
    """CF (Sec. 4.4) wants a time coordinate's units as "<unit> since <reference>" and no
    _FillValue on a coordinate; the run has no calendar date, so the reference is the
    Unix epoch standing for the run's start (tools that decode CF times, xarray
    included, show it as 1970-01-01T00:00:00 plus the elapsed time)."""
    import xarray as xr

    time = xr.Variable(("time",), values, {
        "units": TIME_UNITS, "calendar": "proleptic_gregorian", "standard_name": "time",
        "long_name": "time since the start of the run", "axis": "T",
        "comment": "elapsed time t in seconds; the reference date is nominal and stands for t = 0",
    })
    time.encoding["_FillValue"] = None
    return time


def _series_variables(result) -> dict:
    """The data variables of a run's result (a :class:`~sprag_atlas.simulate.integrate.SimulationResult`)."""
    import xarray as xr

    variables = {}
    for name, (units, long_name) in SERIES_ATTRS.items():
        values = getattr(result, _SERIES_FIELDS.get(name, name))
        if values is not None:
            variables[name] = xr.Variable(("time",), np.asarray(values, float),
                                          {"units": units, "long_name": long_name})
    schema = FILES.SERIES_KIND.variables  # (the time series' file schema)
    variables["sticking"] = xr.Variable(("time",), result.sticking.astype(np.int8), schema["sticking"].cf_attrs)
    for end, column in (("start", 0), ("end", 1)):
        variables[f"stick_{end}"] = xr.Variable(("stick_interval",), result.stick_intervals[:, column],
                                                schema[f"stick_{end}"].cf_attrs)
    variables["section_time"] = xr.Variable(("section_crossing",), result.section_times,
                                            schema["section_time"].cf_attrs)
    return variables


def _series_attrs(result, history: str | None) -> dict[str, Any]:
    """The global attributes of a run: the point, the realisation, the integration, the cycle."""
    from .. import __version__

    real, lam = result.realisation, result.linear_eigenvalues
    attrs = {
        "Conventions": CONVENTIONS,
        "title": f"sprag-atlas {real.model} simulation at mu0 = {real.mu0:g}, beta = {real.beta:g}, "
        f"eps = {real.eps:g}, sigma = {real.sigma:g}" + (f", gamma = {real.gamma:g}" if real.gamma else ""),
        "source": f"sprag-atlas {__version__}",
        "history": history if history is not None else history_line(),
        "model": real.model, "mu0": real.mu0, "beta": real.beta, "eps": real.eps,
        "theta_deg": real.theta_deg, "sigma": real.sigma, "gamma": real.gamma,
        "method": result.method, "rtol": result.rtol, "atol": np.asarray(result.atol, float),
        "perturbation": result.perturbation, "status": result.status, "status_message": result.message,
        "stop_time": result.stop_time, "rhs_evaluations": result.rhs_evaluations, "cpu_time": result.cpu_time,
        "linear_growth_rate": float(lam[0].real) if lam.size else np.nan,
        "linear_frequency": float(abs(lam[0].imag)) if lam.size else np.nan,
        "stick_fraction_total": result.stick_fraction_total,
    }
    attrs.update(real.to_attrs())
    if result.limit_cycle is not None:
        attrs.update(result.limit_cycle.to_attrs())
    if result.settling is not None:  # a run until it settles (simulate/settle.py)
        attrs.update(result.settling.to_attrs())
    return attrs


def series_dataset(result, *, scene_text: str | None = None, history: str | None = None):
    """A run's result (:class:`~sprag_atlas.simulate.integrate.SimulationResult`) as an
    :class:`xarray.Dataset` in the time-series schema (module docstring)."""
    import xarray as xr

    attrs = _series_attrs(result, history)
    if scene_text:
        attrs["scene"] = scene_text
    return xr.Dataset(_series_variables(result), coords={"time": _time_coordinate(result.time)},
                      attrs=_attr_values(attrs))


def write_series(result, path: str | Path, *, overwrite: bool = False,
                 scene_text: str | None = None, history: str | None = None) -> Path:
    """Write a run's ``result`` to ``path`` atomically (:func:`sprag_atlas.outputs.atomic_output`)."""
    target = check_netcdf_target(path, overwrite)
    ds = series_dataset(result, scene_text=scene_text, history=history)
    encoding = {name: {"zlib": True, "complevel": 4} for name in ds.data_vars}
    with atomic_output(target, overwrite) as tmp:
        ds.to_netcdf(tmp, format="NETCDF4", engine="netcdf4", encoding=encoding)
    return target




def open_series(path: str | Path):
    """Open a simulation file written by :func:`write_series` (loaded into memory);
    ``time`` stays in seconds from the run's start (not decoded to dates).  Refused with
    one line (``InputError("file", ...)``) as :func:`open_atlas` refuses, for a file that
    is not a simulation's (an atlas, say), and for one that breaks the time series'
    schema (:func:`.validate.check_file`)."""
    from .validate import open_netcdf

    with open_netcdf(path, "a simulation file", decode_times=False) as ds:
        if not is_simulation(ds):
            raise InputError("file", f"{str(path)!r} is not a simulation file of 'sprag-atlas simulate' "
                             "(no time series); open other files with xarray.open_dataset")
        check_atlas(ds, path, ("series",))
        return ds.load()
