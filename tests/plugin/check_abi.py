#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The plugin ABI's fingerprint: a SHA-256 of the headers a plugin includes (reach/plugin/author.h
and every libreach header it reaches), with comments and white space taken out so that a
comment or a reformatting does not count as a change. tests/plugin/abi_hashes.txt records one fingerprint per
kPluginAbiVersion. The test fails when the headers' fingerprint is not the one recorded for the
version reach/plugin/registry.h declares: raise the version when the headers change, and record
the new fingerprint (the message says both). Exit code 1 on a mismatch."""
import hashlib
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parents[2]
include = root / "libreach" / "include"


def strip(text):
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return "".join(text.split())  # line breaks, indentation and spacing do not count either


def reachable(start):
    seen, todo = set(), [start]
    while todo:
        h = todo.pop()
        if h in seen:
            continue
        seen.add(h)
        for inc in re.findall(r'#include "(reach/[^"]+)"', (include / h).read_text()):
            todo.append(inc)
    return sorted(seen)


headers = reachable("reach/plugin/author.h")
digest = hashlib.sha256()
for h in headers:
    digest.update(h.encode() + b"\0" + strip((include / h).read_text()).encode() + b"\0")
fingerprint = digest.hexdigest()
version = int(re.search(r"kPluginAbiVersion\s*=\s*(\d+)",
                        (include / "reach/plugin/registry.h").read_text()).group(1))
recorded = {}
table = root / "tests" / "plugin" / "abi_hashes.txt"
for line in table.read_text().splitlines():
    if line.strip() and not line.startswith("#"):
        v, h = line.split()
        recorded[int(v)] = h
print(f"plugin ABI version {version}: {len(headers)} headers, fingerprint {fingerprint}")
if recorded.get(version) == fingerprint:
    print("1 passed, 0 failed")
    sys.exit(0)
if version in recorded:
    print(f"FAIL the plugin ABI headers changed since version {version} was recorded: raise "
          f"kPluginAbiVersion in libreach/include/reach/plugin/registry.h to {version + 1} and add "
          f"the line '{version + 1} {fingerprint}' to tests/plugin/abi_hashes.txt")
else:
    print(f"FAIL version {version} has no recorded fingerprint: add the line "
          f"'{version} {fingerprint}' to tests/plugin/abi_hashes.txt")
print("0 passed, 1 failed")
sys.exit(1)
