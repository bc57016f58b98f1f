#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Plots a controller run (the JSON-lines log of reach-surveillance run, docs/hardware.md).

    python3 surveillance/plot_run.py LOG.jsonl [LOG2.jsonl ...] -o run.png

One panel per log: the arena seen from above, the camera's footprint at every step (darker =
later), each evader's observed path with its disc drawn where the camera saw it (filled) or
did not (open), and the predicted success probability per step in the title's line below.
"""
import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402


def read(path):
    header, steps, summary = {}, [], {}
    with open(path) as f:
        for line in f:
            d = json.loads(line)
            if "header" in d:
                header = d["header"]
            elif "summary" in d:
                summary = d["summary"]
            elif "k" in d:
                steps.append(d)
    return header, steps, summary


def panel(ax, path):
    header, steps, summary = read(path)
    (x0, x1), (y0, y1) = header["arena"]["x"], header["arena"]["y"]
    ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1, color="0.3"))
    cx, cy = header["camera_position"]
    n = max(1, len(steps) - 1)
    for i, s in enumerate(steps):
        ax.add_patch(Polygon(s["footprint"], closed=True, fill=True, alpha=0.05 + 0.25 * i / n,
                             color="tab:blue", lw=0))
        ax.add_patch(Polygon(s["footprint"], closed=True, fill=False, alpha=0.3 + 0.7 * i / n,
                             color="tab:blue", lw=0.8))
    colors = ["tab:red", "tab:green", "tab:purple", "tab:orange"]
    r = header.get("evader_radius", 0.06)
    for e, name in enumerate(header.get("evaders", [])):
        pts = [s["evaders"][name] for s in steps if name in s.get("evaders", {})]
        if not pts:
            continue
        c = colors[e % len(colors)]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", color=c, lw=1, label=name)
        for s in steps:
            if name not in s.get("evaders", {}):
                continue
            p = s["evaders"][name]
            seen = s.get("visible", {}).get(name, False)
            ax.add_patch(Circle((p[0], p[1]), r, fill=seen, alpha=0.7 if seen else 0.9, color=c, lw=1))
    ax.set_aspect("equal")
    # Frame what happened (footprints and paths), not the whole arena.
    xs = [v[0] for s in steps for v in s["footprint"]]
    ys = [v[1] for s in steps for v in s["footprint"]]
    for s in steps:
        for p in s.get("evaders", {}).values():
            xs.append(p[0])
            ys.append(p[1])
    if xs:
        m = 0.3
        ax.set_xlim(max(x0, min(xs)) - m, min(x1, max(xs)) + m)
        ax.set_ylim(max(y0, min(ys)) - m, min(y1, max(ys)) + m)
    else:
        ax.set_xlim(x0 - 0.2, x1 + 0.2)
        ax.set_ylim(y0 - 0.2, max(y1, cy) + 0.2)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    pred = " ".join(f"{s['predicted_success']:.2f}" for s in steps)
    verdict = "succeeded" if summary.get("task_success") else "failed"
    ax.set_title(f"{header.get('mode')}: task {verdict}\npredicted success per step: {pred}",
                 fontsize=8)
    ax.legend(loc="lower right", fontsize=8)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("logs", nargs="+")
    ap.add_argument("-o", "--output", default="run.png")
    a = ap.parse_args()
    fig, axes = plt.subplots(1, len(a.logs), figsize=(5.5 * len(a.logs), 6), squeeze=False)
    for ax, path in zip(axes[0], a.logs):
        panel(ax, path)
    fig.tight_layout()
    fig.savefig(a.output, dpi=110)
    print(f"wrote {a.output}")


if __name__ == "__main__":
    main()
