# SPDX-License-Identifier: Apache-2.0
"""Errors carry the reach command's messages; solves can be cancelled and interrupted."""

import os
import re
import signal
import subprocess
import threading

import numpy as np
import pytest
import scipy.sparse as sp

import reach
from conftest import HAVE_SURVEILLANCE, SOURCE, names_surveillance

FIXTURES = sorted((SOURCE / "tests" / "spec_errors").glob("*.json"))


# The message for a plugin's type in a spec that does not name the plugin depends on whether the
# process has loaded that plugin before: the module, once it has (for an earlier spec), says
# which plugin to add; a fresh reach command lists the types it knows. Both refuse the spec.
REGISTRY_DEPENDENT = {"surveillance_visible_without_plugin"}
# The .expected text is the reader's without a plugin loader (tests/io/test_spec_errors.cpp); with
# one, as here and in the reach command, the same spec is a PluginError naming the search path.
LOADER_DEPENDENT = {"plugin_unknown"}


@pytest.mark.parametrize("spec", FIXTURES, ids=lambda p: p.stem)
def test_spec_errors_match_the_reach_command(spec, cli, tmp_path):
    # (A fixture named surveillance_* is about the plugin, even one that forgets to name it.)
    if (names_surveillance(spec) or spec.stem.startswith("surveillance_")) and not HAVE_SURVEILLANCE:
        pytest.skip("built without the surveillance plugin")
    expected = spec.with_suffix(".expected").read_text().strip()
    cli_run = subprocess.run([cli, "solve", "-q", "-o", str(tmp_path / "out"), str(spec)],
                             capture_output=True, text=True)
    with pytest.raises(reach.Error) as info:
        reach.load(spec)
    message = str(info.value)
    if spec.stem in LOADER_DEPENDENT:
        assert isinstance(info.value, reach.PluginError) and cli_run.returncode == 7
    else:
        assert expected in message
    assert not (tmp_path / "out").exists()
    if spec.stem not in REGISTRY_DEPENDENT:
        # The very text the command prints (the module loads plugins as the command does), but
        # for the memory the machine has free at the time of each run (the memory guard's
        # message quotes it; tests running beside change it).
        def free_memory_masked(text):
            return re.sub(r"the [0-9.e+]+ GiB available", "the N GiB available", text)
        assert free_memory_masked(message) in free_memory_masked(cli_run.stderr)
    if isinstance(info.value, reach.SpecError):
        assert cli_run.returncode == 3
        assert info.value.file == str(spec)
        assert message.startswith(f"{spec}: ") and message.endswith(info.value.detail)
        assert f"at {info.value.pointer or '/'}: " in message


def test_error_types():
    with pytest.raises(reach.IoError):
        reach.load("/nonexistent/spec.json")
    with pytest.raises(reach.SpecError) as info:
        reach.load(SOURCE / "tests" / "spec_errors" / "bad_objective_type.json")
    assert info.value.pointer == "/objective/type"
    assert issubclass(reach.SpecError, reach.Error) and issubclass(reach.Error, RuntimeError)


def test_missing_plugin_is_a_plugin_error(tmp_path):
    spec = tmp_path / "needs_plugin.json"
    spec.write_text((SOURCE / "examples" / "explicit" / "corridor.json").read_text()
                    .replace('"name": "corridor",', '"name": "x", "plugin": "no-such-plugin",'))
    with pytest.raises(reach.PluginError, match="reach-plugin-no-such-plugin.so"):
        reach.load(spec, plugin_path=[str(tmp_path)])


def long_problem(horizon):
    # A random 2000-state, 3-action kernel: each stage takes microseconds, so a solve of this
    # horizon would run for many seconds if nothing stopped it.
    rng = np.random.default_rng(1)
    n, a, succ = 2000, 3, 4
    rows = n * a
    cols = rng.integers(0, n, size=(rows, succ))
    vals = np.full((rows, succ), 1.0 / succ)
    m = sp.csr_matrix((vals.ravel(), (np.repeat(np.arange(rows), succ), cols.ravel())),
                      shape=(rows, n))
    target = (np.arange(n) < 10).astype(float)
    return reach.Problem.from_arrays(m, target, None, horizon=horizon, objective="reach")


def test_cancel_from_another_thread():
    problem = long_problem(10**6)
    token = reach.CancelToken()
    started = threading.Event()
    stages = []

    def progress(stage, horizon):
        stages.append(stage)
        started.set()

    def canceller():
        started.wait()
        token.cancel()

    t = threading.Thread(target=canceller)
    t.start()
    with pytest.raises(reach.Cancelled):
        problem.solve(store="first_stage", policy=False, progress=progress, cancel=token)
    t.join()
    assert token.cancelled
    assert 0 < len(stages) < 10**6  # stopped long before the end


def test_progress_callback_can_cancel_and_raise():
    problem = long_problem(100)
    with pytest.raises(reach.Cancelled):
        problem.solve(progress=lambda stage, horizon: stage > 90)  # False at stage 90
    def boom(stage, horizon):
        raise ZeroDivisionError("from the callback")
    with pytest.raises(ZeroDivisionError, match="from the callback"):
        problem.solve(progress=boom)
    # Counting down N-1 .. 0 after the terminal stage.
    seen = []
    problem.solve(progress=lambda s, h: seen.append((s, h)))
    assert seen[0] == (99, 100) and seen[-1] == (0, 100) and len(seen) == 100


def test_ctrl_c_interrupts_a_solve():
    problem = long_problem(10**6)
    started = threading.Event()
    timer = threading.Thread(target=lambda: (started.wait(), os.kill(os.getpid(), signal.SIGINT)))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        problem.solve(store="first_stage", policy=False, progress=lambda s, h: started.set())
    timer.join()


def test_the_gil_is_released_while_solving():
    # Another Python thread makes progress while a solve without a callback runs.
    problem = long_problem(3000)
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(1)
            done.wait(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    problem.solve(store="first_stage", policy=False)
    done.set()
    t.join()
    assert len(ticks) > 3
