#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Every source file git tracks (C, C++, Python, shell, CMake, JavaScript) carries the line
'SPDX-License-Identifier: Apache-2.0' in its first two lines (after a shebang). Data, docs and
the example specs are not sources. Exit code 1 if any lacks it, naming them."""
import pathlib
import subprocess
import sys

root = pathlib.Path(__file__).resolve().parents[2]
TAG = "SPDX-License-Identifier: Apache-2.0"
SOURCE_SUFFIXES = {".cpp", ".h", ".c", ".py", ".pyi", ".sh", ".cmake", ".js"}
SOURCE_NAMES = {"CMakeLists.txt", "run"}


def tracked():
    try:
        out = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True,
                             check=True).stdout
        return [root / f for f in out.splitlines()]
    except (OSError, subprocess.CalledProcessError):  # not a git checkout: every file
        return [p for p in root.rglob("*") if p.is_file() and "build" not in p.parts[len(root.parts):][:1]]


missing = []
checked = 0
for path in tracked():
    if not path.is_file():
        continue
    if not (path.suffix in SOURCE_SUFFIXES or path.name in SOURCE_NAMES or
            path.name.endswith((".cmake.in", ".py.in"))):
        continue
    checked += 1
    head = path.read_text(errors="replace").split("\n", 2)[:2]
    if not any(TAG in line for line in head):
        missing.append(str(path.relative_to(root)))
for m in missing:
    print(f"FAIL no '{TAG}' line at the top of {m}")
print(f"{checked} source files; {'1 passed, 0 failed' if not missing else '0 passed, 1 failed'}")
sys.exit(1 if missing else 0)
