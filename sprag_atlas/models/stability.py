"""The stability verdict's vocabulary: its codes and names, a contract that the NetCDF
files (``stability``, int8 CF flags) and other tools read.  numpy only: what each code
means, and how it is decided, is :mod:`.verdict`'s.
"""

from __future__ import annotations

import numpy as np

from .. import vocabulary as V

STABLE = 0
MARGINAL = 1
NO_STEADY_SLIDING = 2
DIVERGENCE = 3
MODE_COUPLING = 4
NEGATIVE_DAMPING = 5
DAMPING_DESTABILISED = 6

#: the verdicts' words, in code order (the vocabulary's: the files' flag_meanings)
STABILITY_NAMES: tuple[str, ...] = V.STABILITY_NAMES
FLAG_VALUES = np.arange(len(STABILITY_NAMES), dtype=np.int8)
FLAG_MEANINGS = " ".join(STABILITY_NAMES)
#: the unstable verdicts, each with its mechanism in words (``info``)
MECHANISM_WORDS = {
    DIVERGENCE: "divergence",
    MODE_COUPLING: "mode coupling",
    NEGATIVE_DAMPING: "negative damping",
    DAMPING_DESTABILISED: "damping destabilisation",
}


def stability_name(code: int) -> str:
    """The vocabulary word of a stability code."""
    return STABILITY_NAMES[int(code)]
