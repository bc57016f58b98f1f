#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Runs the benchmarks of docs/performance.md and prints one table (scripts/bench.sh calls it).

Each group runs in its own process, so the peak resident memory (os.wait4) is that group's.
Within a group the rows share one process and one data set, so a row's ratio to its reference
is measured side by side: Google Benchmark medians of --repetitions runs.

    /usr/bin/python3 bench/run_bench.py BUILD_DIR [--repetitions 5] [--json out/bench/bench.json]
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]

# (group, binary, benchmark filter)
GROUPS = [
    ("stream", "reach_kernel_bench", "BM_Stream"),
    ("mdp random", "reach_kernel_bench", "BM_MdpSideBySide/band:0/"),
    ("mdp banded", "reach_kernel_bench", "BM_MdpSideBySide/band:60/"),
    ("mdp random, 2-6 successors", "reach_kernel_bench", "BM_MdpSideBySide/band:-1/"),
    ("cube3d factored", "reach_kernel_bench", "BM_Cube3dFactored"),
    ("cube3d sparse", "reach_kernel_bench", "BM_Cube3dSparse"),
    ("grid 200^3", "reach_kernel_bench", "BM_Grid200"),
    ("bas4d build", "reach_kernel_bench", "BM_Bas4dBuild"),
    # Interval bounds beside the grid solve of the same problem (docs/bounds.md, 2 threads).
    ("bounds", "reach_bounds_bench", "BM_Bounds"),
    ("surveillance", "reach_bench", "BM_(Marginals/[0-9]/100000|Covering|Kernel|DynamicProgramming|WholeSolve/[0-9]/(20000|100000))"),
    # Issue 9's aim is a whole task on one core: the sampler against the previous one (same
    # trajectories), and whole tasks with Sobol points (docs/surveillance.md, their errors).
    ("surveillance 1 core", "reach_bench",
     "BM_(MarginalsReference/100000|MarginalsAlone/100000|MarginalsSobol|WholeSolveSobol/.*)",
     {"OMP_NUM_THREADS": "1"}),
]


def run_group(build, binary, flt, reps, env=None):
    exe = build / "bench" / binary
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        cmd = [str(exe), f"--benchmark_filter={flt}", f"--benchmark_repetitions={reps}",
               "--benchmark_report_aggregates_only=true", f"--benchmark_out={out.name}",
               "--benchmark_out_format=json"]
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, env={**os.environ, **(env or {})})
        _, status, usage = os.wait4(p.pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit(f"{' '.join(cmd)} failed")
        data = json.loads(pathlib.Path(out.name).read_text())
    rows = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name", "median") != "median" and b.get("run_type") == "aggregate":
            continue
        name = b.get("run_name", b["name"]).replace("/real_time", "").replace("/iterations:1", "")
        rows[name] = b
    return rows, usage.ru_maxrss * 1024


def numpy_baseline(build, reps):
    out = tempfile.mkdtemp()
    spec = ROOT / "examples" / "grid" / "cube3d_factored.json"
    subprocess.run([str(build / "libreach" / "cli" / "reach"), "solve", str(spec), "-o",
                    f"{out}/r", "--quiet"], check=True)
    p = subprocess.Popen([sys.executable, str(ROOT / "bench" / "numpy_cube3d.py"), "--repeat",
                          str(reps), "--spec", str(spec), "--compare", f"{out}/r/values.npy"],
                         stdout=subprocess.PIPE)
    text = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("numpy baseline failed")
    return json.loads(text), usage.ru_maxrss * 1024


def ms(b):
    unit = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
    return b["real_time"] * unit


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build", type=pathlib.Path)
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--json", type=pathlib.Path)
    ap.add_argument("--skip", action="append", default=[], help="a group to leave out")
    args = ap.parse_args()
    table = []  # (group, row, median ms, throughput, peak MiB, ratio text, note)
    collected = {}
    for group, binary, flt, *env in GROUPS:
        if group in args.skip:
            continue
        reps = 1 if group in ("cube3d sparse", "grid 200^3") or group.startswith("mdp") \
            else (3 if group == "bounds" else args.repetitions)
        print(f"running {group} ...", file=sys.stderr, flush=True)
        rows, peak = run_group(args.build, binary, flt, reps, env[0] if env else None)
        collected[group] = {"rows": rows, "peak_bytes": peak}
        for name, b in rows.items():
            if "bounds_ms" in b:
                # Bounds (tables + both bounds) against the grid solve, with the gaps.
                spec = ["double integrator 160^2", "BAS-4D 20^2 x 12^2", "3-D affine 100^3"][
                    int(name.split("spec:")[1].split("/")[0])]
                gaps = "; ".join(
                    f"[{b[f'lower_{i}']:.4f}, {b[f'upper_{i}']:.4f}] (grid {b[f'v0_{i}']:.4f})"
                    for i in range(4) if f"gap_{i}" in b)
                table.append([group, f"{spec}: grid solve", b["grid_ms"], None, "", peak / 2**20,
                              "", "the spec's solver, same process"])
                table.append([group, f"{spec}: both bounds", b["tables_ms"] + b["bounds_ms"],
                              None, "", peak / 2**20, f"{(b['tables_ms'] + b['bounds_ms']) / b['grid_ms']:.2f}x grid",
                              f"tables {b['tables_ms']:.0f} ms; V_0 in {gaps}"])
                continue
            if "fused_ms" in b:
                # Side by side: one row per way, the ratio of medians to the plain loop.
                n = b["nnz_per_s"] * b["fused_ms"] * 1e-3
                for way, key, rk in (("plain loop", "plain_ms", None),
                                     ("reach::solve (fused)", "fused_ms", "fused_vs_plain"),
                                     ("reach reference loop", "reference_ms", "reference_vs_plain")):
                    table.append([group, f"{name.split('/', 1)[1]} {way}", b[key],
                                  n / (b[key] * 1e-3), "nnz/s", peak / 2**20,
                                  f"{b[rk]:.2f}x plain" if rk else "", "median of 7, interleaved"])
                continue
            thr = b.get("nnz_per_s") or b.get("GB_per_s")
            unit = "GB/s" if "GB_per_s" in b else "nnz/s"
            note = ""
            if "max_diff_vs_plain" in b:
                note = f"max |V - plain| = {b['max_diff_vs_plain']:.1e}"
            if "V0" in b:
                note = f"V0 = {b['V0']:.10f}"
            table.append([group, name, ms(b), thr, unit, peak / 2**20, "", note])
    # Ratios within a group: reach (fused sweep, and its reference loop) against the plain loop
    # at the same thread count; the plain loop's 2-thread scaling.
    for r in table:
        for prefix in ("BM_MdpReachReference", "BM_MdpReach"):
            if r[1].startswith(prefix + "/"):
                ref = r[1].replace(prefix, "BM_MdpPlain")
                for q in table:
                    if q[1] == ref:
                        r[6] = f"{q[2] / r[2]:.2f}x plain"
                break
        if "threads:2" in r[1] and (r[0].startswith("mdp") or r[1].startswith("BM_Cube")
                                    or r[1].startswith("BM_Bas4d")):
            one = r[1].replace("threads:2", "threads:1")
            for q in table:
                if q[1] == one:
                    r[7] = (r[7] + "; " if r[7] else "") + f"2 threads: {q[2] / r[2]:.2f}x 1 thread"
    # The evader sampler against the previous one (the same trajectories, in the same process).
    for r in table:
        if r[1] == "BM_MarginalsAlone/100000":
            for q in table:
                if q[1] == "BM_MarginalsReference/100000" and q[0] == r[0]:
                    r[6] = f"{q[2] / r[2]:.2f}x previous"
    if "numpy" not in args.skip:
        print("running numpy baseline ...", file=sys.stderr, flush=True)
        nb, peak = numpy_baseline(args.build, 3)
        collected["numpy"] = {"result": nb, "peak_bytes": peak}
        table.append(["cube3d numpy", "numpy_cube3d.py (exact)", nb["median_seconds"] * 1e3, None,
                      "", peak / 2**20, "",
                      f"max |V - reach| = {nb['max_abs_difference_vs_reach']:.1e}"])
    # The 3-D system: factored (2 threads) against the sparse matrix and NumPy.
    fac = [r for r in table if r[1] == "BM_Cube3dFactored/threads:2"]
    if fac:
        for r in table:
            if r[0] in ("cube3d sparse", "cube3d numpy"):
                r[6] = f"{r[2] / fac[0][2]:.1f}x factored"
    print()
    print(f"| {'group':16} | {'row':38} | {'median ms':>10} | {'throughput':>14} | "
          f"{'peak MiB':>8} | {'ratio':>16} | note")
    print(f"|{'-' * 18}|{'-' * 40}|{'-' * 12}|{'-' * 16}|{'-' * 10}|{'-' * 18}|------")
    for g, name, t, thr, unit, peak, ratio, note in table:
        thr_text = f"{thr:.3g} {unit}" if thr else ""
        print(f"| {g:16} | {name:38} | {t:10.2f} | {thr_text:>14} | {peak:8.0f} | {ratio:>16} | "
              f"{note}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"table": table, "raw": collected}, indent=1))


if __name__ == "__main__":
    main()
