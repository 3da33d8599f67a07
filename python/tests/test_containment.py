"""The Python package against the CLI and the paper: same bits as `containment run`, containment
error decaying on the paper scenario, sweeps equal to runs, clear ValueErrors on bad input."""

import json
import math
import os
import signal
import subprocess
import threading
import tempfile

import numpy as np
import pytest

import containment

CLI = os.environ.get("CONTAINMENT_BIN")


def test_presets_and_scenarios_round_trip():
    names = containment.presets()
    assert "paper" in names and "paper-vs-baselines" in names
    s = containment.Scenario.from_preset("paper")
    assert (s.name, s.num_followers, s.dim) == ("paper", 5, 6)
    again = containment.Scenario.from_toml(s.to_toml())
    assert again.to_toml() == s.to_toml()
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(s.to_toml())
    try:
        assert containment.Scenario.from_file(f.name).to_toml() == s.to_toml()
    finally:
        os.unlink(f.name)


def test_run_returns_arrays_and_the_error_decays_on_the_paper_scenario():
    s = containment.Scenario.from_preset("paper")
    r = containment.run(s, t_end=20.0)
    n = r["t"].shape[0]
    assert r["q"].shape == (n, 5, 6) and r["qd"].shape == (n, 5, 6) and r["e1"].shape == (n, 5, 6)
    assert r["leader_q"].shape == (n, 4, 6)
    assert r["hull_distance"].shape == (n, 5) and r["e1_norm"].shape == (n,)
    assert np.all(np.isfinite(r["q"]))
    # ‖E1‖ is the norm of the stacked e1.
    assert math.isclose(np.linalg.norm(r["e1"][-1]), r["e1_norm"][-1], rel_tol=1e-12)
    # The paper's law: ‖E1‖ falls by more than 10x in 20 s and the followers end near the hull.
    assert r["e1_norm"][-1] < 0.1 * r["e1_norm"][0]
    assert r["summary"]["completed"] is True
    assert r["hull_distance"][-1].max() < 0.1


@pytest.mark.skipif(CLI is None, reason="CONTAINMENT_BIN (the CLI binary) is not set")
def test_a_run_has_the_bits_of_the_cli():
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([CLI, "run", "paper", "--t-end", "3", "--set", "controller.gains.alpha1=0.4",
                        "--out", out], check=True, capture_output=True)
        with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
            cli = json.load(f)
    s = containment.Scenario.from_preset("paper")
    r = containment.run(s, t_end=3.0, set=["controller.gains.alpha1=0.4"])
    assert r["summary"]["state_digest"] == cli["state_digest"]
    assert r["summary"]["trajectory_csv_fnv1a"] == cli["trajectory_csv_fnv1a"]
    edited = s.with_set(["controller.gains.alpha1=0.4", "integration.t_end_secs=3"])
    assert containment.run_digest(edited) == cli["state_digest"]


def test_sweep_rows_are_runs():
    spec = """
base = "demo-2d"
set = ["integration.t_end_secs=1.0"]
[axes]
"controller.gains.alpha1" = [0.5, 2.0]
seed = { range = [1, 3] }
"""
    cols = containment.sweep(spec)
    assert list(cols["run"]) == list(range(6))
    assert cols["controller.gains.alpha1"] == ["0.5", "0.5", "0.5", "2.0", "2.0", "2.0"]
    assert all(cols["completed"])
    for k in (0, 4):
        s = containment.Scenario.from_preset("demo-2d").with_set([
            "integration.t_end_secs=1.0",
            f"controller.gains.alpha1={cols['controller.gains.alpha1'][k]}",
            f"seed={cols['seed'][k]}",
        ])
        assert containment.run_digest(s) == cols["state_digest"][k]
    part = containment.sweep(spec, runs=[4, 1])
    assert part["state_digest"] == [cols["state_digest"][4], cols["state_digest"][1]]
    # Larger α1 contains faster on this scenario: the final error is smaller.
    assert cols["final_e1_norm"][3] < cols["final_e1_norm"][0]
    # Runs spread over all cores give the rows of one thread.
    one = containment.sweep(spec, threads=1)
    for key, col in cols.items():
        if isinstance(col, np.ndarray):
            np.testing.assert_array_equal(one[key], col, err_msg=key)
        else:
            assert one[key] == col, key


def test_bad_input_raises_value_error_naming_the_field():
    s = containment.Scenario.from_preset("paper")
    with pytest.raises(ValueError, match="alpha9"):
        containment.run(s, t_end=1.0, set=["controller.gains.alpha9=1"])
    with pytest.raises(ValueError, match="TOML"):
        containment.Scenario.from_toml("name = 'x'\ndim = [\n")
    with pytest.raises(ValueError, match="no preset"):
        containment.Scenario.from_preset("nope")
    with pytest.raises(ValueError, match="t_end"):
        containment.run(s, t_end=-1.0)
    with pytest.raises(ValueError, match="alpha1"):
        containment.run(s, t_end=1.0, set=["controller.gains.alpha1=-1"])
    with pytest.raises(ValueError, match="empty"):
        containment.sweep('base = "demo-2d"\n[axes]\nseed = []\n')
    with pytest.raises(ValueError, match="threads = 0"):
        containment.sweep('base = "demo-2d"\n[axes]\nseed = [1]\n', threads=0)
    with pytest.raises(ValueError, match="out of range"):
        containment.sweep('base = "demo-2d"\n[axes]\nseed = [1]\n', runs=[5])
    report = containment.check(s)
    assert report["valid"] is True and len(report["lb_eigenvalues"]) == 5


def test_ctrl_c_stops_long_runs_and_sweeps():
    # Each call is an hour of work or more (a run of 10^6 s, a sweep of 10^5 runs): SIGINT 0.3 s
    # in must end it with KeyboardInterrupt; without that the test would hang for an hour.
    # A shell's background job (CI runs so) starts with SIGINT ignored, and Python then installs
    # no handler of its own: install the one an interactive Python has.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _interrupt_each_call()
    finally:
        signal.signal(signal.SIGINT, previous)


def _interrupt_each_call():
    s = containment.Scenario.from_preset("paper")
    calls = [
        lambda: containment.run(s, t_end=1e6),
        lambda: containment.run_digest(s.with_set(["integration.t_end_secs=1000000"])),
        lambda: containment.sweep('base = "paper"\n[axes]\nseed = { range = [1, 100000] }\n'),
    ]
    for call in calls:
        timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            call()
        timer.join()
    # And the package still works afterwards.
    assert containment.run(s, t_end=0.5)["summary"]["completed"] is True


def test_the_dask_backend_gives_the_local_rows():
    pytest.importorskip("dask.distributed")
    spec = """
base = "demo-2d"
set = ["integration.t_end_secs=1.0"]
[axes]
"controller.gains.alpha1" = [0.5, 1.0, 2.0]
seed = { range = [1, 4] }
"""
    local = containment.sweep(spec)
    remote = containment.sweep(spec, backend="dask", n_workers=2, chunk_size=3)
    assert list(remote["run"]) == list(range(12))
    for key, col in local.items():
        if isinstance(col, np.ndarray):
            np.testing.assert_array_equal(remote[key], col, err_msg=key)
        else:
            assert remote[key] == col, key
    some = containment.sweep(spec, runs=[7, 2], backend="dask", n_workers=1)
    assert some["state_digest"] == [local["state_digest"][7], local["state_digest"][2]]
    with pytest.raises(ValueError, match="backend"):
        containment.sweep(spec, backend="ray")
    with pytest.raises(ValueError, match="alpha9"):
        containment.sweep(spec.replace("alpha1", "alpha9"), backend="dask")


def test_an_independent_numpy_implementation_reaches_the_cores_state():
    # python/reference/demo2d_numpy.py writes demo-2d from the paper's equations alone (numpy,
    # vectorised over followers, RK4): its state at t = 3 s agrees with the core's to round-off.
    import importlib.util

    path = os.path.join(os.path.dirname(__file__), "..", "reference", "demo2d_numpy.py")
    spec = importlib.util.spec_from_file_location("demo2d_numpy", path)
    ref = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ref)
    q, qd, _, e1 = ref.simulate(t_end=3.0)
    r = containment.run(containment.Scenario.from_preset("demo-2d"), t_end=3.0)
    assert r["t"][-1] == pytest.approx(3.0)
    assert np.abs(q - r["q"][-1]).max() < 1e-9
    assert np.abs(qd - r["qd"][-1]).max() < 1e-9
    assert e1 == pytest.approx(r["e1_norm"][-1], rel=1e-9)
