"""The Python executor hook: a kdrrf.Executor subclass drives the closed loop; its exceptions end
the run as execution-failed, never a crash."""
import numpy as np
import pytest

import kdrrf


class Wrapping(kdrrf.Executor):
    """A Python executor that hands everything to the simulated one, and records what it saw."""

    def __init__(self, scene, seed):
        super().__init__()
        self.sim = kdrrf.SimulatedExecutor(scene, seed=seed)
        self.segments = []

    def observe(self):
        return self.sim.observe()

    def execute(self, segment):
        self.segments.append(segment)
        return self.sim.execute(segment)


def test_python_executor_runs_the_loop(small_scene):
    ex = Wrapping(small_scene, 2)
    r = kdrrf.plan(small_scene, seed=2, budget=30, executor=ex)
    assert r["outcome"] == "goal", r["message"]
    assert len(ex.segments) == r["num_cycles"]
    s = ex.segments[0]
    assert s.controls.shape == (len(s.predicted), 3) and len(s.predicted) > 0
    assert s.transit.ndim == 2 and s.transit.shape[1] == 7
    assert s.duration > 0 and np.all(s.durations == s.duration)
    assert s.predicted[0].objects.shape == (small_scene.num_objects, 3)
    # Wrapping the simulated executor changes nothing: the run is the one without the wrapper.
    direct = kdrrf.plan(small_scene, seed=2, budget=30)
    assert np.array_equal(r["final_state"]["objects"], direct["final_state"]["objects"])
    assert r["num_actions"] == direct["num_actions"]
    # One trajectory frame per observation.
    assert len(r["trajectory"]["t"]) == r["num_cycles"] + 1


def test_a_segment_gives_its_trajectories_within_the_franka_limits(small_scene):
    ex = Wrapping(small_scene, 2)
    kdrrf.plan(small_scene, seed=2, budget=30, executor=ex)
    velocity = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
    acceleration = np.array([15, 7.5, 10, 12.5, 15, 20, 20])
    kinds = []
    for segment in ex.segments:
        parts = segment.trajectory(rate=1000)
        kinds += [p["kind"] for p in parts]
        for p in parts:
            q = p["q"]
            assert q.shape == (len(p["t"]), 7) and p["dq"].shape == q.shape and p["ddq"].shape == q.shape
            assert p["duration"] == pytest.approx(p["t"][-1])
            # From rest to rest, within the limits with the 10 % margin, by the positions alone.
            held = np.vstack([q[:1], q[:1], q, q[-1:], q[-1:]])
            v = np.diff(held, axis=0) * 1000
            a = np.diff(v, axis=0) * 1000
            assert np.all(np.abs(v) <= 0.9 * velocity + 1e-9)
            assert np.all(np.abs(a) <= 0.9 * acceleration + 1e-6)
            assert np.allclose(p["dq"][1:], np.diff(q, axis=0) * 1000)
            assert max(p["peaks"].values()) <= 1
        if segment.transit.shape[0] >= 2:
            assert np.allclose(parts[0]["q"][0], segment.transit[0]) and np.allclose(parts[0]["q"][-1], segment.transit[-1])
        assert np.allclose(parts[-1]["q"][0], segment.root.robot)
    assert "pushes" in kinds
    with pytest.raises(ValueError, match="margin"):
        ex.segments[0].trajectory(margin=1.5)


class FailsOnSecondSegment(Wrapping):
    def execute(self, segment):
        if self.segments:
            raise RuntimeError("gripper jammed")
        return super().execute(segment)


def test_exception_in_execute_fails_the_run(small_scene):
    ex = FailsOnSecondSegment(small_scene, 2)
    r = kdrrf.plan(small_scene, seed=2, budget=30, executor=ex)
    assert r["outcome"] == "execution-failed" and r["success"] is False
    assert "RuntimeError: gripper jammed" in r["message"]
    assert r["num_cycles"] == 2


class BadObservation(kdrrf.Executor):
    def observe(self):
        return np.zeros(7), np.zeros((5, 3))  # the scene has 2 objects

    def execute(self, segment):
        raise AssertionError("never reached")


def test_bad_observation_fails_the_run(small_scene):
    r = kdrrf.plan(small_scene, budget=5, executor=BadObservation())
    assert r["outcome"] == "execution-failed"
    assert "object poses: expected shape (2 x 3), got (5 x 3)" in r["message"]
    assert r["num_cycles"] == 0


class NotImplemented_(kdrrf.Executor):
    pass


def test_missing_methods_fail_the_run(small_scene):
    r = kdrrf.plan(small_scene, budget=5, executor=NotImplemented_())
    assert r["outcome"] == "execution-failed"
    assert "observe" in r["message"]


def test_not_an_executor_is_a_type_error(small_scene):
    with pytest.raises(TypeError):
        kdrrf.plan(small_scene, budget=1, executor=object())


def test_simulated_executor_observes_with_noise(small_scene):
    clean = kdrrf.SimulatedExecutor(small_scene, seed=3)
    noisy = kdrrf.SimulatedExecutor(small_scene, seed=3, position_noise=0.01)
    joints, poses = clean.observe()
    assert joints.shape == (7,) and poses.shape == (2, 3)
    assert np.array_equal(poses[:, :2], [[0.5, 0.0], [0.55, 0.22]])
    _, noisy_poses = noisy.observe()
    assert not np.array_equal(noisy_poses, poses)
    assert np.array_equal(noisy.true_state().objects, clean.true_state().objects)
