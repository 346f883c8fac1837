"""The part of :class:`xarray.DataArray` that :mod:`.maps` uses, over a plain file.

``sprag-atlas plot`` of an atlas spent more than half its time importing xarray,
pandas and dask (xarray imports dask, where installed, at its first Variable: 0.5 s
of CPU before a line is drawn).  An atlas that needs no CF decoding is read through
netCDF4 alone (:mod:`sprag_atlas.store.plain`, as ``info`` reads it), and
:func:`from_plain` gives one of its variables as a :class:`LabelledArray`: its
values (read lazily: only the slice ``--sel`` keeps is read), dimensions, attributes
and the coordinates xarray would attach, in xarray's order.  It answers what the
maps ask of a DataArray -- ``dims``, ``sizes``, ``coords``, ``values``, ``attrs``,
``isel`` (integers, slices, index arrays), ``squeeze``, ``transpose``, ``where``,
``assign_coords``, ``swap_dims``, ``reindex`` and ``drop_isel`` of a dimension
coordinate, ``float()`` of a scalar -- with xarray's results
(``tests/test_plot_labelled.py`` compares the two, and the images drawn from each).
Nothing else of xarray's API is offered.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..store.plain import Shaped


class _Slab:
    """A netCDF4 variable and the index (integers and slices) still to be read of it."""

    def __init__(self, var, index: tuple, shape: tuple[int, ...]):
        self.var, self.index, self.shape = var, index, shape
        self.dtype = np.dtype(var.dtype)

    def read(self) -> np.ndarray:
        if 0 in self.shape:  # (netCDF4 cannot index an empty variable by slices)
            return np.zeros(self.shape, dtype=self.dtype)
        return np.asarray(self.var[self.index] if self.index else self.var[...]).reshape(self.shape)

    def take(self, keys: list) -> _Slab:
        """The slab indexed further by an integer (dropping the axis) or ``slice(None)``
        per remaining axis."""
        index = list(self.index) if self.index else [slice(None)] * len(self.var.shape)
        free = [i for i, k in enumerate(index) if isinstance(k, slice)]
        shape = []
        for pos, key, n in zip(free, keys, self.shape):
            if isinstance(key, slice):
                shape.append(n)
            else:
                index[pos] = range(*index[pos].indices(self.var.shape[pos]))[key]
        return _Slab(self.var, tuple(index), tuple(shape))


def _promoted(dtype: np.dtype) -> np.dtype:
    """The dtype xarray gives a variable that gains missing values (xarray's dtypes.maybe_promote)."""
    if dtype.kind == "f":
        return dtype
    if dtype.kind in "iu":
        return np.dtype(np.float32 if dtype.itemsize <= 2 else np.float64)
    raise NotImplementedError(f"no missing value for {dtype}")


class LabelledArray(Shaped):
    """Values over named dimensions with coordinates and attributes (see the module docstring).

    Parameters
    ----------
    data : array_like or _Slab
        The values, or a slab of a file's variable read on first use of ``values``.
    dims : tuple of str
        One name per dimension of ``data``.
    coords : mapping of str to LabelledArray, optional
        The coordinates, each over a subset of ``dims`` (``()`` for a scalar), in order.
    attrs : dict, optional
    name : str, optional
    """

    def __init__(self, data, dims=(), coords: Mapping[str, LabelledArray] | None = None,
                 attrs: dict | None = None, name: str | None = None):
        self._data = data if isinstance(data, _Slab) else np.asarray(data)
        self.dims = tuple(str(d) for d in dims)
        if len(self.dims) != len(self._data.shape):
            raise ValueError(f"{len(self.dims)} dims for an array of shape {self._data.shape}")
        self.coords: dict[str, LabelledArray] = dict(coords or {})
        self.attrs: dict[str, Any] = dict(attrs or {})
        self.name = name

    # -- what the array is
    @property
    def values(self) -> np.ndarray:
        if isinstance(self._data, _Slab):
            self._data = self._data.read()
        return self._data

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self._data.shape)

    @property
    def dtype(self) -> np.dtype:
        return self._data.dtype

    @property
    def sizes(self) -> dict[str, int]:
        return dict(zip(self.dims, self.shape))

    def __getitem__(self, name: str) -> LabelledArray:
        """The coordinate ``name`` (its attributes are the array's own: setting one sets it here)."""
        return self.coords[name]

    def __float__(self) -> float:
        return float(self.values)

    def __gt__(self, other) -> np.ndarray:
        return self.values > other

    def _replace(self, data, dims, coords) -> LabelledArray:
        return LabelledArray(data, dims, coords, self.attrs, self.name)

    # -- selections
    def isel(self, indexers: Mapping[str, Any]) -> LabelledArray:
        """Positions along dimensions: an integer drops the dimension (its coordinates
        become scalars), a slice or an array of indices keeps it."""
        for dim in indexers:
            if dim not in self.dims:
                raise ValueError(f"{dim!r} is not a dimension of {self.dims}")
        keys = [indexers.get(d, slice(None)) for d in self.dims]
        keys = [k if isinstance(k, slice) else (np.asarray(k) if np.ndim(k) else int(k)) for k in keys]
        dims = tuple(d for d, k in zip(self.dims, keys) if not isinstance(k, int))
        coords = {n: c.isel({d: indexers[d] for d in c.dims if d in indexers}) for n, c in self.coords.items()}
        return self._replace(self._take(keys), dims, coords)

    def _take(self, keys: list):
        whole = slice(None)
        if isinstance(self._data, _Slab) and all(isinstance(k, int) or (isinstance(k, slice) and k == whole)
                                                 for k in keys):
            return self._data.take(keys)
        data = self.values
        for axis in reversed(range(len(keys))):  # one axis at a time: orthogonal, as xarray indexes
            key = keys[axis]
            data = data[(slice(None),) * axis + (key,)]
        return data

    def squeeze(self, drop: bool = False) -> LabelledArray:
        """Every dimension of length 1 dropped, its coordinates kept as scalars."""
        if drop:
            raise NotImplementedError("squeeze(drop=True)")
        return self.isel({d: 0 for d, n in zip(self.dims, self.shape) if n == 1})

    def transpose(self, *dims: str) -> LabelledArray:
        if sorted(dims) != sorted(self.dims):
            raise ValueError(f"transpose({', '.join(dims)}) of an array over {self.dims}")
        order = [self.dims.index(d) for d in dims]
        return self._replace(np.transpose(self.values, order), dims, self.coords)

    def drop_isel(self, indexers: Mapping[str, Any]) -> LabelledArray:
        """The array without the positions ``indexers`` names along each dimension."""
        keep = {d: np.setdiff1d(np.arange(self.sizes[d]), np.asarray(i, dtype=int)) for d, i in indexers.items()}
        return self.isel(keep)

    def where(self, cond) -> LabelledArray:
        """NaN where ``cond`` is false (an integer array becomes floating, as in xarray)."""
        cond = cond.values if isinstance(cond, LabelledArray) else np.asarray(cond)
        dtype = _promoted(self.dtype)
        return self._replace(np.where(cond, self.values.astype(dtype, copy=False), dtype.type(np.nan)),
                             self.dims, self.coords)

    # -- coordinates
    def assign_coords(self, coords: Mapping[str, LabelledArray]) -> LabelledArray:
        """The array with these coordinates added (or replaced, in place of the old)."""
        for n, c in coords.items():
            if not set(c.dims) <= set(self.dims):
                raise ValueError(f"coordinate {n!r} over {c.dims} on an array over {self.dims}")
        new = {**self.coords, **{n: LabelledArray(c.values, c.dims, attrs=c.attrs, name=n) for n, c in coords.items()}}
        return self._replace(self._data, self.dims, new)

    def swap_dims(self, dims: Mapping[str, str]) -> LabelledArray:
        """Dimension ``old`` renamed ``new``, for ``new`` a coordinate along ``old``."""
        for old, new in dims.items():
            if old not in self.dims or self.coords.get(new) is None or self.coords[new].dims != (old,):
                raise ValueError(f"swap_dims({old!r}: {new!r})")
        rename = lambda ds: tuple(dims.get(d, d) for d in ds)  # noqa: E731
        coords = {n: LabelledArray(c._data, rename(c.dims), attrs=c.attrs, name=n) for n, c in self.coords.items()}
        return self._replace(self._data, rename(self.dims), coords)

    def reindex(self, indexers: Mapping[str, np.ndarray]) -> LabelledArray:
        """The array at the dimension coordinate's values ``indexers`` gives: NaN (in a
        promoted dtype) at a value the coordinate does not hold; the new coordinate keeps
        the old one's attributes; the dimension coordinates come first, as in xarray."""
        (dim, wanted), = indexers.items()
        wanted = np.asarray(wanted)
        old = np.asarray(self.coords[dim].values)
        where = {v: i for i, v in enumerate(old.tolist())}
        pos = np.array([where.get(v, -1) for v in wanted.tolist()], dtype=np.intp)
        missing = pos < 0

        def along(arr: LabelledArray) -> LabelledArray:
            if dim not in arr.dims:
                return arr
            axis = arr.dims.index(dim)
            data = np.take(arr.values, np.where(missing, 0, pos), axis=axis)
            if missing.any():
                data = data.astype(_promoted(arr.dtype))
                shape = [1] * data.ndim
                shape[axis] = missing.size
                data = np.where(missing.reshape(shape), np.nan, data)
            return LabelledArray(data, arr.dims, attrs=arr.attrs, name=arr.name)

        coords = {n: (LabelledArray(wanted, (dim,), attrs=c.attrs, name=dim) if n == dim else along(c))
                  for n, c in self.coords.items()}
        index = [n for n, c in coords.items() if c.dims == (n,)]  # xarray puts the indexes first
        coords = {n: coords[n] for n in index + [n for n in coords if n not in index]}
        out = along(self)
        return LabelledArray(out.values, self.dims, coords, self.attrs, self.name)


def from_plain(ds, name: str) -> LabelledArray:
    """Variable ``name`` of a :class:`sprag_atlas.store.plain.PlainDataset` with the
    coordinates xarray's ``ds[name]`` has: those whose dimensions are among the
    variable's, in the file's order (xarray's ``Dataset._construct_dataarray``)."""
    var = ds[name]

    def labelled(v, n) -> LabelledArray:
        return LabelledArray(_Slab(v._var, v._index, v.shape), v.dims, attrs=v.attrs, name=n)

    coords = {n: labelled(v, n) for n, v in ds.variables.items()
              if n in ds.coords and set(v.dims) <= set(var.dims)}
    return LabelledArray(_Slab(var._var, var._index, var.shape), var.dims, coords, var.attrs, name)
