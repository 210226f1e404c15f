"""kdrrf.plan: a real closed-loop run, its result against the CLI's run file, parameters, progress."""
import json
import os
import subprocess

import numpy as np
import pytest

import kdrrf

BUDGET = 30.0


@pytest.fixture(scope="module")
def run():
    scene = kdrrf.Scene.from_yaml(__import__("conftest").SMALL_SCENE, "small.yaml")
    cycles = []
    result = kdrrf.plan(scene, seed=2, budget=BUDGET, progress=cycles.append)
    return scene, result, cycles


def test_plan_reaches_the_goal(run):
    _, r, _ = run
    assert r["success"] is True and r["outcome"] == "goal", r["message"]
    assert r["format"] == "kdrrf-run/1"
    assert r["planner"] == "kdrrf" and r["seed"] == 2 and r["task"] == "relocating"
    assert r["num_actions"] > 0 and r["num_cycles"] == len(r["cycles"])
    assert r["planning_time_s"] < BUDGET


def test_large_arrays_are_numpy(run):
    scene, r, _ = run
    t = r["trajectory"]
    frames = len(t["t"])
    assert frames > 1
    assert isinstance(t["robot"], np.ndarray) and t["robot"].shape == (frames, 7)
    assert t["objects"].shape == (frames, scene.num_objects, 3)
    assert t["tcp"].shape == (frames, 4)
    assert isinstance(r["final_state"]["objects"], np.ndarray)
    assert r["final_state"]["objects"].shape == (scene.num_objects, 3)
    # The final frame is where the objects ended: the target within the goal circle.
    x, y = t["objects"][-1, 0, :2]
    assert np.hypot(x - 0.58, y + 0.08) <= 0.06


def test_same_run_as_the_command_line(run, tmp_path, small_scene_text):
    """The dict is the run file `kdrrf plan` writes for the same scene and seed."""
    _, r, _ = run
    binary = os.environ.get("KDRRF_BINARY")
    if not binary:
        pytest.skip("KDRRF_BINARY not set (CTest sets it)")
    (tmp_path / "s.yaml").write_text(small_scene_text)
    subprocess.run([binary, "plan", "s.yaml", "--seed", "2", "--budget", str(BUDGET), "-o", "run.json",
                    "--no-pictures"], cwd=tmp_path, check=True, capture_output=True)
    cli = json.loads((tmp_path / "run.json").read_text())
    assert set(cli) == set(r)
    for key in ["outcome", "num_actions", "num_cycles", "num_transit_motions", "heuristic_final", "scene_yaml"]:
        assert cli[key] == r[key], key
    assert np.array_equal(np.array([f["robot"] for f in cli["trajectory"]]), r["trajectory"]["robot"])
    assert np.array_equal(np.array(cli["final_state"]["objects"]), r["final_state"]["objects"])


def test_progress_called_per_cycle(run):
    _, r, cycles = run
    assert len(cycles) == r["num_cycles"]
    assert [c["cycle"] for c in cycles] == list(range(len(cycles)))
    assert all(c["forest"]["forest_size"] > 0 for c in cycles)
    assert cycles[-1]["elapsed_planning_s"] == pytest.approx(r["planning_time_s"], abs=1e-3)


def test_simulated_executor_object_is_the_default_run(run):
    scene, r, _ = run
    mine = kdrrf.plan(scene, seed=2, budget=BUDGET, executor=kdrrf.SimulatedExecutor(scene, seed=2))
    assert mine["outcome"] == r["outcome"]
    assert np.array_equal(mine["trajectory"]["objects"], r["trajectory"]["objects"])


def test_params_have_defaults_and_ranges():
    params = kdrrf.params("kdrrf", "relocating")
    trees = params["trees"]
    assert trees["type"] == "int" and trees["min"] <= trees["value"] <= trees["max"]
    assert trees["value"] == 5  # N_tree of the paper
    assert all("help" in p and "value" in p for p in params.values())
    assert set(kdrrf.planners()) >= {"kdrrf", "dhrrt", "kdrrf-uniform"}
    assert kdrrf.params("dhrrt", "relocating")["trees"]["value"] == 1


def test_bad_parameter_raises(small_scene):
    with pytest.raises(ValueError, match="trees"):
        kdrrf.plan(small_scene, params={"trees": 0}, budget=1)
    with pytest.raises(ValueError):
        kdrrf.plan(small_scene, planner="nope", budget=1)
