"""The paper's Figs. 14-17 (Sec. 3.3, nonlinear behaviour): scenes in ``sweeps/``, one recipe each.

``FIGURES`` maps ``"fig14"`` ... ``"fig17"`` to :class:`~sprag_atlas.plot.spec.FigureSpec`.
Each ``render(out, quality)`` realises its scene's atlas point, integrates it and draws:

* fig14 -- the friction law of Eq. 53 against sliding speed, for three alpha and the
  non-smooth limit, with the operating point of Fig. 15;
* fig15 / fig16 -- (a) phase plane (x - x0, dx/dt), (b) velocity history, Case V / II:
  the event-driven run (alpha -> infinity) and, except at quality "test", the smooth law
  at the scene's alpha;
* fig17 -- a spectrogram against eps: one run per eps to its limit cycle, the velocity's
  power spectrum over the last part of each run as one column, with the linear frequency
  |Im(lambda)|/(2 pi) and the limit cycle's 1/period laid over it.  The runs go through
  the batched integrator (:func:`sprag_atlas.simulate.batch.sampled_rows`: the same
  realisation, method, rtol and start as ``simulate``, x' sampled every output_step),
  401 of them at the default quality (the scene's 25 eps values are what
  ``sprag-atlas simulate sweeps/fig17.toml`` writes as time series).

Qualities: ``"test"`` (short runs, few points: deterministic, well under a second each),
``"draft"`` (the scenes as written, a few seconds each), ``"fine"`` (tighter tolerance,
longer runs, more eps values).  Plot functions take a matplotlib Axes and return artists.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib as mpl
import numpy as np

from ..simulate.batch import BatchOptions, parameter_rows, sampled_rows, small_perturbation_starts
from ..simulate.friction import FrictionLaw
from ..simulate.integrate import (DEFAULT_OUTPUT_STEP, DEFAULT_RTOL, DEFAULT_SMOOTH_METHOD, DEFAULT_T_END,
                                  EVENT_DRIVEN, IntegrationError, SimulationResult, simulate)
from ..scenes import SimulationScene, load_simulation_scene, parse_axis
from ..simulate.realise import Realisation, linear_eigenvalues_1d, realise_scene
from . import maps
from .figures import sweeps_dir
from ..vocabulary import RESPONSE_FLAGS
from .spec import FigureSpec, check_quality


# ------------------------------------------------------------------ plot functions
def plot_friction_law(ax, law: FrictionLaw, max_speed: float, *, operating_speed: float | None = None,
                      alphas=(), num: int = 2001):
    """mu against relative velocity on ``ax`` (Fig. 14): Eq. 53 for each alpha, and its limit."""
    w = np.linspace(-max_speed, max_speed, num)
    artists = []
    for i, alpha in enumerate(alphas or (law.alpha,)):
        lw = FrictionLaw(law.mu_static, law.mu_kinetic, alpha, law.decay_rate)
        artists += ax.plot(w, lw.coefficient(w), color=f"C{i}", lw=1.3, label=rf"Eq. 53, $\alpha$ = {alpha:g} s/m")
    pos = w[w > 0]
    neg = w[w < 0]
    artists += ax.plot(pos, law.limit_coefficient(pos), color="k", lw=0.9, ls="--",
                       label=r"$\alpha\to\infty$: stick-slip limit")
    artists += ax.plot(neg, law.limit_coefficient(neg), color="k", lw=0.9, ls="--")
    artists += ax.plot([0.0, 0.0], [-law.mu_static, law.mu_static], color="k", lw=2.0, solid_capstyle="butt",
                       label=r"stiction: $\mu\in[-\mu_s, \mu_s]$")
    if operating_speed is not None:
        mu_op = float(law.coefficient(operating_speed))
        artists += ax.plot([operating_speed], [mu_op], "o", color="C3", ms=5,
                           label=rf"steady sliding (Fig. 15): $V$ = {operating_speed:g} m/s, $\mu_0$ = {mu_op:.3g}")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.axvline(0.0, color="0.7", lw=0.6)
    ax.set_xlabel(r"sliding velocity $V - \dot{x}$ [m/s]")
    ax.set_ylabel(r"friction coefficient $\mu$")
    return artists


def plot_phase_plane(ax, result, *, label=None, color="C0", lw=0.8):
    """dx/dt against x - x0 (the steady-sliding deformation removed)."""
    real = result.realisation
    artists = ax.plot(result.displacement - real.steady_displacement, result.velocity, color=color, lw=lw,
                      label=label)
    artists += ax.plot([0.0], [0.0], "k+", ms=8)
    artists.append(ax.axhline(real.belt_speed, color="0.5", lw=0.7, ls=":"))
    ax.set_xlabel(r"$x - x_0$ [m]")
    ax.set_ylabel(r"$\dot{x}$ [m/s]")
    return artists


def plot_velocity_history(ax, result, *, label=None, color="C0", lw=0.8):
    """dx/dt against time, the belt speed V dotted."""
    real = result.realisation
    artists = ax.plot(result.time, result.velocity, color=color, lw=lw, label=label)
    artists.append(ax.axhline(real.belt_speed, color="0.5", lw=0.7, ls=":"))
    ax.set_xlabel(r"time $t$ [s]")
    ax.set_ylabel(r"$\dot{x}$ [m/s]")
    return artists


def velocity_spectrum(result, t_from: float):
    """(frequency [Hz], power [dB, 0 at the peak]) of dx/dt over t >= t_from (Hann window)."""
    sel = result.time >= t_from
    v = result.velocity[sel] - result.velocity[sel].mean()
    dt = float(result.time[1] - result.time[0])
    window = np.hanning(v.size)
    spec = np.abs(np.fft.rfft(v * window)) ** 2
    freq = np.fft.rfftfreq(v.size, dt)
    spec = spec / max(spec.max(), 1e-300)
    return freq, 10.0 * np.log10(np.maximum(spec, 1e-12))


def plot_spectrogram(ax, eps_values, freq, power_db, *, vmin=-60.0):
    """Power (dB) over (eps, frequency): one column per run."""
    e = np.asarray(eps_values, float)
    edges = np.concatenate([[e[0] - 0.5 * (e[1] - e[0])], 0.5 * (e[1:] + e[:-1]), [e[-1] + 0.5 * (e[-1] - e[-2])]]) \
        if e.size > 1 else np.array([e[0] - 0.5, e[0] + 0.5])
    f = np.asarray(freq, float)
    df = f[1] - f[0]
    f_edges = np.append(f - 0.5 * df, f[-1] + 0.5 * df)
    mesh = ax.pcolormesh(edges, f_edges, power_db.T, shading="flat", cmap="magma", vmin=vmin, vmax=0.0,
                         rasterized=True)
    ax.set_xlabel(r"sprag parameter $\varepsilon$")
    ax.set_ylabel("frequency [Hz]")
    return [mesh]


def plot_work_precision(ax, rows, quantity: str = "period_error"):
    """Error against CPU time, one line per method (rows: dicts of the benchmark table)."""
    artists = []
    methods = []
    for r in rows:
        if r["method"] not in methods:
            methods.append(r["method"])
    for i, m in enumerate(methods):
        sel = [r for r in rows if r["method"] == m and np.isfinite(r[quantity])]
        if not sel:
            continue
        t = [r["cpu_time"] for r in sel]
        e = [max(r[quantity], 1e-16) for r in sel]
        artists += ax.loglog(t, e, "o-", color=f"C{i}", ms=3, lw=1.0, label=m)
    ax.set_xlabel("CPU time per run [s]")
    ax.set_ylabel(quantity.replace("_", " ") + " (relative)")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize="small")
    return artists


# ------------------------------------------------------------------------ recipes
def _scene(name):
    return load_simulation_scene(sweeps_dir() / f"{name}.toml")


def _run_options(scene, quality):
    opts = dict(scene.run)
    if quality == "test":
        opts["t_end"] = min(float(opts.get("t_end", DEFAULT_T_END)), 60.0)
        opts["rtol"] = 1e-6
        opts["perturbation"] = 0.5
        opts["output_step"] = 0.05
    elif quality == "fine":
        opts["rtol"] = min(float(opts.get("rtol", DEFAULT_RTOL)), 1e-10)
        opts["output_step"] = 0.01
    return opts


# ---------------------------------------------------------------- Fig. 14
def _render_fig14(out: Path, quality: str) -> dict:
    check_quality(quality)
    scene = _scene("fig14")
    real = realise_scene(scene)
    num = {"test": 401, "draft": 2001, "fine": 8001}[quality]
    with mpl.rc_context(maps.STYLE):
        fig = maps.new_figure(6.0, 4.0)
        ax = fig.add_subplot()
        plot_friction_law(ax, real.law, 3.0 * real.belt_speed, operating_speed=real.belt_speed,
                          alphas=(10.0, real.law.alpha, 1000.0), num=num)
        ax.set_title(r"Eq. 53: $\mu_s$ = %.4g, $\mu_k$ = %.4g, decay rate %g s/m"
                     % (real.law.mu_static, real.law.mu_kinetic, real.law.decay_rate))
        fig.legend(loc="outside right center", fontsize="small")  # beside the curves, never over them
    maps.save_figure(fig, out)
    return {"mu_static": real.law.mu_static, "mu_kinetic": real.law.mu_kinetic, "alpha": [10.0, real.law.alpha, 1000.0],
            "decay_rate": real.law.decay_rate, "belt_speed": real.belt_speed, "mu0": real.mu0, "quality": quality}


# ---------------------------------------------------------------- Figs. 15 and 16
@dataclass(frozen=True)
class TimeHistories:
    """What Figs. 15 and 16 draw: the event-driven run and (except at "test") the smooth law's."""

    realisation: Realisation
    options: dict
    event_driven: SimulationResult
    smooth: SimulationResult | None  # the smooth law at the scene's alpha


def _time_histories(name: str, quality: str) -> TimeHistories:
    check_quality(quality)
    scene = _scene(name)
    real = realise_scene(scene)
    opts = _run_options(scene, quality)
    opts["method"] = EVENT_DRIVEN
    ev = simulate(real, **opts)
    sm = None
    if quality != "test":
        try:
            sm = simulate(real, **{**opts, "method": DEFAULT_SMOOTH_METHOD})
        except IntegrationError:  # scipy's LSODA event location can fail; Radau is the robust fallback
            sm = simulate(real, **{**opts, "method": "Radau"})
    return TimeHistories(real, opts, ev, sm)


def _draw_time_histories(runs: TimeHistories, case: str):
    real, ev, sm = runs.realisation, runs.event_driven, runs.smooth
    with mpl.rc_context(maps.STYLE):
        fig = maps.new_figure(9.0, 3.8)
        a, b = fig.subplots(1, 2, width_ratios=(1.0, 1.6))
        plot_phase_plane(a, ev, label=r"event-driven ($\alpha\to\infty$)")
        plot_velocity_history(b, ev, label=r"event-driven ($\alpha\to\infty$)")
        if sm is not None:
            label = rf"Eq. 53, $\alpha$ = {real.law.alpha:g} s/m ({sm.method})"
            plot_phase_plane(a, sm, label=label, color="C1", lw=0.6)
            plot_velocity_history(b, sm, label=label, color="C1", lw=0.6)
        a.set_title("(a) phase plane")
        cyc = ev.limit_cycle
        text = (f"limit cycle: T = {cyc.period:.4g} s, stick {cyc.stick_fraction:.0%}" if cyc is not None
                else ev.message if ev.status != "completed" else "no limit cycle yet")
        b.set_title(f"(b) velocity; {text}")
        fig.legend(handles=b.get_lines()[:1] + ([b.get_lines()[2]] if sm is not None else []),
                   loc="outside lower center", ncols=2, fontsize="small")  # below the panels, off the data
        fig.suptitle(rf"Case {case}: $\mu_0$ = {real.mu0:g}, $\beta$ = {real.beta:g}, $\sigma$ = {real.sigma:g}, "
                     rf"$\varepsilon$ = {real.eps:g} ($\theta_o$ = {real.theta_deg:.1f}°)", fontsize="medium")
    return fig


def _time_history_parameters(runs: TimeHistories, quality: str) -> dict:
    real, ev, opts = runs.realisation, runs.event_driven, runs.options
    out_params = {"mu0": real.mu0, "beta": real.beta, "sigma": real.sigma, "eps": real.eps,
                  "method": EVENT_DRIVEN, "rtol": opts.get("rtol"), "t_end": opts.get("t_end"),
                  "status": ev.status, "quality": quality}
    cyc = ev.limit_cycle
    if cyc is not None:
        out_params.update(period=cyc.period, amplitude=cyc.amplitude, stick_fraction=cyc.stick_fraction)
    return out_params


def _render_time_history(name: str, case: str):
    def render(out: Path, quality: str) -> dict:
        runs = _time_histories(name, quality)
        maps.save_figure(_draw_time_histories(runs, case), out)
        return _time_history_parameters(runs, quality)

    return render


# ---------------------------------------------------------------- Fig. 17
@dataclass(frozen=True)
class Spectrogram:
    """What Fig. 17 draws: one velocity power spectrum per eps (rows NaN where a run failed)."""

    scene: SimulationScene
    eps_values: np.ndarray
    frequency: np.ndarray  # [Hz]
    power_db: np.ndarray  # (eps, frequency)
    fundamentals: list  # the limit cycle's 1/period per eps [Hz], NaN without one
    options: dict
    t_end: float


def _fig17_runs(quality: str) -> Spectrogram:
    check_quality(quality)
    scene = _scene("fig17")
    (axis, spec), = scene.axes.items()
    eps_values = parse_axis(axis, spec)
    if quality == "test":
        eps_values = np.linspace(eps_values[0], eps_values[-1], 5)
    elif quality == "fine":
        eps_values = np.linspace(eps_values[0], eps_values[-1], 61)
    elif quality == "draft":
        eps_values = np.linspace(eps_values[0], eps_values[-1], FIG17_DRAFT_RUNS)
    opts = _run_options(scene, quality)
    if quality == "test":
        opts["t_end"] = 100.0
    if quality == "fine":
        opts["t_end"] = 400.0
    t_end = float(opts.get("t_end", DEFAULT_T_END))  # the run's, also without a scene value
    reals = [realise_scene(scene, eps=float(e)) for e in eps_values]
    result, velocity = _batch_velocities(reals, opts, t_end)
    columns, fundamentals = [], []
    freq = None
    for i, real in enumerate(reals):
        if result.response[i] == RESPONSE_FLAGS.index("contact_lost"):
            columns.append(None)
            fundamentals.append(np.nan)
            continue
        times = np.arange(velocity.shape[1]) * (opts["output_step"] * real.time_scale)
        f, p = velocity_spectrum(_Series(times, velocity[i]), 0.5 * t_end * real.time_scale)
        freq = f if freq is None else freq
        columns.append(np.interp(freq, f, p))
        fundamentals.append(1.0 / result.period[i])  # NaN without a limit cycle
    if freq is None:
        raise RuntimeError("fig17: no run of the eps set reached a limit cycle")
    power = np.vstack([c if c is not None else np.full(freq.size, np.nan) for c in columns])
    return Spectrogram(scene, eps_values, freq, power, fundamentals, opts, t_end)


#: eps values (runs) of the default-quality Fig. 17: each a batched run (simulate.batch)
FIG17_DRAFT_RUNS = 401


@dataclass(frozen=True)
class _Series:
    """A sampled velocity, as :func:`velocity_spectrum` reads it from a result."""

    time: np.ndarray
    velocity: np.ndarray


def _batch_velocities(reals, opts: dict, t_end: float):
    """The runs of Fig. 17 through the batched integrator (the scene's method, rtol and
    perturbation; x' every output_step tau): ``(BatchResult, velocity)``."""
    opts.setdefault("output_step", DEFAULT_OUTPUT_STEP)
    method = opts.get("method", EVENT_DRIVEN)
    options = BatchOptions(method=method if method == EVENT_DRIVEN else "smooth",
                           rtol=float(opts.get("rtol", DEFAULT_RTOL)), t_end=t_end)
    params = parameter_rows(reals, t_end)
    starts = small_perturbation_starts(params, float(opts.get("perturbation", 0.01)))
    return sampled_rows(params, starts, options, float(opts["output_step"]))


def _draw_fig17(runs: Spectrogram):
    eps_values, freq, power, scene = runs.eps_values, runs.frequency, runs.power_db, runs.scene
    fmax = 1.2
    keep = freq <= fmax
    with mpl.rc_context(maps.STYLE):
        fig = maps.new_figure(7.0, 4.2)
        ax = fig.add_subplot()
        (mesh,) = plot_spectrogram(ax, eps_values, freq[keep], power[:, keep])
        fig.colorbar(mesh, ax=ax, label="velocity power [dB, per run]")
        ax.plot(eps_values, runs.fundamentals, "o", color="C2", ms=3 if eps_values.size < 60 else 1.2,
                label=r"limit cycle $1/T$")
        real0 = realise_scene(scene, eps=float(eps_values[0]))
        ax.set_ylim(0.0, fmax)
        # the Case II / V boundary: where Im(lambda) leaves 0 (sign change of the discriminant of Eq. 38)
        grid = np.linspace(eps_values[0], eps_values[-1], 4001)
        imag = np.array([abs(linear_eigenvalues_1d(real0.mu0, real0.beta, g, real0.sigma)[0].imag) for g in grid])
        change = np.nonzero((imag[:-1] == 0) != (imag[1:] == 0))[0]
        where = "; ".join(rf"Im$\,\lambda$ = 0 / > 0 at $\varepsilon$ = {grid[i]:.3f}" for i in change)
        for i in change:
            ax.axvline(grid[i], color="w", lw=0.6, ls=":")
        ax.plot(grid, imag / (2 * math.pi) / real0.time_scale, "w--", lw=1.0,
                label=r"linear $|$Im$\,\lambda|/2\pi$")
        ax.set_title(rf"$\mu_0$ = {real0.mu0:g}, $\beta$ = {real0.beta:g}, $\sigma$ = {real0.sigma:g}; "
                     f"Case II | V boundary: {where or 'none in range'}", fontsize="medium")
        # below the axes, on the figure's white: the dashed line is white, and the map is data everywhere
        leg = fig.legend(loc="outside lower center", ncols=2, fontsize="small", facecolor="0.35", labelcolor="w")
        leg.get_frame().set_edgecolor("0.35")
    return fig, real0


def _render_fig17(out: Path, quality: str) -> dict:
    runs = _fig17_runs(quality)
    fig, real0 = _draw_fig17(runs)
    maps.save_figure(fig, out)
    eps_values = runs.eps_values
    return {"mu0": real0.mu0, "beta": real0.beta, "sigma": real0.sigma,
            "eps": f"{eps_values[0]:.4g} to {eps_values[-1]:.4g}, {eps_values.size} runs",
            "method": runs.options.get("method"), "t_end": runs.t_end, "quality": quality}


FIGURES: dict[str, FigureSpec] = {
    "fig14": FigureSpec(
        name="fig14",
        caption="Friction curve of Eq. 53 against sliding speed (α = 10, 100, 1000 s/m and the stick-slip "
                "limit), with the operating point of Fig. 15.",
        render=_render_fig14, scene="fig14.toml", tags=("nonlinear", "friction law"),
    ),
    "fig15": FigureSpec(
        name="fig15",
        caption="Case V at (μ0, β, σ) = (0.7, −0.1, 0.3), ε = 0.9: (a) phase plane, (b) velocity; the "
                "spiral-out grows into a stick-slip limit cycle.",
        render=_render_time_history("fig15", "V"), scene="fig15.toml", tags=("nonlinear", "stick-slip"),
    ),
    "fig16": FigureSpec(
        name="fig16",
        caption="Case II at (μ0, β, σ) = (0.7, −2.0, 0.3), ε = 0.4: (a) phase plane, (b) velocity; the "
                "source diverges into a stick-slip limit cycle.",
        render=_render_time_history("fig16", "II"), scene="fig16.toml", tags=("nonlinear", "stick-slip"),
    ),
    "fig17": FigureSpec(
        name="fig17",
        caption="Spectrogram of the velocity against ε at (μ0, β, σ) = (0.7, −2.0, 0.3): the stick-slip "
                "frequency changes with the sprag parameter across the Case II / V boundary.",
        render=_render_fig17, scene="fig17.toml", tags=("nonlinear", "spectrogram"),
    ),
}
