# SPDX-License-Identifier: Apache-2.0
"""libreach: stochastic reachability of discrete-time stochastic hybrid systems.

Load a JSON spec and solve it::

    import reach
    problem = reach.load("examples/explicit/corridor.json")
    result = problem.solve()
    result.values[0]          # V_0 as a NumPy view, shape (n,)
    result.policy[0]          # mu_0 (action ids), shape (n,)

Or build a problem from arrays (a scipy.sparse CSR matrix with one row per state-action pair,
or the raw CSR arrays) with Problem.from_arrays. Errors are reach.Error subclasses carrying the
messages of the reach command (SpecError has .file and .pointer). See docs/python.md.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from . import _paths
from ._reach import (  # noqa: F401  (re-exported)
    CancelToken,
    Cancelled,
    Error,
    ExternalError,
    IoError,
    ModelError,
    PluginError,
    Problem,
    Result,
    Simulation,
    SpecError,
    UnsupportedError,
    __version__,
    _problem_from_csr,
    check,
    load,
)

__all__ = [
    "CancelToken", "Cancelled", "Error", "ExternalError", "IoError", "ModelError",
    "PluginError", "Problem", "Result", "Simulation", "SpecError", "UnsupportedError", "check",
    "load", "surveillance", "examples_dir", "__version__",
]

# Deprecated: the camera's errors are reach.surveillance.DeviceError, a subclass of this.
DeviceError = ExternalError


def __getattr__(name: str):
    # reach.surveillance is imported on first use: it is a separate extension, built with the
    # surveillance plugin.
    if name == "surveillance":
        import importlib

        return importlib.import_module(".surveillance", __name__)
    raise AttributeError(f"module 'reach' has no attribute '{name}'")


def examples_dir() -> Path:
    """The directory of the shipped example specs (examples/ of the source, or the installed
    share/reach/examples; REACH_EXAMPLES_DIR overrides both)."""
    candidates = [os.environ.get("REACH_EXAMPLES_DIR"),
                  Path(__file__).resolve().parent / _paths.INSTALLED_EXAMPLES_RELATIVE,
                  _paths.SOURCE_EXAMPLES]
    for c in candidates:
        if c and Path(c, "explicit", "corridor.json").is_file():
            return Path(c)
    raise IoError("the shipped examples were not found (set REACH_EXAMPLES_DIR)")


def _default_row_actions(row_group_start: np.ndarray) -> np.ndarray:
    # Rows of state s are actions 0, 1, ... in order.
    counts = np.diff(row_group_start)
    starts = np.repeat(row_group_start[:-1], counts)
    return (np.arange(int(row_group_start[-1])) - starts).astype(np.uint32)


def _check_row_groups(row_group_start: np.ndarray, row_action, rows: int) -> None:
    # Named errors for what NumPy or the engine would report as something else (issue 29).
    if row_group_start.ndim != 1 or len(row_group_start) < 2:
        raise ValueError("row_group_start: expected n+1 >= 2 offsets (n states)")
    if not np.issubdtype(row_group_start.dtype, np.integer):
        raise TypeError(f"row_group_start: expected integers, got {row_group_start.dtype} "
                        "(offsets are not truncated)")
    if row_group_start[0] != 0:
        raise ValueError(f"row_group_start must start at 0, not {row_group_start[0]}")
    if np.any(np.diff(row_group_start) < 0):
        at = int(np.argmax(np.diff(row_group_start) < 0))
        raise ValueError(f"row_group_start must be non-decreasing: entry {at + 1} "
                         f"({row_group_start[at + 1]}) is below entry {at} ({row_group_start[at]})")
    if row_action is not None and len(np.asarray(row_action)) != rows:
        raise ValueError(f"row_action: expected one action id per row ({rows}), got "
                         f"{len(np.asarray(row_action))}")


def _from_arrays(kernel, target=None, safe=None, *, horizon: int, objective: str = "reach_avoid",
                 direction: str = "sup", row_group_start=None, row_action=None,
                 num_actions: int | None = None, copy: bool = False) -> Problem:
    """A problem from arrays.

    kernel: a scipy.sparse matrix of shape (#rows, n), one row per enabled (state, action)
      pair, grouped by state (row_group_start gives state s the rows
      row_group_start[s]:row_group_start[s+1]; without it every state has the same number of
      rows, #rows / n); or a tuple (row_group_start, row_action, row_start, column, value) of
      raw CSR arrays (docs/data-layout.md).
    row_action: the action id of each row (default: 0, 1, ... within each group).
    target, safe: covering functions p(x) = P(x in K): None (the empty target / the whole safe
      set), a number, an array of shape (n,) (every step) or (horizon+1, n).
    objective: 'reach_avoid', 'reach' (safe ignored) or 'safety' (target ignored).
    direction: 'sup' (max over policies) or 'inf'.
    The arrays are validated (row sums <= 1, probabilities in [0, 1]). The kernel reads them in
    place, without a copy, where their layout is the engine's (C-contiguous; int64 offsets,
    uint32 or int32 columns, float64 values; a scipy CSR matrix's indices and data are), and
    marks those arrays read-only, since changing them would bypass the validation; other
    arrays are converted once. copy=True copies everything and leaves your arrays writable.
    """
    if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)):
        raise TypeError(f"horizon: expected an integer >= 0, got {type(horizon).__name__}")
    if isinstance(kernel, tuple):
        if len(kernel) != 5:
            raise ValueError("a raw kernel is (row_group_start, row_action, row_start, column, value)")
        row_group_start, row_action, row_start, column, value = (np.asarray(a) for a in kernel)
        n = len(row_group_start) - 1
        originals = (row_start, column, value)
    else:
        import scipy.sparse as sp  # only needed for matrices

        if not sp.issparse(kernel):
            raise TypeError("kernel: expected a scipy.sparse matrix or a tuple of CSR arrays")
        m = kernel if kernel.format == "csr" else sp.csr_matrix(kernel)
        if not m.has_canonical_format:
            m = m.copy()
            m.sum_duplicates()  # also sorts the columns
        n = m.shape[1]
        if n == 0:
            raise ValueError("kernel: the matrix has no states (0 columns)")
        row_start, column, value = m.indptr, m.indices, m.data
        originals = (m.indptr, m.indices, m.data)
        if row_group_start is None:
            if m.shape[0] % n != 0:
                raise ValueError(f"kernel has {m.shape[0]} rows, not a multiple of its {n} "
                                 "columns: pass row_group_start")
            row_group_start = np.arange(n + 1) * (m.shape[0] // n)
        row_group_start = np.asarray(row_group_start)
        if len(row_group_start) != n + 1 or row_group_start[-1] != m.shape[0]:
            raise ValueError(f"row_group_start must have n+1 = {n + 1} entries ending at the "
                             f"kernel's {m.shape[0]} rows")
    _check_row_groups(np.asarray(row_group_start), row_action, len(row_start) - 1)
    if row_action is None:
        row_action = _default_row_actions(np.asarray(row_group_start, dtype=np.int64))
    row_action = np.asarray(row_action)
    if num_actions is None:
        num_actions = int(row_action.max()) + 1 if len(row_action) else 1
    target = 0.0 if target is None else target
    safe = 1.0 if safe is None else safe
    if copy:
        row_start, column, value = (np.array(a, copy=True) for a in (row_start, column, value))
    elif column.dtype == np.int32 and column.flags.c_contiguous:
        column = column.view(np.uint32)  # same bits; negative ids become >= n and are refused
    problem = _problem_from_csr(n, num_actions, row_group_start, row_action, row_start, column,
                                value, target, safe, horizon, objective, direction)
    if not copy:
        for original, used in zip(originals, problem.kernel()[2:]):
            if np.shares_memory(original, used):
                original.setflags(write=False)
    return problem


Problem.from_arrays = staticmethod(_from_arrays)


def _values_on_grid(self: Result, problem: Problem, stage: int = 0) -> np.ndarray:
    """V_stage reshaped onto problem.grid_shape (a view)."""
    return self.values[stage].reshape(problem.grid_shape)


Result.values_on_grid = _values_on_grid


def _result_repr(self: Result) -> str:
    """What a result holds, in one line (issue 29: the default repr said nothing)."""
    values = self.values
    stages = values.shape[0] if values.ndim == 2 else 1
    states = values.shape[-1]
    parts = [f"solver={self.solver!r}", f"horizon={self.horizon}", f"states={states}",
             f"value_stages={stages}",
             f"policy={'none' if self.policy is None else 'x'.join(map(str, self.policy.shape))}",
             f"V0 in [{float(values.reshape(stages, states)[0].min()):.6g}, "
             f"{float(values.reshape(stages, states)[0].max()):.6g}]",
             f"solve_seconds={self.solve_seconds:.3g}"]
    if self.values_lower is not None:
        parts.append("bounds=lower,upper")
    return "reach.Result(" + ", ".join(parts) + ")"


Result.__repr__ = _result_repr
