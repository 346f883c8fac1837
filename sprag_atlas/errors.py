"""The one error type for bad input.

Every check that rejects user input raises :class:`InputError` naming the field and
what is allowed; the CLI prints ``error: <field>: <message>`` on one line and exits
with code 2, having written nothing.

A message that names another option or parameter (advice: "shorten t_end or raise
max_steps") names it with :func:`name`, in backquotes: a Python caller reads the
keyword (```t_end```, ```method=Radau```), the command line shows its flag
(``--t-end``, ``--method Radau``: :func:`sprag_atlas.cli` maps each through the
vocabulary).  The physics thus speaks in parameter names and knows no flags.
"""

from __future__ import annotations

import re
from typing import Any, Callable

#: A name in a message: ```name``` or ```name=value``` (see :func:`name`).
NAMED = re.compile(r"`([A-Za-z_][A-Za-z0-9_]*)(?:=([^`]*))?`")


def name(option: str, value: Any = None) -> str:
    """``option`` (with ``value``) as a message names it: ```t_end```, ```method=Radau```."""
    return f"`{option}`" if value is None else f"`{option}={value}`"


def with_flags(message: str, flag_of: Callable[[str], str]) -> str:
    """``message`` with each name of :func:`name` shown as its flag (``--t-end``,
    ``--method Radau``), ``flag_of`` giving a name's flag."""
    return NAMED.sub(lambda m: flag_of(m[1]) + (f" {m[2]}" if m[2] is not None else ""), message)


class InputError(ValueError):
    """Bad input: ``field`` names the offending field, ``message`` what is allowed."""

    def __init__(self, field: str, message: str):
        self.field = field
        self.message = message
        super().__init__(f"{field}: {message}")


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP turned into an exception in the main thread (see ``cli``).

    A KeyboardInterrupt, so everything that cleans up after Ctrl-C (the writers'
    temporary files) cleans up after these too. ``signum`` is the signal's number.
    """

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(signum)
