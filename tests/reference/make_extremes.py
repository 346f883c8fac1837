"""Generate the extreme-value reference sets used by tests/test_extremes.py.

    python tests/reference/make_extremes.py        # writes tests/reference/extremes_{1d,2d}.npz

Points are drawn (fixed seeds) log-uniformly at the extremes the "fast and exact"
issue names: 1 + eps*delta (and its 2-DOF counterpart) from 1e-14 to 1e14; sigma and
gamma from 1e-8 to 1e8; |beta| from 1e-8 to 1e8; theta within 1e-9 rad of 0, 90 and
180 deg; near critical damping (1-DOF) and near-merging mode pairs (2-DOF).  For each
point the reference label and roots are computed in 50-digit arithmetic from the
float inputs exactly as stored (rational arithmetic from eps; mpmath trigonometry
from theta), independent of the package's kernels: the roots come from the closed
form of Eq. 38 (1-DOF) and from ``mpmath.polyroots`` on the exactly formed
characteristic polynomial (2-DOF).
"""

from __future__ import annotations

import math
import sys
from fractions import Fraction
from pathlib import Path

import mpmath
import numpy as np

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parent.parent))

from sprag_atlas.models import exact  # noqa: E402  (labels: the exact arbitration code)
from sprag_atlas.models.geometry import GEOMETRY_EPS, GEOMETRY_THETA  # noqa: E402

DPS = 50


def _loguniform(rng, lo, hi, n):
    return 10 ** rng.uniform(math.log10(lo), math.log10(hi), n)


def _eps_for_target(rng, mu0, sigma, target):
    """eps with 1 + eps*mu0^2/((mu0^2 + (1-eps)^2) sigma) = target (one of two roots)."""
    k = sigma * (target - 1.0)
    a, b, c = k, -(2 * k + mu0 * mu0), k * (mu0 * mu0 + 1)
    disc = b * b - 4 * a * c
    if a == 0 or disc < 0:
        return float(rng.uniform(-1, 1))
    r = (-b + math.copysign(math.sqrt(disc), -b)) / (2 * a)
    return r if rng.random() < 0.5 else c / (a * r)


def _geometry(kind, g, mu0):
    if kind == GEOMETRY_EPS:
        e, m = Fraction(g), Fraction(mu0)
        p = m * m + (1 - e) ** 2
        conv = lambda f: mpmath.mpf(f.numerator) / f.denominator  # noqa: E731
        return conv(m * m / p), conv(m * (1 - e) / p), conv((1 - e) ** 2 / p), conv(e * m * m / p)
    th = mpmath.mpf(g) * mpmath.pi / 180
    c, s = mpmath.cos(th), mpmath.sin(th)
    return c * c, s * c, s * s, c * c - mpmath.mpf(mu0) * s * c


def roots_1d(kind, g, mu0, sigma, beta):
    c2, sc, s2, epsc2 = _geometry(kind, g, mu0)
    sg, bt = mpmath.mpf(sigma), mpmath.mpf(beta)
    e = (sg + epsc2) / sg
    if e <= 0:
        return [mpmath.nan] * 2
    b = bt * (sg + c2) / (sg + epsc2)
    d = b * b - 4 * e
    if d >= 0:
        q = -(b + mpmath.sign(b) * mpmath.sqrt(d)) / 2 if b != 0 else mpmath.sqrt(-e)
        r = [q, e / q]
    else:
        w = mpmath.sqrt(-d) / 2
        r = [mpmath.mpc(-b / 2, w), mpmath.mpc(-b / 2, -w)]
    return r


def roots_2d(kind, g, mu0, sigma, beta, gamma):
    c2, sc, s2, epsc2 = _geometry(kind, g, mu0)
    sg, bt, gm = mpmath.mpf(sigma), mpmath.mpf(beta), mpmath.mpf(gamma)
    s2v = sg * gm + gm * epsc2 + sg * s2
    if s2v <= 0:
        return [mpmath.nan] * 4
    b = bt * gm * (sg + c2) / s2v
    a2 = (1 + gm + sg) / sg
    a1 = b * (s2 + gm) / sg
    a0 = s2v / sg / sg
    return mpmath.polyroots([a0, a1, a2, b, 1], maxsteps=800, extraprec=6 * DPS + 400, asc=True)


def _pack(roots):
    out = np.full((len(roots), 2), np.nan)
    for k, r in enumerate(roots):
        r = mpmath.mpc(r)
        out[k] = float(r.real), float(r.imag)
    return out


def sample_1d(n, seed=1):
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n):
        cat = i % 4
        mu0 = float(_loguniform(rng, 1e-2, 10, 1)[0])
        sigma = float(_loguniform(rng, 1e-8, 1e8, 1)[0])
        beta = float(rng.choice([-1, 1]) * _loguniform(rng, 1e-8, 1e8, 1)[0])
        if cat == 0:  # 1 + eps*delta from 1e-14 to 1e14
            target = float(_loguniform(rng, 1e-14, 1e14, 1)[0])
            rows.append((GEOMETRY_EPS, _eps_for_target(rng, mu0, sigma, target), mu0, sigma, beta))
        elif cat == 1:  # theta within 1e-9 rad of 0, 90, 180 deg
            d = float(_loguniform(rng, 1e-12, math.degrees(1e-9), 1)[0])  # 180 - d must stay < 180
            th = [d, 90.0 - d, 90.0 + d, 180.0 - d][i // 4 % 4]
            rows.append((GEOMETRY_THETA, th, mu0, sigma, beta))
        elif cat == 2:  # near critical damping: beta = +-2 E^1.5/(1+delta) (1 + eta)
            eps = float(rng.uniform(-2, 1.5))
            c2 = mu0 * mu0 / (mu0 * mu0 + (1 - eps) ** 2)
            e = 1 + eps * c2 / sigma
            if e <= 0:
                eps = -eps
                e = 1 + eps * c2 / sigma
            if e <= 0:
                e, eps = 1.0, 0.0
                c2 = mu0 * mu0 / (mu0 * mu0 + 1)
            eta = float(rng.choice([-1, 1]) * _loguniform(rng, 1e-15, 1e-2, 1)[0])
            bc = 2 * e**1.5 / (1 + c2 / sigma) * (1 + eta)  # beta^2 (1+delta)^2 = 4 E^3
            rows.append((GEOMETRY_EPS, eps, mu0, sigma, float(rng.choice([-1, 1]) * bc)))
        else:  # plain random over the extremes
            eps = float(rng.choice([-1, 1]) * _loguniform(rng, 1e-8, 1e8, 1)[0])
            rows.append((GEOMETRY_EPS, eps, mu0, sigma, beta))
    return rows


def sample_2d(n, seed=2):
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n):
        cat = i % 4
        mu0 = float(_loguniform(rng, 1e-2, 10, 1)[0])
        sigma = float(_loguniform(rng, 1e-8, 1e8, 1)[0])
        gamma = float(_loguniform(rng, 1e-8, 1e8, 1)[0])
        beta = float(rng.choice([-1, 1, 0]) * _loguniform(rng, 1e-8, 1e8, 1)[0])
        if cat == 0:  # 1 + eps delta + sin^2/gamma near 0 .. large: target on the 1-DOF part
            target = float(_loguniform(rng, 1e-14, 1e14, 1)[0])
            rows.append((GEOMETRY_EPS, _eps_for_target(rng, mu0, sigma, target), mu0, sigma, beta, gamma))
        elif cat == 1:
            d = float(_loguniform(rng, 1e-12, math.degrees(1e-9), 1)[0])  # 180 - d must stay < 180
            th = [d, 90.0 - d, 90.0 + d, 180.0 - d][i // 4 % 4]
            rows.append((GEOMETRY_THETA, th, mu0, sigma, beta, gamma))
        elif cat == 2:  # near-merging mode pairs: Disc = (1+g-s)^2 + 4 (s - g eps) delta ~ 0
            sg = float(_loguniform(rng, 1e-2, 1e2, 1)[0])
            gm = float(_loguniform(rng, 1e-1, 1e2, 1)[0])
            mu = float(rng.uniform(0.2, 1.5))
            eps = float(rng.uniform(0.05, 1.0))
            # solve Disc(eps) = 0 by bisection in eps over (0, 1e3) where it changes sign
            def disc(e):
                c2 = mu * mu / (mu * mu + (1 - e) ** 2)
                return (1 + gm - sg) ** 2 + 4 * (sg - gm * e) * c2 / sg
            lo, hi = max(sg / gm, 1e-6), 1e4
            grid = np.geomspace(lo, hi, 400)
            vals = [disc(e) for e in grid]
            cross = [k for k in range(399) if vals[k] * vals[k + 1] < 0]
            if cross:
                a, b = grid[cross[0]], grid[cross[0] + 1]
                for _ in range(200):
                    m = 0.5 * (a + b)
                    if disc(a) * disc(m) <= 0:
                        b = m
                    else:
                        a = m
                eps = float(a * (1 + float(rng.choice([-1, 1])) * _loguniform(rng, 1e-15, 1e-3, 1)[0]))
            small_beta = float(rng.choice([0.0, 1.0, -1.0]) * _loguniform(rng, 1e-8, 1e-2, 1)[0])
            rows.append((GEOMETRY_EPS, eps, mu, sg, small_beta, gm))
        else:
            eps = float(rng.choice([-1, 1]) * _loguniform(rng, 1e-8, 1e8, 1)[0])
            rows.append((GEOMETRY_EPS, eps, mu0, sigma, beta, gamma))
    return rows


def build(model, rows):
    labels = np.empty(len(rows), np.int8)
    roots = np.empty((len(rows), 2 if model == "1d" else 4, 2))
    with mpmath.workdps(DPS):
        for i, r in enumerate(rows):
            if model == "1d":
                labels[i] = exact.regime_1d(*r)
                roots[i] = _pack(roots_1d(*r))
            else:
                labels[i] = exact.regime_2d(*r)
                roots[i] = _pack(roots_2d(*r))
    arr = np.array([r[1:] for r in rows], dtype=np.float64)
    kind = np.array([r[0] for r in rows], dtype=np.int8)
    return dict(kind=kind, params=arr, labels=labels, roots=roots)


def main():
    n1 = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
    n2 = int(sys.argv[2]) if len(sys.argv) > 2 else 10000
    np.savez_compressed(HERE / "extremes_1d.npz", **build("1d", sample_1d(n1)))
    print("1d done")
    np.savez_compressed(HERE / "extremes_2d.npz", **build("2d", sample_2d(n2)))
    print("2d done")


if __name__ == "__main__":
    main()
