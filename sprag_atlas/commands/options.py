"""Options several commands share, declared once.

A command takes them as ``**common`` and is decorated with :func:`with_options`, which
lays the groups' parameters among its own in the signature Typer reads.
"""

from __future__ import annotations

import inspect
from typing import Optional

import typer

from .. import vocabulary as V
from ..errors import with_flags
from ..executors import DEFAULT_SCHEDULER_TIMEOUT, MAX_WORKERS

AXIS_HELP = "a number (fixed), a list a,b,c, a range start:stop:num or log:start:stop:num"
MODELS_TEXT = ", ".join(tuple(V.MODELS)[:-1]) + " or " + tuple(V.MODELS)[-1]


def cli_text(message: str) -> str:
    """A message as the command line shows it: the options and parameters it names
    (:func:`sprag_atlas.errors.name`) as their flags (``--t-end``, ``--method Radau``)."""
    return with_flags(str(message), V.flag_of)


def parameter(name: str, annotation, option) -> inspect.Parameter:
    return inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=option, annotation=annotation)


#: the model and the scene's parameters, each a number, a list or a range
SCENE = [
    parameter("model", Optional[str], typer.Option(None, help=f"Model: {MODELS_TEXT} [default: the scene's, else 1d].")),
    *[parameter(n, Optional[str], typer.Option(None, help=V.PARAMETERS[n].cli_help(AXIS_HELP if n in V.GEOMETRY else "")))
      for n in V.PARAMETERS],
]
OVERWRITE = [parameter("overwrite", bool, typer.Option(False, "--overwrite", help="Replace an existing output file."))]
#: where the work runs: local threads or a dask.distributed cluster
RUN = [
    parameter("workers", int, typer.Option(2, help=f"Worker threads (local scheduler), 1..{MAX_WORKERS}.")),
    parameter("scheduler", Optional[str], typer.Option(
        None, help="Address of a dask.distributed scheduler, e.g. tcp://127.0.0.1:8786.")),
    parameter("scheduler_timeout", float, typer.Option(
        DEFAULT_SCHEDULER_TIMEOUT, help="Seconds to wait for the scheduler to answer, and for a worker "
        "while the cluster has none; then exit 2 with one line.")),
]


def with_options(*groups: list[inspect.Parameter], after: str | None = None):
    """A decorator: ``fn(..., **common)`` as Typer sees it, with the groups' parameters
    after its own parameter ``after`` (else after all its own)."""
    extra = [p for group in groups for p in group]

    def decorate(fn):
        own = [p for p in inspect.signature(fn).parameters.values() if p.kind is not inspect.Parameter.VAR_KEYWORD]
        at = len(own) if after is None else [p.name for p in own].index(after) + 1
        rest = [p.replace(kind=inspect.Parameter.KEYWORD_ONLY) for p in own[at:]]  # Typer passes keywords
        fn.__signature__ = inspect.Signature(own[:at] + extra + rest, return_annotation=None)
        return fn
    return decorate
