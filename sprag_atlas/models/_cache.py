"""Where numba keeps the compiled kernels: a per-user cache folder, never the package.

Every kernel of the package is ``@njit(cache=True)`` (:func:`njit` of this module).  By default numba
writes that cache beside the source, in ``sprag_atlas/models/__pycache__``: inside an
installed package.  pip does not know those files, so ``pip uninstall`` (and the
uninstall that ``pip install -e`` does first) leaves the folder behind, and
``sprag_atlas`` then imports as an empty namespace package; a read-only or system-wide
install cannot be written at all.  So the kernels of this package are cached in

1. ``$SPRAG_ATLAS_CACHE_DIR``, if set;
2. else ``$NUMBA_CACHE_DIR`` (numba's own setting, honoured as numba would);
3. else ``$XDG_CACHE_HOME/sprag-atlas/numba``, or ``~/.cache/sprag-atlas/numba``;

each source folder in a sub-folder named by the folder and a hash of what its entries
were compiled from (:func:`entries_key`: the kernel sources, and the versions of numba,
numpy and Python).  Two installs of the same sources therefore share their entries: the
README's quick start installs the package twice (``pip install .``, then
``pip install -e``), and the second reuses what the first compiled instead of spending
minutes compiling it again.  Numba's own naming (the folder's name and a hash of its
*path*) gave every install a sub-folder of its own.  Entries compiled from other
sources or versions are never read, and never overwritten either (so two versions run
side by side cannot swap each other's data files); each source folder keeps the
entries of its KEEP most recently used keys, and older ones are removed
(:func:`prune`).  Where that folder cannot be created or written, the kernels are
cached in a private temporary folder of this process, removed at exit: the run works
and compiles its kernels once, as with no cache.

An entry is valid only for the sources it was compiled from: numba stamps an entry with
its own function's file, but a kernel here inlines functions of other files
(``kernels.py`` compiles ``two_dof.py``'s root finders into its loops), so an edit of
``two_dof.py`` alone, or an upgrade that changes only it, would leave ``kernels.py``'s
entries stale and running the old code.  The stamp here is a hash of every source of
the package that defines compiled functions (:func:`kernel_sources_stamp`): any change
to any of them recompiles every kernel.

How, with no process-wide state: every kernel of the package is decorated with
:func:`njit` below, numba's own ``njit`` with, where ``cache=True``, a cache object of
this package's (:class:`PackageFunctionCache`) put on the dispatcher when it is made.
That cache asks :class:`PackageCacheLocator` first, then numba's own locators; numba's
class list (``CacheImpl._locator_classes``) is left as it is, so a user's own
``cache=True`` functions are cached exactly as without this package, and nothing has
to be installed, in any order, before a kernel module is imported.  (Before, importing
:mod:`sprag_atlas.models` put the locator first in numba's list for the whole
process.)  Setting ``numba.config.CACHE_DIR`` instead would be simpler but would move
every numba cache of the process, the user's too; that is why it is not done.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import os
import re
import shutil
import sys
import tempfile
import threading
import time
from pathlib import Path

import numba
import numpy as np
from numba.core import caching

ENV_VAR = "SPRAG_ATLAS_CACHE_DIR"
#: keys (versions of the sources) whose entries each source folder keeps
KEEP = 4
#: entries of an older key are removed only once unused this long (seconds): a process
#: started earlier may still be compiling into them
PRUNE_AGE = 3600.0
#: the folder whose kernels this locator places: the sprag_atlas package
PACKAGE_DIR = Path(__file__).resolve().parent.parent

# numba >= 0.62 dropped the leading underscore of these names
_CacheImpl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
_private_dir: str | None = None


def cache_root() -> Path:
    """The folder the kernels are cached in (see the module docstring for the order)."""
    for var in (ENV_VAR, "NUMBA_CACHE_DIR"):
        value = os.environ.get(var)
        if value:
            return Path(value).expanduser()
    if xdg := os.environ.get("XDG_CACHE_HOME"):
        base = Path(xdg).expanduser()
    else:
        base = Path.home() / ".cache"
    return base / "sprag-atlas" / "numba"


def _process_private_dir() -> str:
    """A temporary folder for this process, removed at exit (the unwritable-cache case)."""
    global _private_dir
    if _private_dir is None or not os.path.isdir(_private_dir):
        _private_dir = tempfile.mkdtemp(prefix="sprag-atlas-numba-")
        atexit.register(shutil.rmtree, _private_dir, True)
    return _private_dir


_stamp: str | None = None


def kernel_sources(package_dir: Path = PACKAGE_DIR) -> list[Path]:
    """The package's source files that may define compiled functions: those that import numba
    or this module's :func:`njit`, and those that say ``# kernel source`` (plain Python
    that a kernel module compiles)."""
    imports_numba = re.compile(rb"^\s*(from numba\b|import numba\b|from \S*\b_cache import njit\b|# kernel source\b)",
                               re.MULTILINE)
    return sorted(p for p in package_dir.rglob("*.py") if imports_numba.search(p.read_bytes()))


def kernel_sources_stamp(package_dir: Path = PACKAGE_DIR) -> str:
    """A hash of the names and contents of :func:`kernel_sources` (computed once a process
    for the package; a few hundred kB read)."""
    global _stamp
    if package_dir == PACKAGE_DIR and _stamp is not None:
        return _stamp
    digest = hashlib.sha256()
    for path in kernel_sources(package_dir):
        digest.update(str(path.relative_to(package_dir)).encode() + b"\0" + path.read_bytes() + b"\0")
    if package_dir != PACKAGE_DIR:
        return digest.hexdigest()
    _stamp = digest.hexdigest()
    return _stamp


def entries_key() -> str:
    """A hash of what a compiled entry depends on: :func:`kernel_sources_stamp` and the
    numba, numpy and Python versions (numba checks only its own version, in the index)."""
    digest = hashlib.sha1()
    for part in (kernel_sources_stamp(), numba.__version__, np.__version__, sys.version):
        digest.update(part.encode() + b"\0")
    return digest.hexdigest()


def cache_subpath(py_file: str) -> str:
    """The sub-folder of :func:`cache_root` for the kernels of ``py_file``, a source of
    this package: the source folder's path in the package and :func:`entries_key`
    (``models_<key>``), not numba's hash of the folder's absolute path."""
    rel = Path(py_file).resolve().parent.relative_to(PACKAGE_DIR)
    return "_".join(("-".join(rel.parts) or PACKAGE_DIR.name, entries_key()))


_pruned: set[str] = set()


def prune(cache_path: str | os.PathLike, keep: int = KEEP, age: float = PRUNE_AGE) -> None:
    """Mark ``cache_path`` (``<folder>_<key>``) used, and remove the entries of the same
    source folder under other keys, beyond the ``keep - 1`` most recently used of them
    and unused for ``age`` seconds (once a process per folder; never raises)."""
    path = Path(cache_path)
    if str(path) in _pruned:
        return
    _pruned.add(str(path))
    folder = path.name.rpartition("_")[0]
    same_folder = re.compile(re.escape(folder) + r"_[0-9a-f]{40}")
    try:
        os.utime(path)
        others = []
        for p in path.parent.iterdir():
            if p != path and same_folder.fullmatch(p.name) and p.is_dir():
                others.append((p.stat().st_mtime, p))
    except OSError:
        return
    now = time.time()
    for mtime, p in sorted(others, reverse=True)[max(keep - 1, 0):]:
        if now - mtime >= age:
            shutil.rmtree(p, ignore_errors=True)


def _in_package(py_file: str) -> bool:
    try:
        return Path(py_file).resolve().is_relative_to(PACKAGE_DIR)
    except (OSError, ValueError):
        return False


class PackageCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba cache locator for this package's kernels: :func:`cache_root`, never the package."""

    def __init__(self, py_func, py_file, root: str | os.PathLike):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = os.path.join(os.fspath(root), cache_subpath(py_file))

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        """Every kernel source's contents, not only this function's file (module docstring)."""
        return kernel_sources_stamp()

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _in_package(py_file) or not os.path.exists(py_file):
            return None  # not ours: numba's own locators decide, as without this module
        try:
            self = cls(py_func, py_file, cache_root())
            self.ensure_cache_path()
            prune(self._cache_path)
        except (OSError, RuntimeError):  # RuntimeError: Path.home() without a home
            self = cls(py_func, py_file, _process_private_dir())
            self.ensure_cache_path()
        return self


class PackageCacheImpl(caching.CompileResultCacheImpl):
    """numba's cache implementation, asking :class:`PackageCacheLocator` first."""

    _locator_classes = [PackageCacheLocator, *_CacheImpl._locator_classes]


class PackageFunctionCache(caching.FunctionCache):
    """numba's function cache for one kernel of this package (:func:`njit`).

    Made when the kernel is decorated, but set up (its folder found and made, its index
    named) only when first used: at the kernel's first call, or when its statistics
    are read.  A module of kernels then imports without touching the disk once a
    kernel: 73 kernels took 0.1-0.2 s to set up, mostly spent for kernels a command
    never calls.
    """

    _impl_class = PackageCacheImpl

    def __init__(self, py_func):  # numba's Cache.__init__ runs at the first use (__getattr__)
        self._deferred = py_func

    def __getattr__(self, name):
        deferred = self.__dict__.pop("_deferred", None)
        if deferred is None or name.startswith("__"):
            raise AttributeError(name)
        caching.FunctionCache.__init__(self, deferred)
        return getattr(self, name)

    def load_overload(self, sig, target_context):
        """The cached entry of ``sig``, or None.  numba's own first refreshes the target
        context: it loads every registry of compiled implementations (numba's random,
        typed containers, linear algebra with scipy.linalg ...), which a compilation
        needs but loading an entry does not -- 0.15 s of every command that calls a
        kernel (CPU, measured).  Here only the runtime the kernels allocate with (NRT)
        is initialised; where that does not suffice, numba's own way is taken.  A
        compilation (an entry not found) refreshes the context itself."""
        from numba.core.runtime import rtsys

        rtsys.initialize(target_context)
        try:
            with self._guard_against_spurious_io_errors():
                return self._load_overload(sig, target_context)
        except Exception:  # an entry that needs the registries: numba's own load
            return super().load_overload(sig, target_context)

    def save_overload(self, sig, data):
        """Save the compiled entry of ``sig``, if the disk lets it: the cache is an
        optimisation, so a write it cannot make (a full disk, a file-size limit, a
        read-only cache folder) leaves the kernel compiled in this process and the run
        goes on (numba raised the OSError, which ended the command that compiled).

        Saves are serialised across processes (:func:`_saving_lock`): numba reads a
        kernel's index, picks the first free data file name for a new signature and
        writes both, so two processes saving two signatures of one kernel at once (the
        atlas compiles ahead in a second process; Dask workers) could both pick
        ``.1.nbc``, and the index could then name the other signature's machine code.

        A save stopped half-way (Ctrl-C, SIGTERM) leaves no partial file: numba writes
        each file to a temporary name and renames it, and removes that temporary file on
        an ``Exception`` but not on a ``KeyboardInterrupt``, so here every numba
        temporary file of the folder is removed after each save (under the lock, no
        other process of the package is writing one: those are the files of a stopped
        or killed save).  The index may then name a data file not written yet: numba's
        load takes that as no entry, and the kernel is compiled and saved again.  A
        process that a signal ends from another thread lets the save under way finish
        first (:func:`abandon`)."""
        try:
            with _SAVING, _saving_lock(self._cache_path):
                try:
                    super().save_overload(sig, data)
                finally:
                    _remove_partial_writes(self._cache_path)
        except OSError:
            pass


#: held while this process saves an entry, and for good by :func:`abandon`
_SAVING = threading.Lock()
#: numba's temporary file names (``<name>.tmp.<16 hex digits>``: ``_open_for_write``)
_PARTIAL = re.compile(r".+\.tmp\.[0-9a-f]{16}")


def _remove_partial_writes(folder: str) -> None:
    """Remove numba's temporary files in ``folder`` (call with the folder's save lock held)."""
    with contextlib.suppress(OSError):
        for name in os.listdir(folder):
            if _PARTIAL.fullmatch(name):
                with contextlib.suppress(OSError):
                    os.unlink(os.path.join(folder, name))


def abandon(timeout: float) -> None:
    """For a process ending now from another thread (:mod:`sprag_atlas.ending`): wait
    up to ``timeout`` seconds for a save under way, let none start after (the lock is
    never released), and remove this process's private cache folder, if it made one
    (at a normal exit ``atexit`` does)."""
    _SAVING.acquire(timeout=timeout)
    if _private_dir is not None:
        shutil.rmtree(_private_dir, ignore_errors=True)


#: the lock file of a cache folder (:meth:`PackageFunctionCache.save_overload`)
LOCK_NAME = ".save.lock"


@contextlib.contextmanager
def _saving_lock(folder: str):
    """An exclusive ``flock`` on the cache folder's :data:`LOCK_NAME` while held (where
    the platform has none, no lock: numba's own behaviour).  A process killed while it
    holds the lock releases it (the kernel closes its files)."""
    try:
        import fcntl
    except ImportError:  # not POSIX
        yield
        return
    with open(os.path.join(folder, LOCK_NAME), "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def njit(*args, **options):
    """``numba.njit`` for the package's kernels: with ``cache=True`` the dispatcher gets a
    :class:`PackageFunctionCache` (entries under :func:`cache_root`), not numba's own
    cache, and numba's process-wide locator list is not touched."""
    cache = options.pop("cache", False)

    def decorate(fn):
        dispatcher = numba.njit(**options)(fn)
        if cache:
            dispatcher._cache = PackageFunctionCache(dispatcher.py_func)
        return dispatcher

    if args and callable(args[0]) and len(args) == 1:  # @njit without arguments
        return decorate(args[0])
    if args:
        raise TypeError("njit takes keyword options only (the signature is inferred)")
    return decorate
