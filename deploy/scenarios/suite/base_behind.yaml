# trajswarm scenario (test suite, docs/scenarios.md): A via behind the robot (base past 150 deg each way).
name: base_behind
description: "A via behind the robot (base past 150 deg each way)."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.7, 0.4]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: behind
    position: [-1.2, 0, 0.7]
    orientation: [0, 1, 0, 0]
goal:
  position: [0.9, 0.7, 0.4]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [-1.4, -1.4, 0.05], max: [1.6, 1.4, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
