name: hand-written
table: {center: [0.55, 0.0], size: [0.8, 1.0]}
robot:
  base: [0, 0, 0]
  push_height: 0.01
objects:
  - {id: a, pose: [0.5, 0.0, 0.0], target: true}
  - {id: b, pose: [0.55, 0.22, 0.0]}
task:
  type: relocating
  goal_x: 0.58
  goal_y: -0.08
  goal_radius: 0.06
# A scene as written by hand: no robot.initial_joints. `kdrrf plan` solves them by IK at the
# default start tool pose, 0.35 m in front of the base (add `start_tool: [x, y, yaw]` under robot
# to choose another). kdRRF solves it in a second or two; the C++ and Python tests use it (they
# refer to its lines: keep the comments below the scene).
