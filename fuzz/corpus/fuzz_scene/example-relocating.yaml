# Example scene: push the yellow target box into a 10 cm circle at the far left of the table,
# past five other boxes, a wall and a post. The format is described in docs/scene-format.md.
name: example-relocating

# The table top is the plane z = 0; centre and full size in metres.
table: {center: [0.55, 0.0], size: [0.8, 1.0]}

robot:
  base: [0.0, 0.0, 0.0]        # x, y (m), yaw (rad)
  # Joint angles (rad) with the fingertips pointing down at the pushing height over (0.33, 0), yaw pi/2.
  initial_joints: [-0.0538, 0.3203, -0.0445, -2.8559, -0.3873, 3.1787, -0.4943]
  push_height: 0.01            # fingertip centre above the table while pushing (m)

physics: {timestep: 0.008, contact_friction: 0.5}

# 5 cm cubes of 200 g; pose is [x, y, yaw] of the centre (m, m, rad).
objects:
  - {id: box0, pose: [0.50, -0.10, 0.0], target: true}
  - {id: box1, pose: [0.58, 0.05, 0.3]}
  - {id: box2, pose: [0.45, 0.15, -0.4]}
  - {id: box3, pose: [0.65, -0.22, 0.8], mass: 0.3}
  - {id: box4, pose: [0.72, 0.12, 0.0], size: [0.06, 0.04, 0.05]}
  - {id: box5, pose: [0.40, -0.28, 0.2], friction: 0.4}

# Static blocks fixed to the table: objects may touch them, the robot may not.
obstacles:
  - {id: wall, pose: [0.82, -0.15, 1.5707963267948966], size: [0.30, 0.03, 0.10]}
  - {id: post, pose: [0.55, 0.30, 0.7853981633974483], size: [0.06, 0.06, 0.12]}

# Relocating: bring the target's centre within goal_radius of (goal_x, goal_y) (m).
task:
  type: relocating
  goal_x: 0.75
  goal_y: 0.25
  goal_radius: 0.1
