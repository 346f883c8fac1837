"""Start-up: the command line imports a numerical package only in the command that needs it.

Before, ``import sprag_atlas.cli`` took 1.3 s: it imported the store, the engine,
scipy.optimize (through simulate.friction), numba (through models._cache) and the whole
simulate package before parsing a flag, so ``sprag-atlas --help`` took 1.5-1.7 s.
Checked in a fresh interpreter (``sys.modules``), so that the start-up cannot creep back.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

#: what a command line that has parsed nothing yet must not have imported
NUMERICAL = ("numba", "llvmlite", "scipy", "matplotlib", "dask", "distributed")


def _loaded(code: str) -> list[str]:
    """The top-level packages of :data:`NUMERICAL` (and xarray, netCDF4, pandas, mpmath,
    and pydantic, which Typer coerces parameters through) that
    ``code``, run in a fresh interpreter, leaves in ``sys.modules``."""
    probe = (f"{code}\nimport json, sys\n"
             "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules} & "
             f"{set(NUMERICAL) | {'xarray', 'netCDF4', 'pandas', 'mpmath', 'pydantic'}!r})))\n")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120,
                          env={k: v for k, v in os.environ.items() if k != "PYTHONSTARTUP"})
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.timeout(120)
def test_importing_the_cli_imports_no_numerical_package():
    assert _loaded("import sprag_atlas.cli") == []


@pytest.mark.timeout(120)
@pytest.mark.parametrize("args", [["--help"], ["sweep", "--help"], ["point", "--help"], ["simulate", "--help"],
                                  ["design", "--help"], ["plot", "--help"], ["critical", "--help"],
                                  ["--version"]])
def test_help_imports_no_numerical_package(args):
    code = ("import sprag_atlas.cli\n"
            f"rc = sprag_atlas.cli.app({args!r}, standalone_mode=False)\n"
            "assert rc == 0, rc\n")
    assert _loaded(code) == []


def _loaded_of(code: str, packages) -> list[str]:
    """Which of ``packages`` (top-level names) ``code``, run in a fresh interpreter, imports."""
    probe = (f"{code}\nimport json, sys\n"
             f"print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & {set(packages)!r})))\n")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300,
                          env={k: v for k, v in os.environ.items() if k != "PYTHONSTARTUP"})
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


#: every command, whose --help must not import numpy either (0.1 s of each help before)
COMMANDS = ("sweep", "point", "info", "plot", "figure", "atlas", "explore", "simulate", "design", "export",
            "boundaries", "critical")


def _python(code: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """``code`` run in a fresh interpreter; its exit status 0 is asserted."""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr
    return proc


@pytest.mark.timeout(300)
def test_no_help_imports_numpy_or_pydantic():
    # the vocabulary imported numpy, commands/simulate.py the store and the integrators,
    # verdict.py the export module's store (0.33 s of CPU of --help, now 0.16-0.2 s)
    from sprag_atlas.cli import app

    assert set(COMMANDS) == {c.name or c.callback.__name__ for c in app.registered_commands}
    code = ("import sprag_atlas.cli\n"
            f"for args in {[['--help']] + [[c, '--help'] for c in COMMANDS]!r}:\n"
            "    assert sprag_atlas.cli.app(args, standalone_mode=False) == 0, args\n")
    assert _loaded_of(code, {"numpy", "pydantic", *NUMERICAL}) == []


@pytest.mark.timeout(300)
def test_a_point_coerces_its_flags_without_pydantic():
    # Typer built a pydantic adapter for each parameter (0.1-0.2 s of CPU of every command);
    # sprag_atlas.commands.coercion coerces them itself
    code = ("import sprag_atlas.cli\n"
            "rc = sprag_atlas.cli.app(['point', '--model', '1d', '--eps', '0.5', '--sigma', '0.3', '--beta=-0.1'],"
            " standalone_mode=False)\n"
            "assert rc == 0, rc\n")
    assert _loaded_of(code, {"pydantic", "xarray", "pandas", "dask", "matplotlib"}) == []


@pytest.mark.timeout(300)
def test_a_point_loads_the_kernels_of_its_model_and_outputs_only():
    # before: one compiled 1-DOF loop held every output set and walk (36 s to compile a
    # first point); now a point compiles (or loads) one variant of it, and nothing of the
    # other models
    code = (
        "import json, sprag_atlas\n"
        "from sprag_atlas.models import kernels as K\n"
        "sprag_atlas.point('1d', eps=0.5, sigma=0.3, beta=-0.1)\n"
        "print(json.dumps({'variants': K.grid_1d_kernel.cache_info().currsize,\n"
        "                  'roots': K.grid_1d_kernel(K.ROOTS, K.TILES, K.CENTRE_NEVER).signatures != [],\n"
        "                  'other': [k.__name__ for k in (K.grid_2d, K.grid_static) if k.signatures]}))\n")
    proc = _python(code, timeout=300)
    assert json.loads(proc.stdout.strip().splitlines()[-1]) == {"variants": 1, "roots": True, "other": []}


def test_compile_variants_takes_every_variant_of_the_1d_loop(monkeypatch):
    # a build that must not compile later (the Docker image) compiles them all; here the
    # variants its grids take are recorded, nothing compiled
    from sprag_atlas import models
    from sprag_atlas.models import kernels as K

    taken = set()

    def record(variant, walk, centre):
        taken.add((variant, walk, centre))
        return lambda *args: None

    monkeypatch.setattr(K, "grid_1d_kernel", record)
    monkeypatch.setattr(K, "undecided_indices", lambda regime: np.empty(0, np.intp))
    for outputs, axes, fixed in models.variant_grids():
        models.evaluate_grid("1d", axes, {"mu0": 0.7, **fixed}, outputs)
    every = {(K.REGIME, walk, K.CENTRE_NEVER) for walk in (K.TILES, K.ALONG_BETA, K.ALONG_SIGMA)}
    for variant in (K.FULL, K.ROOTS):
        every |= {(variant, K.TILES, K.CENTRE_NEVER), (variant, K.TILES, K.CENTRE_ALWAYS),
                  (variant, K.ALONG_BETA, K.CENTRE_NEVER)}
        every |= {(variant, K.ALONG_SIGMA, c) for c in (K.CENTRE_NEVER, K.CENTRE_ALWAYS, K.CENTRE_ROWS)}
    assert taken == every and len(every) == 15


@pytest.mark.timeout(300)
def test_a_one_point_sweep_imports_no_xarray_pandas_matplotlib_or_dask(tmp_path):
    # the sweep command called api.sweep, which reopened the written file with xarray
    # (pandas, dask.array) only for the command to close it: 0.5 s of CPU of every sweep;
    # and a one-block sweep imported dask for its synchronous executor (0.1 s)
    out = tmp_path / "one.nc"
    code = ("import sprag_atlas.cli\n"
            "rc = sprag_atlas.cli.app(['sweep', '--model', '1d', '--eps', '0.5:0.5:1', '--sigma', '0.3', "
            f"'--beta=-0.1', '-o', {str(out)!r}, '--no-progress'], standalone_mode=False)\n"
            "assert rc == 0, rc\n"
            "import sys\n"
            "assert not [m for m in sys.modules if m.startswith(('dask.array', 'dask.dataframe'))]\n")
    assert _loaded_of(code, {"xarray", "pandas", "matplotlib", "pydantic", "distributed", "dask"}) == []
    assert out.stat().st_size > 0


@pytest.mark.timeout(120)
def test_the_console_entry_point_ends_without_the_interpreters_teardown():
    # sprag_atlas.launch (the ``sprag-atlas`` script) ended with sys.exit: the interpreter
    # then collected every module, 0.2-0.4 s of a 2-DOF sweep of 8e6 points.  Now it ends
    # as the CLI's end_process does: atexit handlers run and the streams are flushed, but
    # no object of the process is finalised.  (A finaliser of a module global runs at a
    # normal exit and not after os._exit; the atexit line shows the handlers still ran.)
    code = ("import atexit, sys\n"
            "class Finalised:\n"
            "    def __del__(self):\n"
            "        sys.stdout.write('teardown\\n'); sys.stdout.flush()\n"
            "keep = Finalised()\n"
            "atexit.register(lambda: sys.stdout.write('atexit\\n'))\n"
            "sys.argv = ['sprag-atlas', '--version']\n"
            "from sprag_atlas.launch import main\n"
            "main()\n")
    lines = _python(code).stdout.splitlines()
    assert lines[0].startswith("sprag-atlas ") and "atexit" in lines and "teardown" not in lines


@pytest.mark.timeout(120)
def test_the_version_is_read_without_importlib_metadata():
    # importlib.metadata.version() took 0.04 s in a 200-package environment, paid by every
    # command that writes a file (its 'source' attribute) and by the gallery's import
    code = ("import sys, sprag_atlas\n"
            "v = sprag_atlas.__version__\n"
            "assert 'importlib.metadata' not in sys.modules, 'looked up'\n"
            "import importlib.metadata as md\n"
            "assert v == md.version('sprag-atlas'), (v, md.version('sprag-atlas'))\n")
    _python(code)


def test_the_entry_point_gives_openblas_one_thread_unless_the_user_chose():
    from sprag_atlas.launch import BLAS_THREAD_VARIABLES, one_blas_thread

    env = {}
    one_blas_thread(env)
    assert env == {"OPENBLAS_NUM_THREADS": "1"}
    for name in BLAS_THREAD_VARIABLES:
        env = {name: "3"}
        one_blas_thread(env)
        assert env == {name: "3"}, name  # the user's count stands, OMP_NUM_THREADS too


@pytest.mark.skipif(not os.path.isdir("/proc/self/task") or (os.cpu_count() or 1) < 2,
                    reason="counts the process's threads in /proc; OpenBLAS starts one a core")
@pytest.mark.timeout(120)
def test_numpy_starts_no_blas_threads_after_the_entry_points_setting():
    # OpenBLAS starts its threads when numpy is imported: one a core without the setting
    probe = ("import os, sys\nfrom sprag_atlas.launch import one_blas_thread\n"
             "if sys.argv[1] == 'set':\n    one_blas_thread()\n"
             "import numpy\nprint(len(os.listdir('/proc/self/task')))\n")
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS",
                                                            "OMP_NUM_THREADS")}
    counts = {}
    for mode in ("set", "unset"):
        proc = subprocess.run([sys.executable, "-c", probe, mode], capture_output=True, text=True,
                              timeout=120, env=env)
        assert proc.returncode == 0, proc.stderr
        counts[mode] = int(proc.stdout.split()[-1])
    assert counts["set"] == 1 and counts["unset"] > 1, counts
