"""What a sweep costs, from its size alone: output bytes and an estimate of the time.

Below the scenes (which quote :meth:`Estimate.summary` when they refuse a grid of more
than ``max_points`` points) and above the vocabulary, whose
:meth:`~sprag_atlas.vocabulary.Model.bytes_per_point` gives the bytes.  Every size is an
exact Python integer; the time is an estimate from the measured rates of
:data:`NS_PER_POINT`.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import vocabulary as V


#: The nonlinear outputs that need the ladder of large disturbances (6 runs a point, not 1).
_LADDER = ("coexistence", "basin_fraction")


def _linear(m: V.Model) -> tuple[str, ...]:
    return tuple(o for o in m.outputs if o not in V.NONLINEAR_OUTPUTS)


#: The output sets whose rates were measured, per model, by cost: the labels only;
#: with N/L; the outputs of one eigenvalue (growth rate and frequency: the eigenvalues
#: are formed everywhere); every output (the roots stored too); for the 1-DOF model the
#: nonlinear runs, one a point or (coexistence) 2 + rungs a point.  The stability label
#: and the damping ratio came after the measurements below: the verdict adds about
#: 8 ns a point to a 2-DOF sweep (1-DOF: 4), the damping ratio 8 bytes a point to
#: write, both within the rates' own spread; the bytes of an estimate are exact.
OUTPUT_CLASSES: dict[str, dict[str, tuple[str, ...]]] = {
    m.name: {"regime": ("regime", "stability"), "nfr": ("regime", "stability", "normal_force_ratio")}
    | ({"eigen": tuple(o for o in _linear(m) if o != "eigenvalues"), "all": _linear(m)}
       if m.n_roots else {})
    | ({"nonlinear": tuple(o for o in V.NONLINEAR_OUTPUTS if o not in _LADDER),
        "coexistence": V.NONLINEAR_OUTPUTS} if set(V.NONLINEAR_OUTPUTS) <= set(m.outputs) else {})
    for m in V.MODELS.values()
}

#: Wall time of a whole sweep to NetCDF a grid point [ns], by model and output class
#: (:func:`output_class`): ``benchmarks/bench_rates.py`` (``sweep_to_file`` as the CLI
#: runs it: 2 local workers, default blocks, zlib, float64, beta != 0, the slower
#: kernel branch), median of 3 runs of 4e7 points regime-only, 1e7 with N/L, 4e6
#: with eigen outputs (1e6 for 2-DOF); the mean of two such runs of the benchmark,
#: which differed by up to 1.5x.  Measured 2026-12-15 on the project's 2-core
#: Intel Xeon VM (KVM) while other jobs shared it (load average 3-6): the rates of
#: a loaded machine; the same sweeps ran up to ~3x faster there in quiet hours (README:
#: 12-23 ns a point for 10^9 1-DOF regime-only points).  Beyond regime-only, writing
#: (zlib, one thread) takes most of the time.
NS_PER_POINT: dict[tuple[str, str], float] = {
    ("static", "regime"): 6.1,
    ("static", "nfr"): 43,
    ("1d", "regime"): 35,
    ("1d", "nfr"): 270,
    ("1d", "eigen"): 710,
    ("1d", "all"): 2060,
    ("2d", "regime"): 150,
    ("2d", "nfr"): 390,
    ("2d", "eigen"): 1300,
    ("2d", "all"): 4880,
    # nonlinear runs (event-driven, t_end 300, rtol 1e-6): benchmarks/bench_batch.py's
    # 200 x 200 map over eps x beta at (mu0, sigma) = (0.7, 0.3), 2 workers, 3.0 s in a
    # quiet moment (75 us a point), doubled for a loaded machine as the rates above;
    # coexistence runs 2 + rungs (4) = 6 runs a point
    ("1d", "nonlinear"): 150_000,
    ("1d", "coexistence"): 900_000,
}
#: The rates above are for this many local workers (the CLI's default); fewer take
#: up to proportionally longer (the kernels scale 1.3-2.0x from 1 worker to 2 here),
#: more are not assumed to help.
RATE_WORKERS = 2


def output_class(model: str, outputs: tuple[str, ...]) -> str:
    """The measured output set (a key of :data:`OUTPUT_CLASSES`) that costs at least
    as much as ``outputs``."""
    if any(o in _LADDER for o in outputs):
        return "coexistence"
    if any(o in V.NONLINEAR_OUTPUTS for o in outputs):
        return "nonlinear"
    if V.MODELS[model].n_roots and V.needs_roots(outputs):
        return "all" if "eigenvalues" in outputs else "eigen"
    return "nfr" if "normal_force_ratio" in outputs else "regime"


@dataclass(frozen=True)
class Estimate:
    """What a run of ``n_points`` costs: output bytes (the kernels' arrays, float64,
    uncompressed: an upper bound for the file) and seconds."""

    n_points: int
    bytes_per_point: int
    output_bytes: int
    seconds: float

    def summary(self) -> str:
        return f"{self.time_text()}, {format_bytes(self.output_bytes)} of output"

    def time_text(self) -> str:
        """``"about 4.1 min"`` (or ``"under 1 s"``)."""
        return "under 1 s" if self.seconds < 1 else f"about {format_seconds(self.seconds)}"


def estimate(model: str, outputs: tuple[str, ...], n_points: int, workers: int = RATE_WORKERS) -> Estimate:
    """The :class:`Estimate` of a local sweep of ``n_points`` points."""
    per_point = V.MODELS[model].bytes_per_point(outputs)
    ns = NS_PER_POINT[(model, output_class(model, outputs))]
    slowdown = RATE_WORKERS / min(max(1, int(workers)), RATE_WORKERS)
    return Estimate(int(n_points), per_point, int(n_points) * per_point, n_points * ns * 1e-9 * slowdown)



def format_bytes(n: int) -> str:
    """``n`` bytes in decimal units: ``"10 GB"``, ``"1.5 MB"`` (an integer past float64,
    as an exact count can be, as ``"about 10^400 B"``)."""
    if n >= 10**300:
        return f"about 10^{len(str(int(n))) - 1} B"
    for unit in ("B", "kB", "MB", "GB", "TB", "PB", "EB", "ZB"):
        if n < 1000:
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1000
    return f"{n:.3g} YB"


def format_seconds(s: float) -> str:
    """A duration for people: ``"0.3 s"``, ``"12 s"``, ``"4.1 min"``, ``"3.2 h"``, ``"5 days"``."""
    if s < 60:
        return f"{s:.2g} s" if s < 10 else f"{s:.0f} s"
    for unit, size, until in (("min", 60, 3600), ("h", 3600, 2 * 86400), ("days", 86400, 730 * 86400)):
        if s < until:
            return f"{s / size:.2g} {unit}" if s / size < 10 else f"{s / size:.0f} {unit}"
    return f"{s / (365.25 * 86400):.3g} years"
