"""The ``design`` command: a design in physical units, swept and written; parse, call, report.

``register(app)`` adds it to a Typer app; :mod:`sprag_atlas.cli` registers it.  Bad input
raises :class:`~sprag_atlas.errors.InputError` (one line, exit 2, nothing written).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np
import typer

from ..errors import InputError
from ..models import dimensional as D

_AXIS = "a number (fixed), a list a,b,c, or a range start:stop:num / log:start:stop:num"


def _help(name: str) -> str:
    return f"{D.PARAMETERS[name].help}: {_AXIS}."


def design(
    scene: Optional[Path] = typer.Argument(None, help="A design file (TOML, kind = \"design\")."),
    output: Path = typer.Option(..., "-o", "--output", help="NetCDF file to write."),
    model: Optional[str] = typer.Option(None, "--model", help="1d or 2d [default: the file's, else 1d]."),
    m: Optional[str] = typer.Option(None, "--m", help=_help("m")),
    k: Optional[str] = typer.Option(None, "--k", help=_help("k")),
    k2: Optional[str] = typer.Option(None, "--k2", help=_help("k2")),
    kc: Optional[str] = typer.Option(None, "--kc", help=_help("kc")),
    L: Optional[str] = typer.Option(None, "--L", help=_help("L")),
    theta: Optional[str] = typer.Option(None, "--theta", help=_help("theta")),
    mu0: Optional[str] = typer.Option(None, "--mu0", help=_help("mu0")),
    c_mu: Optional[str] = typer.Option(None, "--C-mu", "--c-mu", help=_help("C_mu")),
    vars_: Optional[str] = typer.Option(None, "--vars", help="Outputs: regime, growth_rate_per_s, frequency_hz, "
                                        "normal_force [default: all]."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an existing output file."),
    simulate: bool = typer.Option(False, "--simulate", help="Integrate the nonlinear model at the design's one point "
                                  "(all parameters fixed, --V given) and write its time series, as `simulate` does."),
    v: Optional[float] = typer.Option(None, "--V", help=_help("V").replace(_AXIS, "one number") + " With --simulate."),
    t_end: Optional[float] = typer.Option(None, "--t-end", help="With --simulate: the longest run, in tau = t "
                                          "sqrt(k2/m) (the run goes on until it settles)."),
) -> None:
    """Sweep a design given in physical units and write it (growth rate in 1/s, frequency in Hz, N in N).

    Each point is mapped to the atlas's (theta, mu0, sigma = k2/k, beta = C_mu L/sqrt(m k2),
    gamma = kc/k) and evaluated by the same exact criteria; time in seconds through
    tau = t sqrt(k2/m).

    \b
    Examples:
      sprag-atlas design --model 2d --m 0.5 --k 1e5 --k2 2e5 --kc 4e5 --L 1000 --mu0 0.5 \\
          --C-mu=-0.01 --theta 10:170:81 -o pad.nc
      sprag-atlas design sweeps/design_pad.toml -o pad.nc
      sprag-atlas plot pad.nc --var growth_rate_per_s
      sprag-atlas design --model 2d --m 0.5 --k 1e5 --k2 2e5 --kc 4e5 --L 1000 --mu0 0.5 \\
          --C-mu=-0.01 --theta 120 --V 2 --simulate -o run.nc

    With --simulate the one point is integrated (until it settles, --t-end the maximum)
    with m, k2, L and V as given and Eq. 53's decay rate solved so that its slope at V
    is C_mu; the time series is written as by `simulate`.
    """
    from ..design import build_design, write_design
    from ..outputs import check_target

    check_target(output, overwrite, inputs=(scene,) if scene else ())
    d = build_design(scene, model=model, outputs=vars_, m=m, k=k, k2=k2, kc=kc, L=L, theta=theta, mu0=mu0,
                     C_mu=c_mu)
    if simulate:
        _simulate(d, v, t_end, output, overwrite)
        return
    if v is not None or t_end is not None:
        raise InputError("V" if v is not None else "t_end", "is for --simulate (a design sweep is linear: no V)")
    path = write_design(d, output, overwrite=overwrite)
    typer.echo(_summary(path, d))


def _simulate(d, v, t_end, output: Path, overwrite: bool) -> None:
    """``--simulate``: the design's one point run as `simulate` runs an atlas point."""
    from ..runs import design_scene
    from ..store import check_netcdf_target
    from .simulate import run_and_report

    if d.axes:
        raise InputError(next(iter(d.axes)), "--simulate runs one point: give every parameter one value")
    if v is None:
        raise InputError("V", f"--simulate needs the belt speed --V [{D.PARAMETERS['V'].units}]")
    target = check_netcdf_target(output, overwrite)
    scene = design_scene(d.fixed, d.model, v)  # L, k, kc, V as given (checked)
    run = {} if t_end is None else {"t_end": float(t_end)}
    run_and_report(scene, {}, {}, run, target, overwrite=overwrite, as_json=False, settle=True)


def _summary(path: Path, d) -> str:
    """``wrote pad.nc: 2d design, theta 81 = 81 points; growth rate ... 1/s; frequency ... Hz``."""
    import xarray as xr

    grid = " x ".join(f"{n} {len(v)}" for n, v in d.axes.items()) or "one point"
    lines = [f"wrote {path}: {d.model} design, {grid} = {d.n_points} points"]
    with xr.open_dataset(path) as ds:
        for name, unit in (("growth_rate_per_s", "1/s"), ("frequency_hz", "Hz"), ("normal_force", "N")):
            if name in ds:
                v = ds[name].values
                v = v[np.isfinite(v)]
                if v.size:
                    lines.append(f"  {name:<18} {v.min():.6g} to {v.max():.6g} {unit}")
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    """Add the ``design`` command to ``app``."""
    app.command("design", short_help="Sweep a design in physical units (1/s, Hz, N).")(design)
