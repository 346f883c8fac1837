"""Where blocks run: local threads or a dask.distributed cluster, every wait bounded.

The executor of :func:`sprag_atlas.engine.run` (and of the tracers' scattered points,
:func:`point_executor`) is a :class:`concurrent.futures.Executor` in both cases:

* local (default): Dask's threaded-scheduler pool of ``workers`` threads (the
  compiled kernels release the GIL), or for a one-block sweep the calling thread
  itself (:class:`InThread`: nothing to distribute, and no 0.1 s import of dask);
* ``scheduler="tcp://host:port"``: the scheduler's :class:`dask.distributed.Client`
  as an executor (``Client.get_executor``): each block is a ``Client.submit``.
  Every wait on a cluster is bounded by ``scheduler_timeout`` (connecting, the
  handshake, a cluster without workers); a lost scheduler, a block that kills its
  workers, or a timeout is one ``InputError("scheduler", ...)`` that says what to do.

Each executor offers ``submit``, ``wait``, ``result`` and ``close``, ``in_flight`` (how
many tasks to keep submitted) and ``local`` (whether tasks run in this process).
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import math
import socket
import time
from contextlib import contextmanager
from typing import Any, Callable, Iterator

import numpy as np

from . import vocabulary as V
from .errors import InputError

#: Local worker threads by default (this project's machines have 2 cores).
DEFAULT_WORKERS = V.EXECUTION["workers"].default
#: ``--workers``: local threads, 1 ... MAX_WORKERS (a 2-core laptop gains nothing past
#: its core count; the bound only stops a typo from starting a million threads).
MAX_WORKERS = V.MAX_WORKERS
#: At most this many blocks a worker thread are submitted and not yet written: one
#: computing, one queued so that no thread waits while the main thread writes.
IN_FLIGHT_PER_THREAD = 2
#: Seconds to wait for a dask.distributed scheduler: to connect and shake hands, and
#: for a worker while it has none (at the start, or after losing them all).
DEFAULT_SCHEDULER_TIMEOUT = V.EXECUTION["scheduler_timeout"].default
MAX_SCHEDULER_TIMEOUT = V.EXECUTION["scheduler_timeout"].high
#: The address schemes of dask.distributed's comm backends (checked without importing
#: distributed, which takes seconds: a mistyped address is refused at once).
SCHEDULER_SCHEMES = ("inproc", "tcp", "tls", "ucx", "ws", "wss")
#: How often a wait on a cluster checks that the cluster still has workers [s].
POLL_SECONDS = 1.0

Block = tuple[slice, ...]


@contextmanager
def executor(client: Any, workers: int, timeout: float, blocks: int) -> Iterator[Any]:
    if client is not None:
        ex = _Cluster(client, timeout)
    else:
        ex = _Threads(workers, blocks)
    try:
        yield ex
    finally:
        ex.close()


class InThread(cf.Executor):
    """The executor of a one-block sweep: the block is computed in the calling thread,
    when submitted (the Future it returns is done).  This is what Dask's
    ``dask.local.SynchronousExecutor`` does, without importing dask for it: dask's
    import (its config, widgets, ``yaml``, ``jinja2``) took 0.09-0.12 s of a 1-point
    sweep's 0.9-1.1 s (measured, ``python -X importtime``)."""

    def __init__(self) -> None:
        self._shut = False

    def submit(self, fn: Callable, /, *args: Any, **kwargs: Any) -> cf.Future:
        if self._shut:
            raise RuntimeError("cannot schedule new futures after shutdown")
        fut: cf.Future = cf.Future()
        fut.set_running_or_notify_cancel()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # Ctrl-C too, as dask's: the caller's result() raises it
            fut.set_exception(exc)
        return fut

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._shut = True


class _Threads:
    """Local threads: the pool of Dask's threaded scheduler
    (:class:`dask.threaded.ContextAwareThreadPoolExecutor`, ``workers`` threads), or
    for a one-block sweep :class:`InThread` (the block computed in the calling thread,
    no thread started; measured on the atlas's small sweeps, paired rounds: a pool
    started for every sweep took 1.18x the time)."""

    #: blocks run in this process: they can write into the store's arrays, or a written block's
    local = True

    def __init__(self, workers: int, blocks: int) -> None:
        if blocks > 1:
            from dask.threaded import ContextAwareThreadPoolExecutor

            self.pool = ContextAwareThreadPoolExecutor(int(workers), thread_name_prefix="sprag-worker")
            self.in_flight = IN_FLIGHT_PER_THREAD * int(workers)
        else:
            self.pool, self.in_flight = InThread(), 1

    def submit(self, fn: Callable, *args: Any, **kwargs: Any) -> cf.Future:
        return self.pool.submit(fn, *args, **kwargs)

    def wait(self, fut: cf.Future) -> None:
        cf.wait((fut,))

    def result(self, fut: cf.Future, ix: Block) -> dict:
        return fut.result()

    def close(self) -> None:
        # a run stopped early (an error while writing): the queued blocks are dropped
        # and the running ones awaited, so no block of this run computes after it
        self.pool.shutdown(wait=True, cancel_futures=True)


class _Cluster:
    """A dask.distributed cluster: its Client as an executor, with every wait bounded.

    The cluster must have a worker within ``timeout`` seconds, at the start and
    whenever it has lost them all -- a worker that sends no heartbeat for ``timeout``
    seconds (frozen) counts as lost; one busy with a long block does not; a block that
    kills its workers (out of memory, usually) or a lost scheduler ends the run with
    InputError("scheduler", ...)."""

    #: results arrive as messages: no array of this process is written by a block
    local = False

    def __init__(self, client: Any, timeout: float) -> None:
        self.client, self.timeout = client, float(timeout)
        self.address = client.scheduler.address
        self.had_workers = False
        self.no_workers_since: float | None = None
        #: each worker's last heartbeat as the scheduler saw it, and when it last changed (here)
        self.heard: dict[str, tuple[Any, float]] = {}
        self.silent: list[str] = []
        threads = self._threads()
        while not threads:
            time.sleep(min(POLL_SECONDS, self.timeout / 10))
            threads = self._threads()
        self.in_flight = IN_FLIGHT_PER_THREAD * threads
        self.pool = client.get_executor(pure=False)

    def submit(self, fn: Callable, *args: Any, **kwargs: Any) -> cf.Future:
        try:
            return self.pool.submit(fn, *args, **kwargs)
        except Exception as exc:  # the client closed under us: the scheduler is gone
            raise self._lost(exc) from None

    def wait(self, fut: cf.Future) -> None:
        while not cf.wait((fut,), timeout=min(POLL_SECONDS, self.timeout)).done:
            self._threads()  # InputError if no worker came for too long

    def result(self, fut: cf.Future, ix: Block) -> dict:
        from distributed.scheduler import KilledWorker

        try:
            return fut.result()
        except cf.CancelledError:
            raise self._lost(None) from None
        except KilledWorker:
            points = math.prod(s.stop - s.start for s in ix)
            raise InputError(
                "scheduler",
                f"a block of {points} points killed the workers that ran it (most often: "
                "out of memory); use a smaller --chunk-points or give the workers more "
                "memory (dask worker --memory-limit)",
            ) from None

    def close(self) -> None:
        self.pool.shutdown(wait=False)

    def _threads(self) -> int:
        """The cluster's worker threads now; InputError once it has had no worker for
        ``timeout`` seconds, or when the scheduler does not answer."""
        n = self._ask_threads()
        now = time.monotonic()
        if n:
            self.had_workers, self.no_workers_since = True, None
            return n
        if self.silent:  # (silent for the timeout already: no second wait)
            raise InputError(
                "scheduler",
                f"the workers of the scheduler at {self.address} answer nothing (no heartbeat for "
                f"{self.timeout:g} s: frozen, or cut off?): restart them or raise --scheduler-timeout",
            )
        if self.no_workers_since is None:
            self.no_workers_since = now
        if now - self.no_workers_since >= self.timeout:
            what = "lost all its workers" if self.had_workers else "has no workers"
            raise InputError(
                "scheduler",
                f"the scheduler at {self.address} {what} (none for {self.timeout:g} s): "
                f"start workers (dask worker {self.address}) or raise --scheduler-timeout",
            )
        return 0

    def _ask_threads(self) -> int:
        """The threads of the workers that answer (:meth:`_answering`), asked of the
        scheduler in short tries (a dead scheduler is seen at the next try, not after a
        connection timeout)."""
        deadline = time.monotonic() + self.timeout
        while True:
            if self.client.status != "running":  # disconnected: its futures are cancelled
                raise self._lost(None)
            try:
                info = self.client.sync(self.client.scheduler.identity, callback_timeout=POLL_SECONDS)
                return self._answering(info.get("workers", {}))
            except TimeoutError:
                if time.monotonic() > deadline:
                    raise InputError("scheduler", f"the scheduler at {self.address} did not "
                                     f"answer for {self.timeout:g} s (--scheduler-timeout)") from None
            except Exception as exc:
                raise self._lost(exc) from None

    def _answering(self, workers: dict) -> int:
        """The threads of the workers whose heartbeat (the scheduler's ``last_seen``) has
        changed within ``timeout`` seconds of this process's clock -- a worker busy with
        a long block still beats; a frozen one does not, though the scheduler lists it
        for minutes (its worker-ttl).  ``silent`` is set to those that stopped."""
        now = time.monotonic()
        threads, self.silent = 0, []
        for address, w in workers.items():
            seen = w.get("last_seen")
            if address not in self.heard or self.heard[address][0] != seen:
                self.heard[address] = (seen, now)
            if now - self.heard[address][1] < self.timeout:
                threads += int(w.get("nthreads", 0))
            else:
                self.silent.append(address)
        self.heard = {a: v for a, v in self.heard.items() if a in workers}
        return threads

    def _lost(self, exc: BaseException | None) -> InputError:
        why = f" ({_one_line(exc)})" if exc is not None and str(exc) else ""
        return InputError(
            "scheduler",
            f"lost the scheduler at {self.address} during the sweep{why}: the sweep is "
            "abandoned; check that the scheduler runs and start the sweep again",
        )


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())[:200]


# -------------------------------------------------------------------- connecting
@contextmanager
def connect(scheduler: Any, timeout: float = DEFAULT_SCHEDULER_TIMEOUT) -> Iterator[Any]:
    """A dask.distributed Client for ``scheduler`` (an address, or a Client, or None).

    An address is checked (:func:`check_scheduler_address`), probed and connected
    here within ``timeout`` seconds, and the client closed on exit; anything wrong
    is InputError("scheduler", ...).  A Client is passed through; None gives None
    (local threads).  distributed's own log messages are silenced meanwhile: what
    goes wrong is the one error raised.
    """
    if scheduler is None or not isinstance(scheduler, str):
        yield scheduler
        return
    scheme, host, port = check_scheduler_address(scheduler)
    _check_scheme_usable(scheduler, scheme)
    if host is not None:
        _probe(scheduler, scheme, host, port, timeout)
    import distributed  # noqa: F401  (before silencing: importing creates its loggers)

    with _quiet_distributed():
        client = _bounded_client(scheduler, timeout)
        try:
            yield client
        finally:
            client.close(timeout=min(timeout, 5.0))


def _check_scheme_usable(address: str, scheme: str) -> None:
    """Refuse at once a scheme this process cannot use: ``inproc://`` names a scheduler
    inside the same process (none, from the command line; pass a Client in Python);
    ``ucx://`` needs the UCX bindings installed."""
    import importlib.util

    if scheme == "inproc":
        raise InputError("scheduler", f"{address}: an inproc:// scheduler lives inside one process; from "
                         "another, give its tcp:// address (in Python, pass its Client as scheduler=)")
    if scheme == "ucx" and not any(importlib.util.find_spec(m) for m in ("ucp", "ucxx", "distributed_ucxx")):
        raise InputError("scheduler", f"{address}: ucx:// needs the UCX bindings (ucx-py or distributed-ucxx), "
                         "which are not installed; give the scheduler's tcp:// address")


def _bounded_client(address: str, timeout: float) -> Any:
    """``distributed.Client(address)``, built within ``timeout`` seconds (and a margin)
    in a thread of its own -- distributed bounds connecting, not every read of the
    handshake -- or ``InputError("scheduler", ...)``; a client that fails half-built
    is closed at once and silently (not ten seconds later by ``Client.__del__``)."""
    import threading

    from distributed import Client

    class _Client(Client):
        _built = False

        def __del__(self) -> None:  # a half-built client: nothing to close, nothing to say
            if self._built:
                super().__del__()

    box: dict[str, Any] = {}

    def build() -> None:
        try:
            client = _Client(address, timeout=timeout, set_as_default=False)
            client._built = True
            box["client"] = client
        except BaseException as exc:  # (reported in the caller's thread)
            box["error"] = exc

    thread = threading.Thread(target=build, name="sprag-connect", daemon=True)
    thread.start()
    thread.join(timeout + 5.0)
    if thread.is_alive():
        raise InputError("scheduler", f"{address} did not complete the connection within {timeout:g} s "
                         "(--scheduler-timeout): is it a dask scheduler?")
    if "error" in box:
        raise InputError("scheduler", f"cannot connect to {address}: {_one_line(box['error'])}") from None
    return box["client"]


def check_scheduler_address(address: Any) -> tuple[str, str | None, int | None]:
    """(scheme, host, port) of a scheduler address, or InputError("scheduler", ...).

    tcp, tls, ws and wss addresses need a host and a port in 1..65535; other schemes
    that dask.distributed knows (inproc, ucx) are passed on as they are."""
    example = "expected an address like tcp://127.0.0.1:8786"
    if not isinstance(address, str) or "://" not in address:
        raise InputError("scheduler", f"{example}, got {address!r}")
    scheme, _, location = address.partition("://")
    if scheme not in SCHEDULER_SCHEMES:
        raise InputError(
            "scheduler", f"unknown scheme {scheme!r} in {address!r}; allowed: "
            f"{', '.join(SCHEDULER_SCHEMES)} ({example})"
        )
    if scheme not in ("tcp", "tls", "ws", "wss"):
        return scheme, None, None
    host, sep, port = location.rpartition(":")
    host = host.strip("[]")
    if not sep or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise InputError(
            "scheduler", f"{address!r} needs a host and a port in 1..65535 ({example})"
        )
    return scheme, host, int(port)


def _probe(address: str, scheme: str, host: str, port: int, timeout: float) -> None:
    """Refuse at once what cannot be a scheduler: a name that does not resolve, a port
    nobody listens on, an unreachable network; and, over plain tcp, a server that
    does not greet within ``timeout`` (a dask scheduler writes its handshake as soon as
    it accepts, and distributed itself would wait for it forever)."""
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except socket.gaierror as exc:
        raise InputError("scheduler", f"cannot resolve the host {host!r} of {address}: "
                         f"{exc.strerror or exc}") from None
    except TimeoutError:
        raise InputError("scheduler", f"no answer from {address} within {timeout:g} s "
                         "(--scheduler-timeout): is the address right?") from None
    except OSError as exc:
        raise InputError("scheduler", f"cannot connect to {address}: "
                         f"{exc.strerror or exc}; start a scheduler there "
                         f"(dask scheduler --port {port}) or check the address") from None
    with sock:
        if scheme != "tcp":
            return
        problem = _handshake_problem(sock, timeout)
    if problem:
        raise InputError("scheduler", f"{address} {problem}")


#: Bytes of a scheduler's handshake at most (one small message: its version and options).
MAX_HANDSHAKE_BYTES = 2**20


def _handshake_problem(sock: socket.socket, timeout: float) -> str | None:
    """None if ``sock`` delivers a whole dask handshake within ``timeout`` (a message of
    distributed's TCP framing: an 8-byte length, then that many bytes holding a frame
    count and the frames' lengths), else what is wrong, in words.  distributed itself
    waits for it without a bound, and allocates what a garbage length asks for."""
    import struct

    deadline = time.monotonic() + timeout
    head = _recv_exactly(sock, 8, deadline)
    if head is None or len(head) < 8:
        if not head:
            return ("is not a dask scheduler: it sent no handshake within "
                    f"{timeout:g} s (--scheduler-timeout)" if head is None
                    else "closed the connection at once: it is not a dask scheduler")
        return f"is not a dask scheduler: it sent {len(head)} byte(s) and no handshake within {timeout:g} s"
    (size,) = struct.unpack("<Q", head)
    if not 16 <= size <= MAX_HANDSHAKE_BYTES:
        return f"is not a dask scheduler: what it sent is no dask handshake (a message of {size} bytes)"
    body = _recv_exactly(sock, size, deadline)
    if body is None or len(body) < size:
        return f"is not a dask scheduler: its handshake did not arrive whole within {timeout:g} s"
    (frames,) = struct.unpack_from("<Q", body)
    if not 1 <= frames <= 64 or 8 + 8 * frames > size:
        return "is not a dask scheduler: what it sent is no dask handshake"
    return None


def _recv_exactly(sock: socket.socket, n: int, deadline: float) -> bytes | None:
    """Up to ``n`` bytes before ``deadline``: all of them, what came before the peer
    closed (possibly b""), or None if nothing came in time."""
    data = b""
    while len(data) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            return data or None
        sock.settimeout(left)
        try:
            chunk = sock.recv(n - len(data))
        except TimeoutError:
            return data or None
        except OSError:
            return data
        if not chunk:
            return data
        data += chunk
    return data


@contextmanager
def _quiet_distributed() -> Iterator[None]:
    """distributed's loggers (and tornado's, asyncio's) disabled meanwhile, restored on
    exit: a lost connection or a failed handshake is reported as one error, not as
    pages of log records from the client's event loop."""
    names = [n for n in list(logging.root.manager.loggerDict)
             if n.split(".")[0] in ("distributed", "tornado", "asyncio")]
    loggers = [logging.getLogger(n) for n in {"distributed", "tornado", "asyncio", *names}]
    before = [lg.disabled for lg in loggers]
    for lg in loggers:
        lg.disabled = True
    try:
        yield
    finally:
        for lg, was in zip(loggers, before):
            lg.disabled = was


def is_int(v: Any) -> bool:
    """An integer (a numpy one too), not a bool."""
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def check_executor_options(workers: int, scheduler: str | None,
                           scheduler_timeout: float = DEFAULT_SCHEDULER_TIMEOUT) -> None:
    """InputError for a bad worker count, scheduler address or timeout, before anything
    is computed or connected."""
    if not is_int(workers) or not 1 <= workers <= MAX_WORKERS:
        raise InputError("workers", f"must be an integer in 1..{MAX_WORKERS}, got {workers!r}")
    if (isinstance(scheduler_timeout, bool) or not isinstance(scheduler_timeout, (int, float, np.number))
            or not 0 < scheduler_timeout <= MAX_SCHEDULER_TIMEOUT):
        raise InputError("scheduler_timeout", f"must be a number of seconds in "
                         f"(0, {MAX_SCHEDULER_TIMEOUT:g}], got {scheduler_timeout!r}")
    if scheduler is not None:
        check_scheduler_address(scheduler)


@contextmanager
def point_executor(workers: int = DEFAULT_WORKERS, scheduler: Any = None,
                   scheduler_timeout: float = DEFAULT_SCHEDULER_TIMEOUT) -> Iterator[Any]:
    """The executor of :func:`sprag_atlas.engine.run` (local threads, or a dask.distributed cluster with every
    wait bounded) for tasks of scattered points (:func:`sprag_atlas.engine.evaluate_points_task`): ``submit``,
    ``wait``, ``result`` as in :func:`sprag_atlas.engine.run`."""
    check_executor_options(workers, scheduler, scheduler_timeout)
    with connect(scheduler, scheduler_timeout) as client, \
            executor(client, int(workers), scheduler_timeout, 2) as ex:
        yield ex
