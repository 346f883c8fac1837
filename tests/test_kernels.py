"""Grid kernels: sub-blocks bit-identical to slices, any axis order, grids vs points."""

from __future__ import annotations

import numpy as np
import pytest

from sprag_atlas.models import evaluate_grid, evaluate_grid_into, evaluate_points
from sprag_atlas.errors import InputError

FULL = ("regime", "growth_rate", "frequency", "eigenvalues", "normal_force_ratio")
AXES = {
    "eps": np.linspace(-2.5, 1.5, 23),
    "sigma": np.geomspace(0.01, 5, 17),
    "beta": np.linspace(-2, 2, 9),
    "gamma": np.array([0.4, 1.0, 3.0]),
}


@pytest.mark.parametrize("model", ["1d", "2d"])
def test_sub_blocks_are_bit_identical_slices(model):
    names = ["eps", "sigma", "beta"] + (["gamma"] if model == "2d" else [])
    axes = [(n, AXES[n]) for n in names]
    whole = evaluate_grid(model, axes, {"mu0": 0.7}, FULL)
    sl = (slice(3, 11), slice(0, 17, 1), slice(4, 5)) + ((slice(1, 3),) if model == "2d" else ())
    sub = evaluate_grid(model, [(n, v[s]) for (n, v), s in zip(axes, sl)], {"mu0": 0.7}, FULL)
    for k, v in sub.items():
        assert np.array_equal(v, whole[k][sl], equal_nan=True), k


@pytest.mark.parametrize("model", ["1d", "2d"])
def test_axis_order_and_points_agree_with_the_grid(model):
    names = ["eps", "sigma", "beta"] + (["gamma"] if model == "2d" else [])
    axes = [(n, AXES[n]) for n in names]
    whole = evaluate_grid(model, axes, {"mu0": 0.7}, FULL)
    rev = evaluate_grid(model, axes[::-1], {"mu0": 0.7}, FULL)
    perm = tuple(range(len(names)))[::-1]
    for k in ("regime", "growth_rate", "normal_force_ratio", "ill_conditioned"):
        assert np.array_equal(np.transpose(rev[k], perm), whole[k], equal_nan=True), k
    mesh = np.meshgrid(*[v for _, v in axes], indexing="ij")
    pts = evaluate_points(model, FULL, mu0=0.7, **{n: m for n, m in zip(names, mesh)})
    for k, v in pts.items():
        assert np.array_equal(v, whole[k], equal_nan=True), k


def test_fixed_mu0_as_an_axis_and_theta_geometry():
    theta = np.linspace(5, 175, 31)
    mu0 = np.array([0.3, 0.7, 1.2])
    a = evaluate_grid("1d", [("mu0", mu0), ("theta", theta)], {"sigma": 0.3, "beta": -0.5}, FULL)
    for i, m in enumerate(mu0):
        b = evaluate_grid("1d", [("theta", theta)], {"mu0": m, "sigma": 0.3, "beta": -0.5}, FULL)
        for k, v in b.items():
            assert np.array_equal(v, a[k][i], equal_nan=True), k


@pytest.mark.parametrize("model", ["1d", "2d"])
def test_reused_buffers_give_the_same_values(model):
    # the engine hands a written block's arrays back to evaluate_grid
    names = ["eps", "sigma", "beta"] + (["gamma"] if model == "2d" else [])
    axes = [(n, AXES[n]) for n in names]
    fresh = evaluate_grid(model, axes, {"mu0": 0.7}, FULL)
    other = [(n, v[::-1] * 1.01) for n, v in axes]  # same shapes, other values
    buffers = evaluate_grid(model, other, {"mu0": 0.7}, FULL)
    addresses = {k: v.__array_interface__["data"][0] for k, v in buffers.items()}
    reused = evaluate_grid_into(buffers, model, axes, {"mu0": 0.7}, FULL)
    for k, v in fresh.items():
        assert np.array_equal(v, reused[k], equal_nan=True), k
        assert reused[k].__array_interface__["data"][0] == addresses[k], k  # really reused


@pytest.mark.parametrize("model", ["1d", "2d"])
def test_output_subsets_agree_with_the_full_evaluation(model):
    # without "eigenvalues" the roots are not stored at all; what is returned must be
    # the same values, and a long row split across tiles must not shift anything
    names = ["eps", "sigma", "beta"] + (["gamma"] if model == "2d" else [])
    axes = [(n, AXES[n]) for n in names] + [("mu0", np.linspace(0.2, 1.4, 61))]
    whole = evaluate_grid(model, axes, {}, FULL)
    for outputs in (("regime",), ("growth_rate",), ("regime", "frequency"),
                    ("normal_force_ratio",), ("eigenvalues",)):
        part = evaluate_grid(model, axes, {}, outputs)
        assert ("eig_real" in part) == ("eigenvalues" in outputs)
        for k, v in part.items():
            assert np.array_equal(v, whole[k], equal_nan=True), (outputs, k)


@pytest.mark.parametrize("evaluate", ["evaluate_points", "evaluate_grid"])
@pytest.mark.parametrize("dtype", ["int8", "float16", "bogus", object])
def test_both_entry_points_refuse_a_dtype_that_is_not_a_float_dtype_of_the_vocabulary(evaluate, dtype):
    # before: evaluate_points(dtype="int8") wrote float results into an int8 array
    import sprag_atlas.models as models

    with pytest.raises(InputError) as err:
        if evaluate == "evaluate_points":
            models.evaluate_points("1d", ("growth_rate",), dtype=dtype, eps=0.5, sigma=1.0, beta=0.0, mu0=0.7)
        else:
            models.evaluate_grid("1d", [("eps", [0.5])], {"sigma": 1.0, "beta": 0.0, "mu0": 0.7},
                                 ("growth_rate",), dtype=dtype)
    assert err.value.field == "dtype" and "float64, float32" in err.value.message


@pytest.mark.parametrize("evaluate", ["evaluate_points", "evaluate_grid"])
def test_both_entry_points_refuse_nonlinear_outputs(evaluate):
    # before: evaluate_grid("1d", ..., ["response"]) returned an array nothing had
    # written (whatever np.empty held); those outputs come from one run a point
    import sprag_atlas.models as models

    with pytest.raises(InputError) as err:
        if evaluate == "evaluate_points":
            models.evaluate_points("1d", ("regime", "response"), eps=0.5, sigma=1.0, beta=-0.1, mu0=0.7)
        else:
            models.evaluate_grid("1d", [("eps", [0.5, 0.6])], {"sigma": 1.0, "beta": -0.1, "mu0": 0.7},
                                 ("cycle_period",))
    assert err.value.field == "vars" and "sprag_atlas.sweep" in err.value.message
