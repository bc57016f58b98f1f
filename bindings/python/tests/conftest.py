"""Shared fixtures of the Python suite. Run by ctest (python.pytest), which sets PYTHONPATH to the
build tree's package, REACH_CLI to the reach command built beside it, REACH_SOURCE_DIR and
REACH_PLUGIN_PATH (the example plugin)."""

import os
import shutil
from pathlib import Path

import pytest

SOURCE = Path(os.environ.get("REACH_SOURCE_DIR", Path(__file__).resolve().parents[3]))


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
    return specs + [SOURCE / "plugins" / "example" / "example.json"]
