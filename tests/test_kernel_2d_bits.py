"""The 2-DOF kernel bit for bit against its stored outputs (tests/reference/kernel_2d.npz).

The reference holds every output as the kernel computes them since its roots come from
the modal form's Newton started directly (tests/reference/make_kernel_2d.py): a speed-up
must keep the arithmetic of every point, so that every bit of every output stays.  A
change of method may change bits only as that one did, checked against the outputs of
main 8570ea1 (kernel_2d_8570ea1.npz, before the kernel was made faster): every label and
flag the same, every NaN where it was, and no value moved beyond rounding.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

REF = Path(__file__).parent / "reference"
sys.path.insert(0, str(REF))

import make_kernel_2d  # noqa: E402


@pytest.fixture(scope="module")
def stored():
    with np.load(REF / "kernel_2d.npz") as d:
        return {k: d[k] for k in d.files}


def test_every_output_is_bit_identical(stored):
    seen = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for case, res in make_kernel_2d.cases():
            for name, v in res.items():
                want = stored[f"{case}/{name}"]
                assert v.dtype == want.dtype and v.shape == want.shape, (case, name)
                assert v.tobytes() == want.tobytes(), (case, name)
                seen += 1
    assert seen == len(stored)


#: how far a value may move from 8570ea1's (a few roundings): roots, growth rate and
#: frequency relative to the largest root's modulus, damping ratios absolutely; the
#: largest moves seen were 2.7e-15 (an extreme point's growth rate and its damping ratio)
ROOTS_TOLERANCE = 2e-14


def test_labels_kept_and_values_within_rounding_of_8570ea1():
    with np.load(REF / "kernel_2d_8570ea1.npz") as d:
        before = {k: d[k] for k in d.files}
    moved = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for case, res in make_kernel_2d.cases():
            modulus = np.abs(res["eig_real"] + 1j * res["eig_imag"]).max(axis=-1)
            for name, v in res.items():
                want = before[f"{case}/{name}"]
                assert v.dtype == want.dtype and v.shape == want.shape, (case, name)
                if v.dtype.kind != "f" or name == "normal_force_ratio":
                    assert v.tobytes() == want.tobytes(), (case, name)  # labels, flags, N/L
                    continue
                np.testing.assert_array_equal(np.isnan(v), np.isnan(want), err_msg=f"{case}/{name}")
                scale = 1.0 if "damping_ratio" in name else (
                    modulus[..., None] if v.ndim > modulus.ndim else modulus)
                ok = ~np.isnan(want)
                worst = (np.abs(v - want) / scale)[ok].max(initial=0.0)
                assert worst <= ROOTS_TOLERANCE, (case, name, worst)
                moved += int((v[ok] != want[ok]).sum())
    assert moved > 0  # the method did change bits: otherwise this test compares nothing new


def test_reference_covers_roots_at_beta_nonzero(stored):
    """What the cube pins: the roots at beta != 0 of every dynamic label, and flagged points."""
    from sprag_atlas.models import regimes as R

    beta = make_kernel_2d.grid_axes()[0][2][1]
    code = stored["grid/regime"][:, :, beta != 0]
    for label in (R.SINK, R.SOURCE, R.SPIRAL_IN, R.SPIRAL_OUT):
        assert (code == label).any(), label
    assert np.isfinite(stored["grid/eig_real"][:, :, beta != 0]).mean() > 0.5
    assert all(stored[f"extremes_{kind}/ill_conditioned"].any() for kind in (0, 1))
