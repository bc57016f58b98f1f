# SPDX-License-Identifier: Apache-2.0
"""Result.write(dir) follows the directory rule of `reach solve -o` (issue 30): a directory is
replaced only when reach's .reach-result marker names every entry in it."""

import json

import pytest

import reach
from conftest import SOURCE


def solved():
    return reach.load(SOURCE / "examples" / "explicit" / "gamble.json").solve()


def test_write_replaces_only_what_reach_wrote(tmp_path):
    r = solved()
    out = tmp_path / "out"
    r.write(out)
    marker = (out / ".reach-result").read_text().splitlines()
    assert set(marker[1:]) == {"summary.json", "values.npy", "policy.npy"}
    r.write(out)  # reach's own result: replaced
    (out / "notes.txt").write_text("mine")
    with pytest.raises(reach.IoError, match="reach did not write: notes.txt"):
        r.write(out)
    assert (out / "notes.txt").read_text() == "mine"


def test_write_keeps_a_folder_with_a_summary_json(tmp_path):
    folder = tmp_path / "thesis"
    (folder / "Documents").mkdir(parents=True)
    (folder / "summary.json").write_text("")
    (folder / "Documents" / "thesis.tex").write_text("precious")
    with pytest.raises(reach.IoError, match="no .reach-result marker"):
        solved().write(folder)
    assert (folder / "Documents" / "thesis.tex").read_text() == "precious"


def test_summary_of_a_spec_named_with_byte_0xff(tmp_path):
    import os
    name = os.fsencode(str(tmp_path)) + b"/g\xff.json"
    with open(name, "wb") as f:
        f.write((SOURCE / "examples" / "explicit" / "gamble.json").read_bytes())
    r = reach.load(os.fsdecode(name)).solve()
    summary = r.summary()  # a str: the byte is escaped as \xff
    assert summary["spec_file"].endswith("g\\xff.json")
    assert summary["escaped_strings"]["fields"] == ["/provenance/spec_file", "/spec_file"]
    r.write(tmp_path / "out")
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["spec_file"] == summary["spec_file"]
