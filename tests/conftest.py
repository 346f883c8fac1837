"""Shared fixtures for the scene, store, engine and CLI tests."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def sweeps_dir() -> Path:
    """The example scenes shipped in sweeps/."""
    return REPO / "sweeps"


def listing(directory: Path) -> list[str]:
    """Every file name in ``directory`` (hidden temporary files included)."""
    return sorted(p.name for p in directory.iterdir())


def assert_bitwise_equal(a, b) -> None:
    """Two datasets hold the same variables, equal bit for bit (NaNs included)."""
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        x, y = a[name].values, b[name].values
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), name
