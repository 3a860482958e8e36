# trajswarm scenario (test suite, docs/scenarios.md): A via far out, near the stretched elbow.
name: near_stretched
description: "A via far out, near the stretched elbow."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.8, -0.6, 0.5]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: far
    position: [1.55, 0, 0.6]
    orientation: [0, 1, 0, 0]
goal:
  position: [0.8, 0.6, 0.5]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
