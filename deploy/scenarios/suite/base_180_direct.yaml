# trajswarm scenario (test suite, docs/scenarios.md): Direct move from the front to the back, base about 180 deg.
name: base_180_direct
description: "Direct move from the front to the back, base about 180 deg."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [1, -0.1, 0.6]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
vias: []
goal:
  position: [-1, -0.1, 0.6]
  orientation: [0, 1, 0, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [-1.4, -1.4, 0.05], max: [1.6, 1.4, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
