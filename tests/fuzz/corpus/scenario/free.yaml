# trajswarm scenario: see docs/scenarios.md for every key.
name: free
description: "No obstacle: the reference environment."
robot:
  urdf: ../robots/kr15/kr15.urdf
  limits: ../robots/kr15/kr15_limits.yaml
  base_link: base_link
  tip_link: tool0
# Pick on the right, transfer in front, place on the left; tool pointing down throughout.
# Identical in free.yaml, one_obstacle.yaml and two_obstacles.yaml so that results compare.
start:
  # Tool down (q5 = -(q2 + q3)) at about (0.899, -0.698, 0.400) m; branch front-up-noflip.
  joints: [-0.66, -0.65, 0.35, 0.0, 0.30, 0.66]
vias:
  - name: transfer
    position: [1.2, 0.0, 0.7]
    orientation: [0.0, 1.0, 0.0, 0.0]
goal:
  position: [0.9, 0.7, 0.4]
  orientation: [0.0, 1.0, 0.0, 0.0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8   # decision vector: 8 x 3 coordinates + 9 weights = 33
  samples: 64
  workspace: {min: [0.4, -1.0, 0.1], max: [1.5, 1.0, 1.3]}
  weight_range: [0.5, 2.0]
weights:
  execution_time: 1.0
  joint_distance: 0.05
  cartesian_length: 0.2
  singularity: 1.0
  obstacle: 10.0
penalties:
  manipulability_threshold: 0.01
  clearance_margin: 0.05
  unreachable: 100.0
  joint_limit: 100.0
  collision: 100.0
obstacles: []
