"""The Python API: one function for each kind of run, each returning an :class:`xarray.Dataset`
(or writing it, with ``output=``) in the file schema the command of that name writes.

=============  =======================================================================
function       what it computes
=============  =======================================================================
``sweep``      the atlas of a scene: regimes, verdicts, eigenvalues over a grid
``design``     the atlas of a design in physical units (outputs in 1/s, Hz, N, s, m)
``simulate``   one nonlinear run (Eq. 5 or Eqs. 24-25) until it settles: a time series
``boundaries`` every boundary of a 2-D slice of a scene or design, to a tolerance
``critical``   the values of one axis at which the regime changes, to a tolerance
``point``      one point's regime, eigenvalues and N/L (a dict)
=============  =======================================================================

Every function takes a scene -- a TOML file, a table, or a scene object of
:mod:`sprag_atlas.scenes` -- and parameters by name on top of it (each in the axis
syntax: a number fixes it, a list or a range sweeps it).  The parameters, options,
units and defaults are those of :mod:`sprag_atlas.vocabulary`; each function's
docstring lists them from there.  Bad input raises
:class:`~sprag_atlas.errors.InputError` naming the parameter, before anything runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from . import vocabulary as V
from .errors import InputError

__all__ = ["sweep", "design", "simulate", "boundaries", "critical", "point"]

_EXE = V.EXECUTION
_TRACE = V.TRACE


def _parameters_doc(names, extra: str = "") -> str:
    """numpydoc entries for parameters ``names``, from the vocabulary (units in brackets)."""
    lines = []
    for n in names:
        p = V.ALL_PARAMETERS[n]
        default = f" Default {p.default:g}." if p.default is not None else ""
        lines += [f"{n} : float, sequence or str, optional",
                  f"    {p.long_name[0].upper() + p.long_name[1:]} [{p.units}]: a number, a list or a range "
                  f"(the axis syntax).{default}{extra}"]
    return "\n".join(lines)


def _options_doc(registry, names) -> str:
    """numpydoc entries for options ``names`` of ``registry``, from the vocabulary."""
    lines = []
    for n in names:
        o = registry[n]
        units = o.units or ("name" if o.choices else "text" if o.text else "count" if o.integer else "1")
        help = o.help.replace(f" [{o.units}]", "") if o.units else o.help
        default = f" Default: {o.default_text}." if o.default_text else (
            f" Default {o.default!r}." if o.default is not None else "")
        kind = "str" if o.choices or o.text else "int" if o.integer else "float"
        lines += [f"{n} : {kind}, optional", f"    {help} [{units}].{default}"]
    return "\n".join(lines)


def _documented(*entries: str):
    """Add the generated entries (each parameter's or option's units and default, from
    the vocabulary) to a function's docstring as its ``Other Parameters`` (before its
    Examples): the source's docstring names them, ``help()`` shows each."""
    def decorate(fn):
        doc = fn.__doc__.rstrip()
        section = "\n\n    Other Parameters\n    ----------------\n    " + _indent("\n".join(entries)) + "\n"
        head, sep, tail = doc.partition("\n    Examples\n")
        fn.__doc__ = head.rstrip() + section + (sep + tail if sep else "")
        return fn
    return decorate


def _indent(text: str) -> str:
    return "\n    ".join(text.splitlines())


_RUN_DOC = _options_doc(_EXE, ("workers", "scheduler", "scheduler_timeout", "chunk_points", "dtype",
                                "compression", "max_points"))


def _scene(scene, kind: str, overrides: dict, max_points, ends_only=()):
    """The scene of ``kind`` ("atlas" or "design") from what was given (the axes
    ``ends_only`` built as their ends: :func:`sprag_atlas.scenes.build_scene`)."""
    from .scenes import DesignScene, Scene, build_design, build_scene

    if isinstance(scene, Scene) and not overrides and (kind == "design") == isinstance(scene, DesignScene):
        return scene
    build = build_design if kind == "design" else build_scene
    return build(scene, max_points=max_points, ends_only=tuple(ends_only), **overrides)


def _given(overrides: dict, **named) -> dict:
    """The scene's overrides: the parameters, and the named keywords that were given."""
    return {**overrides, **{k: v for k, v in named.items() if v is not None}}


def sweep_to_file(scene, output: str | Path, *, overwrite: bool = False, workers: int = _EXE["workers"].default,
                  chunk_points: int | None = None, scheduler: str | None = None,
                  scheduler_timeout: float = _EXE["scheduler_timeout"].default, progress: bool = True,
                  compression: str = _EXE["compression"].default, complevel: int | None = None,
                  dtype: str = _EXE["dtype"].default, history: str | None = None) -> Path:
    """Sweep the scene ``scene`` (an atlas or a design: a built Scene) into the NetCDF file
    ``output``, atomically; returns its path.

    Every option is checked (and the target is refused if it exists and not
    ``overwrite``) before any computation; a scheduler is connected before the file
    is created, and nothing is left behind when the sweep fails.  The engine
    (:func:`sprag_atlas.engine.run`) writes into the store given it, here a
    :class:`~sprag_atlas.store.AtlasWriter`; ``scheduler_timeout`` [s] bounds every
    wait on a scheduler.
    """
    import numpy as np

    from .engine import blocks_for, check_run_options, check_scene, run
    from .executors import connect
    from .store import AtlasWriter, check_compression, check_dtype, check_netcdf_target

    check_run_options(workers, chunk_points, scheduler, scheduler_timeout)
    check_scene(scene)
    check_compression(compression, complevel)
    dt = np.dtype(check_dtype(dtype)).name
    path = check_netcdf_target(output, overwrite)
    block = blocks_for(scene, chunk_points, workers)
    with connect(scheduler, scheduler_timeout) as client:  # fails before any file
        with AtlasWriter(path, scene, chunk_shape=block, overwrite=overwrite, compression=compression,
                         complevel=complevel, dtype=dt, history=history) as writer:
            run(scene, writer, block=block, dtype=dt, workers=int(workers), scheduler=client,
                scheduler_timeout=scheduler_timeout, progress=progress)
    return path


def sweep_scene(scene, *, workers: int = _EXE["workers"].default, chunk_points: int | None = None,
                scheduler: str | None = None, scheduler_timeout: float = _EXE["scheduler_timeout"].default,
                progress: bool = False, dtype: str = _EXE["dtype"].default, history: str | None = None,
                compression: str | None = None):
    """Sweep the scene ``scene`` (a built Scene) in memory and return its atlas as an
    :class:`xarray.Dataset` (the file's schema): the engine writes into a
    :class:`~sprag_atlas.store.MemoryStore`.  ``compression`` is a file's: not used."""
    import numpy as np

    from .engine import blocks_for, check_run_options, check_scene, run
    from .store import MemoryStore, check_dtype

    check_run_options(workers, chunk_points, scheduler, scheduler_timeout)
    check_scene(scene)
    dt = np.dtype(check_dtype(dtype)).name
    store = MemoryStore(scene, dtype=dt, history=history)
    run(scene, store, block=blocks_for(scene, chunk_points, workers), dtype=dt, workers=int(workers),
        scheduler=scheduler, scheduler_timeout=scheduler_timeout, progress=progress)
    return store.dataset()


def _sweep(scene, output, overwrite, progress, history, what: str, **run) -> Any:
    """Sweep ``scene`` (an atlas or a design) in memory, or into ``output``."""
    from .store import history_line, open_atlas

    history = history or history_line(f"sprag_atlas.{what}() (Python API), scene {scene.name!r}")
    if output is not None:
        sweep_to_file(scene, output, overwrite=overwrite, progress=progress, history=history, **run)
        return open_atlas(output)
    return sweep_scene(scene, progress=progress, history=history, **run)


@_documented(_RUN_DOC, _parameters_doc(V.PARAMETERS))
def sweep(scene=None, *, output: str | Path | None = None, overwrite: bool = False, progress: bool = False,
          workers: int = _EXE["workers"].default, scheduler: str | None = None,
          scheduler_timeout: float = _EXE["scheduler_timeout"].default, chunk_points: int | None = None,
          dtype: str = _EXE["dtype"].default, compression: str = _EXE["compression"].default,
          max_points: int | None = V.DEFAULT_MAX_POINTS, history: str | None = None, model: str | None = None,
          outputs=None, nonlinear=None, **overrides):
    """Sweep a scene and return its atlas (regime, verdict, growth rate, ... over the grid).

    Parameters
    ----------
    scene : str, Path, mapping or Scene, optional
        The scene [TOML file, table or Scene]: a file of ``sweeps/``, or a
        :class:`~sprag_atlas.scenes.Scene`.
    output : str or Path, optional
        The NetCDF file to write [path] (block by block, atomically); the result is
        then the file, opened lazily.  Without it the atlas is computed in memory.
    overwrite : bool
        Replace an existing ``output`` [flag].
    progress : bool
        A progress bar on stderr, on a terminal [flag].
    workers, scheduler, scheduler_timeout, chunk_points, dtype, compression, max_points : optional
        How the run runs [threads, address, s, points, dtype name, filter name, points]:
        local threads or a dask.distributed scheduler, blocks, the file's floats and
        compression, the largest grid (each under Other Parameters).
    history : str, optional
        The file's ``history`` line [text] (default: this call).
    model : str, optional
        The model [name]: ``static``, ``1d`` or ``2d`` (default: the scene's, else ``1d``).
    outputs : str or sequence of str, optional
        What to compute [output names] (:data:`sprag_atlas.vocabulary.OUTPUTS`; default:
        the scene's).
    nonlinear : mapping, optional
        Options of the nonlinear outputs' runs [table] (:data:`sprag_atlas.vocabulary.NONLINEAR`).
    **overrides : float, sequence or str
        The scene's parameters by name [each in its own units], in the axis syntax (a
        number fixes one, a list or a range sweeps it; each under Other Parameters).

    Returns
    -------
    xarray.Dataset
        One variable an output array (``regime`` and ``stability`` int8 flags;
        ``growth_rate`` [1/tau], ``frequency`` [rad/tau], ...; tau = t sqrt(k2/m)), one
        dimension a swept parameter.

    Examples
    --------
    >>> ds = sweep(model="1d", eps="-3:1:81", sigma="log:0.01:10:61", beta=-1.0)  # doctest: +SKIP
    """
    sc = _scene(scene, "atlas", _given(overrides, model=model, outputs=outputs, nonlinear=nonlinear), max_points)
    return _sweep(sc, output, overwrite, progress, history, "sweep", workers=workers, scheduler=scheduler,
                  scheduler_timeout=scheduler_timeout, chunk_points=chunk_points, dtype=dtype,
                  compression=compression)


@_documented(_RUN_DOC, _parameters_doc(n for n in V.PHYSICAL if n != "V"))
def design(scene=None, *, output: str | Path | None = None, overwrite: bool = False, progress: bool = False,
           workers: int = _EXE["workers"].default, scheduler: str | None = None,
           scheduler_timeout: float = _EXE["scheduler_timeout"].default, chunk_points: int | None = None,
           dtype: str = _EXE["dtype"].default, compression: str = _EXE["compression"].default,
           max_points: int | None = V.DEFAULT_MAX_POINTS, history: str | None = None, model: str | None = None,
           outputs=None, nonlinear=None, **overrides):
    """Sweep a design given in physical units and return its atlas in SI units.

    A design is an atlas in physical coordinates: each point is mapped to the atlas's
    (theta, mu0, sigma = k2/k, beta = C_mu L/sqrt(m k2), gamma = kc/k) by the paper's
    definitions (Eqs. 12, 14, 33, 34) and evaluated by the same exact criteria, block by
    block as any sweep; time runs in seconds through tau = t sqrt(k2/m).

    Parameters
    ----------
    scene : str, Path, mapping or DesignScene, optional
        The design [TOML file, table or DesignScene]: a file of ``kind = "design"``
        (``sweeps/design_pad.toml``), or a :class:`~sprag_atlas.scenes.DesignScene`.
    output : str or Path, optional
        The NetCDF file to write [path] (block by block, atomically); the result is
        then the file.
    overwrite : bool
        Replace an existing ``output`` [flag].
    progress : bool
        A progress bar on stderr, on a terminal [flag].
    workers, scheduler, scheduler_timeout, chunk_points, dtype, compression, max_points : optional
        How the run runs [threads, address, s, points, dtype name, filter name, points]:
        local threads or a dask.distributed scheduler, blocks, the file's floats and
        compression, the largest grid (each under Other Parameters).
    history : str, optional
        The file's ``history`` line [text] (default: this call).
    model : str, optional
        The model [name]: ``1d`` or ``2d`` (default: the file's, else ``1d``).
    outputs : str or sequence of str, optional
        The atlas's outputs [output names] (``stability``, ``damping_ratio``,
        ``eigenvalues``, ...; default: the file's, else the atlas's defaults).
    **overrides : float, sequence or str
        The design's physical parameters by name [each in its own units: kg, N m-1, N,
        degree, s m-1], in the axis syntax (each under Other Parameters).

    Returns
    -------
    xarray.Dataset
        One dimension a swept physical parameter; the outputs in SI units
        (:mod:`sprag_atlas.vocabulary.designs`): ``growth_rate_per_s`` [s-1],
        ``frequency_hz`` [Hz], ``normal_force`` [N], every mode's ``eig_real_per_s``
        [s-1], ``eig_imag_hz`` [Hz] and ``eig_damping_ratio``, ``regime``, ``stability``,
        ``damping_ratio``, ``ill_conditioned``; the nonlinear outputs in s and m; the
        points' atlas coordinates (eps, sigma, beta, gamma, time_scale [s]).

    Examples
    --------
    >>> ds = design("sweeps/design_pad.toml", outputs="stability,eigenvalues")  # doctest: +SKIP
    """
    sc = _scene(scene, "design", _given(overrides, model=model, outputs=outputs, nonlinear=nonlinear), max_points)
    return _sweep(sc, output, overwrite, progress, history, "design", workers=workers, scheduler=scheduler,
                  scheduler_timeout=scheduler_timeout, chunk_points=chunk_points, dtype=dtype,
                  compression=compression)


def _split_run(kwargs: dict) -> tuple[dict, dict, dict]:
    """Keyword arguments of :func:`simulate` as the scene's point, [law] and [simulate] values."""
    point, law, run = {}, {}, {}
    for key, value in kwargs.items():
        if value is None:
            continue
        target = point if key in V.PARAMETERS else law if key in V.LAW else run if key in V.SIMULATE else None
        if target is None:
            allowed = [*V.PARAMETERS, *V.LAW, *V.SIMULATE]
            raise InputError(key, f"unknown parameter or option; allowed: {', '.join(allowed)}")
        target[key] = value
    return point, law, run


@_documented(_parameters_doc(V.PARAMETERS), _options_doc(V.LAW, V.LAW), _options_doc(V.SIMULATE, V.SIMULATE))
def simulate(scene=None, *, output: str | Path | None = None, overwrite: bool = False, settle: bool = True,
             model: str | None = None, progress=None, history: str | None = None, **values):
    """Integrate the nonlinear model at one point and return the time series.

    The atlas point is realised as a dimensional system with the friction law of Eq. 53
    (mu(V) = mu0, its slope giving beta; :mod:`sprag_atlas.simulate.realise`) and run from
    a small perturbation of steady sliding (Eq. 5, or Eqs. 24-25 for ``2d``), until the
    motion settles (``settle``; ``t_end`` the maximum) or for exactly ``t_end``.

    Parameters
    ----------
    scene : str, Path or SimulationScene, optional
        The run's scene [TOML file or SimulationScene] (``kind = "simulation"``, e.g.
        ``sweeps/fig15.toml``), or a design (then ``V`` [m s-1] too, and ``t_end`` and
        ``output_step`` in seconds [s], as the design is in physical units; an atlas
        point's are in tau).
    output : str or Path, optional
        The NetCDF file to write [path] (atomically).
    overwrite : bool
        Replace an existing ``output`` [flag].
    settle : bool
        Run until the motion settles [flag] (steady sliding, a limit cycle, contact lost).
    model : str, optional
        The model [name]: ``1d`` or ``2d``.
    progress : callable, optional
        Called as ``progress(t)`` as the run goes [t in tau].
    history : str, optional
        The file's ``history`` line [text].
    **values : float or str
        The atlas point's parameters, and the options of the scene's [law] and
        [simulate] tables, by name [each in its own units] (each under Other Parameters).

    Returns
    -------
    xarray.Dataset
        ``displacement`` [m], ``velocity`` [m s-1], ``friction_coefficient``,
        ``normal_force_ratio`` over ``time`` [s]; the realisation, the run's status and
        the limit cycle (``period`` [s], ``amplitude`` [m]) as attributes.
    """
    from .runs import run_scene
    from .scenes import SimulationScene, load_simulation_scene, scene_kind

    if scene_kind(scene, values) == "design":
        return _simulate_design(scene, output, overwrite, progress, history, {**values, "model": model})
    if isinstance(scene, SimulationScene):
        sc = scene
    else:
        sc = load_simulation_scene(scene) if scene is not None else SimulationScene()
    if model is not None and model not in V.RUN_MODELS:
        raise InputError("model", f"must be {' or '.join(V.RUN_MODELS)}, got {model!r}")
    point, law, run = _split_run(values)
    sc = sc.with_overrides(point, law, run, model)
    real, result = run_scene(sc, settle=settle, progress=progress)
    return _series(sc, result, output, overwrite, history)


def _series(scene, result, output, overwrite, history):
    """A run's result as a Dataset, or written to ``output`` and read back."""
    from .store import history_line, open_series, series_dataset, write_series

    history = history or history_line("sprag_atlas.simulate() (Python API)")
    text = scene.stored_text()
    if output is None:
        return series_dataset(result, scene_text=text, history=history)
    write_series(result, output, overwrite=overwrite, scene_text=text, history=history)
    return open_series(output)


def _simulate_design(scene, output, overwrite, progress, history, values: dict):
    """:func:`simulate` of one point of a design (every physical parameter one value) at
    belt speed ``V`` [m s-1]: m, k2, L, V and the dampers as given, Eq. 53's decay rate
    solved so that its slope at V is C_mu (:mod:`sprag_atlas.simulate.design`), or the
    design's friction table as the law; ``t_end`` and ``output_step`` in seconds
    (:data:`~sprag_atlas.vocabulary.DESIGN_SIMULATE`, :func:`sprag_atlas.runs.design_run`)."""
    from .runs import design_run, design_scene, run_scene

    from .scenes import friction_table_of

    values = dict(values)
    belt_speed, run = values.pop("V", None), {k: values.pop(k) for k in list(values) if k in V.DESIGN_SIMULATE}
    tabled = values.get("friction_table") is not None or bool(friction_table_of(scene))
    d = _scene(scene, "design", {**values, **({"V": belt_speed} if tabled else {})}, 1)
    if d.axes:
        raise InputError(next(iter(d.axes)), "a design's simulation runs one point: give every parameter one value")
    if belt_speed is None:
        raise InputError("V", f"a design's simulation needs the belt speed V [{V.PHYSICAL['V'].units}]")
    sc = design_scene(d.fixed, d.model, V.check_number("V", belt_speed, positive=True), run=design_run(d.fixed, run),
                      friction_table=d.friction_table, table=d.table)
    real, result = run_scene(sc, settle=True, progress=progress, seconds=True)
    return _series(sc, result, output, overwrite, history)


def _traced(scene, overrides: dict, run: dict, traced, bound, max_points):
    """The scene (an atlas's or a design's, by its kind) and run options of a traced run.

    A traced axis is only its ends (its resolution is the tracer's): it is built as
    them, and a 10^12-point range costs what a 2-point one does.  The points of the
    other axes are counted from the axes as written and refused past ``max_points``
    and the run's own ``bound(points)`` before any is built."""
    import math

    from .engine import check_run_options
    from .scenes import parse, scene_kind
    from .trace.run import RunOptions

    check_run_options(run["workers"], run["chunk_points"], run["scheduler"], run["scheduler_timeout"])
    options = RunOptions(run["workers"], run["chunk_points"], run["scheduler"], run["scheduler_timeout"])
    kind = scene_kind(scene, overrides)
    every = tuple(V.ALL_PARAMETERS)
    ends = every if None in traced else tuple(traced)  # (an axis not named yet: none is built)
    written = _scene(scene, kind, overrides, None, ends_only=every)
    sizes = {n: parse(n, written.specs.get(n, written.axes[n])).size for n in written.axes if n not in ends}
    points = math.prod(sizes.values())
    if max_points is not None and points > max_points:
        dims = " x ".join(f"{n} {k}" for n, k in sizes.items())
        raise InputError("max_points", f"the axes not traced have {points} points ({dims}), more than "
                         f"max_points {max_points}; pass --max-points {points} to run it")
    bound(points)
    return _scene(scene, kind, overrides, None, ends_only=ends), options


_TRACED_RUN = _options_doc(_EXE, ("workers", "scheduler", "scheduler_timeout"))
_TRACED_PARAMETERS = _parameters_doc(V.ALL_PARAMETERS, " (of a design: the physical parameters)")


@_documented(_TRACED_RUN, _options_doc(_TRACE, ("tol", "resolution", "refine")), _TRACED_PARAMETERS)
def boundaries(scene=None, *, x: str | None = None, y: str | None = None, level: Sequence[str] = (),
               tol: float = _TRACE["tol"].default, resolution: float = _TRACE["resolution"].default,
               refine: int = _TRACE["refine"].default, output: str | Path | None = None, format: str = "nc",
               overwrite: bool = False, workers: int = _EXE["workers"].default, chunk_points: int | None = None,
               scheduler: str | None = None, scheduler_timeout: float = _EXE["scheduler_timeout"].default,
               history: str | None = None, max_points: int | None = _EXE["max_points"].default, **overrides):
    """Trace every regime boundary (and each ``level``) of a 2-D slice ``x`` by ``y``.

    The scene's other swept axes become facets (one set of curves each).  On a design
    the axes are physical and a level is put on an output in SI units
    (``growth_rate_per_s=50``).

    Parameters
    ----------
    scene : str, Path, mapping or scene, optional
        An atlas scene or a design, by its ``kind`` [TOML file, table or scene].
    x, y : str
        The slice's axes [parameter names] (two swept axes).
    level : sequence of str
        Level sets of a continuous output [VAR=VALUE, in VAR's units] (``growth_rate=0.05``).
    tol, resolution, refine : optional
        How finely it is traced [1, 1, count] (under Other Parameters).
    output : str or Path, optional
        The file to write [path] (``.nc``, or ``.csv`` with ``format="csv"``).
    format : str
        The file's format [name]: ``nc`` (CF-1.8 line geometries) or ``csv``.
    overwrite : bool
        Replace an existing ``output`` [flag].
    workers, scheduler, scheduler_timeout : optional
        Where the points run [threads, address, s]: local threads or a dask.distributed
        scheduler (under Other Parameters).
    chunk_points : int, optional
        Points a task [count] (default 65536).
    history : str, optional
        The file's ``history`` line [text].
    max_points : int, optional
        The most points of the axes not traced (the facets) [count]; a traced axis is
        only its ends.
    **overrides : float, sequence or str
        The scene's parameters by name [each in its own units] (each under Other
        Parameters).

    Returns
    -------
    xarray.Dataset
        The curves (CF-1.8 line geometries, nodes in the axes' units), the
        codimension-2 points and the flagged cells.
    """
    from .store.boundaries import boundaries_dataset, boundary_rows, check_output, write
    from .trace.run import check_boundaries, check_facet_count, trace_scene

    path = None if output is None else check_output(output, format, overwrite, inputs=(scene,) if scene else ())
    sc, options = _traced(scene, overrides, dict(workers=workers, chunk_points=chunk_points, scheduler=scheduler,
                                                 scheduler_timeout=scheduler_timeout), (x, y), check_facet_count,
                          max_points)
    run = check_boundaries(sc, x, y, level, tol, resolution, refine)
    trace_scene(run, tol, options)
    ds = boundaries_dataset(run, tol, history or _history("boundaries", sc))
    if path is not None:
        write(ds, path, format, overwrite, lambda: boundary_rows(ds))
    ds.attrs["evaluations"] = int(run.evaluations)
    return ds


def _history(what: str, scene) -> str:
    from .store import history_line

    return history_line(f"sprag_atlas.{what}() (Python API), scene {scene.name!r}")


@_documented(_TRACED_RUN, _options_doc(_TRACE, ("tol", "resolution", "fold")), _TRACED_PARAMETERS)
def critical(scene=None, *, along: str | None = None, level: Sequence[str] = (), fold: str = _TRACE["fold"].default,
             tol: float = _TRACE["tol"].default, resolution: float = _TRACE["resolution"].default,
             output: str | Path | None = None, format: str = "nc", overwrite: bool = False,
             workers: int = _EXE["workers"].default, chunk_points: int | None = None, scheduler: str | None = None,
             scheduler_timeout: float = _EXE["scheduler_timeout"].default, history: str | None = None,
             max_points: int | None = _EXE["max_points"].default, **overrides):
    """The values of ``along`` at which the regime changes, at every point of the other axes.

    Also the crossings of each ``level``, and the maxima and minima of the crossings over
    the ``fold`` axis.  On a design the values are physical: the critical kc in N/m, the
    critical theta in degrees.

    Parameters
    ----------
    scene : str, Path, mapping or scene, optional
        An atlas scene or a design, by its ``kind`` [TOML file, table or scene].
    along : str
        The axis along which the crossings are found [parameter name] (a swept axis).
    level : sequence of str
        Level sets of a continuous output [VAR=VALUE, in VAR's units].
    fold, tol, resolution : optional
        The fold axis and how finely the crossings are located [name, 1, 1] (under Other
        Parameters).
    output : str or Path, optional
        The file to write [path] (``.nc``, or ``.csv`` with ``format="csv"``).
    format : str
        The file's format [name]: ``nc`` or ``csv``.
    overwrite : bool
        Replace an existing ``output`` [flag].
    workers, scheduler, scheduler_timeout : optional
        Where the points run [threads, address, s]: local threads or a dask.distributed
        scheduler (under Other Parameters).
    chunk_points : int, optional
        Points a task [count] (default 65536).
    history : str, optional
        The file's ``history`` line [text].
    max_points : int, optional
        The most points of the other axes [count]; ``along`` is only its ends.
    **overrides : float, sequence or str
        The scene's parameters by name [each in its own units] (each under Other
        Parameters).

    Returns
    -------
    xarray.Dataset
        ``crossing_value`` (in ``along``'s units) over the other axes and a ``crossing``
        dimension, the regimes before and after, the level crossings and the extrema.
    """
    from .store.boundaries import check_output, critical_dataset, critical_rows, write
    from .trace.run import check_critical, check_critical_count, critical_scene

    path = None if output is None else check_output(output, format, overwrite, inputs=(scene,) if scene else ())
    sc, options = _traced(scene, overrides, dict(workers=workers, chunk_points=chunk_points, scheduler=scheduler,
                                                 scheduler_timeout=scheduler_timeout), (along,),
                          lambda n: check_critical_count(n, resolution), max_points)
    run = check_critical(sc, along, level, tol, resolution, fold)
    critical_scene(run, tol, options)
    ds = critical_dataset(run, tol, history or _history("critical", sc))
    if path is not None:
        write(ds, path, format, overwrite, lambda: critical_rows(ds))
    return ds


@_documented(_parameters_doc(V.PARAMETERS))
def point(model: str = "1d", **params) -> dict[str, Any]:
    """One point of a model: regime, verdict, eigenvalues, N/L and the derived theta, eps, delta.

    Parameters
    ----------
    model : str
        The model [name]: ``static``, ``1d`` or ``2d``.
    **params : float
        The model's parameters by name, one number each [each in its own units: theta in
        degree, the others 1] (each under Other Parameters); left out: their defaults.

    Returns
    -------
    dict
        ``regime`` and ``stability`` (vocabulary words), ``eigenvalues`` (a list of
        [re, im] per unit tau = t sqrt(k2/m)), ``growth_rate``, ``frequency``,
        ``damping_ratio``, ``normal_force_ratio`` (N/L), ``theta_deg``, ``eps``, ``delta``.

    Examples
    --------
    >>> point("1d", eps=0.5, sigma=0.3, beta=-0.1)["regime"]  # doctest: +SKIP
    'spiral_out'
    >>> sprag_atlas.point("2d", theta=20, mu0=0.5, sigma=0.5, gamma=2, beta=-0.035,
    ...                   zeta_x=0.07, zeta_y=0.07)["stability"]  # doctest: +SKIP
    'stable'
    """
    from . import models
    from .scenes import check_point

    for name in params:
        if name not in V.PARAMETERS:
            raise InputError(name, f"unknown parameter; allowed: {', '.join(V.PARAMETERS)}")
    return models.point(model, **check_point(model, params))
