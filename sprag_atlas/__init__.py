"""sprag-atlas: maps of where friction-driven sprag models squeal, stick-slip or lose steady sliding.

The science is Sec. 2-3 of "The onset of friction-induced vibration and spragging".

Layers, lowest first (a module imports only the rows above its own;
docs/architecture.md says where each thing lives)::

    errors, vocabulary      the words: models, parameters, outputs, the one value check
    models/                 the paper's models (numpy + numba only)
    costs                   what a sweep costs: bytes and time, from its size
    scenes                  the scene format (atlas and simulation kinds) -> validated scenes
    outputs, store/         how files are written; every file schema (atlas, time series, boundaries)
    engine, plan, simulate/ blocks -> executor -> store; the nonlinear layer's physics
    api, runs, design       sweep, design, simulate, boundaries, critical, point
    intervals, export       stable intervals by bisection on the exact verdict; CSV export
    plot/                   maps, figures, gallery
    cli, commands/          the command line: the app and its command modules
"""

#: The package's version: pyproject.toml reads it from here (``[tool.setuptools.dynamic]``),
#: so that no command pays for ``importlib.metadata`` (0.04 s a lookup, measured, in
#: an environment of 200 packages) to name the software in a file it writes.
__version__ = "0.1.0"

__all__ = ["__version__", "sweep", "boundaries", "critical", "point", "Scene", "build_scene", "load_scene",
           "open_simulation", "InputError"]

_LAZY = {
    # (design and simulate are sprag_atlas.api's: the package's modules of those names are others)
    **{name: ("sprag_atlas.api", name) for name in ("sweep", "boundaries", "critical", "point")},
    "Scene": ("sprag_atlas.scenes", "Scene"),
    "build_scene": ("sprag_atlas.scenes", "build_scene"),
    "load_scene": ("sprag_atlas.scenes", "load_scene"),
    "open_simulation": ("sprag_atlas.store", "open_series"),
    "InputError": ("sprag_atlas.errors", "InputError"),
}


def __getattr__(name):
    # Lazy, so that ``import sprag_atlas.models`` does not pull in dask and netCDF4.
    if name in _LAZY:
        from importlib import import_module

        module, attr = _LAZY[name]
        return getattr(import_module(module), attr)
    raise AttributeError(f"module 'sprag_atlas' has no attribute {name!r}")
