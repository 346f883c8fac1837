"""The batched 2-DOF integrator against ``simulate --model 2d`` (the scipy path), point by point.

Measured claims (issue 28, item 1):

* at the same method (event-driven, or the smooth law against scipy's DOP853) and rtol,
  the period, the sliding amplitude (x), the normal amplitude (y) and the stick
  fraction of the limit cycle agree to 10 rtol (stick fraction 100 rtol) over random
  points of both mechanisms of the linear atlas (``stability`` = mode_coupling and
  negative_damping), and the outcome (cycle, contact lost, steady sliding) is the same;
* the 2-DOF response tends to the 1-DOF one as gamma = kc/k -> infinity (the rigid
  contact), at the rate 1/gamma: the distance of period and amplitude at gamma = 1e2,
  1e3, 1e4 (Case V and Case II of the paper).

The scipy reference runs t_end (default 300) tau from the same start, x'(0) = 0.01 V;
both paths locate the extrema of y (the normal amplitude is half their range over the
last cycle) and ask the normal amplitudes to agree from cycle to cycle too.

Run:  python benchmarks/agreement_2d.py [--points 120] [--rtol 1e-6] [--seed 0]
Prints Markdown tables; writes the raw numbers to benchmarks/results/agreement_2d.json.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from sprag_atlas import vocabulary as V
from sprag_atlas.errors import InputError
from sprag_atlas.models import evaluate_points
from sprag_atlas.models.verdict import STABILITY_NAMES as STABILITY
from sprag_atlas.simulate import realise, simulate
from sprag_atlas.simulate.batch import BatchOptions, simulate_batch

MECHANISMS = ("mode_coupling", "negative_damping")


def mechanism(point: dict) -> str:
    """The linear atlas's stability verdict at a 2-DOF point."""
    got = evaluate_points("2d", ("stability",), **{k: np.array([v]) for k, v in point.items()})
    return STABILITY[int(got["stability"][0])]


def _draw(rng, kind: str) -> dict:
    """A random point from the box where the linear atlas finds ``kind`` (mode coupling:
    eps > 1 with gamma of order 1, the flutter of Eqs. 47-52), with dampers half the time."""
    if kind == "mode_coupling":
        pt = {"mu0": rng.uniform(0.5, 1.0), "sigma": 10 ** rng.uniform(-1, 0.5), "eps": rng.uniform(1.05, 3.0),
              "gamma": 10 ** rng.uniform(-0.3, 0.7),
              "beta": -10 ** rng.uniform(-2, 0.5) if rng.uniform() < 0.8 else 10 ** rng.uniform(-2, -0.5)}
    else:
        pt = {"mu0": rng.uniform(0.3, 1.0), "beta": -10 ** rng.uniform(-2.5, -0.3), "sigma": 10 ** rng.uniform(-1, 0.5),
              "eps": rng.uniform(-0.5, 2.5), "gamma": 10 ** rng.uniform(-1, 1.5)}
    if rng.uniform() < 0.5:
        pt["zeta_y"] = rng.uniform(0.0, 0.3)
    if rng.uniform() < 0.3:
        pt["zeta_x"] = rng.uniform(0.0, 0.05)
    return pt


def random_points(rng, n_per: int, cycles_only: bool = False, max_tries: int = 200000) -> list[dict]:
    """``n_per`` realisable random points of each mechanism (the linear verdict without
    dampers); ``cycles_only``: only points whose batched run ends on a limit cycle (the
    cycle comparison; the outcome comparison takes every point)."""
    found: dict[str, list] = {m: [] for m in MECHANISMS}
    for _ in range(max_tries):
        if all(len(v) >= n_per for v in found.values()):
            break
        kind = MECHANISMS[int(rng.integers(len(MECHANISMS)))]
        if len(found[kind]) >= n_per:
            continue
        pt = _draw(rng, kind)
        if mechanism({k: v for k, v in pt.items() if not k.startswith("zeta")}) != kind:
            continue
        try:
            real = realise(model="2d", **pt)
        except InputError:
            continue
        if cycles_only and V.RESPONSE_FLAGS[int(simulate_batch([real]).response[0])] not in ("stick_slip",
                                                                                          "slip_cycle"):
            continue
        found[kind].append(pt)
    return [dict(p, mechanism=m) for m, pts in found.items() for p in pts]


def compare(point: dict, rtol: float, t_end: float, method: str) -> dict:
    pt = {k: v for k, v in point.items() if k != "mechanism"}
    real = realise(model="2d", **pt)
    t0 = time.process_time()
    ref = simulate(real, rtol=rtol, t_end=t_end, method="event-driven" if method == "event-driven" else "DOP853",
                   max_steps=10**7)
    t1 = time.process_time()
    got = simulate_batch([real], BatchOptions(method=method, rtol=rtol, t_end=t_end))
    t2 = time.process_time()
    out = {**point, "scipy_status": ref.status, "batch": V.RESPONSE_FLAGS[int(got.response[0])],
           "scipy_seconds": t1 - t0, "batch_seconds": t2 - t1}
    lc = ref.limit_cycle
    if lc is not None:
        out["scipy"] = V.cycle_response(lc.stick_fraction)
        out["period_error"] = abs(got.period[0] / lc.period - 1)
        out["amplitude_error"] = abs(got.amplitude[0] / lc.amplitude - 1)
        out["amplitude_y_error"] = abs(got.amplitude_y[0] / lc.amplitude_y - 1)
        out["stick_fraction_error"] = abs(got.stick_fraction[0] - lc.stick_fraction)
        worst = max(out["period_error"], out["amplitude_error"], out["amplitude_y_error"])
        if worst > 10 * rtol:  # which of the two is off: both against simulate at rtol 1e-10
            tight = simulate(real, rtol=1e-10, t_end=t_end, max_steps=10**7).limit_cycle
            if tight is not None:
                truth = (tight.period, tight.amplitude, tight.amplitude_y)
                ours = (got.period[0], got.amplitude[0], got.amplitude_y[0])
                theirs = (lc.period, lc.amplitude, lc.amplitude_y)
                out["batch_vs_tight"] = max(abs(a / b - 1) for a, b in zip(ours, truth))
                out["scipy_vs_tight"] = max(abs(a / b - 1) for a, b in zip(theirs, truth))
    else:
        out["scipy"] = ref.status if ref.status != "completed" else "no_cycle"  # (contact_lost, stuck: the flags' words)
    return out


def gamma_convergence(rtol: float = 1e-8, zetas=(0.05, 0.2)) -> list[dict]:
    """Distance of the 2-DOF cycle from the 1-DOF one at gamma = 1e2, 1e3, 1e4, with a
    normal damper zeta_y (without one the contact mode that each stick excites never
    decays: the motion stays quasi-periodic and no cycle repeats)."""
    out = []
    for (name, pt), zeta_y in ((c, z) for c in (("Case V", {"mu0": 0.7, "beta": -0.1, "sigma": 0.3, "eps": 0.9}),
                                                  ("Case II", {"mu0": 0.7, "beta": -2.0, "sigma": 0.3, "eps": 0.4}))
                               for z in zetas):
        one = simulate_batch([realise(**pt)], BatchOptions(rtol=rtol, t_end=3000.0))
        for gamma in (1e2, 1e3, 1e4):
            two = simulate_batch([realise(model="2d", gamma=gamma, zeta_y=zeta_y, **pt)],
                                 BatchOptions(rtol=rtol, t_end=3000.0))
            out.append({"point": name, "zeta_y": zeta_y, "gamma": gamma,
                        "response": V.RESPONSE_FLAGS[int(two.response[0])],
                        "period": abs(two.period[0] / one.period[0] - 1),
                        "amplitude": abs(two.amplitude[0] / one.amplitude[0] - 1),
                        "stick_fraction": abs(two.stick_fraction[0] - one.stick_fraction[0])})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=30, help="random points a mechanism (outcomes)")
    ap.add_argument("--cycles", type=int, default=60, help="points a mechanism ending on a cycle")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--t-end", type=float, default=300.0)
    ap.add_argument("--method", default="event-driven", choices=("event-driven", "smooth"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    rows = [compare(p, args.rtol, args.t_end, args.method)
            for p in random_points(rng, args.points) + random_points(rng, args.cycles, cycles_only=True)]
    print(f"| mechanism | points | same outcome | cycles compared | period err (max) | x amp err (max) "
          f"| y amp err (max) | stick frac err (max) | within 10 rtol | beyond it: batch / scipy vs rtol 1e-10 "
          f"| scipy CPU s/run | batch CPU s/run |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for m in MECHANISMS:
        sel = [r for r in rows if r["mechanism"] == m]
        cyc = [r for r in sel if "period_error" in r]
        same = sum(r["scipy"] == r["batch"] or (r["scipy"] == "no_cycle" and r["batch"] in ("unsettled",
                                                                                          "steady_sliding"))
                   for r in sel)  # (stuck and contact_lost: the same word in both)
        worst = {k: max((r[k] for r in cyc), default=math.nan) for k in
                 ("period_error", "amplitude_error", "amplitude_y_error", "stick_fraction_error")}
        ok = sum(r["period_error"] <= 10 * args.rtol and r["amplitude_error"] <= 10 * args.rtol
                 and r["amplitude_y_error"] <= 10 * args.rtol for r in cyc)
        out_of = [r for r in cyc if "batch_vs_tight" in r]
        tight = (f"{max(r['batch_vs_tight'] for r in out_of):.1e} / {max(r['scipy_vs_tight'] for r in out_of):.1e}"
                 if out_of else "-")
        print(f"| {m} | {len(sel)} | {same} | {len(cyc)} | {worst['period_error']:.1e} | "
              f"{worst['amplitude_error']:.1e} | {worst['amplitude_y_error']:.1e} | "
              f"{worst['stick_fraction_error']:.1e} | {ok}/{len(cyc)} | {tight} | "
              f"{np.median([r['scipy_seconds'] for r in sel]):.3f} | {np.median([r['batch_seconds'] for r in sel]):.4f} |")
    conv = gamma_convergence()
    print(f"\n{len(rows)} runs at rtol {args.rtol:g}, t_end {args.t_end:g}, method {args.method}")
    print("\n| point | zeta_y | gamma | response | period distance | amplitude distance | stick fraction distance |")
    print("|---|---|---|---|---|---|---|")
    for r in conv:
        print(f"| {r['point']} | {r['zeta_y']:g} | {r['gamma']:g} | {r['response']} | {r['period']:.2e} | {r['amplitude']:.2e} | "
              f"{r['stick_fraction']:.2e} |")
    folder = Path(__file__).parent / "results"
    folder.mkdir(exist_ok=True)
    (folder / "agreement_2d.json").write_text(json.dumps({"rows": rows, "gamma": conv}, indent=1, default=float))


if __name__ == "__main__":
    main()
