#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Solve a generic example and a surveillance task with libreach's Python module, and save
pictures: the thermostat's value function, the camera's value function over (pan, tilt), and the
surveillance scene (the arena, the evader's marginals, and the footprints the optimal policy
looks at from x_0).

    PYTHONPATH=<prefix>/lib/python3/dist-packages python3 examples/python/solve_and_plot.py --out pictures
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import reach  # noqa: E402


def thermostat(out: Path) -> None:
    problem = reach.load(reach.examples_dir() / "grid" / "thermostat.json")
    result = problem.solve()
    values = result.values_on_grid(problem)  # (modes, cells): a view of V_0
    temperature = problem.axes[0]["centers"]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for mode, label in enumerate(["heater off", "heater on"]):
        ax.plot(temperature, values[mode], label=label)
    ax.set_xlabel("temperature T at k = 0")
    ax.set_ylabel("V_0")
    ax.set_title(f"{problem.name}: {problem.objective}, N = {problem.horizon}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "thermostat_values.png", dpi=120)
    plt.close(fig)
    for s in problem.initial_states:
        print(f"thermostat  V_0({s['label']}) = {result.v0(s['state']):.6f}")


def surveillance(out: Path) -> None:
    problem = reach.load(reach.examples_dir() / "surveillance" / "acquire_1.json")
    result = problem.solve()
    pan, tilt = problem.axes[0]["centers"], problem.axes[1]["centers"]
    values = result.values_on_grid(problem)[:, :, 0]  # (pan, tilt, zoom) with one zoom node
    fig, ax = plt.subplots(figsize=(6, 4))
    mesh = ax.pcolormesh(np.degrees(pan), np.degrees(tilt), values.T, shading="nearest",
                         vmin=0, vmax=1)
    fig.colorbar(mesh, label="V_0: probability of acquiring e1 within N steps")
    ax.set_xlabel("pan (deg)")
    ax.set_ylabel("tilt (deg)")
    ax.set_title("acquire_1: V_0 over the camera states")
    fig.tight_layout()
    fig.savefig(out / "acquire_1_values.png", dpi=120)
    plt.close(fig)

    # The scene: the evader's marginals at every step, and the footprints the optimal policy
    # moves the camera through while the evader is not yet seen. The camera's moves are
    # deterministic (one successor per row), so the path follows the kernel's rows.
    scene = reach.surveillance.scene(problem)
    x0 = problem.initial_states[0]["state"]
    group, action, row_start, column, _ = problem.kernel()
    path = [x0]
    for k in range(problem.horizon):
        s = path[-1]
        rows = range(group[s], group[s + 1])
        row = next(r for r in rows if action[r] == result.policy[k][s])
        path.append(int(column[row_start[row]]))
    footprints = reach.surveillance.footprints(problem, path)
    fig, ax = plt.subplots(figsize=(6, 6))
    (xlo, xhi), (ylo, yhi) = scene["arena"]["x"], scene["arena"]["y"]
    ax.add_patch(plt.Rectangle((xlo, ylo), xhi - xlo, yhi - ylo, fill=False, color="k"))
    for k, m in enumerate(reach.surveillance.marginals(problem, "e1")):
        c = m["centers"]
        ax.scatter(c[:, 0], c[:, 1], s=1, alpha=0.3, color=plt.cm.viridis(k / problem.horizon))
    for k, f in enumerate(footprints):
        ax.fill(f[:, 0], f[:, 1], alpha=0.15, color="tab:red",
                label="field of view, k = 0..N (optimal policy)" if k == 0 else None)
    ax.plot(*scene["camera_position"], "ks", label="camera")
    ax.set_xlim(xlo - 0.5, xhi + 0.5)
    ax.set_ylim(ylo - 0.5, yhi + 0.8)
    ax.set_aspect("equal")
    ax.set_title("acquire_1: evader marginals k = 0..N and the camera's footprint")
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out / "acquire_1_scene.png", dpi=120)
    plt.close(fig)
    sim = result.simulate(x0, episodes=20000, seed=1)
    print(f"acquire_1   V_0(x_0) = {result.v0(x0):.4f}; Monte Carlo of the policy on the "
          f"finite model {sim.frequency:.4f} +- {sim.standard_error:.4f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("pictures"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    thermostat(args.out)
    surveillance(args.out)
    print(f"pictures in {args.out}/")


if __name__ == "__main__":
    main()
