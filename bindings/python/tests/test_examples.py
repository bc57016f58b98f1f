# SPDX-License-Identifier: Apache-2.0
"""Every shipped example solved through Python gives exactly what `reach solve` writes."""

import json
import subprocess

import numpy as np
import pytest

import reach
from conftest import SOURCE, example_specs

PINS = json.loads((SOURCE / "tests" / "reference" / "example_v0.json").read_text())["examples"]


@pytest.mark.parametrize("spec", example_specs(), ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_identical_to_the_reach_command(spec, cli, tmp_path):
    out = tmp_path / "cli"
    subprocess.run([cli, "solve", str(spec), "-q", "-o", str(out)], check=True)
    problem = reach.load(spec)
    result = problem.solve()
    cli_values = np.load(out / "values.npy")
    assert result.values.dtype == cli_values.dtype
    assert np.array_equal(result.values, cli_values)  # bit for bit
    if (out / "policy.npy").exists():
        assert np.array_equal(result.policy, np.load(out / "policy.npy"))
    # The summaries agree too, apart from times, memory and provenance.
    summary = json.loads((out / "summary.json").read_text())
    mine = result.summary()
    for key in ("name", "objective", "initial_states", "model", "grid", "diagnostics"):
        if key in summary:
            assert mine[key] == summary[key], key
    # And V_0 stays what tests/reference/example_v0.json pins (regression values of the reach
    # command, compared to 1e-12 there too).
    pin = PINS.get(str(spec.relative_to(SOURCE)).removeprefix("examples/"))
    if pin is not None:
        v0 = result.values[0]
        assert v0.size == pin["states"]
        assert abs(v0.sum() - pin["sum_V0"]) <= 1e-12 * max(1.0, abs(pin["sum_V0"]))
        for state, value in zip(problem.initial_states, pin["initial_V0"]):
            assert abs(v0[state["state"]] - value) <= 1e-12


def test_write_matches_the_reach_command(cli, tmp_path):
    spec = SOURCE / "examples" / "grid" / "thermostat.json"
    subprocess.run([cli, "solve", str(spec), "-q", "-o", str(tmp_path / "cli")], check=True)
    reach.load(spec).solve().write(tmp_path / "py")
    for f in ("values.npy", "policy.npy"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes()


def test_check_reports_the_size():
    info = reach.check(SOURCE / "examples" / "explicit" / "corridor.json")
    # corridor.json: 4 states, 2 actions, 6 rows of 1 or 2 entries = 8 nonzeros (by hand).
    assert info["states"] == 4 and info["actions"] == 2
    assert info["nonzeros"] == 8 and info["nonzeros_exact"]


def test_grid_axes_reshape_the_values():
    problem = reach.load(SOURCE / "examples" / "grid" / "thermostat.json")
    result = problem.solve()
    # thermostat.json: 2 modes x 100 cells of 0.05 from 17.5 (summary.json "grid").
    assert problem.grid_shape == (2, 100)
    axis = problem.axes[0]
    assert axis["name"] == "T" and axis["centers"].shape == (100,)
    assert axis["centers"][0] == pytest.approx(17.525) and axis["step"] == pytest.approx(0.05)
    on_grid = result.values_on_grid(problem)
    assert on_grid.shape == (2, 100)
    for s in problem.initial_states:  # flat index = mode * 100 + cell
        cell = int(np.argmin(abs(axis["centers"] - s["point"][0])))
        assert on_grid[s["mode"], cell] == result.v0(s["state"])


def test_monte_carlo_of_the_policy():
    problem = reach.load(SOURCE / "examples" / "explicit" / "gamble.json")
    result = problem.solve()
    # gamble.json: V_0(start) = 0.95 by hand (tests/io/test_examples.cpp).
    start = problem.initial_states[0]["state"]
    assert result.v0(start) == pytest.approx(0.95, abs=1e-15)
    sim = result.simulate(start, episodes=20000, seed=3)
    assert sim.episodes == 20000
    assert abs(sim.frequency - 0.95) <= 4 * sim.standard_error
    # Same seed, same answer.
    again = result.simulate(start, episodes=20000, seed=3)
    assert again.successes == sim.successes


def test_continuous_simulation_of_a_grid_model():
    problem = reach.load(SOURCE / "examples" / "grid" / "thermostat.json")
    result = problem.solve()
    s = problem.initial_states[0]
    sim = result.simulate_continuous(s["point"], mode=s["mode"], episodes=4000, seed=2)
    # The gridding error of this example is below one standard error at this size
    # (tests/io/test_grid_examples.cpp), as `reach simulate` checks in tests/CMakeLists.txt.
    assert abs(sim.frequency - result.v0(s["state"])) <= 4 * sim.standard_error + 1e-3


def test_a_factored_kernel_is_not_stored():
    # examples/grid/cube3d_factored.json asks for a factored kernel: no matrix is built for
    # the properties (its explicit form would hold about 2e9 nonzeros).
    problem = reach.load(SOURCE / "examples" / "grid" / "cube3d_factored.json")
    assert problem.kernel_storage == "factored"
    assert problem.num_nonzeros == 0
    assert reach.load(SOURCE / "examples" / "grid" / "thermostat.json").kernel_storage == "sparse"
