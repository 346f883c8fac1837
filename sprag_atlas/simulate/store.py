"""The time-series NetCDF of one simulation: schema, atomic write, reading back.

Schema (a contract other tools read):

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
  ``perturbation``; ``status`` and ``status_message``; ``linear_growth_rate`` and
  ``linear_frequency`` [1/tau] of the atlas at this point; and, once a limit cycle is
  found, ``period`` [s], ``amplitude`` [m] and ``stick_fraction`` [1];
* ``scene``: the TOML text of the run setup, when it came from one.

Written atomically (:func:`sprag_atlas.outputs.atomic_output`): to a temporary file in
the target's folder, then published, so there is never a partial file at the target.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from sprag_atlas.errors import InputError
from sprag_atlas.outputs import atomic_output, check_netcdf_name
from sprag_atlas.outputs import check_target as _check_output_target
from sprag_atlas.store import history_line
from sprag_atlas.simulate.integrate import SimulationResult

CONVENTIONS = "CF-1.10"
#: units of the ``time`` coordinate: seconds since the run's start (see :func:`to_dataset`)
TIME_UNITS = "s since 1970-01-01 00:00:00"


def check_target(path: str | Path, overwrite: bool, inputs=()) -> Path:
    """The output path, or InputError("output", ...): call before any computation.

    The checks of every output (:func:`sprag_atlas.outputs.check_target`), and a NetCDF suffix.
    """
    return _check_output_target(check_netcdf_name(path), overwrite, inputs=inputs)


def _clean_attrs(attrs: dict) -> dict:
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


def to_dataset(result: SimulationResult, *, scene_text: str | None = None, history: str | None = None) -> xr.Dataset:
    """The result as an xarray Dataset in the schema above."""
    from sprag_atlas import __version__

    real = result.realisation
    # CF (Sec. 4.4) wants a time coordinate's units as "<unit> since <reference>" and no
    # _FillValue on a coordinate; the run has no calendar date, so the reference is
    # the Unix epoch standing for the run's start (tools that decode CF times, xarray
    # included, show it as 1970-01-01T00:00:00 plus the elapsed time).
    time = xr.Variable(("time",), result.time, {
        "units": TIME_UNITS, "calendar": "proleptic_gregorian", "standard_name": "time",
        "long_name": "time since the start of the run", "axis": "T",
        "comment": "elapsed time t in seconds; the reference date is nominal and stands for t = 0",
    })
    time.encoding["_FillValue"] = None
    data = {
        "displacement": (result.displacement, "m", "displacement x of the mass along the belt"),
        "velocity": (result.velocity, "m s-1", "velocity dx/dt of the mass"),
        "relative_velocity": (result.relative_velocity, "m s-1", "sliding velocity V - dx/dt"),
        "friction_coefficient": (result.friction_coefficient, "1", "friction coefficient mu"),
        "normal_force_ratio": (result.normal_force_ratio, "1", "normal contact force over pre-load N/L"),
    }
    if result.vertical is not None:
        data["vertical_displacement"] = (result.vertical, "m", "displacement y normal to the belt")
        data["vertical_velocity"] = (result.vertical_velocity, "m s-1", "velocity dy/dt normal to the belt")
    variables = {
        name: xr.Variable(("time",), np.asarray(values, float), {"units": units, "long_name": long_name})
        for name, (values, units, long_name) in data.items()
    }
    variables["sticking"] = xr.Variable(
        ("time",),
        result.sticking.astype(np.int8),
        {"long_name": "mass sticks to the belt", "flag_values": np.array([0, 1], np.int8),
         "flag_meanings": "slipping sticking"},
    )
    variables["stick_start"] = xr.Variable(("stick_interval",), result.stick_intervals[:, 0],
                                           {"units": "s", "long_name": "time a stick interval starts"})
    variables["stick_end"] = xr.Variable(("stick_interval",), result.stick_intervals[:, 1],
                                         {"units": "s", "long_name": "time a stick interval ends"})
    variables["section_time"] = xr.Variable(
        ("section_crossing",), result.section_times,
        {"units": "s", "long_name": "upward crossings of the Poincare section x = x0"},
    )
    lam = result.linear_eigenvalues
    attrs = {
        "Conventions": CONVENTIONS,
        "title": f"sprag-atlas {real.model} simulation at mu0 = {real.mu0:g}, beta = {real.beta:g}, "
        f"eps = {real.eps:g}, sigma = {real.sigma:g}" + (f", gamma = {real.gamma:g}" if real.gamma else ""),
        "source": f"sprag-atlas {__version__}",
        "history": history if history is not None else history_line(),
        "model": real.model,
        "mu0": real.mu0,
        "beta": real.beta,
        "eps": real.eps,
        "theta_deg": real.theta_deg,
        "sigma": real.sigma,
        "gamma": real.gamma,
        "method": result.method,
        "rtol": result.rtol,
        "atol": np.asarray(result.atol, float),
        "perturbation": result.perturbation,
        "status": result.status,
        "status_message": result.message,
        "stop_time": result.stop_time,
        "rhs_evaluations": result.rhs_evaluations,
        "cpu_time": result.cpu_time,
        "linear_growth_rate": float(lam[0].real) if lam.size else np.nan,
        "linear_frequency": float(abs(lam[0].imag)) if lam.size else np.nan,
        "stick_fraction_total": result.stick_fraction_total,
    }
    attrs.update(real.to_attrs())
    if result.limit_cycle is not None:
        attrs.update(result.limit_cycle.to_attrs())
    if scene_text:
        attrs["scene"] = scene_text
    return xr.Dataset(variables, coords={"time": time}, attrs=_clean_attrs(attrs))


def write_simulation(result: SimulationResult, path: str | Path, *, overwrite: bool = False,
                     scene_text: str | None = None, history: str | None = None) -> Path:
    """Write ``result`` to ``path`` atomically (:func:`sprag_atlas.outputs.atomic_output`)."""
    target = check_target(path, overwrite)
    ds = to_dataset(result, scene_text=scene_text, history=history)
    encoding = {name: {"zlib": True, "complevel": 4} for name in ds.data_vars}
    with atomic_output(target, overwrite) as tmp:
        ds.to_netcdf(tmp, format="NETCDF4", engine="netcdf4", encoding=encoding)
    return target


def open_simulation(path: str | Path) -> xr.Dataset:
    """Open a simulation file written by :func:`write_simulation` (loaded into memory).

    ``time`` stays in seconds from the run's start (not decoded to dates).
    """
    with xr.open_dataset(path, engine="netcdf4", decode_times=False) as ds:
        return ds.load()
