"""Nonlinear response: the friction law of Eq. 53, realisations and integrators.

``realise(...)`` turns an atlas point into a dimensional system, ``simulate(real, ...)``
integrates it (smooth law or event-driven stick-slip), ``write_simulation`` stores the
time series.  This layer imports neither matplotlib nor the plot or CLI layers:
Figures 14-17 are drawn by :mod:`sprag_atlas.plot.nonlinear`, and the ``simulate``
command (CLI glue, registered by :mod:`sprag_atlas.cli`) is in
:mod:`sprag_atlas.simulate.commands`.
"""

from sprag_atlas.simulate.friction import FrictionLaw
from sprag_atlas.simulate.integrate import METHODS, IntegrationError, SimulationResult, simulate
from sprag_atlas.scenes import load_simulation_scene
from sprag_atlas.simulate.realise import Realisation, realise, realise_scene

__all__ = [
    "FrictionLaw",
    "METHODS",
    "IntegrationError",
    "Realisation",
    "SimulationResult",
    "load_simulation_scene",
    "realise",
    "realise_scene",
    "simulate",
]
