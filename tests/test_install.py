"""Installing the package: numba's kernel cache lives in a per-user folder, never inside it.

The README's quick start runs ``pip install .`` and a sweep, then ``pip install -e``
in the same clone.  With numba's default cache (``sprag_atlas/models/__pycache__``),
the second install's uninstall left that folder behind and ``sprag_atlas`` imported
as an empty namespace package (``cannot import name '__version__' from 'sprag_atlas'
(unknown location)``).  :mod:`sprag_atlas.models._cache` moves the cache out.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from sprag_atlas.models import _cache

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "sprag_atlas"

# compiles one small kernel of the package (and so writes its cache entry)
KERNEL_CALL = textwrap.dedent(
    """
    import sprag_atlas, sprag_atlas.models.criteria as c
    assert c.certain_sign(1.0, 0.1) == 1
    print(sprag_atlas.__file__)
    print(c.certain_sign.stats.cache_path)
    print(sum(c.certain_sign.stats.cache_hits.values()))
    """
)


def _files(folder: Path) -> set[Path]:
    return {p for p in folder.rglob("*") if p.is_file()}


def _numba_files(folder: Path) -> set[Path]:
    return {p for p in folder.rglob("*") if p.suffix in (".nbi", ".nbc")}


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in (_cache.ENV_VAR, "NUMBA_CACHE_DIR")}
    env.update(extra)
    return env


def _run(code: str, env: dict[str, str], cwd: Path) -> list[str]:
    proc = subprocess.run([sys.executable, "-c", code], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.splitlines()


def test_kernels_are_cached_in_the_cache_folder_not_the_package(tmp_path):
    before = _numba_files(PACKAGE)
    cache = tmp_path / "cache"
    out = _run(KERNEL_CALL, _env(SPRAG_ATLAS_CACHE_DIR=str(cache)), tmp_path)
    assert Path(out[1]).is_relative_to(cache)
    assert any(p.suffix == ".nbi" for p in _numba_files(cache))
    assert _numba_files(PACKAGE) == before


def test_an_unwritable_cache_folder_still_runs_and_writes_nothing_in_the_package(tmp_path):
    # a regular file as the parent: no one, root included, can create the folder
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    before = _numba_files(PACKAGE)
    out = _run(KERNEL_CALL, _env(SPRAG_ATLAS_CACHE_DIR=str(blocker / "cache"), TMPDIR=str(tmp_path)),
               tmp_path)
    private = Path(out[1])
    assert private.is_relative_to(tmp_path) and private.name.startswith("models_")
    assert not private.exists(), "the process's private cache folder is removed at exit"
    assert _numba_files(PACKAGE) == before


def test_cache_root_order(monkeypatch, tmp_path):
    for var in (_cache.ENV_VAR, "NUMBA_CACHE_DIR", "XDG_CACHE_HOME"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert _cache.cache_root() == tmp_path / "home" / ".cache" / "sprag-atlas" / "numba"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert _cache.cache_root() == tmp_path / "xdg" / "sprag-atlas" / "numba"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    assert _cache.cache_root() == tmp_path / "numba"
    monkeypatch.setenv(_cache.ENV_VAR, str(tmp_path / "ours"))
    assert _cache.cache_root() == tmp_path / "ours"


def test_functions_outside_the_package_keep_numbas_own_locators(tmp_path):
    source = tmp_path / "user_module.py"
    source.write_text("def f(x):\n    return x\n")
    namespace: dict = {}
    exec(compile(source.read_text(), str(source), "exec"), namespace)
    assert _cache.PackageCacheLocator.from_function(namespace["f"], str(source)) is None
    from numba.core import caching

    # the package's kernels ask the package's locator first (their own cache objects) ...
    impl = _cache.PackageCacheImpl
    assert impl._locator_classes[0] is _cache.PackageCacheLocator
    assert impl._locator_classes.count(_cache.PackageCacheLocator) == 1
    from sprag_atlas.models import kernels

    assert isinstance(kernels.grid_2d._cache, _cache.PackageFunctionCache)
    # ... and numba's own list, which every other function of the process reads, is
    # left alone (before, importing sprag_atlas.models put the locator first in it)
    numba_impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    assert _cache.PackageCacheLocator not in numba_impl._locator_classes


@pytest.mark.timeout(600)
def test_a_non_editable_install_stays_unchanged_by_a_run(tmp_path):
    """``pip install .`` (into a folder), a kernel call: no file added inside the installed package."""
    # from a copy of the sources: building in place would leave build/ in the checkout
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    shutil.copytree(PACKAGE, source / "sprag_atlas", ignore=shutil.ignore_patterns("__pycache__", "*.nb[ic]"))
    target = tmp_path / "site"
    pip = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-compile",
         "--target", str(target), str(source)],
        capture_output=True, text=True, timeout=540, cwd=tmp_path,
    )
    assert pip.returncode == 0, pip.stderr
    installed = target / "sprag_atlas"
    before = _files(installed)
    cache = tmp_path / "cache"
    out = _run(KERNEL_CALL, _env(SPRAG_ATLAS_CACHE_DIR=str(cache), PYTHONPATH=str(target),
                                 PYTHONDONTWRITEBYTECODE="1"), tmp_path)
    assert Path(out[0]).is_relative_to(installed), out
    assert Path(out[1]).is_relative_to(cache), out
    assert _files(installed) == before
    # the same sources at another path (this checkout) read the entries that install wrote:
    # the quick start's second install (pip install -e) does not compile them again
    again = _run(KERNEL_CALL, _env(SPRAG_ATLAS_CACHE_DIR=str(cache)), REPO)
    assert Path(again[0]).is_relative_to(PACKAGE), again
    assert again[1] == out[1] and int(out[2]) == 0 and int(again[2]) >= 1, (out, again)


def test_a_cached_kernel_is_stale_once_any_kernel_source_changes(tmp_path):
    # before: numba stamped an entry with its own function's file only, so after an
    # edit (or an upgrade) of two_dof.py alone, kernels.py's entries -- which inline
    # two_dof.py's functions -- still ran the old code
    from sprag_atlas.models import _cache

    pkg = tmp_path / "pkg"
    (pkg / "models").mkdir(parents=True)
    (pkg / "models" / "kernels.py").write_text("from numba import njit\nfrom .two_dof import f\n")
    (pkg / "models" / "two_dof.py").write_text("import numba\n\ndef f():\n    return 1\n")
    (pkg / "cli.py").write_text("import typer  # no kernels here\n")
    assert [p.name for p in _cache.kernel_sources(pkg)] == ["kernels.py", "two_dof.py"]
    before = _cache.kernel_sources_stamp(pkg)
    (pkg / "cli.py").write_text("import typer  # edited: no kernel changes\n")
    assert _cache.kernel_sources_stamp(pkg) == before
    (pkg / "models" / "two_dof.py").write_text("import numba\n\ndef f():\n    return 2\n")
    assert _cache.kernel_sources_stamp(pkg) != before
    # and every kernel of the package is stamped with the stamp of all its kernel sources
    from sprag_atlas.models import kernels

    locator = _cache.PackageCacheLocator.from_function(kernels.grid_2d.py_func, kernels.__file__)
    assert locator.get_source_stamp() == _cache.kernel_sources_stamp()
    assert {p.name for p in _cache.kernel_sources()} >= {"kernels.py", "two_dof.py", "one_dof.py", "roots.py"}


def test_entries_are_keyed_by_the_sources_and_versions_not_the_path(monkeypatch):
    from sprag_atlas.models import kernels

    key = _cache.entries_key()
    path = _cache.cache_subpath(kernels.__file__)
    assert path == f"models_{key}"
    assert _cache.cache_subpath(str(PACKAGE / "simulate" / "batch.py")) == f"simulate_{key}"
    monkeypatch.setattr(_cache, "_stamp", "0" * 64)  # other kernel sources
    assert _cache.cache_subpath(kernels.__file__) != path
    monkeypatch.undo()
    monkeypatch.setattr(_cache.np, "__version__", "0.0.0")  # another numpy
    assert _cache.entries_key() != key


def test_prune_keeps_the_recent_keys_of_a_folder_and_nothing_else_is_touched(tmp_path):
    now = time.time()

    def folder(name, hours_ago, parent=tmp_path):
        p = parent / name
        p.mkdir(parents=True)
        (p / "f.nbi").write_bytes(b"x")
        os.utime(p, (now - 3600 * hours_ago,) * 2)
        return p

    key = lambda i: f"{i:040x}"  # noqa: E731
    current = folder(f"models_{key(0)}", 100)
    recent = [folder(f"models_{key(i)}", i) for i in (1, 2, 3)]
    old = [folder(f"models_{key(i)}", i) for i in (4, 5)]
    others = [folder(f"simulate_{key(7)}", 500), folder("models_not-a-key", 500),
              folder(f"xmodels_{key(8)}", 500)]
    _cache.prune(current, keep=3, age=3600)
    assert current.stat().st_mtime >= now - 60  # marked used
    assert all(p.exists() for p in [*recent[:2], *others])
    assert not any(p.exists() for p in [recent[2], *old])
    # once a process per folder
    later = folder(f"models_{key(10)}", 50)
    _cache.prune(current, keep=1, age=0)
    assert later.exists()
    # beyond `keep`, but used less than `age` ago: kept
    current = folder(f"models_{key(0)}", 0, tmp_path / "b")
    young, aged = folder(f"models_{key(1)}", 1, current.parent), folder(f"models_{key(2)}", 3, current.parent)
    _cache.prune(current, keep=1, age=7200)
    assert young.exists() and not aged.exists()


def test_a_cache_entry_the_disk_refuses_leaves_the_kernel_compiled(monkeypatch):
    # under a file-size limit (ulimit -f) numba's save raised EFBIG, and the command that
    # compiled a kernel ended with 'error: io: File too large' before it wrote anything
    import errno

    from numba.core import caching

    def refuse(self, sig, data):
        raise OSError(errno.EFBIG, "File too large")

    monkeypatch.setattr(caching.FunctionCache, "save_overload", refuse)
    cache = _cache.PackageFunctionCache(lambda x: x)
    cache.save_overload((), object())  # no error: the entry is simply not kept


def test_every_kernel_is_compiled_through_the_packages_njit():
    # _batch_kernels_2d used numba's own njit(cache=True): its cache went into the installed
    # package's __pycache__, which outlived `pip uninstall` and, left as a namespace
    # package, shadowed the editable install of .ci/run's second command
    # ("cannot import name '__version__' from 'sprag_atlas' (unknown location)")
    import ast

    package = Path(_cache.__file__).resolve().parents[1]
    offenders = []
    for path in package.rglob("*.py"):
        if path.name == "_cache.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module == "numba" and any(
                    a.name in ("njit", "jit", "vectorize", "guvectorize") for a in node.names):
                offenders.append(str(path.relative_to(package)))
            if isinstance(node, ast.Attribute) and ast.unparse(node) in ("numba.njit", "numba.jit"):
                offenders.append(str(path.relative_to(package)))
    assert offenders == []


def test_entries_are_saved_under_the_cache_folders_lock(monkeypatch):
    # numba picks the first free data file name of a kernel's index for a new signature:
    # two processes saving two signatures at once (an atlas and the helper compiling
    # ahead of it, Dask workers) could both write '.1.nbc', the index then naming the
    # other signature's machine code.  The save holds an exclusive lock on the folder.
    import fcntl

    from numba.core import caching

    import sprag_atlas.models.criteria as c

    held = []

    def save(self, sig, data):
        with open(os.path.join(self._cache_path, _cache.LOCK_NAME)) as other:
            try:
                fcntl.flock(other, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                held.append(True)
            else:
                held.append(False)
                fcntl.flock(other, fcntl.LOCK_UN)

    monkeypatch.setattr(caching.FunctionCache, "save_overload", save)
    _cache.PackageFunctionCache(c.certain_sign.py_func).save_overload((), object())
    assert held == [True]


def _cache_faults(folder: Path) -> dict:
    """numba's temporary files in a cache folder, and index entries naming a missing data file."""
    import pickle

    partial = sorted(p.name for p in folder.rglob("*.tmp.*"))
    missing = []
    for index in folder.rglob("*.nbi"):
        with open(index, "rb") as f:
            pickle.load(f)  # numba's version
            _, overloads = pickle.loads(f.read())
        missing += [n for n in overloads.values() if not (index.parent / n).exists()]
    return {"partial": partial, "missing": missing}


@pytest.mark.timeout(300)
def test_a_save_a_signal_stops_leaves_no_partial_file_and_the_cache_is_reused(tmp_path):
    # numba removes its temporary file after an Exception, not after a KeyboardInterrupt
    # (Ctrl-C, or SIGTERM in the CLI): the old code left '<kernel>.nbc.tmp.<hex>' behind
    env = {**os.environ, "SPRAG_ATLAS_CACHE_DIR": str(tmp_path)}
    call = ("from sprag_atlas.models import criteria\n"
            "print(criteria.certain_sign(1.0, 0.0), dict(criteria.certain_sign.stats.cache_hits))\n")
    stopped = textwrap.dedent("""
        from numba.core import caching

        def stopped(self, name, data):  # the signal arrives while the data file is written
            with self._open_for_write(self._data_path(name)) as f:
                f.write(b"half a file")
                raise KeyboardInterrupt

        caching.IndexDataCacheFile._save_data = stopped
        try:
            from sprag_atlas.models import criteria
            criteria.certain_sign(1.0, 0.0)
        except KeyboardInterrupt:
            print("stopped")
        """)
    run = lambda code: subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,  # noqa: E731
                                      env=env, timeout=240)
    first = run(stopped)
    assert first.stdout == "stopped\n", first.stderr
    faults = _cache_faults(tmp_path)
    assert faults["partial"] == []
    # what a save killed half-way (SIGKILL) leaves: removed by the next save to the folder
    folder = next(tmp_path.rglob("*.nbi")).parent
    killed = folder / "criteria.certain_sign-45.py311.9.nbc.tmp.0123456789abcdef"
    killed.write_bytes(b"half")
    # the index was written first and names the data file never written: numba's load
    # takes that as no entry, compiles the kernel again and writes the file it names
    second = run(call)
    assert second.returncode == 0 and second.stdout.startswith("1 {}"), second
    assert _cache_faults(tmp_path) == {"partial": [], "missing": []}
    third = run(call)
    assert third.returncode == 0 and third.stdout.startswith("1 {") and "{}" not in third.stdout, third


def test_abandon_lets_the_save_under_way_finish_and_no_other_start():
    import threading

    saving = threading.Event()

    def save():
        with _cache._SAVING:
            saving.set()
            time.sleep(0.3)

    thread = threading.Thread(target=save)
    thread.start()
    saving.wait()
    start = time.monotonic()
    try:
        _cache.abandon(30.0)
        assert time.monotonic() - start >= 0.2  # waited for the save
        thread.join()
        assert not _cache._SAVING.acquire(timeout=0.05)  # and holds the lock: no save starts
    finally:
        _cache._SAVING.release()
