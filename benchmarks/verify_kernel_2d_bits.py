"""Every output of the 2-DOF kernels, bit for bit, against another version of the code.

    # digests of the outputs as the code on the path computes them (each version in its
    # own process, with its own kernel cache):
    SPRAG_ATLAS_CACHE_DIR=/tmp/c_main PYTHONPATH=/tmp/kmain python benchmarks/verify_kernel_2d_bits.py save main.json
    SPRAG_ATLAS_CACHE_DIR=/tmp/c_new python benchmarks/verify_kernel_2d_bits.py save new.json
    python benchmarks/verify_kernel_2d_bits.py compare main.json new.json

A change meant to make the 2-DOF kernels faster must not move any output by one ulp
(tests/test_kernel_2d_bits.py pins a small sample of them; this is the wide check, too
slow for the test suite: about 2.5e7 points, a minute or two warm).  For each case
below, every output array the models API returns (regime, stability, growth rate,
frequency, damping ratio, eigenvalues' real and imaginary parts and damping ratios,
normal_force_ratio, ill_conditioned) is digested (sha256 of its raw bytes, with its
dtype and shape), in slabs along the first axis so that a difference is located;
``compare`` lists the cases and slabs whose digests differ.  Raw bytes: NaNs compare
equal only where their bits do, -0.0 and +0.0 differ.

The cases: the benchmarks' grid (bench_kernels.py, bench_end_to_end.py: eps -3..2 x
sigma 0.01..10 log x beta -2..2, 400 x 400 x 50, mu0 0.7, gamma 1) with every output and
with growth_rate alone (the roots not stored: the CLI sweep of issue 30); a 1e7-point
grid whose beta axis has 0; 1e6 random points of each geometry kind over wide ranges
(sigma, gamma 1e-6..1e6 log, |beta| 1e-12..1e3 log of both signs and 5 % at 0, eps
over [-1e3, 1), theta over (0, 180) deg, mu0 0.01..10); every point of
tests/reference/extremes_2d.npz; every 2-DOF scene and design of sweeps/ (its own
outputs where they are all linear, and with every linear output); the damped kernel (zeta_x, zeta_y not 0) on random
points and on a grid.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
import tomllib
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
LINEAR = ("regime", "stability", "growth_rate", "frequency", "damping_ratio", "eigenvalues",
          "normal_force_ratio")
SLABS = 16


def digest(a: np.ndarray, slabs: int = SLABS) -> list[str]:
    """sha256 of the raw bytes of ``a`` in up to ``slabs`` slabs along its first axis (a
    mismatch is then located to a slab); also verify_batch_bits.py's."""
    a = np.ascontiguousarray(a)
    if a.ndim == 0 or a.shape[0] == 0:
        return [hashlib.sha256(a.tobytes()).hexdigest()]
    edges = np.linspace(0, a.shape[0], min(slabs, a.shape[0]) + 1).astype(int)
    return [hashlib.sha256(a[lo:hi].tobytes()).hexdigest() for lo, hi in zip(edges[:-1], edges[1:])]


def _record(out: dict, case: str, res) -> None:
    names = res.data_vars if hasattr(res, "data_vars") else res
    for name in sorted(names):
        v = np.asarray(res[name])
        out[f"{case}/{name}"] = {"dtype": str(v.dtype), "shape": list(v.shape), "sha256": digest(v)}


def _loguniform(rng, lo, hi, n):
    return np.exp(rng.uniform(np.log(lo), np.log(hi), n))


def random_points(kind: str, n: int, seed: int, damped: bool = False) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    p = {"mu0": _loguniform(rng, 0.01, 10.0, n), "sigma": _loguniform(rng, 1e-6, 1e6, n),
         "gamma": _loguniform(rng, 1e-6, 1e6, n),
         "beta": rng.choice([-1.0, 1.0], n) * _loguniform(rng, 1e-12, 1e3, n)}
    p["beta"][rng.random(n) < 0.05] = 0.0
    usual = rng.random(n) < 0.5  # half in the atlas's usual box
    p["sigma"][usual] = _loguniform(rng, 1e-2, 1e2, usual.sum())
    p["gamma"][usual] = _loguniform(rng, 1e-2, 1e2, usual.sum())
    p["beta"][usual] = rng.uniform(-3.0, 3.0, usual.sum())
    if kind == "eps":
        g = rng.uniform(-3.0, 1.0, n)
        wide = rng.random(n) < 0.5
        g[wide] = rng.uniform(-1e3, 1.0, wide.sum())
    else:
        g = rng.uniform(1e-9, 180.0 - 1e-9, n)
    p[kind] = g
    if damped:
        p["zeta_x"] = _loguniform(rng, 1e-4, 1.0, n)
        p["zeta_y"] = _loguniform(rng, 1e-4, 1.0, n)
        p["zeta_x"][rng.random(n) < 0.2] = 0.0
        p["zeta_y"][rng.random(n) < 0.2] = 0.0
    return p


def cases():
    """(name, function returning the outputs) of every case."""
    from sprag_atlas import api
    from sprag_atlas.models import evaluate_grid, evaluate_points
    from sprag_atlas.scenes import build_scene

    bench = [("eps", np.linspace(-3.0, 2.0, 400)), ("sigma", np.geomspace(0.01, 10.0, 400)),
             ("beta", np.linspace(-2.0, 2.0, 50))]
    fixed = {"mu0": 0.7, "gamma": 1.0}
    yield "grid_8e6_all", lambda: evaluate_grid("2d", bench, fixed, LINEAR)
    yield "grid_8e6_growth_rate", lambda: evaluate_grid("2d", bench, fixed, ("growth_rate",))
    with_zero = [("eps", np.linspace(-3.0, 2.0, 400)), ("sigma", np.geomspace(0.01, 10.0, 500)),
                 ("beta", np.linspace(-2.0, 2.0, 51))]
    yield "grid_1e7_beta0", lambda: evaluate_grid("2d", with_zero, fixed, LINEAR)
    for kind, seed in (("eps", 11), ("theta", 12)):
        yield f"random_{kind}", lambda kind=kind, seed=seed: evaluate_points(
            "2d", LINEAR, **random_points(kind, 10**6, seed))
    with np.load(ROOT / "tests" / "reference" / "extremes_2d.npz") as d:
        params, kinds = d["params"], d["kind"]
    for k, kind in enumerate(("eps", "theta")):
        p = params[kinds == k]
        yield f"extremes_{kind}", lambda p=p, kind=kind: evaluate_points(
            "2d", LINEAR, **{kind: p[:, 0], "mu0": p[:, 1], "sigma": p[:, 2], "beta": p[:, 3],
                             "gamma": p[:, 4]})
    for path in sorted((ROOT / "sweeps").glob("*.toml")):
        text = path.read_text()
        if 'model = "2d"' not in text:
            continue
        # the scene's own outputs where all are linear (the nonlinear ones simulate: not
        # the kernels'), and every linear output
        own = tomllib.loads(text).get("outputs")
        variants = [("linear", list(LINEAR))]
        if own is None or set(own) <= set(LINEAR):
            variants.insert(0, ("own", None))
        for label, outputs in variants:
            if 'kind = "design"' in text:
                yield f"design_{path.stem}_{label}", lambda path=path, outputs=outputs: api.design(
                    path, outputs=outputs, workers=1)
            else:
                yield f"scene_{path.stem}_{label}", lambda path=path, outputs=outputs: api.sweep_scene(
                    build_scene(path, outputs=outputs), workers=1)
    for kind, seed in (("eps", 21), ("theta", 22)):
        yield f"damped_random_{kind}", lambda kind=kind, seed=seed: evaluate_points(
            "2d", LINEAR, **random_points(kind, 2 * 10**5, seed, damped=True))
    yield "damped_grid", lambda: evaluate_grid(
        "2d", [("eps", np.linspace(-3.0, 2.0, 100)), ("sigma", np.geomspace(0.01, 10.0, 100)),
               ("beta", np.linspace(-2.0, 2.0, 21))], {**fixed, "zeta_x": 0.02, "zeta_y": 0.05}, LINEAR)


def save(path: str) -> None:
    import sprag_atlas

    out, meta = {}, {"code": str(Path(sprag_atlas.__file__).parent), "skipped": {}, "seconds": {}}
    print("code:", meta["code"], flush=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for name, fn in cases():
            t = time.perf_counter()
            try:
                res = fn()
            except Exception as e:  # a scene this version cannot build is listed, not hidden
                meta["skipped"][name] = f"{type(e).__name__}: {e}"[:300]
                print(f"{name}: skipped ({meta['skipped'][name]})", flush=True)
                continue
            _record(out, name, res)
            meta["seconds"][name] = round(time.perf_counter() - t, 2)
            print(f"{name}: {meta['seconds'][name]} s", flush=True)
    Path(path).write_text(json.dumps({"meta": meta, "digests": out}, indent=1))


def compare(a: str, b: str) -> int:
    da, db = (json.loads(Path(p).read_text()) for p in (a, b))
    ka, kb = da["digests"], db["digests"]
    bad = 0
    for key in sorted(set(ka) | set(kb)):
        if key not in ka or key not in kb:
            print(f"only in {'the first' if key in ka else 'the second'}: {key}")
            bad += 1
            continue
        x, y = ka[key], kb[key]
        if x["dtype"] != y["dtype"] or x["shape"] != y["shape"]:
            print(f"{key}: {x['dtype']}{x['shape']} against {y['dtype']}{y['shape']}")
            bad += 1
        elif x["sha256"] != y["sha256"]:
            slabs = [i for i, (p, q) in enumerate(zip(x["sha256"], y["sha256"])) if p != q]
            print(f"{key}: differs in slabs {slabs} of {len(x['sha256'])}")
            bad += 1
    for d, p in ((da, a), (db, b)):
        for name, why in d["meta"]["skipped"].items():
            print(f"{p}: {name} skipped: {why}")
    n = len(set(ka) & set(kb))
    print(f"{n} arrays compared, {bad} differ" + ("" if bad else ": bit-identical"))
    return 1 if bad else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("save", help="digest every case's outputs into a JSON file")
    s.add_argument("out")
    c = sub.add_parser("compare", help="compare two saved digests")
    c.add_argument("a")
    c.add_argument("b")
    args = ap.parse_args()
    if args.cmd == "save":
        save(args.out)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
