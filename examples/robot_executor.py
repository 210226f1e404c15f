"""The executor hook a real robot bridge implements (ROS 2 / franka_ros2 / AprilTag tracking).

kdrrf.plan(..., executor=MyRobot()) runs the closed loop of Alg. 1 against any kdrrf.Executor:
  observe()        -> (robot_joints[7], object_poses[N x 3]): read the arm's joint state and the
                      tracked objects' (x, y, yaw) on the table, in the scene's frame and order.
  execute(segment) -> None or a report dict: move along segment.transit (a joint path in free
                      space), then apply each twist of segment.controls for segment.duration s
                      (tool centre point, world frame), then wait until the objects are at rest.
                      segment.trajectory(rate=1000) gives both as jerk-limited joint trajectories a
                      1 kHz controller takes (docs/robot.md). segment.predicted holds the planner's
                      predicted state after each control, for a driver that wants to check or stop
                      early (return executed_controls=k).
An exception ends the run as 'execution-failed' with its message; Ctrl-C cancels it.

This stand-in streams each segment's trajectories to a stand-in send() at 1 kHz (where a real
driver writes the robot's joint command), checking them against the limits from their samples
alone; the simulated executor stands in for the robot's physics, with perception noise added as a
camera pipeline would, and the segment is stopped early when the observed objects stray from the
prediction.

    PYTHONPATH=build/python python3 examples/robot_executor.py [--budget 60] [--noise 0.003]
"""
import argparse

import numpy as np

import kdrrf


# Franka's published joint limits (rad/s, rad/s^2, rad/s^3), and the share of them the trajectories keep.
VELOCITY = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
ACCELERATION = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
JERK = np.array([7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0])
MARGIN = 0.1


def check_limits(q, rate):
    """Raises if the samples, at rest before and after, break a joint limit (by finite differences)."""
    held = np.vstack([q[:1]] * 3 + [q] + [q[-1:]] * 3)
    v = np.diff(held, axis=0) * rate
    a = np.diff(v, axis=0) * rate
    j = np.diff(a, axis=0) * rate
    for name, x, limit in (("velocity", v, VELOCITY), ("acceleration", a, ACCELERATION), ("jerk", j, JERK)):
        over = np.abs(x) > limit * (1 - MARGIN) * (1 + 1e-9)
        if over.any():
            k, joint = np.argwhere(over)[0]
            raise RuntimeError(f"joint {joint + 1} {name} {x[k, joint]:.4g} at sample {k} over its limit")


class NoisyRobot(kdrrf.Executor):
    def __init__(self, scene, noise_m, seed):
        super().__init__()
        self.sim = kdrrf.SimulatedExecutor(scene, seed=seed, friction_spread=0.2)  # "the real world"
        self.noise = noise_m
        self.rng = np.random.default_rng(seed)
        self.segments = 0
        self.commands = 0      # joint commands sent
        self.commanded_s = 0.0  # seconds of them at 1 kHz
        self.last_command = None

    def send(self, q):
        """Where a real driver writes the robot's joint position command (one per millisecond)."""
        self.last_command = q
        self.commands += 1

    def observe(self):
        joints, poses = self.sim.observe()  # a real driver: joint states + AprilTag poses
        poses = poses.copy()
        poses[:, :2] += self.rng.normal(0.0, self.noise, size=(len(poses), 2))
        return joints, poses

    def execute(self, segment):
        self.segments += 1
        # The transit, then the pushes, each from rest to rest at 1 kHz: stream every sample.
        for part in segment.trajectory(rate=1000):
            check_limits(part["q"], 1000)
            for q in part["q"]:
                self.send(q)
            self.commanded_s += part["duration"]
        # The stand-in's physics carries the segment out (a real robot has just done so).
        report = self.sim.execute(segment)
        if not report["ok"]:
            raise RuntimeError(f"robot stopped: {report['reason']}")
        return report


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--task", default="relocating")
    parser.add_argument("--objects", type=int, default=8)
    parser.add_argument("--budget", type=float, default=60.0)
    parser.add_argument("--noise", type=float, default=0.003, help="observation noise (m, std)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    scene = kdrrf.generate_scene(args.task, seed=args.seed, objects=args.objects)
    robot = NoisyRobot(scene, args.noise, args.seed)
    run = kdrrf.plan(scene, seed=args.seed, budget=args.budget, executor=robot,
                     progress=lambda c: print(f"cycle {c['cycle']}: h {c['heuristic_start']:.3f} -> "
                                              f"{c['heuristic_observed']:.3f}", flush=True))
    print(f"{run['outcome']} after {robot.segments} segments, {run['num_actions']} actions, "
          f"{run['planning_time_s']:.1f} s planning; {run['message']}")
    print(f"{robot.commands} joint commands sent ({robot.commanded_s:.1f} s at 1 kHz), all within the limits")
    return 0 if run["outcome"] in ("goal", "budget") else 1


if __name__ == "__main__":
    raise SystemExit(main())
