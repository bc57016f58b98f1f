# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures of the Python suite. Run by ctest (python.pytest), which sets PYTHONPATH to the
build tree's package, REACH_CLI to the reach command built beside it, REACH_SOURCE_DIR and
REACH_PLUGIN_PATH (the example plugin)."""

import importlib.util
import json
import os
import shutil
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("REACH_SOURCE_DIR", Path(__file__).resolve().parents[3]))

# A core-only build (REACH_BUILD_SURVEILLANCE=OFF) has neither the surveillance plugin nor
# reach.surveillance: the cases that need them are skipped there, and only there.
HAVE_SURVEILLANCE = importlib.util.find_spec("reach._surveillance") is not None
needs_surveillance = pytest.mark.skipif(not HAVE_SURVEILLANCE,
                                        reason="built without the surveillance plugin")


def names_surveillance(spec: Path) -> bool:
    """True if the spec file names the surveillance plugin."""
    try:
        plugin = json.loads(spec.read_text()).get("plugin", [])
    except (ValueError, AttributeError):
        return False
    return "surveillance" in (plugin if isinstance(plugin, list) else [plugin])


@pytest.fixture(scope="session")
def source() -> Path:
    return SOURCE


@pytest.fixture(scope="session")
def cli() -> str:
    path = os.environ.get("REACH_CLI") or shutil.which("reach")
    if not path:
        pytest.skip("the reach command is not available (set REACH_CLI)")
    return path


def example_specs():
    specs = sorted((SOURCE / "examples").glob("*/*.json"))
    if not HAVE_SURVEILLANCE:
        specs = [s for s in specs if not names_surveillance(s)]
    return specs + [SOURCE / "plugins" / "example" / "example.json"]
