#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The measurements of docs/bounds.md: for each grid example, the grid value, the bounds and
Monte Carlo of the continuous system under the certified policy at its reported states, with the
times; the double integrator's refinement table; and the picture of a slice of it.

    PYTHONPATH=build/python /usr/bin/python3 scripts/bounds_report.py [--episodes 20000]
        [--figure docs/img/bounds_slice.png] [--skip-figure]

Never part of the tests (it takes a few minutes); the tests check soundness on their own
(tests/bounds/, bindings/python/tests/test_bounds.py)."""
import argparse
import json
import math
import pathlib
import tempfile
import time

import numpy as np

import reach

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ["grid/double_integrator.json", "grid/thermostat.json", "grid/moving_obstacle.json",
            "grid/pendulum.json", "grid/cube3d_factored.json", "arch/integrator_chain_2.json",
            "arch/bas4d_sigma_std.json"]


def solve(spec: dict, tmp: pathlib.Path, threads: int = 2):
    path = tmp / f"{spec['name']}.json"
    path.write_text(json.dumps(spec))
    t0 = time.perf_counter()
    problem = reach.load(path, bounds=True)
    result = problem.solve(threads=threads)
    return problem, result, time.perf_counter() - t0


def monte_carlo(result, problem, state, episodes):
    point = state.get("point")
    mode = state.get("mode", 0)
    s = result.simulate_continuous(point, mode=mode, episodes=episodes, seed=11)
    return s.frequency, max(s.standard_error, 1 / episodes)


def example_table(tmp, episodes):
    print("| example | state | grid V0 | [lower, upper] | continuous MC (certified policy) | "
          "time (s) |")
    print("|---|---|---|---|---|---|")
    for name in EXAMPLES:
        spec = json.loads((ROOT / "examples" / name).read_text())
        problem, result, seconds = solve(spec, tmp)
        b = result.bounds
        for st in problem.initial_states:
            x = st["state"]
            lo, hi = result.values_lower[0][x], result.values_upper[0][x]
            p, se = monte_carlo(result, problem, st, episodes)
            ok = lo - 4 * se <= p <= hi + 4 * se
            print(f"| {name} | {st['label']} | {result.values[0][x]:.4f} | [{lo:.4f}, {hi:.4f}] "
                  f"| {p:.4f} ± {se:.4f}{'' if ok else ' OUTSIDE'} | {seconds:.2f} "
                  f"(tables {b['build_seconds']:.2f}, bounds {b['solve_seconds']:.2f}) |")


def refinement(tmp, episodes):
    base = json.loads((ROOT / "examples/grid/double_integrator.json").read_text())
    print("| cells | state | grid V0 | lower | upper | gap | continuous MC | time (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for cells in (20, 40, 80, 160, 320):
        spec = json.loads(json.dumps(base))
        for a in spec["model"]["state"]:
            a["cells"] = cells
        spec["model"]["kernel"] = "factored"
        spec["name"] = f"di{cells}"
        problem, result, seconds = solve(spec, tmp)
        for st in problem.initial_states:
            x = st["state"]
            lo, hi = result.values_lower[0][x], result.values_upper[0][x]
            p, se = monte_carlo(result, problem, st, episodes)
            print(f"| {cells}² | {st['label']} | {result.values[0][x]:.4f} | {lo:.4f} | {hi:.4f} "
                  f"| {hi - lo:.4f} | {p:.4f} ± {se:.4f} | {seconds:.2f} |")


def figure(tmp, path, episodes):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    spec = json.loads((ROOT / "examples/grid/double_integrator.json").read_text())
    cells = 160
    for a in spec["model"]["state"]:
        a["cells"] = cells
    spec["model"]["kernel"] = "factored"
    spec["name"] = "di_slice"
    problem, result, _ = solve(spec, tmp)
    # The slice x2 = 0.003125 (the centres of the row of cells just above x2 = 0).
    h = 2.0 / cells
    row = cells // 2
    xs = -1 + h / 2 + h * np.arange(cells)
    flat = np.arange(cells) * cells + row
    grid = result.values[0][flat]
    lo = result.values_lower[0][flat]
    hi = result.values_upper[0][flat]
    x2 = -1 + h / 2 + h * row
    # Cell centres: the bounds hold for every point of a cell's interior (its faces have
    # probability 0 under the noise, docs/bounds.md), and a point on a set's edge is in no
    # cell's interior.
    mc_x = xs[2::4]
    mc, se = [], []
    for x in mc_x:
        s = result.simulate_continuous([float(x), x2], episodes=episodes, seed=3)
        mc.append(s.frequency)
        se.append(max(s.standard_error, 1 / episodes))
    fig, ax = plt.subplots(figsize=(7.5, 4))
    ax.fill_between(xs, lo, hi, step="mid", color="#9ecae1", alpha=0.6,
                    label="guaranteed [lower, upper]")
    ax.step(xs, grid, where="mid", color="#08519c", lw=1.2, label="grid value V0")
    ax.errorbar(mc_x, mc, yerr=4 * np.array(se), fmt="o", ms=3, color="#d94801",
                label="continuous system, certified policy (MC ± 4 s.e.)")
    ax.set_xlabel("x1 (x2 = %.4f)" % x2)
    ax.set_ylabel("P(reach target, avoid obstacle, N = 10)")
    ax.set_title("Double integrator, 160 x 160 cells")
    ax.axvspan(-0.45, -0.25, color="0.85", zorder=0, label="obstacle (|x2| <= 0.3)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    cell = np.clip(np.floor((mc_x + 1) / h).astype(int), 0, cells - 1)  # the bounds are per cell
    outside = sum(not (lo[c] - 4 * s <= m <= hi[c] + 4 * s) for m, s, c in zip(mc, se, cell))
    print(f"figure: {path} ({len(mc_x)} Monte Carlo points, {outside} outside the bounds)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=20000)
    ap.add_argument("--figure", type=pathlib.Path, default=ROOT / "docs/img/bounds_slice.png")
    ap.add_argument("--skip-figure", action="store_true")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        tmp = pathlib.Path(d)
        example_table(tmp, args.episodes)
        print()
        refinement(tmp, args.episodes)
        print()
        if not args.skip_figure:
            args.figure.parent.mkdir(parents=True, exist_ok=True)
            figure(tmp, args.figure, 4000)


if __name__ == "__main__":
    main()
