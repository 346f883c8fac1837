"""A read-only view of a plain NetCDF file through netCDF4 alone, for ``info`` and ``plot``.

``xarray`` (with pandas, and dask where installed) takes 0.5-0.8 s of CPU to import:
more than ``sprag-atlas info`` may take in all.  The files ``info`` and ``plot`` read
most (``plot`` draws a variable as :mod:`sprag_atlas.plot.labelled`'s array), atlases,
need none of xarray's decoding: numbers, CF flags, a ``_FillValue`` of NaN and
``coordinates`` attributes.  :func:`open_plain` opens such a file as a
:class:`PlainDataset`, which answers exactly what :mod:`.validate` and ``info`` ask
of an ``xarray.Dataset`` (``attrs``, ``variables``, ``dims``, ``sizes``, ``coords``,
``data_vars``, ``encoding["source"]``; a variable's ``dims``, ``shape``, ``dtype``,
``attrs``, ``values``, ``isel`` of slices) with the values, names, orders and attributes xarray gives
(``tests/test_store_plain.py`` compares the two on every kind of file).  A file
that needs more (a CF time, or units xarray may read as a time difference -- a design's
``time_scale`` in seconds --, scale factors, a fill value that is not NaN, text or char
arrays, groups) is not opened: :func:`open_plain` returns None and the reader uses xarray.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

#: variable attributes xarray decodes (or hides): a file holding one is read with xarray
_DECODED = frozenset({"scale_factor", "add_offset", "missing_value", "calendar", "_Unsigned", "_Encoding",
                      "dtype", "bounds", "grid_mapping", "cell_measures", "formula_terms", "ancillary_variables"})
#: units xarray reads as a time or a time difference (a variable with one: xarray)
_TIME_UNITS = frozenset({"days", "day", "d", "hours", "hour", "hr", "h", "minutes", "minute", "min", "seconds",
                         "second", "sec", "s", "milliseconds", "millisecond", "msec", "ms", "microseconds",
                         "microsecond", "usec", "us", "nanoseconds", "nanosecond", "nsec", "ns"})


class Shaped:
    """``ndim`` and ``size`` of anything with ``dims`` and ``shape``, as xarray's: a plain
    file's variable, and what plot draws from it (:class:`sprag_atlas.plot.labelled.LabelledArray`)."""

    @property
    def ndim(self) -> int:
        return len(self.dims)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))


class PlainVariable(Shaped):
    """One variable (or a slice of it along its leading dimension), read on ``values``."""

    def __init__(self, name: str, var, dims: tuple[str, ...], shape: tuple[int, ...], attrs: dict[str, Any],
                 index: tuple = ()):
        self.name, self._var, self.dims, self.shape, self.attrs, self._index = name, var, dims, shape, attrs, index
        self.dtype = np.dtype(var.dtype)

    @property
    def values(self) -> np.ndarray:
        """The stored values (no masking: a plain file's fill value is NaN, read as NaN)."""
        if self.size == 0:  # (netCDF4 cannot index an empty variable by slices)
            return np.zeros(self.shape, dtype=self.dtype)
        data = np.asarray(self._var[self._index] if self._index else self._var[...])
        return data.reshape(self.shape)

    def isel(self, indexers: dict[str, slice]) -> PlainVariable:
        """The slice ``{dims[0]: slice(start, stop)}`` (a step of 1), as xarray's ``isel``."""
        (dim, sl), = indexers.items()
        if dim != self.dims[0] or self._index or not isinstance(sl, slice) or sl.step not in (None, 1):
            raise NotImplementedError("a plain variable slices its leading dimension once")
        start, stop, _ = sl.indices(self.shape[0])
        stop = max(start, stop)
        return PlainVariable(self.name, self._var, self.dims, (stop - start, *self.shape[1:]), self.attrs,
                             (slice(start, stop),))

    def expand_dims(self, dim: str) -> PlainVariable:
        """A scalar as one value along ``dim`` (a one-point design's labels)."""
        if self.ndim:
            raise NotImplementedError("only a scalar gains a dimension here")
        return _Expanded(self.name, self._var, (dim,), (1,), self.attrs)


class _Expanded(PlainVariable):
    @property
    def values(self) -> np.ndarray:
        return np.asarray(self._var[...]).reshape(1)

    def isel(self, indexers: dict[str, slice]) -> PlainVariable:
        (_, sl), = indexers.items()
        return self if sl.indices(1)[0] == 0 else _Expanded(self.name, self._var, self.dims, (0,), self.attrs)


class PlainDataset:
    """The file's variables in xarray's order (data variables, then coordinates), its
    dimensions in the order xarray finds them, the coordinates xarray makes (a
    dimension's own variable, the names of ``coordinates`` attributes)."""

    def __init__(self, nc, variables: dict[str, PlainVariable], coord_names: set[str]):
        self._nc = nc
        self.attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
        #: the absolute path, as xarray's ``encoding["source"]``
        self.encoding = {"source": os.path.abspath(os.path.expanduser(nc.filepath()))}
        data = {n: v for n, v in variables.items() if n not in coord_names}
        coords = {n: v for n, v in variables.items() if n in coord_names}
        self.variables = {**data, **coords}
        self.data_vars, self.coords = data, coords
        self.dims: dict[str, int] = {}
        for v in self.variables.values():
            for d, n in zip(v.dims, v.shape):
                self.dims.setdefault(d, n)
        self.sizes = self.dims

    def __getitem__(self, name: str) -> PlainVariable:
        return self.variables[name]

    def __contains__(self, name: object) -> bool:
        return name in self.variables

    def close(self) -> None:
        self._nc.close()

    def __enter__(self) -> PlainDataset:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _plain(var) -> dict[str, Any] | None:
    """The attributes xarray shows of a variable that needs no decoding, else None."""
    attrs = {k: var.getncattr(k) for k in var.ncattrs()}
    kind = np.dtype(var.dtype).kind if isinstance(var.dtype, np.dtype) else "O"
    if kind not in "iuf" or _DECODED & attrs.keys():
        return None
    units = attrs.get("units")
    if isinstance(units, str) and (" since " in units or units.strip().lower() in _TIME_UNITS):
        return None
    if "_FillValue" in attrs:
        fill = np.asarray(attrs.pop("_FillValue"))
        if kind != "f" or fill.size != 1 or not np.isnan(fill).all():
            return None
    return attrs


def open_plain(path: str | Path) -> PlainDataset | None:
    """``path`` as a :class:`PlainDataset`, or None when xarray must read it (see the
    module docstring); raises what ``netCDF4.Dataset`` raises on a file it cannot open."""
    import netCDF4

    nc = netCDF4.Dataset(path)
    try:
        nc.set_auto_maskandscale(False)
        if nc.groups or "coordinates" in nc.ncattrs():
            nc.close()
            return None
        variables, coord_names = {}, set()
        for name, var in nc.variables.items():
            attrs = _plain(var)
            if attrs is None:
                nc.close()
                return None
            coord_names.update(str(attrs.pop("coordinates", "")).split())
            if var.dimensions == (name,):
                coord_names.add(name)
            variables[name] = PlainVariable(name, var, tuple(var.dimensions), tuple(var.shape), attrs)
        return PlainDataset(nc, variables, coord_names & variables.keys())
    except BaseException:
        if nc.isopen():
            nc.close()
        raise
