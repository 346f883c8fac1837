"""Every option of every kind of run, declared once: name, default, range or choices,
units, meaning, command-line flag, and which scene tables may hold it.

A scene table is a registry here: a simulation scene's ``[law]`` (:data:`LAW`: the
friction law of Eq. 53 and the realisation's free choices) and ``[simulate]``
(:data:`SIMULATE`: the integrator's options), an atlas scene's ``[nonlinear]``
(:data:`NONLINEAR`: the nonlinear atlas's runs).  Options that are not written in a
scene are here too: how a run runs (:data:`EXECUTION`: workers, scheduler, blocks,
compression, float type, the grid's size limit) and how boundaries and critical values
are traced (:data:`TRACE`).  One :class:`Option` can sit in several tables (``rtol``
in [simulate] and [nonlinear], ``alpha`` in [law] and [nonlinear]): its default is
then written once.  The physics modules (:mod:`sprag_atlas.simulate`) read their
defaults here; the command line builds its flags and help texts from these entries.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from ..errors import InputError
from .parameters import ALL_PARAMETERS, check_number, format_value


# --------------------------------------------------------------------------- options
@dataclass(frozen=True)
class Option:
    """One option: a number in [low, high] (``integer``: a count), a choice among
    ``choices``, a switch (``default`` a bool) or a text (an address; ``text``).

    ``help`` is what it means, as its flag's help says it (units as a reader writes
    them: "[s/m]", "in tau"); ``default`` None means "chosen at run time"
    (``default_text`` says how); ``units`` as in a NetCDF ``units`` attribute, ``tau``
    for the atlas's dimensionless time, "" for a choice, a count or a ratio; ``flags``:
    the command-line spelling where it is not ``--name`` with dashes; ``tables``: the
    scene tables that may hold it."""

    name: str
    default: Any
    help: str
    units: str = ""
    choices: tuple[str, ...] = ()
    low: float = -math.inf
    high: float = math.inf
    integer: bool = False
    text: bool = False
    default_text: str = ""
    flags: tuple[str, ...] = ()
    tables: tuple[str, ...] = ()

    @property
    def flag(self) -> str:
        """The command-line flag (``--t-end``)."""
        return self.flags[0] if self.flags else "--" + self.name.replace("_", "-")

    @property
    def range_text(self) -> str:
        """What the option takes, in words (``1e-13 ... 0.1``, ``eq53, stribeck``)."""
        if self.choices:
            return ", ".join(self.choices)
        if self.text or isinstance(self.default, bool):
            return ""
        low, high = format_value(self.low), format_value(self.high)
        if self.integer:
            return f"integer {low} ... {high}" if math.isfinite(self.high) else f"integer >= {low}"
        if self.low == 0.0 and not math.isfinite(self.high):
            return "> 0"
        return f"{low} ... {high}"

    def cli_help(self, default: bool = True) -> str:
        """The flag's help: meaning (and the choices), default (``[default 0.01]``; not
        with ``default`` False: the command line shows it itself)."""
        text = self.help
        if self.choices and not all(c in self.help for c in self.choices):
            text += f": {', '.join(self.choices)}"
        if not default:
            pass
        elif self.default_text:
            text += f" [default: {self.default_text}]"
        elif self.default is not None and not isinstance(self.default, bool):
            text += f" [default: {format_value(self.default) if isinstance(self.default, float) else self.default}]"
        return text + "."

    def check(self, value: Any) -> Any:
        """``value`` checked (a choice, a count, a number in range; None: the default), or
        :class:`InputError` naming the option."""
        if value is None:
            return self.default
        if self.choices:
            if value not in self.choices:
                raise InputError(self.name, f"must be one of {', '.join(self.choices)}; got {str(value)[:40]!r}")
            return value
        if self.text:
            return str(value)
        x = check_number(self.name, value)
        if self.integer and (not float(x).is_integer() or isinstance(value, float) and not value.is_integer()):
            raise InputError(self.name, f"must be an integer, got {format_value(x)}")
        if not (self.low <= x <= self.high):
            raise InputError(self.name, f"must be in [{format_value(self.low)}, {format_value(self.high)}], "
                                        f"got {format_value(x)}")
        return int(x) if self.integer else x


def _table(*options: Option) -> dict[str, Option]:
    return {o.name: o for o in options}


# ------------------------------------------------ the friction law and its realisation
#: The friction law of Eq. 53 and the realisation's free choices
#: (:func:`sprag_atlas.simulate.realise.realise`); alpha, decay_rate and kinetic_ratio
#: also shape the nonlinear atlas's law.
ALPHA = Option("alpha", 100.0, "Eq. 53's regularisation rate [s/m]", "s m-1", low=1e-6, high=1e12,
               tables=("law", "nonlinear"))  # 100x the decay rate: the rise is 1 % of the fall's width
DECAY_RATE = Option("decay_rate", 1.0, "Eq. 53's decay rate mu_s -> mu_k [s/m]", "s m-1", low=1e-6, high=1e6,
                    tables=("law", "nonlinear"))
KINETIC_RATIO = Option("kinetic_ratio", 0.5, "mu_k/mu_s of the falling law", low=1e-6, high=1e6,
                       tables=("law", "nonlinear"))
#: A measured friction curve (issue 27; sprag_atlas.simulate.table): a design's mu0 and C_mu
#: at its disc speed V, and a run's law in the slip phases (the event-driven method)
FRICTION_TABLE = Option("friction_table", None, "A measured friction curve, a CSV of sliding speed [m/s] and mu "
                        "(PCHIP-interpolated): the law of the slip phases instead of Eq. 53, scaled so that "
                        "mu(V) = mu0 at the belt speed V, which it needs; mu_s its value at v -> 0 unless given",
                        text=True, default_text="Eq. 53", tables=("law",))
#: mu_s: Eq. 53's (a simulation's [law]), or a friction table's stiction (also a design's
#: nonlinear runs on a table, [nonlinear]: there only with a table)
MU_STATIC = Option("mu_static", None, "mu_s of Eq. 53 (with a friction table: its stiction)", default_text="scaled to mu0",
                   tables=("law",))
LAW: dict[str, Option] = _table(
    MU_STATIC,
    Option("mu_kinetic", None, "mu_k of Eq. 53", default_text="scaled to mu0", tables=("law",)),
    ALPHA, DECAY_RATE, KINETIC_RATIO,
    Option("belt_speed", None, "Belt speed V [m/s]", "m s-1", low=0.0, default_text="1/decay_rate",
           tables=("law",)),
    # m = 1 kg and k2 = 1 N/m: physical time t [s] is then the atlas's tau
    Option("mass", 1.0, "Mass m [kg]", "kg", low=0.0, tables=("law",)),
    Option("lateral_stiffness", 1.0, "Lateral stiffness k2 [N/m]", "N m-1", low=0.0, tables=("law",)),
    Option("preload", 1.0, "Pre-load L [N] where beta = 0 leaves it free (Eq. 14)", "N", low=0.0, tables=("law",)),
    FRICTION_TABLE,
)

# ------------------------------------------------------------------ time-domain runs
#: The integrators (:mod:`sprag_atlas.simulate.integrate`): scipy's, and the event-driven one.
SMOOTH_METHODS: tuple[str, ...] = ("RK45", "DOP853", "Radau", "BDF", "LSODA")
EVENT_DRIVEN = "event-driven"
#: rtol 1e-6: with it the event-driven method gives the limit cycle's period and amplitude
#: to <= 1.2e-7 and 6e-7 of its rtol-1e-12 reference (benchmarks/bench_integrators.py)
RTOL = Option("rtol", 1e-6, "Relative tolerance of the integration", low=1e-13, high=0.1,
              tables=("simulate", "nonlinear"))
#: the run's length: long enough for the paper's cycles to settle (Figs. 15-17)
T_END = Option("t_end", 300.0, "Run length in tau = t sqrt(k2/m)", "tau", low=0.0, tables=("simulate", "nonlinear"))
PERTURBATION = Option("perturbation", 0.01, "The small start's x'(0)/V", low=-1.0, high=1.0,
                      tables=("simulate", "nonlinear"))
#: measured on the paper's Case V: the default run takes 1,000 (event-driven) to 20,000
#: (Radau) steps; one that cannot finish ends after about 5 s (LSODA) to 45 s (Radau)
MAX_STEPS = Option("max_steps", 100_000, "Step budget (scene key max_steps): a run that needs more ends with one "
                   "error line, exit 2", low=1, integer=True, tables=("simulate", "nonlinear"))
SIMULATE: dict[str, Option] = _table(
    Option("method", EVENT_DRIVEN, "Integrator", choices=SMOOTH_METHODS + (EVENT_DRIVEN,), tables=("simulate",)),
    RTOL, T_END, PERTURBATION,
    Option("output_step", 0.05, "Sampling step in tau", "tau", low=0.0, tables=("simulate",)),
    MAX_STEPS,
    # 10^7 samples are 490 MB of 1-DOF time series (the default run has 6,001)
    Option("max_samples", 10_000_000, "Limit on the samples, t_end/output_step + 1, checked before the run "
           "(scene key max_samples)", low=1, integer=True, tables=("simulate",)),
)
#: The longest run of one that goes on until it settles (:mod:`sprag_atlas.simulate.settle`): ten default runs.
SETTLE_T_END = Option("t_end", 10 * T_END.default, "Longest run in tau = t sqrt(k2/m)", "tau", low=0.0)
#: The run options of a design's simulation (``design --simulate``, ``api.simulate`` of a
#: design): a design is in physical units, so its run length and output step are in
#: seconds (each converted to tau by its scale, :data:`.designs.SI_OPTIONS`); the others
#: are :data:`SIMULATE`'s.  The atlas's own ``simulate`` keeps tau.
_T = "T = sqrt(m/k2)"
DESIGN_SIMULATE: dict[str, Option] = {
    **SIMULATE,
    "t_end": Option("t_end", None, "The longest run [s] (the run goes on until it settles)", "s", low=0.0,
                    default_text=f"{format_value(SETTLE_T_END.default)} T, {_T}, the atlas's "
                                 f"{format_value(SETTLE_T_END.default)} tau"),
    "output_step": Option("output_step", None, "Sampling step [s]", "s", low=0.0,
                          default_text=f"{format_value(SIMULATE['output_step'].default)} T, {_T}"),
}
#: Options of the simulation scenes' tables that are counts (integers >= 1).
RUN_COUNT_KEYS: tuple[str, ...] = tuple(n for n, o in SIMULATE.items() if o.integer)

# ------------------------------------------------------------- the nonlinear atlas
#: The keys of ``[nonlinear]``: the law, the realisation's free choices (as the
#: simulation scenes' [law]), the run (as [simulate]), the ladder of coexistence.
NONLINEAR: dict[str, Option] = _table(
    Option("law", "eq53", "Friction law: Eq. 53, or the Stribeck-type extension", choices=("eq53", "stribeck"),
           tables=("nonlinear",)),
    Option("method", EVENT_DRIVEN, "Alpha -> infinity with exact stick/slip, or the smooth law",
           choices=(EVENT_DRIVEN, "smooth"), tables=("nonlinear",)),
    RTOL,
    replace(T_END, help="Longest run [tau]", low=1e-3, high=1e7),
    replace(PERTURBATION, low=1e-12, high=1.0),
    Option("rungs", 4, "Initial disturbances of the coexistence ladder", low=1, high=64, integer=True,
           tables=("nonlinear",)),
    # 3: as the simulations' own test (simulate/integrate.py); at most the kernels' MAX_CYCLES, 16
    Option("cycles", 3, "Cycles the limit-cycle test compares (their periods and amplitudes agree to 1e-3)",
           low=1, high=16, integer=True, tables=("nonlinear",)),
    replace(MAX_STEPS, high=1e9),
    ALPHA, DECAY_RATE, KINETIC_RATIO,
    Option("stribeck_speed", 1.0, "Stribeck speed v_s [m/s]", "m s-1", low=1e-6, high=1e6, tables=("nonlinear",)),
    # c v_s / mu_s = 0.1: the minimum at v_s ln 5 = 1.61 v_s with mu_k/mu_s = 1/2
    Option("viscous_ratio", 0.1, "c v_s/mu_s of the Stribeck law", low=1e-9, high=1.0, tables=("nonlinear",)),
    replace(MU_STATIC, help="Stiction mu_s of a friction table's runs (a design with a friction table only)",
            default_text="the table's value at v -> 0", low=1e-9, high=1e3, tables=("nonlinear",)),
)

#: The tables of the scene files, by name.
TABLES: dict[str, dict[str, Option]] = {"law": LAW, "simulate": SIMULATE, "nonlinear": NONLINEAR}
#: The keys of each table (the names a scene file may use).
LAW_KEYS: tuple[str, ...] = tuple(LAW)
RUN_KEYS: tuple[str, ...] = tuple(SIMULATE)
NONLINEAR_KEYS: dict[str, Option] = NONLINEAR


def check_nonlinear(table: Any) -> dict[str, Any]:
    """The ``[nonlinear]`` table checked, every key filled in (defaults), or InputError."""
    if table is None:
        table = {}
    if not isinstance(table, dict):
        raise InputError("nonlinear", f"must be a table, got {str(table)[:40]!r}")
    for name in table:
        if name not in NONLINEAR:
            raise InputError("nonlinear", f"unknown key {name!r}; allowed: {', '.join(NONLINEAR)}")
    out = {name: key.check(table.get(name, key.default)) for name, key in NONLINEAR.items()}
    if out["law"] == "stribeck" and out["kinetic_ratio"] + out["viscous_ratio"] >= 1.0:
        raise InputError("viscous_ratio", "the Stribeck law needs kinetic_ratio + viscous_ratio < 1, so that it "
                         f"falls and then rises; got {format_value(out['kinetic_ratio'])} + "
                         f"{format_value(out['viscous_ratio'])}")
    return out


def check_table_runs(nonlinear: dict[str, Any]) -> None:
    """InputError where a friction table (:data:`FRICTION_TABLE`, issue 27) cannot be the law
    of the runs of a checked ``[nonlinear]`` table: it replaces the law (no Stribeck) and
    is the law of the event-driven runs' slip phases (the smooth method regularises a law)."""
    if nonlinear["method"] != EVENT_DRIVEN:
        raise InputError("method", f"a friction table is the law of the {EVENT_DRIVEN} runs' slip phases (exact "
                                   f"stick and slip); {nonlinear['method']} integrates a regularised law")
    if nonlinear["law"] != NONLINEAR["law"].default:
        raise InputError("law", f"a friction table is the law of the runs; law = {nonlinear['law']!r} cannot be "
                                "used with it")


def check_law_runs(nonlinear: dict[str, Any], table: bool) -> None:
    """InputError where a checked ``[nonlinear]`` table does not fit the runs' law: a
    friction table's (:func:`check_table_runs`), or Eq. 53 / Stribeck, whose mu_s follows
    mu0 at every point, so that ``mu_static`` (a table's stiction) has no meaning there."""
    if table:
        check_table_runs(nonlinear)
    elif nonlinear.get("mu_static") is not None:
        raise InputError("mu_static", "is the stiction of a friction table's runs (a design with a friction table); "
                                      f"the {nonlinear['law']} law's mu_s follows mu0 at every point")


# ------------------------------------------------------------- how a run runs
#: Local worker threads at most (the kernels release the GIL).
MAX_WORKERS = 256
#: Blocks are also the HDF5 chunks, which HDF5 limits to 4 GiB: 2**26 points keep the
#: largest (2-DOF eigenvalues, 4 float64 roots a point) at 2 GiB.
MAX_CHUNK_POINTS = 2**26
#: Twice the largest sweep the README runs (10^9 points in benchmarks/bench_billion.py):
#: about 40 s and 2 GB of output regime-only, an hour and 150 GB with every 2-DOF output.
DEFAULT_MAX_POINTS = 2 * 10**9
EXECUTION: dict[str, Option] = _table(
    Option("workers", 2, f"Worker threads (local scheduler), 1..{MAX_WORKERS}", low=1, high=MAX_WORKERS,
           integer=True),
    Option("scheduler", None, "Address of a dask.distributed scheduler, e.g. tcp://127.0.0.1:8786", text=True,
           default_text="local threads"),
    # 30 s: a cluster's scheduler answers in well under a second; a worker may take a while to join
    Option("scheduler_timeout", 30.0, "Seconds to wait for the scheduler to answer, and for a worker while the "
           "cluster has none; then exit 2 with one line", "s", low=0.0, high=24 * 3600.0),
    Option("chunk_points", None, "Points per block (and per HDF5 chunk)", low=1, high=MAX_CHUNK_POINTS,
           integer=True, default_text="about 32 MiB of outputs a block, a power of two up to 2^20; smaller for "
           "grids that would give fewer than 16 blocks a worker"),
    # zlib level 1 + shuffle: most of the size reduction of higher levels and of zstd at a
    # fraction of their write time (sprag_atlas.store)
    Option("compression", "zlib", "none, zlib (level 1 + shuffle) or zstd", choices=("none", "zlib", "zstd")),
    Option("complevel", 1, "Compression level", low=0, high=9, integer=True),
    Option("dtype", "float64", "float64 or float32 for the float variables", choices=("float64", "float32")),
    Option("max_points", DEFAULT_MAX_POINTS, "Refuse grids of more points than this (checked before anything "
           "is built)", low=1, integer=True),
)

# ------------------------------------------------- traced boundaries and critical values
TRACE: dict[str, Option] = _table(
    Option("tol", 1e-12, "Every vertex within this of the true curve, relative to the axis' span in its own "
           "scale (log for a log axis)", low=0.0, high=0.1),
    Option("resolution", 1.0 / 64, "Smallest feature the coarse pass is guaranteed to see: every region "
           "containing a square of this side (relative to the spans) is found", low=1e-6, high=0.5),
    Option("refine", 3, "Fine cells per coarse cell where labels change: 2^REFINE along each axis (the "
           "polylines' node spacing)", low=0, high=8, integer=True),
    Option("fold", "auto", "Other axis over which the crossings' maxima and minima are located (auto: the first "
           "with 3 or more values; none: no extrema)", text=True),
    Option("chunk_points", 2**16, "Points a task", low=1, high=MAX_CHUNK_POINTS, integer=True),
)


def flag_of(name: str) -> str:
    """The command-line flag of an option or a parameter (``t_end`` -> ``--t-end``,
    ``C_mu`` -> ``--C-mu``): how the CLI shows a name a message gives
    (:func:`sprag_atlas.errors.name`)."""
    for registry in (ALL_PARAMETERS, EXECUTION, TRACE, *TABLES.values()):
        if name in registry:
            return registry[name].flag
    return "--" + name.replace("_", "-")


def option(table: str, name: str) -> Option:
    """The option ``name`` of registry ``table`` ("law", "simulate", "nonlinear",
    "execution", "trace")."""
    registry = {**TABLES, "execution": EXECUTION, "trace": TRACE}[table]
    return registry[name]

