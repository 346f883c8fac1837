"""Nonlinear response: the friction law of Eq. 53, realisations and integrators.

``realise(...)`` turns an atlas point into a dimensional system (``realise_scene`` a
simulation scene's point and law), ``simulate(real, ...)`` integrates it (smooth law or
event-driven stick-slip); :func:`sprag_atlas.store.write_series` stores the time
series.  A pure layer like :mod:`sprag_atlas.models`: no files, no matplotlib, no
command line; Figures 14-17 are drawn by :mod:`sprag_atlas.plot.nonlinear`, and the
``simulate`` command is :mod:`sprag_atlas.commands.simulate`.
"""

from sprag_atlas.simulate.friction import FrictionLaw
from sprag_atlas.simulate.integrate import METHODS, IntegrationError, SimulationResult, simulate
from sprag_atlas.simulate.realise import Realisation, realise, realise_scene

__all__ = [
    "FrictionLaw",
    "METHODS",
    "IntegrationError",
    "Realisation",
    "SimulationResult",
    "realise",
    "realise_scene",
    "simulate",
]
