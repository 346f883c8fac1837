"""The 2-DOF kernel bit for bit against its stored outputs (tests/reference/kernel_2d.npz).

The reference holds every output as main 8570ea1 computed it, before the kernel was made
faster (tests/reference/make_kernel_2d.py): a speed-up must keep the arithmetic of
every point, so that every bit of every output stays.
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


def test_reference_covers_roots_at_beta_nonzero(stored):
    """What the cube pins: the roots at beta != 0 of every dynamic label, and flagged points."""
    from sprag_atlas.models import regimes as R

    beta = make_kernel_2d.grid_axes()[0][2][1]
    code = stored["grid/regime"][:, :, beta != 0]
    for label in (R.SINK, R.SOURCE, R.SPIRAL_IN, R.SPIRAL_OUT):
        assert (code == label).any(), label
    assert np.isfinite(stored["grid/eig_real"][:, :, beta != 0]).mean() > 0.5
    assert all(stored[f"extremes_{kind}/ill_conditioned"].any() for kind in (0, 1))
