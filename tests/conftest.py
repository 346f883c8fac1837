"""Shared fixtures for the scene, store, engine and CLI tests."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: ``scheduler_kwargs`` of the tests' ``distributed.LocalCluster``s (dashboard_address=None):
#: the scheduler's HTTP server (health and metrics routes, which it starts even without a
#: dashboard) on a port the system picks, not 8787, which a concurrent test's cluster (the
#: tests run in two processes) or another program may hold (a UserWarning, then a random port)
NO_DASHBOARD_PORT = {"dashboard_address": "127.0.0.1:0"}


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


def pytest_sessionstart(session) -> None:
    """Compile the package's bytecode once, before any test: the tests' subprocesses
    (the CLI run as a user runs it) then read it, as an installed package's would be
    read.  Where ``PYTHONDONTWRITEBYTECODE`` is set (these machines set it), each of
    them would otherwise compile every source file it imports, 0.1-0.3 s a process
    (measured: ``point`` 0.78 s of CPU against 0.47 s).  ``py_compile`` writes the files
    whatever that setting says; ``__pycache__`` is ignored by git."""
    import compileall

    compileall.compile_dir(REPO / "sprag_atlas", quiet=2)
