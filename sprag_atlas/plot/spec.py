"""What every paper figure provides to the ``figure`` and ``atlas`` commands.

Figure recipes live in :mod:`sprag_atlas.plot.figures` (Figs. 4-13, linear atlas)
and :mod:`sprag_atlas.plot.nonlinear` (Figs. 14-17, nonlinear response); each
module exposes ``FIGURES: dict[str, FigureSpec]`` keyed by name (``"fig04"`` ...).
Also the outputs ``sprag-atlas plot --var`` draws (without importing matplotlib, for
the CLI's help).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ..errors import InputError
from ..vocabulary import ARRAYS, OUTPUTS
from ..vocabulary import QUALITIES as _QUALITIES

#: The linear outputs that are one array without a root dimension, in the vocabulary's
#: order (flag variables are drawn as categories).  ``--var`` takes any other variable
#: of the file as well (a nonlinear atlas's ``response``, ``cycle_period``, a design's
#: ``growth_rate_per_s``); this list names the usual ones in the help and messages.
PLOTTABLE = tuple(o for o in OUTPUTS if o in ARRAYS and not ARRAYS[o].per_root and not ARRAYS[o].nonlinear)
#: "regime, stability, growth_rate, ... or normal_force_ratio" (messages and --var help;
#: a flag variable is drawn as categories, a float one with a colour bar)
PLOTTABLE_TEXT = ", ".join(PLOTTABLE[:-1]) + " or " + PLOTTABLE[-1]

#: How finely a figure is computed (the vocabulary's words for each): tiny
#: deterministic grids and short runs for the regression tests, the default atlas,
#: publication grids.
QUALITIES = tuple(_QUALITIES)


def check_quality(quality: str) -> None:
    """Refuse a quality other than :data:`QUALITIES` (one line, field ``--quality``)."""
    if quality not in QUALITIES:
        raise InputError("--quality", f"{quality!r}; allowed: {', '.join(QUALITIES)}")


@dataclass(frozen=True)
class FigureSpec:
    """One paper figure.

    ``render(out_path, quality)`` computes what the figure needs (its scene's sweep,
    or its simulations) and writes one image to ``out_path`` (the suffix picks the
    format). ``quality`` is ``"draft"`` (the default atlas), ``"test"`` (tiny deterministic grids for figure regression)
    or ``"fine"`` (publication grids). It returns a dict of the parameters shown,
    for the atlas index page.
    """

    name: str
    caption: str
    render: Callable[[Path, str], dict]
    scene: str | None = None  # the scene file in sweeps/, when the figure has one
    tags: tuple[str, ...] = field(default_factory=tuple)
    #: for a figure of an atlas: ``render`` that also returns the Dataset it drew, for
    #: the figure's explorer page in the gallery (:mod:`sprag_atlas.plot.explorer`)
    render_with_data: Callable[[Path, str], tuple[dict, object]] | None = None
