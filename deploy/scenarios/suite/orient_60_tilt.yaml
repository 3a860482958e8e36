# trajswarm scenario (test suite, docs/scenarios.md): Tool tilts 30 deg at the via and turns 60 deg at the goal.
name: orient_60_tilt
description: "Tool tilts 30 deg at the via and turns 60 deg at the goal."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.9, -0.6, 0.45]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias:
  - name: mid
    position: [1.1, 0, 0.75]
    orientation: [-0.258819045103, 0.965925826289, 0, 0]
goal:
  position: [0.9, 0.6, 0.45]
  orientation: [0, 0.866025403784, 0.5, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [0.2, -1.2, 0.05], max: [1.6, 1.2, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
