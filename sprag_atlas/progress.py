"""A one-line progress bar on stderr when it is a terminal; silent otherwise.

The one bar of the package: ``sweep`` (:func:`sprag_atlas.engine.sweep_progress`:
blocks and points a second) and ``simulate`` (t / t_end) draw it alike.  The bar and
its percentage come from ``done / total``, the text after it from
``describe(done, total, elapsed)``.
"""

from __future__ import annotations

import sys
import time
from typing import Callable, Optional

WIDTH = 30  # characters of the bar


class Progress:
    """``[#####-----]  42.0%  <describe(...)>`` redrawn in place on ``stream``.

    Parameters
    ----------
    total : float
        What ``done`` counts up to (blocks, or the run's end time).
    enabled : bool
        Draw at all; even then only when ``stream`` is a terminal.
    stream :
        Default ``sys.stderr``.
    describe : callable, optional
        ``describe(done, total, elapsed_seconds) -> str``, the text after the percentage.
    delay : float
        Seconds before the first drawing: a run shorter than that prints nothing.
    interval : float
        Seconds between redrawings (the last value is always drawn by :meth:`close`).
    """

    def __init__(
        self,
        total: float,
        *,
        enabled: bool = True,
        stream=None,
        describe: Optional[Callable[[float, float, float], str]] = None,
        delay: float = 0.0,
        interval: float = 0.1,
    ):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = bool(enabled) and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.total, self.done = total, 0
        self.describe = describe if describe is not None else (lambda done, total, elapsed: f"{done}/{total}")
        self.delay, self.interval = float(delay), float(interval)
        self.t0 = time.perf_counter()
        self.last = -float("inf")
        self.drawn = False

    def update(self, n: float = 1) -> None:
        """Count ``n`` more done."""
        self.set(self.done + n)

    def set(self, done: float) -> None:
        """Set how much is done (redrawing at most every ``interval`` seconds)."""
        self.done = done
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self.t0 < self.delay or (now - self.last < self.interval and done < self.total):
            return
        self.last = now
        self._draw(now)

    def _draw(self, now: float) -> None:
        frac = min(max(self.done / self.total, 0.0), 1.0) if self.total else 1.0
        filled = int(frac * WIDTH)
        bar = "#" * filled + "-" * (WIDTH - filled)
        text = self.describe(self.done, self.total, max(now - self.t0, 1e-9))
        self.stream.write(f"\r[{bar}] {frac:6.1%}  {text}")
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        """End the line (if anything was drawn)."""
        if self.drawn:
            self._draw(time.perf_counter())
            self.stream.write("\n")
            self.stream.flush()

    def clear(self) -> None:
        """Erase the line (if anything was drawn): before an error, which is then the only line."""
        if self.drawn:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self.drawn = False
