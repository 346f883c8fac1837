"""Work-precision of the nonlinear integrators, and the smooth law's distance from its limit.

Measured claim (issue #4, Sec. 6): for each method of :data:`sprag_atlas.simulate.integrate.METHODS`
and a ladder of tolerances, the relative error of the limit cycle's period and amplitude
against a tight reference, against the CPU time of the run; and, as alpha grows, the
distance of the smooth law's limit cycle (Eq. 53) from the event-driven stick-slip limit.

Points: the two paper examples, Case V at (mu0, beta, sigma, eps) = (0.7, -0.1, 0.3, 0.9)
(Fig. 15) and Case II at (0.7, -2.0, 0.3, 0.4) (Fig. 16), each from x'(0) = 0.5 V.

References: the smooth methods against Radau at rtol 1e-12 (checked against Radau at
1e-11: the difference is printed with the table); the event-driven method against itself at
rtol 1e-12.  CPU time is process time of one run (the best of ``--repeat`` runs).

Run:  python benchmarks/bench_integrators.py [--quick] [--figure docs/nonlinear_work_precision.png]
Prints Markdown tables; writes the raw rows as JSON to benchmarks/results/ (not in git).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from sprag_atlas.simulate.integrate import EVENT_DRIVEN, METHODS, IntegrationError, simulate
from sprag_atlas.simulate.realise import realise

POINTS = {
    "Case V (Fig. 15)": dict(mu0=0.7, beta=-0.1, sigma=0.3, eps=0.9),
    "Case II (Fig. 16)": dict(mu0=0.7, beta=-2.0, sigma=0.3, eps=0.4),
}
T_END = 120.0
PERTURBATION = 0.5
RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
ALPHAS = (10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0, 10000.0)


def run(real, method, rtol, repeat=1):
    best = math.inf
    res = None
    for _ in range(repeat):
        try:
            res = simulate(real, method=method, rtol=rtol, t_end=T_END, perturbation=PERTURBATION)
        except IntegrationError as exc:
            print(f"  {method} rtol {rtol:g}: {exc}", file=sys.stderr)
            return None, math.nan
        best = min(best, res.cpu_time)
        if best > 1.0:  # slow runs: one timing is enough
            break
    return res, best


def rel(a, b):
    return abs(a - b) / abs(b)


def work_precision(real, rtols, methods, repeat):
    ref_smooth = simulate(real, method="Radau", rtol=1e-12, t_end=T_END, perturbation=PERTURBATION).limit_cycle
    check = simulate(real, method="Radau", rtol=1e-11, t_end=T_END, perturbation=PERTURBATION).limit_cycle
    ref_event = simulate(real, method=EVENT_DRIVEN, rtol=1e-12, t_end=T_END, perturbation=PERTURBATION).limit_cycle
    assert ref_smooth is not None and ref_event is not None and check is not None
    refs = {"smooth": ref_smooth, "event": ref_event, "smooth_check": check}
    rows = []
    for method in methods:
        ref = ref_event if method == EVENT_DRIVEN else ref_smooth
        for rtol in rtols:
            res, cpu = run(real, method, rtol, repeat)
            if res is None:
                rows.append({"method": method, "rtol": rtol, "cpu_time": math.nan, "rhs_evaluations": 0,
                             "period_error": math.nan, "amplitude_error": math.nan, "status": "integration failed"})
                continue
            cyc = res.limit_cycle
            rows.append({
                "method": method, "rtol": rtol, "cpu_time": cpu, "rhs_evaluations": res.rhs_evaluations,
                "period_error": rel(cyc.period, ref.period) if cyc else math.nan,
                "amplitude_error": rel(cyc.amplitude, ref.amplitude) if cyc else math.nan,
                "status": res.status if cyc else f"{res.status}, no cycle",
            })
            print(f"  {method:13s} rtol {rtol:7.0e}: {cpu:8.3f} s  period err {rows[-1]['period_error']:.2e}  "
                  f"amplitude err {rows[-1]['amplitude_error']:.2e}", file=sys.stderr, flush=True)
    return rows, refs


def alpha_distance(point, alphas):
    rows = []
    for alpha in alphas:
        real = realise(**point, alpha=alpha)
        limit = simulate(real, method=EVENT_DRIVEN, rtol=1e-11, t_end=T_END, perturbation=PERTURBATION).limit_cycle
        t0 = time.process_time()
        try:
            smooth = simulate(real, method="LSODA", rtol=1e-10, t_end=T_END, perturbation=PERTURBATION)
        except IntegrationError:
            smooth = simulate(real, method="Radau", rtol=1e-10, t_end=T_END, perturbation=PERTURBATION)
        cpu = time.process_time() - t0
        cyc = smooth.limit_cycle
        rows.append({
            "alpha": alpha, "lsoda_cpu_time": cpu,
            "period_distance": rel(cyc.period, limit.period) if cyc else math.nan,
            "amplitude_distance": rel(cyc.amplitude, limit.amplitude) if cyc else math.nan,
            "stick_fraction_smooth": cyc.stick_fraction if cyc else math.nan,
            "stick_fraction_limit": limit.stick_fraction,
        })
        print(f"  alpha {alpha:8g}: period {rows[-1]['period_distance']:.2e} amplitude "
              f"{rows[-1]['amplitude_distance']:.2e} ({cpu:.2f} s)", file=sys.stderr, flush=True)
    return rows


def markdown_wp(name, rows, refs):
    out = [f"**{name}** -- reference period {refs['smooth'].period:.10g} s, amplitude {refs['smooth'].amplitude:.10g} m "
           f"(smooth law, Radau 1e-12; Radau 1e-11 differs by {rel(refs['smooth_check'].period, refs['smooth'].period):.1e} "
           f"/ {rel(refs['smooth_check'].amplitude, refs['smooth'].amplitude):.1e}); stick-slip limit "
           f"{refs['event'].period:.10g} s, {refs['event'].amplitude:.10g} m (event-driven 1e-12)", "",
           "| method | rtol | CPU [s] | RHS evals | period error | amplitude error |",
           "|---|---|---|---|---|---|"]
    for r in rows:
        pe = f"{r['period_error']:.1e}" if np.isfinite(r["period_error"]) else r["status"]
        cpu = f"{r['cpu_time']:.3f}" if np.isfinite(r["cpu_time"]) else "-"
        ae = f"{r['amplitude_error']:.1e}" if np.isfinite(r["amplitude_error"]) else ""
        out.append(f"| {r['method']} | {r['rtol']:.0e} | {cpu} | {r['rhs_evaluations']} | {pe} | {ae} |")
    return "\n".join(out)


def markdown_alpha(name, rows):
    out = [f"**{name}** -- smooth law (LSODA, rtol 1e-10) against the event-driven limit (rtol 1e-11)", "",
           "| alpha [s/m] | period distance | amplitude distance | stick fraction (smooth / limit) | LSODA CPU [s] |",
           "|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['alpha']:g} | {r['period_distance']:.2e} | {r['amplitude_distance']:.2e} | "
                   f"{r['stick_fraction_smooth']:.3f} / {r['stick_fraction_limit']:.3f} | {r['lsoda_cpu_time']:.2f} |")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="three tolerances, three alphas (a smoke run)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--figure", type=Path, default=None, help="write the work-precision figure here")
    args = ap.parse_args(argv)
    rtols = (1e-4, 1e-6, 1e-8) if args.quick else RTOLS
    alphas = (10.0, 100.0, 1000.0) if args.quick else ALPHAS
    results = {}
    for name, point in POINTS.items():
        print(f"{name}", file=sys.stderr, flush=True)
        real = realise(**point)
        rows, refs = work_precision(real, rtols, METHODS, args.repeat)
        results[name] = {"rows": rows, "alpha": alpha_distance(point, alphas),
                         "refs": {k: v.to_attrs() for k, v in refs.items()}}
        print(markdown_wp(name, rows, refs) + "\n")
        print(markdown_alpha(name, results[name]["alpha"]) + "\n", flush=True)
    outdir = Path(__file__).resolve().parent / "results"
    outdir.mkdir(exist_ok=True)
    (outdir / "bench_integrators.json").write_text(json.dumps(results, indent=1, default=float))
    if args.figure is not None:
        import matplotlib as mpl

        from sprag_atlas.plot import maps
        from sprag_atlas.plot.nonlinear import plot_work_precision

        with mpl.rc_context(maps.STYLE):
            fig = maps.new_figure(10.0, 7.0)
            axes = fig.subplots(2, 3)
            for i, (name, res) in enumerate(results.items()):
                plot_work_precision(axes[i, 0], res["rows"], "period_error")
                plot_work_precision(axes[i, 1], res["rows"], "amplitude_error")
                axes[i, 0].set_title(f"{name}: period")
                axes[i, 1].set_title(f"{name}: amplitude")
                a = [r["alpha"] for r in res["alpha"]]
                ax = axes[i, 2]
                ax.loglog(a, [r["period_distance"] for r in res["alpha"]], "o-", ms=3, label="period")
                ax.loglog(a, [r["amplitude_distance"] for r in res["alpha"]], "s-", ms=3, label="amplitude")
                ax.set_xlabel("alpha [s/m]")
                ax.set_ylabel("smooth vs stick-slip limit (relative)")
                ax.set_title(f"{name}: distance from the limit")
                ax.grid(True, which="both", lw=0.3, alpha=0.5)
                ax.legend(fontsize="small")
        maps.save_figure(fig, args.figure)
        print(f"wrote {args.figure}", file=sys.stderr)


if __name__ == "__main__":
    main()
