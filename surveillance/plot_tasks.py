#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Pictures of the surveillance tasks from `reach-surveillance table` output.

For each task directory OUT/TASK (summary.json, values.npy, scene.json, marginals_*.npy,
s1_coverage.npy) writes OUT/TASK.png: left, the ground plane with the evader marginals at a few
steps, contours of S1's covering function (p = 0.1, 0.5) at the last of them, and the field-of-view
footprints along the most likely camera path; right, a heat map of the success probability at
k = 0 over (pan, tilt) with Table I's x_0.

Usage: plot_tasks.py OUT_DIR"""
import json
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_task(task_dir: pathlib.Path) -> pathlib.Path:
    scene = json.loads((task_dir / "scene.json").read_text())
    summary = json.loads((task_dir / "summary.json").read_text())
    values = np.load(task_dir / "values.npy")
    arena = scene["arena"]
    extent = [arena["x"][0], arena["x"][1], arena["y"][0], arena["y"][1]]

    fig, (ground, heat) = plt.subplots(1, 2, figsize=(13, 5.6))
    # Evader marginals: a few steps summed per evader, each in its own colour map.
    for name, cmap in zip(scene["evaders"], ["Blues", "Oranges"]):
        m = np.load(task_dir / f"marginals_{name}.npy")
        density = m.sum(axis=0)
        masked = np.ma.masked_where(density <= 0, density)
        ground.imshow(masked, origin="lower", extent=extent, cmap=cmap, alpha=0.9,
                      interpolation="nearest", norm=matplotlib.colors.LogNorm())
        for i, k in enumerate(scene["marginal_steps"]):
            if m[i].sum() <= 0 or i not in (0, len(scene["marginal_steps"]) - 1):
                continue
            ys, xs = np.indices(m[i].shape)
            w = m[i] / m[i].sum()
            cx = extent[0] + (xs.ravel() + 0.5) @ w.ravel() * arena["cell"]
            cy = extent[2] + (ys.ravel() + 0.5) @ w.ravel() * arena["cell"]
            ground.annotate(f"{name} k={k}", (cx, cy), fontsize=7, xytext=(4, 4),
                            textcoords="offset points")
    # S1: the probability that a ground point is covered by some evader (contours, last step).
    s1 = np.load(task_dir / "s1_coverage.npy")
    xs = extent[0] + (np.arange(arena["nx"]) + 0.5) * arena["cell"]
    ys = extent[2] + (np.arange(arena["ny"]) + 0.5) * arena["cell"]
    if s1[-1].max() > 0.1:
        ground.contour(xs, ys, s1[-1], levels=[0.1, 0.5], colors=["0.5", "0.2"], linewidths=0.8)
    for step in scene["path"]:
        fp = np.array(step["footprint"] + [step["footprint"][0]])
        shade = 0.25 + 0.75 * step["k"] / max(1, len(scene["path"]) - 1)
        ground.plot(fp[:, 0], fp[:, 1], color=(shade, 0.1, 0.1), lw=1)
    cam = scene["camera_position"]
    ground.add_patch(plt.Rectangle((extent[0], extent[2]), extent[1] - extent[0],
                                   extent[3] - extent[2], fill=False, lw=1.5, color="gray"))
    # Zoom on where things happen: the footprints and the evaders' support, with a margin.
    pts = np.array([v for s in scene["path"] for v in s["footprint"]])
    for name in scene["evaders"]:
        m = np.load(task_dir / f"marginals_{name}.npy").sum(axis=0)
        ys, xs = np.nonzero(m)
        pts = np.vstack([pts, np.c_[extent[0] + (xs + 0.5) * arena["cell"],
                                    extent[2] + (ys + 0.5) * arena["cell"]]])
    lo, hi = pts.min(axis=0) - 0.3, pts.max(axis=0) + 0.3
    ground.set_xlim(lo[0], hi[0])
    ground.set_ylim(lo[1], hi[1])
    ground.set_aspect("equal")
    ground.set_xlabel("x (m)")
    ground.set_ylabel("y (m)")
    ground.set_title("evader marginals (k = %s) and FOV along the most likely camera path"
                     % ", ".join(map(str, scene["marginal_steps"])), fontsize=9)
    ground.text(0.02, 0.98, "camera at (%.2f, %.2f) m; arena [%g, %g] x [%g, %g] m"
                % (cam[0], cam[1], *extent), transform=ground.transAxes, fontsize=8, va="top")

    pan0, pan_step, n_pan = scene["value_grid"]["pan"]
    tilt0, tilt_step, n_tilt = scene["value_grid"]["tilt"]
    v0 = values[0].reshape(int(n_pan), int(n_tilt), -1)[:, :, 0]
    if scene["complemented"]:
        v0 = 1 - v0
    pans = np.degrees(pan0 + pan_step * np.arange(int(n_pan)))
    tilts = np.degrees(tilt0 + tilt_step * np.arange(int(n_tilt)))
    im = heat.pcolormesh(pans, tilts, v0.T, shading="nearest", vmin=0, vmax=1, cmap="viridis")
    fig.colorbar(im, ax=heat, label="success probability at k = 0")
    x0 = scene["x0"]
    heat.plot([math.degrees(x0[0])], [math.degrees(x0[1])], "r+", ms=14, mew=2, label="x0 (Table I)")
    path = np.array([[math.degrees(s["pan"]), math.degrees(s["tilt"])] for s in scene["path"]])
    heat.plot(path[:, 0], path[:, 1], "w.-", lw=1, ms=4, label="most likely path")
    heat.set_xlim(math.degrees(x0[0]) - 20, math.degrees(x0[0]) + 20)
    heat.set_ylim(max(tilts[0], math.degrees(x0[1]) - 15), min(tilts[-1], math.degrees(x0[1]) + 15))
    heat.set_xlabel("pan (deg)")
    heat.set_ylabel("tilt (deg)")
    heat.legend(loc="lower left", fontsize=8)
    label = "1 - V_0" if scene["complemented"] else "V_0"
    v_at = summary["initial_states"][0]["V0"]
    shown = 1 - v_at if scene["complemented"] else v_at
    heat.set_title(f"{summary['name']}: {label} over (pan, tilt); at x0 node {shown:.4f}", fontsize=9)
    fig.tight_layout()
    out = task_dir.parent / f"{task_dir.name}.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    root = pathlib.Path(sys.argv[1])
    tasks = sorted(p for p in root.iterdir() if (p / "scene.json").exists())
    if not tasks:
        print(f"no task results in {root}", file=sys.stderr)
        return 1
    for t in tasks:
        print(f"wrote {plot_task(t)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
