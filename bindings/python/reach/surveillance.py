# SPDX-License-Identifier: Apache-2.0
"""reach.surveillance: helpers of the PTZ surveillance plugin (Kariotoglou et al.).

footprints(problem), footprint(pan, tilt), marginals(problem, evader) and scene(problem) draw a
surveillance problem's scene; TASKS and load_task(name) give the paper's four tasks (shipped
example specs); DeviceError is the camera's error (a reach.ExternalError). The extension
reach._surveillance is built with the surveillance plugin (CMake option
REACH_BUILD_SURVEILLANCE, on by default); the core module reach._reach does not need it.
"""

from __future__ import annotations

try:
    from ._surveillance import DeviceError, footprint, footprints, marginals, scene  # noqa: F401
except ImportError as e:  # a core-only build
    raise ImportError("reach.surveillance is not available: libreach was built without the "
                      "surveillance plugin (REACH_BUILD_SURVEILLANCE=OFF)") from e

from . import Problem, examples_dir, load

__all__ = ["DeviceError", "TASKS", "footprint", "footprints", "load_task", "marginals", "scene"]

# The paper's four surveillance tasks (Kariotoglou et al., Sec. V), shipped as example specs.
TASKS = ("acquire_1", "track_1", "track_1_acquire_2", "track_1_and_2")


def load_task(name: str) -> Problem:
    """Loads one of the paper's four tasks (TASKS) from the shipped examples."""
    if name not in TASKS:
        raise KeyError(f"unknown task '{name}': expected one of {', '.join(TASKS)}")
    return load(examples_dir() / "surveillance" / f"{name}.json")
