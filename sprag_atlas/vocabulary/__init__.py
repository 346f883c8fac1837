"""The vocabulary of sprag-atlas, written once: models, parameters, outputs, and the
one check of a parameter's values.

Every layer reads these tables -- the models (which parameters and outputs a model
has, how many roots), the scenes (names, defaults, order), the engine and the plan
(bytes a point), the store (NetCDF names, units, long_name), the CLI (help texts) --
and none repeats them.  This package sits at the bottom of the layer stack, beside
:mod:`sprag_atlas.errors`: it imports only the errors (numpy where a function uses it), so that
:mod:`sprag_atlas.models` can read it without importing upward (and without the
compiled kernels, or numpy, loading when the CLI only prints its help).

Parameters (paper symbols, see the README's table):

========  =========================================================  ========  ========
name      meaning                                                    units     default
========  =========================================================  ========  ========
eps       sprag parameter 1 - mu0 tan(theta) (Eq. 12)                1         --
theta     inclination angle, 0 < theta < 180 (instead of eps)        degree    --
mu0       friction coefficient at steady sliding, > 0 (Eq. 7)        1         0.7
sigma     stiffness ratio k2/k, > 0 (Eq. 33)                         1         0.3
beta      friction-velocity slope C_mu L / sqrt(m k2) (Eq. 14)       1         0
gamma     contact stiffness ratio kc/k, > 0 (Eq. 34), 2d only        1         1
zeta_x    damping ratio c_x/(2 sqrt(m k2)) along the sliding direction 1       0
zeta_y    damping ratio c_y/(2 sqrt(m k2)) along the normal, 2d only 1         0
========  =========================================================  ========  ========

The dampers (zeta_x, zeta_y; issue 27) are 0 where a scene leaves them out and are
then not filled in, so an undamped scene's files are those of the undamped models.

The supported ranges (:attr:`Parameter.range_text`) and why they end where they do:
:mod:`sprag_atlas.models.ranges`.

The physical parameters of a design (:data:`PHYSICAL`: these, and theta and mu0 as
above, the same entries), mapped to the atlas's by :mod:`sprag_atlas.models.dimensional`:

========  =========================================================  ========
name      meaning                                                    units
========  =========================================================  ========
m         mass                                                       kg
k         stiffness of the inclined spring                           N m-1
k2        stiffness of the lateral spring                            N m-1
kc        contact stiffness, 2d only                                 N m-1
L         normal pre-load                                            N
C_mu      friction-velocity slope d mu/d V_rel at V (Eq. 9)          s m-1
c_x       viscous damper along the sliding direction (none if left out) N s m-1
c_y       viscous damper along the normal, 2d only (none if left out) N s m-1
V         belt speed (simulations; designs with a friction table)    m s-1
========  =========================================================  ========
"""

from __future__ import annotations

from . import designs
from .figures import DEFAULT_QUALITY, FIGURES, QUALITIES, figures_text, qualities_text
from .models import (
    DESIGN_MODELS,
    MODELS,
    RUN_MODELS,
    Model,
    check_geometry,
    check_model,
    check_output,
    check_parameter,
)
from .options import (
    DEFAULT_MAX_POINTS,
    DESIGN_SIMULATE,
    EVENT_DRIVEN,
    EXECUTION,
    FRICTION_TABLE,
    LAW,
    LAW_KEYS,
    MAX_CHUNK_POINTS,
    MAX_WORKERS,
    NONLINEAR,
    NONLINEAR_KEYS,
    RUN_COUNT_KEYS,
    RUN_KEYS,
    SETTLE_T_END,
    SIMULATE,
    SMOOTH_METHODS,
    TABLES,
    TRACE,
    Option,
    check_nonlinear,
    check_law_runs,
    check_table_runs,
    flag_of,
    option,
)
from .outputs import (
    ARRAYS,
    FLAG_REASONS,
    FLOAT_DTYPES,
    FORMER_OUTCOMES,
    LADDER_OUTPUTS,
    LEVEL_OUTPUTS,
    LEVEL_SIDES,
    NONLINEAR_OUTPUTS,
    OUTPUTS,
    REGIME_NAMES,
    RESPONSE_FLAGS,
    ROOT_LONG_NAME,
    RUN_STATUSES,
    SETTLING_STATES,
    STABILITY_NAMES,
    Array,
    Output,
    arrays_for,
    cycle_response,
    needs_roots,
    nonlinear_outputs,
)
from .parameters import (
    ALL_PARAMETERS,
    DAMPING,
    DEFAULTS,
    GEOMETRY,
    PARAMETERS,
    PHYSICAL,
    Parameter,
    check_friction_table,
    check_number,
    check_values,
    format_value,
    in_range,
)

from .files import FILE_KINDS, FileKind  # noqa: E402  (files.py reads the tables above)

__all__ = [
    "DEFAULT_QUALITY", "FIGURES", "QUALITIES", "figures_text", "qualities_text",
    "ALL_PARAMETERS", "ARRAYS", "DAMPING", "DEFAULTS", "DESIGN_MODELS", "DESIGN_SIMULATE", "DEFAULT_MAX_POINTS", "EVENT_DRIVEN", "EXECUTION", "FILE_KINDS",
    "FLAG_REASONS", "FLOAT_DTYPES", "FORMER_OUTCOMES", "FRICTION_TABLE", "FileKind", "GEOMETRY", "LADDER_OUTPUTS", "LAW", "LAW_KEYS", "LEVEL_OUTPUTS", "LEVEL_SIDES",
    "MAX_CHUNK_POINTS", "MAX_WORKERS", "MODELS", "NONLINEAR", "NONLINEAR_KEYS", "NONLINEAR_OUTPUTS", "OUTPUTS",
    "PARAMETERS", "PHYSICAL", "REGIME_NAMES", "RESPONSE_FLAGS", "ROOT_LONG_NAME", "STABILITY_NAMES", "RUN_COUNT_KEYS", "RUN_KEYS", "RUN_MODELS", "RUN_STATUSES", "SETTLE_T_END", "SETTLING_STATES", "SIMULATE", "SMOOTH_METHODS",
    "TABLES", "TRACE", "Array", "Model", "Option", "Output", "Parameter", "arrays_for", "check_geometry", "cycle_response",
    "check_model", "check_nonlinear", "check_law_runs", "check_table_runs", "designs", "flag_of", "check_friction_table", "check_number", "check_output", "check_parameter", "check_values",
    "format_value", "in_range", "needs_roots", "nonlinear_outputs", "option",
]
