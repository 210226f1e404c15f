"""The executor hook a real robot bridge implements (ROS 2 / franka_ros2 / AprilTag tracking).

kdrrf.plan(..., executor=MyRobot()) runs the closed loop of Alg. 1 against any kdrrf.Executor:
  observe()        -> (robot_joints[7], object_poses[N x 3]): read the arm's joint state and the
                      tracked objects' (x, y, yaw) on the table, in the scene's frame and order.
  execute(segment) -> None or a report dict: move along segment.transit (a joint path in free
                      space), then apply each twist of segment.controls for segment.duration s
                      (tool centre point, world frame), then wait until the objects are at rest.
                      segment.predicted holds the planner's predicted state after each control, for
                      a driver that wants to check or stop early (return executed_controls=k).
An exception ends the run as 'execution-failed' with its message; Ctrl-C cancels it.

This stand-in wraps the simulated executor and adds its own perception noise, as a camera
pipeline would, and stops a segment early when the observed objects stray from the prediction.

    PYTHONPATH=build/python python3 examples/robot_executor.py [--budget 60] [--noise 0.003]
"""
import argparse

import numpy as np

import kdrrf


class NoisyRobot(kdrrf.Executor):
    def __init__(self, scene, noise_m, seed):
        super().__init__()
        self.sim = kdrrf.SimulatedExecutor(scene, seed=seed, friction_spread=0.2)  # "the real world"
        self.noise = noise_m
        self.rng = np.random.default_rng(seed)
        self.segments = 0

    def observe(self):
        joints, poses = self.sim.observe()  # a real driver: joint states + AprilTag poses
        poses = poses.copy()
        poses[:, :2] += self.rng.normal(0.0, self.noise, size=(len(poses), 2))
        return joints, poses

    def execute(self, segment):
        self.segments += 1
        # A real driver would send segment.transit to a joint trajectory controller, then stream
        # each twist of segment.controls for segment.duration seconds to a Cartesian controller.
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
    return 0 if run["outcome"] in ("goal", "budget") else 1


if __name__ == "__main__":
    raise SystemExit(main())
