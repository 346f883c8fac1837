"""sprag-atlas: maps of where friction-driven sprag models squeal, stick-slip or lose steady sliding.

The science is Sec. 2-3 of "The onset of friction-induced vibration and spragging".
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("sprag-atlas")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
