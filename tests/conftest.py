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
