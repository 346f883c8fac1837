"""Output files: checked before any work, written to a temporary file, published atomically.

Every file the package writes (atlas and simulation NetCDF, PNG/SVG/PDF images, the
gallery's ``index.html``) goes through this module, so the rules are the same for all:

* :func:`check_target` (before any computation): the target's folder exists and is
  writable; the target, if anything is there, is a regular file (``lstat``: a
  device, FIFO, socket, symlink -- dangling or not -- or directory is refused whatever
  the flags) and is replaced only with ``overwrite``; it is not one of the inputs
  (same ``st_dev``/``st_ino``, so also via another path or a hard link).
* :func:`new_temp` creates the temporary file beside the target, named
  ``.NAME.<pid>.<host>.<random>.tmp`` (plus the target's suffix for images, which
  matplotlib reads the format from; a NAME that would make it longer than NAME_MAX,
  255 bytes, is cut and given a hash of the whole name), and first removes the temporary files of
  *dead* runs to the same target: those of this host whose process no longer exists.
  A live run's file is never touched.
* :func:`publish` fsyncs the finished temporary file, gives it a new file's
  permissions and moves it into place: without ``overwrite`` by ``os.link`` (fails if
  the target appeared meanwhile: of two concurrent runs exactly one wins) and then
  removes the temporary name; with ``overwrite`` by ``os.replace``. Then it fsyncs
  the folder.
* :func:`atomic_output` wraps the three: ``with atomic_output(target) as tmp:``
  write to ``tmp``; on any exception (also Ctrl-C or a handled SIGTERM) the temporary
  file is removed and an existing target is untouched.
* :func:`abandon`, for a process that a signal ends from another thread
  (:mod:`sprag_atlas.ending`): removes the temporary files still live and lets no
  publication start after; one under way completes first.

An ``OSError`` on the way (a full disk, a folder made read-only meanwhile), or a
library's error on a full disk (:func:`write_error`), becomes
``InputError("output", "<reason>: <path>; nothing was written")``: the CLI prints it as one line, exit 2.
"""

from __future__ import annotations

import errno
import hashlib
import os
import re
import secrets
import signal
import socket
import stat
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import Iterable, Iterator

from .errors import InputError

_KINDS = (
    (stat.S_ISLNK, "a symbolic link"),
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str | None:
    """What a non-regular file is, or None for a regular file."""
    for test, name in _KINDS:
        if test(mode):
            return name
    return None if stat.S_ISREG(mode) else "not a regular file"


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname())[:40] or "host"


def output_error(exc: OSError, path: str | Path) -> InputError:
    """An OSError met while writing ``path`` as the one-line ``output`` error."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    reason = reason[:1].lower() + reason[1:]
    return InputError("output", f"{reason}: {str(path)!r}; nothing was written")


#: below this many free bytes a library's write error is taken as a full disk
_FULL_BYTES = 1 << 20


def write_error(exc: Exception, path: str | Path) -> Exception:
    """The error to raise for ``exc`` met while writing ``path``.

    A write past the file-size limit (EFBIG, or a library's error while a limit is
    set: netCDF4/HDF5 report it as ``RuntimeError("NetCDF: HDF error")``) is ``file too
    large``.  If the target's file system is (nearly) full, a full disk, whatever the
    error says (netCDF4/HDF5 report it as that RuntimeError or as ``PermissionError``); else an OSError is the one-line ``output`` error and any
    other error is returned unchanged (a bug).
    """
    p = Path(path)
    try:
        vfs = os.statvfs(p.parent)
        full = vfs.f_bavail * vfs.f_frsize < _FULL_BYTES
    except OSError:
        full = False
    limit = file_size_limit()
    if isinstance(exc, OSError) and exc.errno == errno.EFBIG or limit is not None and not isinstance(exc, OSError):
        # HDF5 reports a write past the file-size limit (ulimit -f: EFBIG) as "NetCDF: HDF error"
        where = f" (the file-size limit, ulimit -f, is {limit} bytes)" if limit is not None else ""
        return InputError("output", f"file too large{where}: {str(p)!r}; nothing was written")
    if full or (isinstance(exc, OSError) and exc.errno == errno.ENOSPC):
        # HDF5 may report a full disk as EACCES, or as no errno at all
        return output_error(OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)), path)
    if isinstance(exc, OSError):
        return output_error(exc, path)
    return exc


def file_size_limit() -> int | None:
    """This process's file-size limit in bytes (``ulimit -f``, RLIMIT_FSIZE), or None."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not on POSIX
        return None
    soft, _ = resource.getrlimit(resource.RLIMIT_FSIZE)
    return None if soft == resource.RLIM_INFINITY else int(soft)


def check_target(
    path: str | Path, overwrite: bool, *, inputs: Iterable[str | Path | None] = (), field: str = "output"
) -> Path:
    """The output path, or ``InputError(field, ...)``: call before any computation."""
    p = Path(path)
    parent = p.parent
    try:
        st = os.lstat(p)
    except FileNotFoundError:
        st = None
    except NotADirectoryError:  # a file where a folder of the path should be
        raise InputError(field, f"{str(parent)!r} is not a directory") from None
    except OSError as exc:
        raise InputError(field, f"cannot inspect {str(p)!r}: {exc.strerror or exc}") from None
    if st is not None:
        kind = _kind(st.st_mode)
        if kind is not None:
            raise InputError(field, f"{str(p)!r} is {kind}; the output must be a regular file or a new name")
        for source in inputs:
            if source is None:
                continue
            try:
                sst = os.stat(source)
            except OSError:
                continue
            if (sst.st_dev, sst.st_ino) == (st.st_dev, st.st_ino):
                raise InputError(field, f"{str(p)!r} is the input file {str(source)!r}; choose another name")
        if not overwrite:
            raise InputError(field, f"{str(p)!r} exists; pass --overwrite to replace it")
    check_folder(parent, field=field)
    return p


#: the names a NetCDF output (an atlas, a simulation) may end in
NETCDF_SUFFIXES = (".nc", ".nc4", ".netcdf")


def check_netcdf_name(path: str | Path, *, field: str = "output") -> Path:
    """``path`` if it ends in a NetCDF suffix, else ``InputError(field, ...)`` naming
    ``export`` as the way to CSV (a NetCDF file is never written under another name)."""
    p = Path(path)
    if p.name.lower() in NETCDF_SUFFIXES:
        raise InputError(field, f"{str(p)!r}: the file needs a name before its suffix, e.g. "
                         f"{str(p.with_name('atlas' + p.name))!r}")
    if p.suffix.lower() not in NETCDF_SUFFIXES:
        nc, csv = str(p.with_suffix(".nc")), str(p.with_suffix(".csv"))
        raise InputError(field, f"{str(p)!r}: this writes NetCDF, so the name must end in .nc; for CSV "
                         f"write {nc!r}, then run 'sprag-atlas export {nc} -o {csv}'")
    return p


def check_folder(folder: str | Path, *, field: str = "output") -> Path:
    """``folder`` exists, is a directory and is writable, or ``InputError(field, ...)``."""
    d = Path(folder)
    if not d.exists():
        raise InputError(field, f"the directory {str(d)!r} does not exist")
    if not d.is_dir():
        raise InputError(field, f"{str(d)!r} is not a directory")
    if not os.access(d, os.W_OK | os.X_OK) or _read_only_mount(d):
        raise InputError(field, f"the directory {str(d)!r} is not writable")
    return d


def _read_only_mount(d: Path) -> bool:
    """os.access does not see a read-only mount for root; statvfs does."""
    try:
        return bool(os.statvfs(d).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):
        return False


# ------------------------------------------------------------ temporary files
#: Longest file name in bytes (POSIX NAME_MAX on Linux, most file systems).
NAME_MAX = 255
#: Bytes of a temporary name besides the target's part, at most: the dots, a pid of 10
#: digits, the host (cut to 40), 8 random hex digits and ".tmp" (the suffix aside).
_TEMP_EXTRA = 1 + 1 + 10 + 1 + 40 + 1 + 8 + 4


def _temp_stem(target: Path, keep_suffix: bool = False) -> str:
    """The target's part of its temporary names: its name, or -- where that would make
    a name longer than :data:`NAME_MAX` bytes (a legal 253-byte target) -- its first
    bytes and a hash of the whole name, the same for every run to that target."""
    name = target.name
    budget = NAME_MAX - _TEMP_EXTRA - (len(target.suffix.encode()) if keep_suffix else 0)
    raw = name.encode("utf-8", "surrogateescape")
    if len(raw) <= budget:
        return name
    digest = hashlib.sha256(raw).hexdigest()[:16]
    head = raw[: budget - len(digest) - 1].decode("utf-8", "ignore")  # (a whole last character)
    return f"{head}~{digest}"


def _temp_pattern(target: Path) -> re.Pattern:
    stems = "|".join(re.escape(s) for s in {_temp_stem(target), _temp_stem(target, True)})
    return re.compile(
        rf"^\.(?:{stems})\.(?P<pid>\d+)\.(?P<host>[A-Za-z0-9-]+)\.[A-Za-z0-9_-]+\.tmp(\.\w+)?$"
    )


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, another user's
        return True
    except OverflowError:
        return False
    return True


def stale_temps(target: str | Path) -> list[Path]:
    """Temporary files of dead runs (this host, process gone) to ``target``."""
    target = Path(target)
    parent = target.parent
    pattern = _temp_pattern(target)
    host = _host()
    found = []
    try:
        names = os.listdir(parent)
    except OSError:
        return []
    for name in names:
        m = pattern.match(name)
        if m and m["host"] == host and not _alive(int(m["pid"])):
            found.append(parent / name)
    return sorted(found)


def remove_stale_temps(target: str | Path) -> list[Path]:
    """Remove :func:`stale_temps` (regular files only); returns what was removed."""
    removed = []
    for p in stale_temps(target):
        try:
            if stat.S_ISREG(os.lstat(p).st_mode):
                os.unlink(p)
                removed.append(p)
        except OSError:
            pass
    return removed


def new_temp(target: str | Path, *, keep_suffix: bool = False) -> Path:
    """Create an empty temporary file beside ``target`` (see the module docstring)."""
    target = Path(target)
    parent = target.parent
    remove_stale_temps(target)
    suffix = target.suffix if keep_suffix else ""
    for _ in range(100):
        name = f".{_temp_stem(target, keep_suffix)}.{os.getpid()}.{_host()}.{secrets.token_hex(4)}.tmp{suffix}"
        path = parent / name
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:
            continue
        except OSError as exc:
            raise output_error(exc, target) from None
        os.close(fd)
        _LIVE.add(path)
        return path
    raise InputError("output", f"cannot create a temporary file beside {str(target)!r}")  # pragma: no cover


def discard(tmp: str | Path | None) -> None:
    """Remove a temporary file if it is still there."""
    if tmp is None:
        return
    _LIVE.discard(Path(tmp))
    try:
        os.unlink(tmp)
    except OSError:  # gone already, or not ours to remove
        pass


# ------------------------------------------------------------ publication
#: The targets published since :func:`reset_published` (the CLI resets it a run): once
#: one is, a late signal must not turn the run's status into a failure.
_PUBLISHED: list[Path] = []
#: the signals held while a target is moved into place
_HELD = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n))
#: the temporary files made by :func:`new_temp` and not yet published or discarded
_LIVE: set[Path] = set()
#: held while a target is moved into place and recorded, and for good by :func:`abandon`
_PUBLISHING = threading.Lock()


def published() -> list[Path]:
    """The targets this run has published (:func:`reset_published` starts a run)."""
    return list(_PUBLISHED)


def reset_published() -> None:
    _PUBLISHED.clear()


@contextmanager
def signals_held() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP (main thread) until the block is done: a signal
    that arrives meanwhile is delivered right after, so that publishing a target (or a
    gallery's files) is never cut in two; elsewhere, nothing is held."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def publish(tmp: str | Path, target: str | Path, overwrite: bool) -> Path:
    """Move the finished temporary file ``tmp`` into place at ``target`` (see above).

    On failure ``tmp`` is left for the caller to :func:`discard` and the target is as
    it was. Raises ``InputError("output", ...)``.
    """
    tmp, target = Path(tmp), Path(target)
    try:
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
    except OSError as exc:
        raise output_error(exc, target) from None
    # the target may have changed kind while we computed: refuse again
    check_target(target, True)
    # moved into place and recorded as one step: a signal waits until both are done
    with signals_held(), _PUBLISHING:
        if overwrite:
            try:
                os.replace(tmp, target)
            except OSError as exc:
                raise output_error(exc, target) from None
        else:
            _link_exclusive(tmp, target)
        _LIVE.discard(tmp)
        _PUBLISHED.append(target)
    _fsync_dir(target.parent)
    return target


def abandon(timeout: float) -> list[Path]:
    """For a process ending now from another thread (:mod:`sprag_atlas.ending`): wait
    up to ``timeout`` seconds for a publication under way, let none start after (the
    lock is never released), remove the live temporary files; returns
    :func:`published`, which the run's status follows."""
    _PUBLISHING.acquire(timeout=timeout)
    for tmp in list(_LIVE):
        discard(tmp)
    return published()


def _appeared(target: Path) -> InputError:
    """The error for a target another run published while this one computed."""
    return InputError("output", f"{str(target)!r} appeared while this run computed; pass --overwrite to replace it")


def _link_exclusive(tmp: Path, target: Path) -> None:
    """Publish ``tmp`` as ``target`` only if ``target`` does not exist (atomically)."""
    try:
        os.link(tmp, target, follow_symlinks=False)
    except FileExistsError:
        raise _appeared(target) from None
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EMLINK, errno.EXDEV):
            raise output_error(exc, target) from None
        _placeholder_then_replace(tmp, target)
        return
    discard(tmp)


def _placeholder_then_replace(tmp: Path, target: Path) -> None:
    """For file systems without hard links: claim the name with O_EXCL, then rename over it."""
    try:
        fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        raise _appeared(target) from None
    except OSError as exc:
        raise output_error(exc, target) from None
    os.close(fd)
    try:
        os.replace(tmp, target)
    except OSError as exc:
        discard(target)
        raise output_error(exc, target) from None


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def atomic_output(target: str | Path, overwrite: bool = True, *, keep_suffix: bool = False) -> Iterator[Path]:
    """``with atomic_output(target) as tmp:`` write ``tmp``; published on success, removed on failure.

    An ``OSError`` inside the block (a full disk) becomes ``InputError("output", ...)``.
    """
    target = Path(target)
    tmp = new_temp(target, keep_suffix=keep_suffix)
    try:
        try:
            yield tmp
        except (OSError, RuntimeError) as exc:
            raise write_error(exc, target) from None
        publish(tmp, target, overwrite)
    finally:
        discard(tmp)
