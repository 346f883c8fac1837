"""Every output of the batched nonlinear integrators, bit for bit, against another version of the code.

    # digests of the outputs as the code on the path computes them (each version in its
    # own process, with its own kernel cache):
    SPRAG_ATLAS_CACHE_DIR=/tmp/c_main python benchmarks/verify_batch_bits.py save main.json --code /tmp/main
    SPRAG_ATLAS_CACHE_DIR=/tmp/c_new python benchmarks/verify_batch_bits.py save new.json
    python benchmarks/verify_batch_bits.py compare main.json new.json

A change meant to make the batched kernels (simulate/_batch_kernels.py, _batch_kernels_2d.py)
faster must not move any output by one ulp.  For each case below every array it returns
is digested (sha256 of its raw bytes, with dtype and shape; NaNs compare equal only where
their bits do), in slabs along the first axis so that a difference is located.

The cases: 1-DOF and 2-DOF atlases (api.sweep) with every nonlinear output -- response,
cycle period and amplitudes (and y's), velocity amplitude, stick fraction, least normal
force, settle time -- event-driven on Eq. 53 and the Stribeck law and the smooth law,
and the coexistence ladder's outputs on a smaller grid; the friction-table design
(sweeps/design_pad_speed.toml, 2-DOF) with the nonlinear outputs;
and the raw result rows (every R_* column, the step counts and suggested t_end
included) and the sampled x' series (:func:`batch.sampled_rows`, the series the
response figures draw) of 1-DOF and 2-DOF runs with and without a friction table.

``--code DIR``: import sprag_atlas from DIR (a worktree of the other version), also where
this one is installed editable (its import hook, which PYTHONPATH does not override, is
removed first).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from verify_kernel_2d_bits import digest

ROOT = Path(__file__).resolve().parent.parent
SLABS = 8
CYCLE = "response,cycle_period,cycle_amplitude,cycle_velocity_amplitude,stick_fraction,min_normal_force_ratio," \
        "settle_time"
COEXIST = "coexistence,basin_fraction,coexisting_period,coexisting_amplitude,coexisting_stick_fraction"


def _record(out: dict, case: str, arrays: dict) -> None:
    for name in sorted(arrays):
        a = np.asarray(arrays[name])
        out[f"{case}/{name}"] = {"dtype": str(a.dtype), "shape": list(a.shape), "slabs": digest(a, SLABS)}


def _dataset(ds) -> dict:
    return {name: ds[name].values for name in ds.data_vars}


def cases():
    from sprag_atlas import api
    from sprag_atlas.scenes import read_friction_table
    from sprag_atlas.simulate import realise
    from sprag_atlas.simulate.batch import BatchOptions, parameter_rows, sampled_rows, small_perturbation_starts, \
        table_rows, simulate_batch

    grid = {"eps": "-1:0.95:24", "sigma": "log:0.05:3:20", "beta": -1.0, "mu0": 0.7}
    yield "sweep_1d_eq53", lambda: _dataset(api.sweep(model="1d", outputs=CYCLE, **grid))
    yield "sweep_1d_stribeck", lambda: _dataset(api.sweep(model="1d", outputs=CYCLE, nonlinear={"law": "stribeck"},
                                                          **grid))
    yield "sweep_1d_smooth", lambda: _dataset(api.sweep(model="1d", outputs=CYCLE, nonlinear={"method": "smooth"},
                                                        **grid))
    yield "sweep_1d_coexist", lambda: _dataset(api.sweep(model="1d", outputs=COEXIST, eps="-1:0.95:8",
                                                         sigma="log:0.05:3:6", beta=-1.0, mu0=0.7))
    cycle_2d = CYCLE + ",cycle_amplitude_y"
    grid_2d = dict(grid, gamma=5.0)
    yield "sweep_2d_eq53", lambda: _dataset(api.sweep(model="2d", outputs=cycle_2d, **grid_2d))
    yield "sweep_2d_damped", lambda: _dataset(api.sweep(model="2d", outputs=cycle_2d, zeta_y=0.05, zeta_x=0.01,
                                                        **grid_2d))
    yield "sweep_2d_stribeck", lambda: _dataset(api.sweep(model="2d", outputs=cycle_2d, nonlinear={"law": "stribeck"},
                                                          **grid_2d))
    yield "sweep_2d_smooth", lambda: _dataset(api.sweep(model="2d", outputs=cycle_2d, nonlinear={"method": "smooth"},
                                                        **grid_2d))
    yield "sweep_2d_coexist", lambda: _dataset(api.sweep(model="2d", outputs=COEXIST + ",coexisting_amplitude_y",
                                                         eps="-1:0.95:8", sigma="log:0.05:3:6", beta=-1.0, mu0=0.7,
                                                         gamma=5.0))
    pad = ROOT / "sweeps" / "design_pad_speed.toml"
    yield "design_table_2d", lambda: _dataset(api.design(pad, outputs=cycle_2d, V="0.01:4:60"))

    table = read_friction_table(ROOT / "sweeps" / "pad_friction.csv")
    points = [{"mu0": 0.7, "beta": -0.1, "sigma": 0.3, "eps": 0.9},
              {"mu0": 0.7, "beta": -2.0, "sigma": 0.3, "eps": 0.4},
              {"mu0": 0.9, "sigma": 0.5, "eps": 0.5, "beta": -1.0}]

    def rows(model, tabled, method="event-driven", **extra):
        reals = []
        for pt in points:
            for e in np.linspace(-1e-3, 1e-3, 5):
                q = dict(pt, eps=pt["eps"] + e, model=model, **extra)
                if tabled:
                    q.update(friction_table=table, belt_speed=0.1)
                reals.append(realise(**q))
        opts = BatchOptions(method=method, t_end=150.0)
        res = simulate_batch(reals, opts)
        params = parameter_rows(reals, opts.t_end)
        tables = table_rows(r.law for r in reals)
        sres, vel = sampled_rows(params, small_perturbation_starts(params), opts, 0.05, tables)
        return {"rows": res.rows, "sampled_rows": sres.rows, "velocity": vel}

    yield "rows_1d", lambda: rows("1d", False)
    yield "rows_1d_smooth", lambda: rows("1d", False, "smooth")
    yield "rows_1d_table", lambda: rows("1d", True)
    yield "rows_2d", lambda: rows("2d", False, gamma=5.0, zeta_y=0.05)
    yield "rows_2d_smooth", lambda: rows("2d", False, "smooth", gamma=5.0)
    yield "rows_2d_table", lambda: rows("2d", True, gamma=5.0, zeta_y=0.05)


def save(path: str) -> None:
    warnings.simplefilter("ignore")
    out: dict = {}
    for case, fn in cases():
        t0 = time.perf_counter()
        _record(out, case, fn())
        print(f"{case}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    Path(path).write_text(json.dumps(out, indent=1))
    print(f"{len(out)} arrays -> {path}")


def compare(a: str, b: str) -> int:
    da, db = json.loads(Path(a).read_text()), json.loads(Path(b).read_text())
    bad = 0
    for key in sorted(set(da) | set(db)):
        if key not in da or key not in db:
            print(f"only in one: {key}")
            bad += 1
        elif da[key] != db[key]:
            slabs = [i for i, (x, y) in enumerate(zip(da[key]["slabs"], db[key]["slabs"])) if x != y]
            print(f"differs: {key} slabs {slabs}")
            bad += 1
    print(f"{len(da)} arrays compared, {bad} differ")
    return 1 if bad else 0


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("save")
    s.add_argument("path")
    s.add_argument("--code", help="import sprag_atlas from this folder")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    args = ap.parse_args()
    if getattr(args, "code", None):
        sys.meta_path[:] = [f for f in sys.meta_path if "editable" not in repr(f).lower()]
        sys.path.insert(0, args.code)
    sys.exit(save(args.path) if args.cmd == "save" else compare(args.a, args.b))
