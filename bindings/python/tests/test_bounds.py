# SPDX-License-Identifier: Apache-2.0
"""Interval bounds (docs/bounds.md) against an independent simulator written here in NumPy: the
continuous system of each model, stepped from the spec's own numbers, under the certified policy
read from the Result, 2 * 10^4 episodes from each of five points. The success frequency must lie
within [lower - 4 s.e., upper + 4 s.e.] (s.e. = sqrt(p (1 - p) / M), at least 1 / M). The same
check with libreach's own simulator is tests/bounds/test_bounds_soundness.cpp."""

import json
import math

import numpy as np
import pytest

import reach
from conftest import SOURCE

EPISODES = 20000


def solve_with_bounds(tmp_path, spec: dict, points):
    spec = dict(spec, report={"initial_states": points})
    path = tmp_path / f"{spec['name']}.json"
    path.write_text(json.dumps(spec))
    problem = reach.load(path, bounds=True)
    result = problem.solve()
    assert result.values_lower is not None and result.values_upper is not None
    assert result.values_lower.shape == result.values.shape
    return problem, result


def cell_index(x, axes):
    """Flat cell of points x (episodes x axes) on the grid, C order, as Axis::cell_of."""
    flat = np.zeros(x.shape[0], dtype=np.int64)
    for i, a in enumerate(axes):
        h = (a["hi"] - a["lo"]) / a["cells"]
        c = np.clip(np.floor((x[:, i] - a["lo"]) / h).astype(np.int64), 0, a["cells"] - 1)
        flat = flat * a["cells"] + c
    return flat


def check(result, problem, name, simulate, points):
    informative = 0
    for state, x0 in zip(problem.initial_states, points):
        p = simulate(np.asarray(x0["x"] if isinstance(x0, dict) else x0, dtype=float), x0)
        se = max(math.sqrt(p * (1 - p) / EPISODES), 1 / EPISODES)
        lo = result.values_lower[0][state["state"]]
        hi = result.values_upper[0][state["state"]]
        assert lo - 4 * se <= p <= hi + 4 * se, f"{name} at {x0}: {p} +- {se} not in [{lo}, {hi}]"
        informative += hi - lo < 0.9
    assert informative >= 3


def test_double_integrator_numpy(tmp_path):
    spec = json.loads((SOURCE / "examples/grid/double_integrator.json").read_text())
    for a in spec["model"]["state"]:
        a["cells"] = 80
    spec["model"]["kernel"] = "factored"
    points = [[-0.7, 0.0], [0.5, -0.3], [0.1, 0.4], [-0.2, -0.6], [0.8, 0.8]]
    problem, result = solve_with_bounds(tmp_path, spec, points)
    axes = spec["model"]["state"]
    A = np.array(spec["model"]["dynamics"]["A"])
    B = np.array(spec["model"]["dynamics"]["B"])[:, 0]
    sigma = np.array(spec["model"]["dynamics"]["noise"]["sigma"])
    u_axis = spec["model"]["inputs"]["axes"][0]
    inputs = np.linspace(u_axis["lo"], u_axis["hi"], u_axis["points"])
    N = spec["objective"]["horizon"]
    policy = result.policy
    rng = np.random.default_rng(5)

    def in_target(x):
        return (np.abs(x[:, 0]) <= 0.15) & (np.abs(x[:, 1]) <= 0.15)

    def unsafe(x):
        in_grid = (np.abs(x[:, 0]) <= 1) & (np.abs(x[:, 1]) <= 1)
        obstacle = (x[:, 0] >= -0.45) & (x[:, 0] <= -0.25) & (np.abs(x[:, 1]) <= 0.3)
        return ~in_grid | obstacle

    def simulate(x0, _):
        x = np.tile(x0, (EPISODES, 1))
        alive = np.ones(EPISODES, dtype=bool)
        success = np.zeros(EPISODES, dtype=bool)
        for k in range(N + 1):
            hit = alive & in_target(x)
            success |= hit
            alive &= ~hit & ~unsafe(x)
            if k == N:
                break
            u = inputs[policy[k][cell_index(np.clip(x, -1, 1), axes)]]
            x = x @ A.T + np.outer(u, B) + rng.normal(0, sigma, size=x.shape)
        return success.mean()

    check(result, problem, "double integrator", simulate, points)


def test_thermostat_numpy(tmp_path):
    spec = json.loads((SOURCE / "examples/grid/thermostat.json").read_text())
    points = [{"x": [20.0], "mode": "off"}, {"x": [20.0], "mode": "on"},
              {"x": [21.0], "mode": "off"}, {"x": [18.2], "mode": "on"},
              {"x": [22.1], "mode": "off"}]
    problem, result = solve_with_bounds(tmp_path, spec, points)
    axis = spec["model"]["state"][0]
    cells = axis["cells"]
    N = spec["objective"]["horizon"]
    policy = result.policy
    rng = np.random.default_rng(6)
    t_inf = np.array([10.0, 26.0])  # off, on

    def simulate(x0, p0):
        t = np.full(EPISODES, x0[0])
        q = np.full(EPISODES, ["off", "on"].index(p0["mode"]))
        alive = np.ones(EPISODES, dtype=bool)
        for k in range(N + 1):
            alive &= (t >= 17.5) & (t <= 22.5)  # safety at k = 0..N; the grid is the safe set
            if k == N:
                break
            cell = cell_index(np.clip(t, 17.5, 22.5)[:, None], [axis])
            switch = policy[k][q * cells + cell] == 1  # action 1 is "switch" (s = 1)
            t = 0.8 * t + 0.2 * t_inf[q] + rng.normal(0, 0.3, EPISODES)
            flips = switch & (rng.random(EPISODES) < 0.9)
            q = np.where(flips, 1 - q, q)
        return alive.mean()

    check(result, problem, "thermostat", simulate, points)


def test_pendulum_numpy(tmp_path):
    spec = json.loads((SOURCE / "examples/grid/pendulum.json").read_text())
    points = [[1.5, 0.0], [-1.0, 1.0], [2.5, -1.0], [0.6, 0.0], [-2.8, 0.5]]
    problem, result = solve_with_bounds(tmp_path, spec, points)
    axes = spec["model"]["state"]
    sigma = np.array(spec["model"]["dynamics"]["noise"]["sigma"])
    u_axis = spec["model"]["inputs"]["axes"][0]
    inputs = np.linspace(u_axis["lo"], u_axis["hi"], u_axis["points"])
    N = spec["objective"]["horizon"]
    policy = result.policy
    rng = np.random.default_rng(7)

    def simulate(x0, _):
        th = np.full(EPISODES, x0[0])
        om = np.full(EPISODES, x0[1])
        alive = np.ones(EPISODES, dtype=bool)
        success = np.zeros(EPISODES, dtype=bool)
        for k in range(N + 1):
            alive &= np.abs(om) <= 4  # leaving the omega range is failure
            hit = alive & (np.abs(th) <= 0.3) & (np.abs(om) <= 0.6)
            success |= hit
            alive &= ~hit
            if k == N:
                break
            u = inputs[policy[k][cell_index(np.stack([th, np.clip(om, -4, 4)], axis=1), axes)]]
            th, om = (th + 0.1 * om + rng.normal(0, sigma[0], EPISODES),
                      om + 0.1 * (-9.81 * np.sin(th) - 0.5 * om + u)
                      + rng.normal(0, sigma[1], EPISODES))
            th = (th + math.pi) % (2 * math.pi) - math.pi  # the periodic angle
        return success.mean()

    check(result, problem, "pendulum", simulate, points)


def test_no_bounds_without_asking():
    result = reach.load(SOURCE / "examples/grid/thermostat.json").solve()
    assert result.values_lower is None and result.values_upper is None and result.bounds is None


def test_bounds_need_a_grid_model(tmp_path):
    with pytest.raises(reach.SpecError, match="interval bounds need a grid model"):
        reach.load(SOURCE / "examples/explicit/corridor.json", bounds=True)
