"""The options of the time-domain runs (simulation scenes' [law] and [simulate]
tables) and of the nonlinear atlas (an atlas scene's [nonlinear] table).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import InputError
from .parameters import check_number, format_value

# ------------------------------------------------------------- time-domain runs
#: The keys of a simulation scene's [law] table: the friction law of Eq. 53 and the
#: realisation's free choices (:func:`sprag_atlas.simulate.realise.realise`).
LAW_KEYS: tuple[str, ...] = ("mu_static", "mu_kinetic", "alpha", "decay_rate", "kinetic_ratio", "belt_speed",
                             "mass", "lateral_stiffness", "preload")
#: The keys of a simulation scene's [simulate] table: the integrator's options
#: (:func:`sprag_atlas.simulate.integrate.simulate`).
RUN_KEYS: tuple[str, ...] = ("method", "rtol", "t_end", "perturbation", "output_step", "max_steps", "max_samples")
#: Run keys whose values are counts (integers >= 1, checked by the integrator).
RUN_COUNT_KEYS: tuple[str, ...] = ("max_steps", "max_samples")
#: The models a time-domain run integrates.
RUN_MODELS: tuple[str, ...] = ("1d", "2d")


# ------------------------------------------------------------- the nonlinear atlas
@dataclass(frozen=True)
class NonlinearKey:
    """One key of an atlas scene's ``[nonlinear]`` table: a choice among ``choices``, an
    integer or a number in [low, high]; ``default`` where the table leaves it out."""

    name: str
    default: Any
    help: str
    choices: tuple[str, ...] = ()
    low: float = 0.0
    high: float = math.inf
    integer: bool = False


#: The keys of ``[nonlinear]``: the law, the realisation's free choices (as the
#: simulation scenes' [law]), the run (as [simulate]), the ladder of coexistence.
NONLINEAR_KEYS: dict[str, NonlinearKey] = {
    k.name: k
    for k in (
        NonlinearKey("law", "eq53", "friction law: Eq. 53, or the Stribeck-type extension",
                     choices=("eq53", "stribeck")),
        NonlinearKey("method", "event-driven", "alpha -> infinity with exact stick/slip, or the smooth law",
                     choices=("event-driven", "smooth")),
        NonlinearKey("rtol", 1e-6, "relative tolerance of the integration", low=1e-13, high=0.1),
        NonlinearKey("t_end", 300.0, "run length [tau]", low=1e-3, high=1e7),
        NonlinearKey("perturbation", 0.01, "the small start's x'(0)/V", low=1e-12, high=1.0),
        NonlinearKey("rungs", 4, "initial disturbances of the coexistence ladder", low=1, high=64, integer=True),
        NonlinearKey("max_steps", 100_000, "integrator steps a run", low=1, high=1e9, integer=True),
        NonlinearKey("alpha", 100.0, "regularisation rate of the law [s/m]", low=1e-6, high=1e12),
        NonlinearKey("decay_rate", 1.0, "Eq. 53's decay rate [s/m]", low=1e-6, high=1e6),
        NonlinearKey("kinetic_ratio", 0.5, "mu_k/mu_s of the falling law", low=1e-6, high=1e6),
        NonlinearKey("stribeck_speed", 1.0, "Stribeck speed v_s [m/s]", low=1e-6, high=1e6),
        NonlinearKey("viscous_ratio", 0.1, "c v_s/mu_s of the Stribeck law", low=1e-9, high=1.0),
    )
}


def check_nonlinear(table: Any) -> dict[str, Any]:
    """The ``[nonlinear]`` table checked, every key filled in (defaults), or InputError."""
    if table is None:
        table = {}
    if not isinstance(table, dict):
        raise InputError("nonlinear", f"must be a table, got {str(table)[:40]!r}")
    out: dict[str, Any] = {}
    for name in table:
        if name not in NONLINEAR_KEYS:
            raise InputError("nonlinear", f"unknown key {name!r}; allowed: {', '.join(NONLINEAR_KEYS)}")
    for name, key in NONLINEAR_KEYS.items():
        value = table.get(name, key.default)
        if key.choices:
            if value not in key.choices:
                raise InputError(name, f"must be one of {', '.join(key.choices)}; got {str(value)[:40]!r}")
            out[name] = value
            continue
        x = check_number(name, value)
        if key.integer and (not float(x).is_integer() or isinstance(value, float) and not value.is_integer()):
            raise InputError(name, f"must be an integer, got {format_value(x)}")
        if not (key.low <= x <= key.high):
            raise InputError(name, f"must be in [{format_value(key.low)}, {format_value(key.high)}], "
                                   f"got {format_value(x)}")
        out[name] = int(x) if key.integer else x
    if out["law"] == "stribeck" and out["kinetic_ratio"] + out["viscous_ratio"] >= 1.0:
        raise InputError("viscous_ratio", "the Stribeck law needs kinetic_ratio + viscous_ratio < 1, so that it "
                         f"falls and then rises; got {format_value(out['kinetic_ratio'])} + "
                         f"{format_value(out['viscous_ratio'])}")
    return out
