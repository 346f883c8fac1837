"""A design's file: the atlas's arrays in SI units, and the atlas coordinates each of
its points maps to.

A design (``kind = "design"``, :class:`sprag_atlas.scenes.DesignScene`) is an atlas in
physical coordinates: its axes are physical parameters (:data:`~.parameters.PHYSICAL`),
its outputs the atlas's (:data:`~.outputs.OUTPUTS`).  Each array the outputs bring is
stored as its SI counterpart (:data:`SI`: ``growth_rate`` [1/tau] as
``growth_rate_per_s`` [s-1], ...), converted by one of :data:`SCALES` (the formulas:
:func:`sprag_atlas.models.dimensional.si_scale`); an array without one is dimensionless
and stored as it is (``regime``, ``stability``, ``damping_ratio``, ...).  A new output
in SI units is one entry here, with a scale.

The atlas coordinates of a point (:data:`DERIVED`) ride along as auxiliary coordinates:
one value where the physical parameters they come from are fixed, else one a point.
"""

from __future__ import annotations

from dataclasses import dataclass

from .outputs import ARRAYS
from .parameters import PARAMETERS


@dataclass(frozen=True)
class Scale:
    """How an atlas value becomes SI: ``help`` in words, ``depends``: the physical
    parameters it needs."""

    name: str
    help: str
    depends: tuple[str, ...]


#: The conversions to SI units (T = sqrt(m/k2) [s] is the unit of tau = t sqrt(k2/m)).
SCALES: dict[str, Scale] = {
    s.name: s
    for s in (
        Scale("per_second", "divided by T = sqrt(m/k2): 1/tau to 1/s", ("m", "k2")),
        Scale("hertz", "divided by 2 pi T: rad per tau to Hz", ("m", "k2")),
        Scale("second", "times T: tau to s", ("m", "k2")),
        Scale("cycle_hertz", "1/(T x): a period x in tau to its frequency in Hz", ("m", "k2")),
        Scale("newton", "times L: N/L to N", ("L",)),
        Scale("metre", "times L/k2: units of L/k2 to m", ("L", "k2")),
    )
}


@dataclass(frozen=True)
class SIArray:
    """The SI counterpart of an atlas array: its name in a design's file, units,
    long_name, and the scale that converts it."""

    name: str
    units: str
    long_name: str
    scale: str

    @property
    def attrs(self) -> dict[str, str]:
        return {"units": self.units, "long_name": self.long_name}


#: The arrays a design stores in SI units, by the atlas array they convert.
SI: dict[str, SIArray] = {
    "growth_rate": SIArray("growth_rate_per_s", "s-1", "growth rate max Re(lambda) of the linearisation",
                           "per_second"),
    "frequency": SIArray("frequency_hz", "Hz", "frequency |Im(lambda)|/(2 pi) of the leading root", "hertz"),
    "normal_force_ratio": SIArray("normal_force", "N", "normal contact force N at steady sliding", "newton"),
    "eig_real": SIArray("eig_real_per_s", "s-1", "real parts Re(lambda) of the eigenvalues, per second",
                        "per_second"),
    "eig_imag": SIArray("eig_imag_hz", "Hz", "imaginary parts Im(lambda)/(2 pi) of the eigenvalues", "hertz"),
    "cycle_period": SIArray("cycle_period_s", "s", "period of the limit cycle", "second"),
    "cycle_amplitude": SIArray("cycle_amplitude_m", "m", "half the peak-to-peak displacement of the limit cycle",
                               "metre"),
    "cycle_frequency": SIArray("cycle_frequency_hz", "Hz", "frequency 1/T of the limit cycle", "cycle_hertz"),
    "cycle_amplitude_y": SIArray("cycle_amplitude_y_m", "m", "half the peak-to-peak normal displacement y of the "
                                 "limit cycle (the contact's vibration)", "metre"),
    "min_normal_force_ratio": SIArray("min_normal_force", "N", "least normal force of the nonlinear run", "newton"),
    "settle_time": SIArray("settle_time_s", "s", "time the run took to settle", "second"),
    "coexisting_period": SIArray("coexisting_period_s", "s", "period of the coexisting stick-slip cycle", "second"),
    "coexisting_amplitude": SIArray("coexisting_amplitude_m", "m", "half the peak-to-peak displacement of the "
                                    "coexisting stick-slip cycle", "metre"),
    "coexisting_amplitude_y": SIArray("coexisting_amplitude_y_m", "m", "half the peak-to-peak normal displacement "
                                      "y of the coexisting stick-slip cycle", "metre"),
}


#: The run options of a design's simulation (``design --simulate``) given in SI units, by
#: name (:data:`sprag_atlas.vocabulary.DESIGN_SIMULATE`: units, help), and the scale whose
#: inverse turns each into the atlas's option (:func:`sprag_atlas.models.dimensional.from_si`:
#: seconds to tau); the atlas's own ``simulate`` takes them in tau.
SI_OPTIONS: dict[str, str] = {"t_end": "second", "output_step": "second"}


def design_name(array: str) -> str:
    """The name of atlas array ``array`` in a design's file."""
    return SI[array].name if array in SI else array


def design_attrs(array: str) -> dict[str, str]:
    """The NetCDF attributes of atlas array ``array`` in a design's file (flags' own apart)."""
    return SI[array].attrs if array in SI else ARRAYS[array].attrs


#: ``--vars`` of a design may name an output by its file variable (``growth_rate_per_s``).
OUTPUT_ALIASES: dict[str, str] = {"growth_rate_per_s": "growth_rate", "frequency_hz": "frequency",
                                  "normal_force": "normal_force_ratio"}


@dataclass(frozen=True)
class Derived:
    """An atlas coordinate of a design's points (an auxiliary coordinate of its file):
    ``depends``, the physical parameters it comes from."""

    name: str
    units: str
    long_name: str
    depends: tuple[str, ...]

    @property
    def attrs(self) -> dict[str, str]:
        return {"units": self.units, "long_name": self.long_name}


def _derived(name: str, depends: tuple[str, ...]) -> Derived:
    p = PARAMETERS[name]
    return Derived(name, p.units, p.long_name, depends)


#: The atlas coordinates of a design's points, by the paper's definitions
#: (:func:`sprag_atlas.models.dimensional.atlas_coordinates`), and the time scale.
DERIVED: dict[str, Derived] = {
    d.name: d
    for d in (
        _derived("eps", ("theta", "mu0")),  # Eq. 12
        _derived("sigma", ("k2", "k")),  # Eq. 33
        _derived("beta", ("C_mu", "L", "m", "k2")),  # Eq. 14
        _derived("gamma", ("kc", "k")),  # Eq. 34
        Derived("time_scale", "s", "time scale sqrt(m/k2) of tau = t sqrt(k2/m)", ("m", "k2")),
        _derived("zeta_x", ("c_x", "m", "k2")),  # the dampers (issue 27): zeta = c/(2 sqrt(m k2))
        _derived("zeta_y", ("c_y", "m", "k2")),
        # a friction table's operating point at the disc speed V (issue 27)
        Derived("table_mu0", "1", "friction coefficient mu0 = mu(V) from the friction table", ("V",)),
        Derived("table_C_mu", "s m-1", "friction-velocity slope C_mu = d mu/d V_rel at V from the friction table "
                "(Eq. 9)", ("V",)),
    )
}


#: What a friction table gives a design at its disc speed V (issue 27): mu0 = mu(V) and
#: C_mu = d mu/d V_rel at V, in place of the design's own.
FROM_TABLE: tuple[str, ...] = ("mu0", "C_mu")


def derived_names(physical) -> tuple[str, ...]:
    """The atlas coordinates (and time scale) a design of these physical parameters
    derives: those whose parameters it has (gamma with kc only, zeta_x with c_x only)."""
    return tuple(n for n, d in DERIVED.items() if all(p in physical for p in d.depends))


#: What each atlas parameter of a design's point comes from (theta and mu0 are given).
COORDINATES: dict[str, tuple[str, ...]] = {"theta": ("theta",), "mu0": ("mu0",),
                                           **{n: d.depends for n, d in DERIVED.items() if n in PARAMETERS}}
