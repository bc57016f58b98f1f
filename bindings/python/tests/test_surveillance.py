# SPDX-License-Identifier: Apache-2.0
"""The surveillance helpers: the same footprints, marginals and values the plugin's DP uses."""

import math

import numpy as np
import pytest

import reach
from conftest import HAVE_SURVEILLANCE, SOURCE

pytestmark = pytest.mark.skipif(not HAVE_SURVEILLANCE, reason="built without the surveillance plugin")

TASKS = ["acquire_1", "track_1", "track_1_acquire_2", "track_1_and_2"]


@pytest.fixture(scope="module")
def acquire():
    return reach.load(SOURCE / "examples" / "surveillance" / "acquire_1.json")


def test_footprints_are_the_camera_geometry_at_the_grid_nodes(acquire):
    axes = {a["name"]: a for a in acquire.axes}
    assert acquire.grid_shape == tuple(len(a["centers"]) for a in acquire.axes)
    fp = reach.surveillance.footprints(acquire)
    assert fp.shape == (acquire.num_states, 4, 2)
    # State s = (pan i, tilt j) in C order; acquire_1.json has no zoom axis (zoom 1) and the
    # paper's camera (Table I), which reach.surveillance.footprint uses by default.
    names = [a["name"] for a in acquire.axes]
    for s in (0, 1, 777, acquire.num_states - 1):
        idx = np.unravel_index(s, acquire.grid_shape)
        pan = axes[names[0]]["centers"][idx[0]]
        tilt = axes[names[1]]["centers"][idx[1]]
        assert np.allclose(fp[s], reach.surveillance.footprint(pan, tilt), atol=1e-12)
    # Counter-clockwise quadrilaterals: positive shoelace area.
    x, y = fp[..., 0], fp[..., 1]
    area = 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)
    assert np.all(area > 0)


def test_marginals_are_distributions(acquire):
    steps = reach.surveillance.marginals(acquire, "e1")
    scene = reach.surveillance.scene(acquire)
    assert len(steps) == acquire.horizon + 1 == scene["horizon"] + 1
    for m in steps:
        assert m["probability"].min() > 0
        assert math.isclose(m["probability"].sum() + m["outside"], 1.0, abs_tol=1e-12)
        assert m["centers"].shape == (len(m["cells"]), 2)
    # k = 0 is the exact start (docs/surveillance.md).
    x0, y0, _ = scene["evader_starts"][0]
    assert steps[0]["centers"].tolist() == [[x0, y0]]
    with pytest.raises(KeyError):
        reach.surveillance.marginals(acquire, "nobody")


def test_the_four_tasks_load_and_solve():
    assert list(reach.surveillance.TASKS) == TASKS
    for task in TASKS:
        problem = reach.surveillance.load_task(task)
        result = problem.solve(store="first_stage")
        assert result.values.shape == (1, 2340)  # the paper's 60 x 39 camera states
        v = result.values[0]
        assert v.min() >= 0 and v.max() <= 1


def test_helpers_refuse_other_problems():
    corridor = reach.load(SOURCE / "examples" / "explicit" / "corridor.json")
    with pytest.raises(reach.UnsupportedError, match="surveillance"):
        reach.surveillance.footprints(corridor)
