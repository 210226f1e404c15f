"""The model for research code: task goal / heuristic / gradient and Gamma (world.rollout)."""
import numpy as np
import pytest

import kdrrf


@pytest.fixture
def world(small_scene):
    return kdrrf.World(small_scene)


def test_heuristic_gradient_and_goal(world):
    q = world.initial_state()
    task = world.task
    assert task.name == "relocating"
    assert not task.goal(q)
    h = task.heuristic(q)
    assert h > 0
    g = task.gradient(q)
    assert g.shape == (2, 3)
    # Against central differences of the heuristic on the target's x.
    eps = 1e-5
    objects = q.objects
    plus, minus = objects.copy(), objects.copy()
    plus[0, 0] += eps
    minus[0, 0] -= eps
    numeric = (task.heuristic(kdrrf.State(q.robot, plus)) - task.heuristic(kdrrf.State(q.robot, minus))) / (2 * eps)
    assert g[0, 0] == pytest.approx(numeric, rel=1e-4, abs=1e-6)
    # The target at the goal centre satisfies the goal.
    at_goal = objects.copy()
    at_goal[0, :2] = [0.58, -0.08]
    assert task.goal(kdrrf.State(q.robot, at_goal))


def test_rollout_moves_the_tool(world):
    q = world.initial_state()
    x0, y0, _ = world.tool_pose(q)
    r = world.rollout(q, (0.0, -0.1, 0.0), 0.4)  # away from the objects
    assert r["ok"], r["reason"]
    assert r["steps"] == 50
    x1, y1, _ = world.tool_pose(r["state"])
    assert (x1 - x0, y1 - y0) == pytest.approx((0.0, -0.04), abs=2e-3)
    assert r["tcp"][:2] == pytest.approx((x1, y1))
    assert np.array_equal(r["state"].objects, q.objects)  # nothing touched
    # Deterministic: the same rollout again gives the same state.
    assert world.rollout(q, (0.0, -0.1, 0.0), 0.4)["state"] == r["state"]


def test_rollout_pushes_an_object(world):
    q = world.initial_state()
    r = world.rollout(q, (0.15, 0.0, 0.0), 1.2)  # the tool at x = 0.35 towards object a at x = 0.5
    assert 0 in r["touched_objects"]
    assert r["state"].objects[0, 0] > 0.5 + 1e-3


def test_bad_rollout_arguments(world):
    q = world.initial_state()
    with pytest.raises(ValueError):
        world.rollout(q, (5.0, 0.0, 0.0), 0.4)  # above the speed bound
    with pytest.raises(ValueError):
        world.task.heuristic(kdrrf.State(q.robot, np.zeros((3, 3))))
