#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""NumPy baseline for the 3-D system of bench/specs/cube3d_gaussian.json, exact (no truncation).

The same DP as libreach's factored kernel, written independently with NumPy: the per-axis
cell-integrated Gaussian factors (erf differences, absorbing boundaries), contracted one axis at
a time with einsum. Prints the median of --repeat solves and, given --compare values.npy (V_0 of
`reach solve` on the same spec with "kernel": "factored"), the largest difference.

    /usr/bin/python3 bench/numpy_cube3d.py [--repeat 3] [--compare out/values.npy]
"""
import argparse
import json
import pathlib
import time

import numpy as np
from scipy.special import ndtr  # the normal CDF

SPEC = pathlib.Path(__file__).resolve().parent / "specs" / "cube3d_gaussian.json"


def factors(mean, edges, sigma):
    """P(mean + w in cell j) for every mean (any shape) and cell: shape mean.shape + (cells,)."""
    z = (edges[None, :] - mean.reshape(-1, 1)) / sigma
    cdf = ndtr(z)
    return (cdf[:, 1:] - cdf[:, :-1]).reshape(mean.shape + (len(edges) - 1,))


def solve(spec):
    axes = spec["model"]["state"]
    n = [a["cells"] for a in axes]
    edges = [np.linspace(a["lo"], a["hi"], a["cells"] + 1) for a in axes]
    centers = [0.5 * (e[1:] + e[:-1]) for e in edges]
    sigma = spec["model"]["dynamics"]["noise"]["sigma"]
    inputs = spec["model"]["inputs"]["axes"]
    grids = [np.linspace(i["lo"], i["hi"], i["points"]) for i in inputs]
    x, y, z = centers
    lo, hi = spec["objective"]["target"]["bounds"]["x"]
    target = np.zeros(n)
    target[(x >= lo) & (x <= hi), :, :] = 1.0
    X, Y = np.meshgrid(x, y, indexing="ij")  # (x, y)
    Yz, Z = np.meshgrid(y, z, indexing="ij")  # (y, z)
    Zx, Xz = np.meshgrid(z, x, indexing="ij")  # (z, x)
    actions = []
    for a in grids[0]:
        for b in grids[1]:
            for c in grids[2]:
                # x' = x + a y, y' = y + b z, z' = 0.9 z + c x (the spec's f)
                P0 = factors(X + a * Y, edges[0], sigma[0])       # [x, y, x']
                P1 = factors(Yz + b * Z, edges[1], sigma[1])      # [y, z, y']
                P2 = factors(0.9 * Zx + c * Xz, edges[2], sigma[2])  # [z, x, z']
                actions.append((P0, P1, P2))
    V = target.copy()
    for _ in range(spec["objective"]["horizon"]):
        best = np.full(n, -1.0)
        for P0, P1, P2 in actions:
            T1 = np.einsum("xyp,pqr->xyqr", P0, V, optimize=True)
            T2 = np.einsum("yzq,xyqr->xyzr", P1, T1, optimize=True)
            E = np.einsum("zxr,xyzr->xyz", P2, T2, optimize=True)
            np.maximum(best, E, out=best)
        V = target + (1 - target) * best
    return V


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--compare", type=pathlib.Path)
    ap.add_argument("--spec", type=pathlib.Path, default=SPEC,
                    help="a spec of the same system (examples/grid/cube3d_factored.json)")
    ap.add_argument("--tolerance", type=float,
                    help="exit 1 if the difference to --compare exceeds this")
    args = ap.parse_args()
    spec = json.loads(args.spec.read_text())
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        V = solve(spec)
        times.append(time.perf_counter() - t0)
    out = {"median_seconds": sorted(times)[len(times) // 2], "runs": times}
    if args.compare:
        ref = np.load(args.compare).reshape(V.shape)
        out["max_abs_difference_vs_reach"] = float(np.max(np.abs(ref - V)))
    print(json.dumps(out))
    if args.tolerance is not None and out["max_abs_difference_vs_reach"] > args.tolerance:
        raise SystemExit(f"FAIL: NumPy and reach differ by {out['max_abs_difference_vs_reach']:.3g}")


if __name__ == "__main__":
    main()
