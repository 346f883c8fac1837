"""The options of every kind of run (sprag_atlas.vocabulary.options): one entry each,
read by the physics modules, the scenes and the command line."""

from __future__ import annotations

import math

import pytest

from sprag_atlas import vocabulary as V
from sprag_atlas.errors import InputError

REGISTRIES = {**V.TABLES, "execution": V.EXECUTION, "trace": V.TRACE}


@pytest.mark.parametrize("table", list(REGISTRIES))
def test_every_default_passes_its_own_check(table):
    for name, option in REGISTRIES[table].items():
        assert option.name == name
        if option.default is None:
            assert option.default_text, name  # "chosen at run time" says how
            continue
        assert option.check(option.default) == option.default, name


def test_an_option_in_two_tables_is_one_entry():
    # rtol and alpha are written once, whichever table holds them
    assert V.SIMULATE["rtol"] is V.NONLINEAR["rtol"]
    assert V.LAW["alpha"] is V.NONLINEAR["alpha"]
    assert V.NONLINEAR["t_end"].default == V.SIMULATE["t_end"].default
    assert V.SETTLE_T_END.default == 10 * V.SIMULATE["t_end"].default
    for table, options in V.TABLES.items():
        assert all(table in o.tables for o in options.values()), table


def test_the_physics_reads_its_defaults_from_the_vocabulary():
    import importlib
    import inspect

    from sprag_atlas.simulate import batch, coexistence, integrate, laws, settle

    realise = importlib.import_module("sprag_atlas.simulate.realise")  # (the package exports a function of that name)

    assert integrate.DEFAULT_T_END == V.SIMULATE["t_end"].default
    assert integrate.METHODS == V.SIMULATE["method"].choices
    assert settle.DEFAULT_MAX_T_END == V.SETTLE_T_END.default
    assert coexistence.DEFAULT_RUNGS == V.NONLINEAR["rungs"].default
    assert laws.LAW_NAMES == V.NONLINEAR["law"].choices
    assert batch.BATCH_METHODS == V.NONLINEAR["method"].choices
    sig = inspect.signature(integrate.simulate).parameters
    for name in ("method", "rtol", "t_end", "perturbation", "output_step", "max_steps", "max_samples"):
        assert sig[name].default == V.SIMULATE[name].default, name
    sig = inspect.signature(realise.realise).parameters
    for name in ("alpha", "decay_rate", "kinetic_ratio", "mass", "lateral_stiffness", "preload"):
        assert sig[name].default == V.LAW[name].default, name


@pytest.mark.parametrize("value, message", [
    (0.5, "must be in [1e-13, 0.1], got 0.5"),
    ("x", "must be a number, got 'x'"),
    (math.inf, "must be a finite number, got inf"),
])
def test_one_check_one_message(value, message):
    with pytest.raises(InputError) as err:
        V.NONLINEAR["rtol"].check(value)
    assert (err.value.field, err.value.message) == ("rtol", message)


def test_counts_and_choices_are_checked():
    assert V.NONLINEAR["rungs"].check(8.0) == 8 and isinstance(V.NONLINEAR["rungs"].check(8.0), int)
    with pytest.raises(InputError, match="must be an integer, got 2.5"):
        V.NONLINEAR["rungs"].check(2.5)
    with pytest.raises(InputError, match="must be one of eq53, stribeck; got 'coulomb'"):
        V.NONLINEAR["law"].check("coulomb")


def test_flags_and_help_come_from_the_entry():
    assert V.SIMULATE["t_end"].flag == "--t-end"
    assert V.SIMULATE["perturbation"].cli_help() == "The small start's x'(0)/V [default: 0.01]."
    assert V.LAW["belt_speed"].cli_help() == "Belt speed V [m/s] [default: 1/decay_rate]."
    assert V.SIMULATE["method"].cli_help().startswith("Integrator: RK45, DOP853, ")
    assert V.PHYSICAL["C_mu"].flag == "--C-mu" and V.PHYSICAL["kc"].flag == "--kc"
