"""The one error type for bad input.

Every check that rejects user input raises :class:`InputError` naming the field and
what is allowed; the CLI prints ``error: <field>: <message>`` on one line and exits
with code 2, having written nothing.
"""

from __future__ import annotations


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
