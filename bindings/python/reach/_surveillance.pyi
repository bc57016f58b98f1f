# SPDX-License-Identifier: Apache-2.0
"""Type stubs of the extension module reach._surveillance (bindings/python/src/surveillance_module.cpp)."""

from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

from ._reach import ExternalError, Problem

class DeviceError(ExternalError): ...

def footprints(
    problem: Problem, states: Sequence[int] | None = None
) -> npt.NDArray[np.float64]: ...
def footprint(pan: float, tilt: float, zoom: float = 1.0) -> npt.NDArray[np.float64]: ...
def marginals(problem: Problem, evader: str) -> list[dict[str, Any]]: ...
def scene(problem: Problem) -> dict[str, Any]: ...
