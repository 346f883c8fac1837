"""``sprag-atlas plot`` on a simulation file: the time series and the phase plane.

A simulation file (:func:`sprag_atlas.store.write_series`) has a ``time`` dimension [s
since the run's start]; its own variables along it are what ``--var`` may name (the
default is the velocity).  The figure has two panels: the variable against time,
and the phase plane dx/dt against x - x0 (the steady-sliding deformation removed),
each axis labelled with the file's units.  No physics here: only what the file holds.
"""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from ..errors import InputError
from . import maps

if TYPE_CHECKING:
    import xarray as xr

#: the variable drawn against time when --var is not given
DEFAULT_VARIABLE = "velocity"


def _units(da: xr.DataArray) -> str:
    units = str(da.attrs.get("units", ""))
    return "s" if units.startswith("s since") else units


def time_variables(ds: xr.Dataset) -> list[str]:
    """The file's numeric variables along ``time``, in file order."""
    return [str(v) for v in ds.data_vars if ds[v].dims == ("time",) and np.issubdtype(ds[v].dtype, np.number)]


def label(da: xr.DataArray) -> str:
    """``long_name [units]`` (``[1]`` left out)."""
    units = _units(da)
    text = str(da.attrs.get("long_name", da.name))
    return f"{text} [{units}]" if units and units != "1" else text


def check_variable(ds: xr.Dataset, var: str) -> str:
    """``var`` if the file has it along time, else ``InputError("--var", ...)`` listing them with units."""
    names = time_variables(ds)
    if var not in names:
        listed = ", ".join(f"{n} [{_units(ds[n]) or '1'}]" for n in names)
        raise InputError("--var", f"{var!r} is not in this simulation file; available: {listed}")
    return var


def status_text(ds: xr.Dataset) -> str:
    """One line on how the run ended: its status, and the cycle's period once one was found."""
    text = str(ds.attrs.get("status", ""))
    if "period" in ds.attrs:
        text += f", period {float(ds.attrs['period']):.4g} s"
    if "settling_message" in ds.attrs:
        text += f"; {ds.attrs['settling_message']}"
    return text


def plot_simulation(ds: xr.Dataset, var: str | None = None) -> Figure:
    """The time series of ``var`` (default :data:`DEFAULT_VARIABLE`) and the phase plane."""
    var = check_variable(ds, var or DEFAULT_VARIABLE)
    with mpl.rc_context(maps.STYLE):
        fig = maps.new_figure(11.0, 4.4)
        ax_t, ax_p = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 2]})
        t = ds["time"]
        ax_t.plot(t.values, ds[var].values, color=maps.CURVE_COLORS[0], lw=0.8)
        ax_t.set_xlabel(f"time t [{_units(t)}]")
        ax_t.set_ylabel(label(ds[var]))
        belt = ds.attrs.get("realisation_belt_speed")
        if var == "velocity" and belt is not None:
            ax_t.axhline(float(belt), color="0.5", lw=0.7, ls=":", label="belt speed V")
            ax_t.legend(loc="best", fontsize="small")
        x0 = float(ds.attrs.get("realisation_steady_displacement", 0.0))
        ax_p.plot(ds["displacement"].values - x0, ds["velocity"].values, color=maps.CURVE_COLORS[3], lw=0.6)
        ax_p.plot([0.0], [0.0], "k+", ms=8)
        if belt is not None:
            ax_p.axhline(float(belt), color="0.5", lw=0.7, ls=":")
        ax_p.set_xlabel(f"x - x0 [{_units(ds['displacement'])}]")
        ax_p.set_ylabel(f"dx/dt [{_units(ds['velocity'])}]")
        ax_p.set_title("phase plane", fontsize="medium")
        width = max(30, int(11 * fig.get_figwidth()))
        fig.suptitle(f"{ds.attrs.get('title', 'simulation')}\n{textwrap.fill(status_text(ds), width)}",
                     fontsize="medium")
    return fig
