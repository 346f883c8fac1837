"""Time-domain runs of a simulation scene: its point realised and integrated.

The physics (:mod:`sprag_atlas.simulate`) takes numbers; this module is where a scene
becomes them.  :func:`run_scene` realises a :class:`~sprag_atlas.scenes.SimulationScene`'s
point with its [law] table (:func:`sprag_atlas.simulate.realise.realise`) and integrates
it with its [simulate] table, until the motion settles (``t_end`` the maximum:
:func:`sprag_atlas.simulate.settle.simulate_until_settled`) or for exactly ``t_end``
(:func:`sprag_atlas.simulate.integrate.simulate`).  :func:`design_scene` is the
simulation scene of one point of a design given in physical units.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from . import vocabulary as V
from .errors import InputError, name
from .scenes import SimulationScene


def check_point(scene: SimulationScene) -> None:
    """InputError unless the scene is one run: no axis left, the geometry given."""
    if scene.axes:
        raise InputError("axes", "simulate runs one point; the scene sweeps "
                         f"{', '.join(scene.axes)} (fix it with its flag)")
    if not any(g in scene.point for g in V.GEOMETRY):
        raise InputError("eps", "give the geometry: --eps or --theta")


def run_t_end(scene: SimulationScene, settle: bool) -> float:
    """The length [tau] the run is given: the scene's ``t_end``, else the default (the
    longest run, :data:`~sprag_atlas.vocabulary.SETTLE_T_END`, for one until it settles)."""
    default = V.SETTLE_T_END.default if settle else V.SIMULATE["t_end"].default
    return float(scene.run.get("t_end", default))


def run_scene(scene: SimulationScene, *, settle: bool = True, progress: Callable[[float], None] | None = None,
              seconds: bool = False):
    """Realise and integrate the scene's one point: ``(realisation, result)``; with
    ``settle``, until the motion settles (``result.settling`` says how, in seconds with
    ``seconds``: a design's run), ``t_end`` the maximum.  ``progress(t)`` [tau] is called
    as the run goes."""
    from .simulate import integrate
    from .simulate.realise import realise_scene
    from .simulate.settle import simulate_until_settled

    check_point(scene)
    real = realise_scene(scene)
    options = dict(scene.run)
    if settle:
        result, settling = simulate_until_settled(real, **options, progress=progress, seconds=seconds)
        result.settling = settling
    else:
        result = integrate.simulate(real, **options, progress=progress)
    return real, result


def design_run(design: Mapping[str, float], run: Mapping[str, Any]) -> dict[str, Any]:
    """The run options of a design's simulation, given in its units, as the atlas's
    [simulate] table takes them: ``t_end`` and ``output_step`` [s]
    (:data:`~sprag_atlas.vocabulary.DESIGN_SIMULATE`) divided by T = sqrt(m/k2) of the
    design's m, k2 into tau (their scales, :data:`~sprag_atlas.vocabulary.designs.SI_OPTIONS`,
    inverted by :func:`~sprag_atlas.models.dimensional.from_si`); the others as given.
    A time that is not a number > 0, or a run length the samples cannot fit, raises
    InputError naming it (``t_end``), in seconds."""
    from .models.dimensional import from_si, time_scale

    t = float(time_scale(design["m"], design["k2"]))
    out = {}
    for key, value in run.items():
        if key not in V.DESIGN_SIMULATE:
            raise InputError(key, f"unknown option of a design's simulation; allowed: {', '.join(V.DESIGN_SIMULATE)}")
        scale = V.designs.SI_OPTIONS.get(key)
        if scale is None:
            out[key] = value
            continue
        seconds = V.check_number(key, value, positive=True)
        tau = float(from_si(scale, seconds, {"m": design["m"], "k2": design["k2"]}))
        if not 0.0 < tau < float("inf"):  # (seconds over a short T can overflow; under a long one, vanish)
            raise InputError(key, f"{V.format_value(seconds)} s is {V.format_value(tau)} tau (T = sqrt(m/k2) = "
                                  f"{V.format_value(t)} s): out of range")
        out[key] = tau
    if "t_end" in out:
        _check_length(run["t_end"], out, t)
    return out


def _check_length(seconds: float, run: Mapping[str, Any], t: float) -> None:
    """InputError on ``t_end`` where a design's run of ``seconds`` [s] (``run``'s options
    in tau, T = ``t`` [s]) is shorter than its sampling step or needs more samples than
    ``max_samples``, as :func:`sprag_atlas.simulate.integrate.simulate` counts them."""
    from .simulate.integrate import sample_count

    step = float(run.get("output_step", V.SIMULATE["output_step"].default))
    limit = run.get("max_samples", V.SIMULATE["max_samples"].default)
    if run["t_end"] < step:
        raise InputError("t_end", f"{V.format_value(float(seconds))} s is shorter than one sampling step, "
                                  f"{step * t:.4g} s ({V.format_value(step)} T, T = sqrt(m/k2) = {t:.4g} s)")
    if isinstance(limit, int) and limit > 1 and sample_count(run["t_end"], step) > limit:
        raise InputError("t_end", f"{V.format_value(float(seconds))} s at one sample every {step * t:.4g} s needs "
                                  f"more than max_samples = {limit} samples: at most {(limit - 1) * step * t:.4g} s; "
                                  f"or a longer {name('output_step')} or a larger {name('max_samples')}")


def design_scene(design: Mapping[str, float], model: str, belt_speed: float,
                 alpha: float = V.LAW["alpha"].default, run: Mapping[str, Any] | None = None,
                 friction_table: str = "", table: tuple = ()) -> SimulationScene:
    """The simulation scene of one design point (``design``: every physical parameter of
    ``model`` one number, its dampers c_x, c_y [N s/m] too), at belt speed ``belt_speed``
    [m/s]: the atlas point and the law of :func:`sprag_atlas.simulate.design.design_point`
    -- Eq. 53, or the design's friction table (``friction_table``, its rows ``table``;
    mu0 and C_mu are then the table's at V) -- checked to realise the design's L, k, kc
    and dampers (:func:`~sprag_atlas.simulate.design.check_realisation`)."""
    from .simulate.design import check_realisation, design_point
    from .simulate.realise import realise_scene

    values = {n: v for n, v in design.items() if n != "V"}  # (a table's disc speed: the belt speed)
    point, law = design_point(model=model, V=belt_speed, alpha=alpha, friction_table=friction_table, **values)
    scene = SimulationScene(name="design", model=model, point=point, law=law, run=dict(run or {}), table=table)
    check_realisation(realise_scene(scene), k=design["k"], L=design["L"], V=belt_speed, kc=design.get("kc"),
                      **{n: design[n] for n in V.MODELS[model].physical_damping if n in design})
    return scene
