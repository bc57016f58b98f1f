#!/usr/bin/env python3
"""Checks that libreach's folders include each other without cycles and that no source file is
longer than 600 lines. Folders are the sub-folders of include/reach and src (core, json, model,
sets, plugin, io, build, ...). Prints the folder graph; exit code 1 on a cycle or a long file."""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parents[2] / "libreach"
edges = {}
long_files = []
for path in list((root / "include/reach").rglob("*.h")) + list((root / "src").rglob("*.[ch]*")):
    rel = path.relative_to(root)
    parts = rel.parts[2:] if rel.parts[0] == "include" else rel.parts[1:]
    folder = parts[0] if len(parts) > 1 else "pipeline"  # top-level files: the pipeline
    text = path.read_text()
    if text.count("\n") > 600:
        long_files.append(f"{rel}: {text.count(chr(10))} lines")
    for target in re.findall(r'#include "reach/([a-z_]+)(?:/|\.h")', text):
        if target != folder:
            edges.setdefault(folder, set()).add(target)

def find_cycle():
    state = {}
    def visit(node, stack):
        state[node] = 1
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return stack + [node, nxt]
            if nxt not in state:
                cycle = visit(nxt, stack + [node])
                if cycle:
                    return cycle
        state[node] = 2
        return None
    for n in sorted(edges):
        if n not in state:
            c = visit(n, [])
            if c:
                return c
    return None

for folder in sorted(edges):
    print(f"{folder} -> {', '.join(sorted(edges[folder]))}")
cycle = find_cycle()
failed = 0
if cycle:
    print("FAIL include cycle between folders: " + " -> ".join(cycle[cycle.index(cycle[-1]):]))
    failed += 1
for f in long_files:
    print(f"FAIL over 600 lines: {f}")
    failed += 1
print(f"{2 - min(failed, 2)} passed, {min(failed, 2)} failed")
sys.exit(1 if failed else 0)
