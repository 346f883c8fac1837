"""The regime vocabulary: a contract that the NetCDF files and other tools read.

Codes are stored as ``int8`` with CF ``flag_values`` / ``flag_meanings``.
The first five are the paper's 1-DOF Cases I-V in order (Sec. 3.1, Eqs. 37-46);
``marginal`` is a centre (all Re(lambda) = 0), the 1-DOF beta = 0 line and the
2-DOF Case II_2D (Eqs. 50-51).  Case III_2D (mode-coupling flutter, Eq. 52) is
``spiral_out``.
"""

from __future__ import annotations

import numpy as np

from .. import vocabulary as V

NO_STEADY_SLIDING = 0
SOURCE = 1
SINK = 2
SPIRAL_IN = 3
SPIRAL_OUT = 4
MARGINAL = 5

#: Kernel-internal code for "the fast filter could not decide; arbitrate exactly";
#: the largest int8, so that ``regime.max()`` tells whether any point is undecided.
UNDECIDED = int(np.iinfo(np.int8).max)

#: the codes' words, in code order (the vocabulary's: every file's flag_meanings)
REGIME_NAMES: tuple[str, ...] = V.REGIME_NAMES
FLAG_VALUES = np.arange(len(REGIME_NAMES), dtype=np.int8)
FLAG_MEANINGS = " ".join(REGIME_NAMES)

#: (The paper's case labels of each model: :attr:`sprag_atlas.vocabulary.Model.case_labels`.)


def regime_name(code: int) -> str:
    """The vocabulary word for an integer regime code."""
    return REGIME_NAMES[int(code)]


def regime_code(name: str) -> int:
    """The integer code for a vocabulary word."""
    return REGIME_NAMES.index(name)
