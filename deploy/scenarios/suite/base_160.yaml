# trajswarm scenario (test suite, docs/scenarios.md): Base turns about 160 deg: from the right side to the front-left.
name: base_160
description: "Base turns about 160 deg: from the right side to the front-left."
robot:
  urdf: ../../robots/kr15/kr15.urdf
  limits: ../../robots/kr15/kr15_limits.yaml
start:
  position: [0.3, -1, 0.6]
  orientation: [0, 0.707106781187, -0.707106781187, 0]
  branch: front-up-noflip
vias:
  - name: over
    position: [1, 0, 0.9]
    orientation: [0, 1, 0, 0]
goal:
  position: [-0.2, 1, 0.6]
  orientation: [0, 0.642787609687, 0.766044443119, 0]
  branch: front-up-noflip
path:
  degree: 3
  free_control_points: 8
  samples: 64
  workspace: {min: [-1.4, -1.4, 0.05], max: [1.6, 1.4, 1.5]}
  weight_range: [0.5, 2.0]
obstacles: []
