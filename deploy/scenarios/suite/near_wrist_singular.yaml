# trajswarm scenario (test suite, docs/scenarios.md): Tool almost aligned with the forearm at the via (wrist close to q5 = 0).
name: near_wrist_singular
description: "Tool almost aligned with the forearm at the via (wrist close to q5 = 0)."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.5, 0.6]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: reach
    position: [1.35, 0, 1]
    orientation: [0.707106781187, 0, 0.707106781187, 0]
goal:
  position: [0.9, 0.5, 0.6]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
