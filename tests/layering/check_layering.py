#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The code's shape, checked against what docs/architecture.md says of it:
  1. libreach's folders (the sub-folders of include/reach and src; top-level files are the
     pipeline) include each other exactly as the folder graph in docs/architecture.md says
     (between the <!-- folder graph --> markers), and without cycles;
  2. no source file of libreach, surveillance or bindings is over 600 lines, and no function
     over 100 (tests and benchmarks are exempt).
--print prints the graph as the document should have it. Exit code 1 on any failure."""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parents[2]
lib = root / "libreach"


def folder_graph():
    edges = {}
    for path in list((lib / "include/reach").rglob("*.h")) + list((lib / "src").rglob("*.[ch]*")):
        rel = path.relative_to(lib)
        parts = rel.parts[2:] if rel.parts[0] == "include" else rel.parts[1:]
        folder = parts[0] if len(parts) > 1 else "pipeline"
        edges.setdefault(folder, set())
        for target in re.findall(r'#include "reach/([a-z_]+)(?:/|\.h")', path.read_text()):
            if target != folder:
                edges[folder].add(target)
    return edges


def graph_lines(edges):
    return [f"{f} -> {', '.join(sorted(t)) if t else '(nothing)'}" for f, t in sorted(edges.items())]


def documented_graph():
    text = (root / "docs/architecture.md").read_text()
    m = re.search(r"<!-- folder graph -->\n(.*?)<!-- /folder graph -->", text, re.S)
    if not m:
        return None
    return [line.strip() for line in m.group(1).splitlines() if "->" in line]


def find_cycle(edges):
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


def strip_code(text):
    """Comments and literals blanked, newlines kept (for counting a function's lines)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
            continue
        raw = re.match(r'R"([^(]*)\(', text[i:i + 20]) if c == "R" else None
        if raw and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            end = ")" + raw.group(1) + '"'
            j = text.find(end, i + len(raw.group(0)))
            j = n if j < 0 else j + len(end)
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
            continue
        if c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum())):
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
            continue
        out.append(c)
        i += 1
    return "".join(out)


SCOPE = re.compile(r"\b(class|struct|enum|union|namespace)\b")


def long_functions(path, limit):
    """(name, first line, lines) of each function body longer than `limit` lines. A body is a
    brace block opened at namespace or class scope after a parameter list; braces of
    constructor initialiser lists are passed over."""
    text = strip_code(path.read_text(errors="replace"))
    stack, header, saved, line, found, preprocessor = [], "", "", 1, [], False
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
            preprocessor = False
            header += " "
            continue
        if c == "#" and not header.strip():
            preprocessor = True
        if preprocessor:
            continue
        if any(kind == "body" for kind, _, _ in stack):
            if c == "{":
                stack.append(("block", line, ""))
            elif c == "}":
                kind, start, name = stack.pop()
                if kind == "body":
                    if text[i + 1:i + 200].lstrip()[:1] in (",", "{"):
                        header = saved  # a braced initialiser of a constructor's member
                        continue
                    if line - start + 1 > limit:
                        found.append((name, start, line - start + 1))
                    header = ""
            continue
        if c == "{":
            paren = header.find("(")
            kw = SCOPE.search(header)
            if (kw and (paren < 0 or kw.start() < paren)) or ("extern" in header and paren < 0):
                stack.append(("scope", line, ""))
                header = ""
            elif paren >= 0 and "=" not in header[:paren].replace("operator=", "").replace("==", ""):
                words = header[:paren].split()
                saved = header
                stack.append(("body", line, words[-1] if words else "?"))
            else:
                stack.append(("block", line, ""))
                header = ""
        elif c == "}":
            if stack:
                stack.pop()
            header = ""
        elif c == ";":
            header = ""
        else:
            header += c
    return found


def size_failures():
    failures = []
    sources = []
    for folder in ("libreach", "surveillance", "bindings"):
        for ext in ("*.h", "*.cpp", "*.c", "*.py"):
            sources += [p for p in (root / folder).rglob(ext) if "tests" not in p.parts]
    for path in sorted(sources):
        rel = path.relative_to(root)
        lines = path.read_text(errors="replace").count("\n")
        if lines > 600:
            failures.append(f"over 600 lines: {rel}: {lines} lines")
        if path.suffix != ".py":
            for name, start, length in long_functions(path, 100):
                failures.append(f"a function over 100 lines: {rel}:{start}: {name}, {length} lines")
    return failures


edges = folder_graph()
if "--print" in sys.argv:
    print("\n".join("    " + line for line in graph_lines(edges)))
    sys.exit(0)
failed = []
documented = documented_graph()
actual = graph_lines(edges)
if documented is None:
    failed.append("docs/architecture.md has no <!-- folder graph --> block")
elif documented != actual:
    missing = [line for line in actual if line not in documented]
    stale = [line for line in documented if line not in actual]
    failed.append("docs/architecture.md's folder graph is not the code's (regenerate it with "
                  "tests/layering/check_layering.py --print):\n  code has:   " +
                  "\n  code has:   ".join(missing) + "\n  doc says:   " + "\n  doc says:   ".join(stale))
cycle = find_cycle(edges)
if cycle:
    failed.append("include cycle between folders: " + " -> ".join(cycle[cycle.index(cycle[-1]):]))
failed += size_failures()
for f in failed:
    print("FAIL " + f)
checks = 4
print(f"{checks - min(len(failed), checks)} passed, {min(len(failed), checks)} failed")
sys.exit(1 if failed else 0)
