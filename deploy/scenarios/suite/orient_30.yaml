# trajswarm scenario (test suite, docs/scenarios.md): Tool turns 30 deg about the vertical between start, via and goal.
name: orient_30
description: "Tool turns 30 deg about the vertical between start, via and goal."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.6, 0.4]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: mid
    position: [1.15, 0, 0.7]
    orientation: [0, 0.991444861374, 0.13052619222, 0]
goal:
  position: [0.9, 0.6, 0.4]
  orientation: [0, 0.965925826289, 0.258819045103, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
